//! Collision-free IK: the robot's collision geometry, scenes of obstacles, the
//! allowed-collision set, exact clearance queries (parry3d) and the solver that keeps a
//! clearance. See `docs/collision.md`.
//!
//! ```
//! use swarmik::collision::{CollisionModel, RobotGeometry, Scene};
//! let text = r#"<robot name="one">
//!   <link name="base"/>
//!   <link name="arm"><collision><origin xyz="0.25 0 0"/>
//!     <geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
//!   <joint name="q" type="revolute"><parent link="base"/><child link="arm"/>
//!     <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
//! </robot>"#;
//! let robot = swarmik::model::urdf::from_str(text, "base", &["arm"])?;
//! let geometry = RobotGeometry::from_urdf_str(text, std::path::Path::new("."), &robot)?;
//! let scene_text = "[[obstacle]]\nname = \"ball\"\nshape = \"sphere\"\nsize = [0.1]\nxyz = [0.0, 0.4, 0.0]\n";
//! let scene = Scene::from_str(scene_text, "scene", std::path::Path::new("."), robot.unit(), &geometry)?;
//! let model = CollisionModel::new(&robot, geometry, scene, None, true, 0.0)?;
//! let mut ws = model.workspace(&robot);
//! // Pointing along x the arm is 0.275 m from the ball's surface (0.4 − 0.1 − 0.025)...
//! let free = model.check(&robot, &[0.0], &mut ws)?;
//! assert!(free.collision_free);
//! assert!((free.min_clearance.unwrap() - 0.275).abs() < 1e-9);
//! // ... and turned a quarter towards +y it goes through it.
//! let hit = model.check(&robot, &[std::f64::consts::FRAC_PI_2], &mut ws)?;
//! assert!(!hit.collision_free);
//! assert_eq!(hit.closest_pair.unwrap(), ["arm".to_string(), "ball".to_string()]);
//! # Ok::<(), swarmik::Error>(())
//! ```

pub mod acm;
pub mod bench;
pub mod bodies;
pub mod check;
pub mod geometry;
pub mod scene;
pub mod solve;

pub use acm::{AllowedCollisions, AllowedPair};
pub use bodies::{Body, Placement, RobotGeometry};
pub use check::{ClearanceReport, Closest, CollisionModel, CollisionWorkspace};
pub use geometry::ShapeSpec;
pub use scene::{Obstacle, ObstacleSpec, Scene, SceneFile};
pub use solve::{
    solve_collision_free, track_collision_free, CollisionAlgorithm, CollisionSolveConfig,
    CollisionSolveReport, CollisionTrackPose,
};
