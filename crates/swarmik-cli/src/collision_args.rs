//! The collision options shared by `solve`, `track` and `bench ik`.

use crate::args::RobotArgs;
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use swarmik::collision::{AllowedCollisions, CollisionModel, RobotGeometry, Scene};
use swarmik::Robot;

/// Samples of the allowed-collision computation when no file is given.
pub const ACM_SAMPLES: usize = 1000;

/// `--scene`, `--clearance`, `--self-collision`, `--allowed-collisions`.
#[derive(clap::Args, Clone, Default)]
pub struct CollisionArgs {
    /// A scene file (TOML): obstacles in the robot's base frame and unit (see docs/collision.md).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Clearance every robot link must keep from obstacles and other links (robot unit).
    #[arg(long, default_value_t = 0.0)]
    pub clearance: f64,
    /// Self-collision checks: on (default when the robot has collision geometry) or off.
    #[arg(long, value_parser = ["on", "off"])]
    pub self_collision: Option<String>,
    /// The allowed-collision file: read if it exists, else computed and written there.
    #[arg(long)]
    pub allowed_collisions: Option<PathBuf>,
    /// Collision search: branches (closed-form branches nearest the start first, then LM
    /// restarts; default), lm (LM restarts with verification and repair) or hybrid (free-space
    /// restarts and a penalised memetic swarm).
    #[arg(long, default_value = "branches", value_parser = ["branches", "lm", "hybrid"])]
    pub collision_algorithm: String,
}

/// The collision geometry of the robot of `a`: URDF `<collision>` elements, or the capsules of
/// a robot file's rows.
pub fn load_geometry(a: &RobotArgs, robot: &Robot) -> Result<RobotGeometry> {
    let text = match swarmik::model::BUILTIN.iter().find(|(n, _)| *n == a.robot) {
        Some((_, t)) => t.to_string(),
        None => {
            std::fs::read_to_string(&a.robot).with_context(|| format!("cannot read {}", a.robot))?
        }
    };
    // Told apart by content, as the robot itself was loaded (`model::file_kind`).
    match swarmik::model::file_kind(&text, &a.robot)? {
        swarmik::model::FileKind::Urdf => Ok(RobotGeometry::from_urdf_file(&a.robot, robot)?),
        // MJCF geometry is not read: such a robot has none to check.
        swarmik::model::FileKind::Mjcf => Ok(RobotGeometry::default()),
        _ => {
            let file = swarmik::model::RobotFile::parse(&text, &a.robot)?;
            Ok(RobotGeometry::from_robot_file(&file, robot)?)
        }
    }
}

impl CollisionArgs {
    /// The collision model, or `None` when nothing is to be checked (no scene and no
    /// self-collision).
    pub fn model(&self, a: &RobotArgs, robot: &Robot) -> Result<Option<CollisionModel>> {
        let geometry = load_geometry(a, robot)?;
        let self_collision = match self.self_collision.as_deref() {
            Some("off") => false,
            Some(_) => {
                if geometry.is_empty() {
                    bail!(
                        "--self-collision on: robot `{}` has no collision geometry",
                        robot.name()
                    );
                }
                true
            }
            None => !geometry.is_empty(),
        };
        if self.scene.is_none() && !self_collision {
            if self.allowed_collisions.is_some() || self.clearance != 0.0 {
                bail!("--allowed-collisions and --clearance need --scene or self-collision checks");
            }
            return Ok(None);
        }
        if geometry.is_empty() {
            bail!(
                "robot `{}` has no collision geometry (URDF <collision> elements, or `collision = {{ radius = R }}` rows)",
                robot.name()
            );
        }
        let scene = match &self.scene {
            Some(p) => Scene::from_file(p, robot.unit(), &geometry)?,
            None => Scene::empty(),
        };
        let acm = if self_collision {
            Some(match &self.allowed_collisions {
                Some(p) if p.exists() => AllowedCollisions::from_file(p, &geometry)?,
                Some(p) => {
                    let acm = AllowedCollisions::compute(robot, &geometry, ACM_SAMPLES, 1)?;
                    std::fs::write(p, acm.to_toml_string()?)
                        .with_context(|| format!("cannot write {}", p.display()))?;
                    eprintln!(
                        "wrote the allowed-collision set ({} pairs) to {}",
                        acm.pairs.len(),
                        p.display()
                    );
                    acm
                }
                None => AllowedCollisions::compute(robot, &geometry, ACM_SAMPLES, 1)?,
            })
        } else {
            None
        };
        Ok(Some(CollisionModel::new(
            robot,
            geometry,
            scene,
            acm.as_ref(),
            self_collision,
            self.clearance,
        )?))
    }

    /// The collision solver's constants.
    pub fn solve_config(&self) -> swarmik::collision::CollisionSolveConfig {
        swarmik::collision::CollisionSolveConfig {
            algorithm: match self.collision_algorithm.as_str() {
                "lm" => swarmik::collision::CollisionAlgorithm::Lm,
                "hybrid" => swarmik::collision::CollisionAlgorithm::Hybrid,
                _ => swarmik::collision::CollisionAlgorithm::Branches,
            },
            ..Default::default()
        }
    }
}
