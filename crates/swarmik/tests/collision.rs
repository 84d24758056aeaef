//! Collision geometry, scenes, allowed-collision sets, clearance queries and the
//! collision-free solver.

#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use swarmik::collision::{
    solve_collision_free, AllowedCollisions, CollisionAlgorithm, CollisionModel,
    CollisionSolveConfig, Placement, RobotGeometry, Scene,
};
use swarmik::goal::Goal;
use swarmik::ik::SolverConfig;
use swarmik::{Error, Robot};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ur5() -> (Robot, RobotGeometry) {
    let path = repo().join("robots/urdf/ur5_collision.urdf");
    let robot = swarmik::model::urdf::from_file(&path, "base_link", &["tool0"]).unwrap();
    let geometry = RobotGeometry::from_urdf_file(&path, &robot).unwrap();
    (robot, geometry)
}

fn panda() -> (Robot, RobotGeometry) {
    let path = repo().join("robots/urdf/panda7_collision.urdf");
    let robot = swarmik::model::urdf::from_file(&path, "base_link", &["flange"]).unwrap();
    let geometry = RobotGeometry::from_urdf_file(&path, &robot).unwrap();
    (robot, geometry)
}

fn scene(robot: &Robot, g: &RobotGeometry, name: &str) -> Scene {
    Scene::from_file(repo().join("robots/scenes").join(name), robot.unit(), g).unwrap()
}

fn message(e: Error) -> String {
    e.to_string()
}

#[test]
fn urdf_links_become_bodies_and_fixed_links_follow_their_segment() {
    let (robot, g) = ur5();
    let names: Vec<&str> = g.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "base_link",
            "shoulder_pan_link",
            "shoulder_lift_link",
            "elbow_link",
            "wrist_1_link",
            "wrist_2_link",
            "wrist_3_link",
            "tool0"
        ]
    );
    assert_eq!(g.bodies[0].segment, None);
    // tool0 hangs from wrist_3_link through a fixed joint: same segment, parent body wrist_3.
    let wrist3 = robot
        .segments()
        .iter()
        .position(|s| s.name == "wrist_3_link")
        .unwrap();
    assert_eq!(g.bodies[7].segment, Some(wrist3));
    assert_eq!(g.bodies[7].parent, Some(6));
    assert_eq!(g.bodies[3].parts.len(), 2); // sphere + cylinder
}

/// The exact minimum by brute force: every rigid part posed from the FK frames, every pair.
fn brute_force_min(robot: &Robot, g: &RobotGeometry, s: &Scene, q: &[f64]) -> f64 {
    let mut fk = swarmik::kinematics::FkWorkspace::new(robot);
    let mut out = vec![swarmik::Frame::IDENTITY; 1];
    robot.fk_into(q, &mut fk, &mut out);
    let frames = fk.segment_frames();
    let mut best = f64::INFINITY;
    for b in &g.bodies {
        for p in &b.parts {
            let Placement::Rigid {
                segment,
                offset,
                shape,
                ..
            } = p
            else {
                panic!("URDF parts are rigid")
            };
            let f = segment.map_or(*robot.base(), |k| frames[k]);
            let iso = f.to_isometry() * offset;
            for o in &s.obstacles {
                if o.allowed_bodies.contains(&g.body_index(&b.name).unwrap()) {
                    continue;
                }
                let c = parry3d_f64::query::contact(
                    &iso,
                    shape.as_ref(),
                    &o.pose,
                    o.shape.as_ref(),
                    10.0,
                )
                .unwrap()
                .unwrap();
                best = best.min(c.dist);
            }
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn bounding_sphere_culling_keeps_the_exact_minimum(t in prop::collection::vec(0.0f64..=1.0, 6)) {
        let (robot, g) = ur5();
        let s = scene(&robot, &g, "ur5_table.toml");
        let model = CollisionModel::new(&robot, g.clone(), s.clone(), None, false, 0.0).unwrap();
        let q: Vec<f64> = robot.joints().iter().zip(&t).map(|(j, t)| j.lower + t * (j.upper - j.lower)).collect();
        let mut ws = model.workspace(&robot);
        let r = model.check(&robot, &q, &mut ws).unwrap();
        let want = brute_force_min(&robot, &g, &s, &q);
        let got = r.min_clearance.unwrap();
        prop_assert!((got - want).abs() <= 1e-9, "culled {got} vs brute force {want}");
        prop_assert_eq!(r.collision_free, want >= 0.0);
    }
}

#[test]
fn sphere_distances_are_exact_and_penetration_is_negative() {
    let text = r#"<robot name="one">
      <link name="base"/>
      <link name="arm"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="q" type="prismatic"><parent link="base"/><child link="arm"/>
        <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    let robot = swarmik::model::urdf::from_str(text, "base", &["arm"]).unwrap();
    let g = RobotGeometry::from_urdf_str(text, Path::new("."), &robot).unwrap();
    let st =
        "[[obstacle]]\nname = \"ball\"\nshape = \"sphere\"\nsize = [0.2]\nxyz = [1.0, 0.0, 0.0]\n";
    let s = Scene::from_str(st, "s", Path::new("."), robot.unit(), &g).unwrap();
    let model = CollisionModel::new(&robot, g, s, None, true, 0.05).unwrap();
    let mut ws = model.workspace(&robot);
    for (q, want) in [(0.0, 0.2), (0.15, 0.05), (0.3, -0.1), (-0.5, 0.7)] {
        let r = model.check(&robot, &[q], &mut ws).unwrap();
        let d = r.min_clearance.unwrap();
        assert!((d - want).abs() < 1e-9, "q = {q}: {d} vs {want}");
        assert_eq!(r.collision_free, d >= 0.05);
    }
}

#[test]
fn dh_rows_with_a_radius_get_capsules_between_frame_origins() {
    let text = r#"
name = "two"
unit = "m"
[[joints]]
type = "revolute"
a = 0.5
collision = { radius = 0.05 }
[[joints]]
type = "revolute"
a = 0.4
collision = { radius = 0.04 }
"#;
    let file = swarmik::model::RobotFile::parse(text, "two").unwrap();
    let robot = file.build().unwrap();
    let g = RobotGeometry::from_robot_file(&file, &robot).unwrap();
    assert_eq!(g.bodies.len(), 2);
    assert_eq!(g.bodies[1].parent, Some(0));
    // A ball at (0.25, 0.3): the first capsule runs (0,0)→(0.5,0) at q = 0, radius 0.05.
    let st =
        "[[obstacle]]\nname = \"b\"\nshape = \"sphere\"\nsize = [0.1]\nxyz = [0.25, 0.3, 0.0]\n";
    let s = Scene::from_str(st, "s", Path::new("."), robot.unit(), &g).unwrap();
    let model = CollisionModel::new(&robot, g, s, None, false, 0.0).unwrap();
    let mut ws = model.workspace(&robot);
    let r = model.check(&robot, &[0.0, 0.0], &mut ws).unwrap();
    assert!((r.min_clearance.unwrap() - (0.3 - 0.1 - 0.05)).abs() < 1e-9);
    assert_eq!(r.closest_pair.unwrap()[0], "chain_1");
    // Turned by 0.9 rad, the first capsule passes 0.009 from the ball's centre.
    let hit = model.check(&robot, &[0.9, 0.0], &mut ws).unwrap();
    assert!(!hit.collision_free);
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swarmik-collision-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

fn cube_stl() -> String {
    let v = |i: usize| -> [f64; 3] {
        [
            [0., 0., 0.],
            [1., 0., 0.],
            [1., 1., 0.],
            [0., 1., 0.],
            [0., 0., 1.],
            [1., 0., 1.],
            [1., 1., 1.],
            [0., 1., 1.],
        ][i]
    };
    let faces = [
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
    ];
    let mut s = String::from("solid cube\n");
    for f in faces {
        s += "facet normal 0 0 0\nouter loop\n";
        for k in f {
            let p = v(k);
            s += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid cube\n"
}

fn one_ball_robot() -> (Robot, RobotGeometry) {
    let text = r#"<robot name="ball">
      <link name="base"/>
      <link name="tip"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="q" type="prismatic"><parent link="base"/><child link="tip"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;
    let robot = swarmik::model::urdf::from_str(text, "base", &["tip"]).unwrap();
    let g = RobotGeometry::from_urdf_str(text, Path::new("."), &robot).unwrap();
    (robot, g)
}

#[test]
fn stl_and_obj_meshes_load_with_their_scale() {
    let dir = tmpdir("mesh");
    write(&dir, "cube.obj", CUBE_OBJ);
    write(&dir, "cube.stl", &cube_stl());
    let (robot, g) = one_ball_robot();
    for file in ["cube.obj", "cube.stl"] {
        // The unit cube scaled by 0.5 in z, placed at z = 1: its top at z = 1.5.
        let st = format!("[[obstacle]]\nname = \"m\"\nshape = \"mesh\"\nfile = \"{file}\"\nscale = [1.0, 1.0, 0.5]\nxyz = [-0.5, -0.5, 1.0]\n");
        let s = Scene::from_str(&st, "s", &dir, robot.unit(), &g).unwrap();
        let model = CollisionModel::new(&robot, g.clone(), s, None, false, 0.0).unwrap();
        let mut ws = model.workspace(&robot);
        let above = model
            .check(&robot, &[2.0], &mut ws)
            .unwrap()
            .min_clearance
            .unwrap();
        assert!((above - 0.4).abs() < 1e-6, "{file}: {above}");
        let below = model
            .check(&robot, &[0.5], &mut ws)
            .unwrap()
            .min_clearance
            .unwrap();
        assert!((below - 0.4).abs() < 1e-6, "{file}: {below}");
        let inside = model
            .check(&robot, &[1.25], &mut ws)
            .unwrap()
            .min_clearance
            .unwrap();
        assert!((inside + 0.35).abs() < 1e-6, "{file}: {inside}");
    }
}

#[test]
fn bad_scenes_name_the_item() {
    let dir = tmpdir("bad");
    write(&dir, "empty.obj", "# nothing\n");
    // Three triangles on the edge 1–2: not manifold.
    write(
        &dir,
        "fan.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0 -1 0\nf 1 2 3\nf 1 2 4\nf 1 2 5\n",
    );
    let (robot, g) = one_ball_robot();
    let cases = [
        ("shape = \"cone\"\nsize = [1.0]", "unknown shape `cone`"),
        (
            "shape = \"box\"\nsize = [1.0, -1.0, 1.0]",
            "box size along y must be a positive",
        ),
        (
            "shape = \"sphere\"\nsize = [0.0]",
            "sphere radius must be a positive",
        ),
        (
            "shape = \"sphere\"\nsize = [nan]",
            "sphere radius must be a positive",
        ),
        (
            "shape = \"sphere\"\nsize = [0.1]\nxyz = [nan, 0.0, 0.0]",
            "origin is not finite",
        ),
        ("shape = \"cylinder\"\nsize = [0.1]", "needs size = [R, L]"),
        (
            "shape = \"mesh\"\nfile = \"missing.stl\"",
            "cannot read mesh",
        ),
        ("shape = \"mesh\"\nfile = \"empty.obj\"", "is empty"),
        ("shape = \"mesh\"\nfile = \"fan.obj\"", "not manifold"),
        (
            "shape = \"mesh\"\nfile = \"fan.obj\"\nscale = [1.0, 0.0, 1.0]",
            "mesh scale along y",
        ),
        (
            "shape = \"sphere\"\nsize = [0.1]\nallow = [\"elbow\"]",
            "names link `elbow`",
        ),
    ];
    for (body, want) in cases {
        let st = format!("[[obstacle]]\nname = \"thing\"\n{body}\n");
        let e = message(Scene::from_str(&st, "s.toml", &dir, robot.unit(), &g).unwrap_err());
        assert!(e.contains("`thing`") && e.contains(want), "{body}: {e}");
    }
    let e =
        message(Scene::from_str("unit = \"mm\"\n", "s.toml", &dir, robot.unit(), &g).unwrap_err());
    assert!(e.contains("in mm but the robot is in m"), "{e}");
}

#[test]
fn bad_urdf_geometry_names_the_link() {
    let text = r#"<robot name="one">
      <link name="base"/>
      <link name="arm"><collision><geometry><box size="0.1 0 0.1"/></geometry></collision></link>
      <joint name="q" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    let robot = swarmik::model::urdf::from_str(text, "base", &["arm"]).unwrap();
    let e = message(RobotGeometry::from_urdf_str(text, Path::new("."), &robot).unwrap_err());
    assert!(
        e.contains("link `arm` collision 1") && e.contains("box size along y"),
        "{e}"
    );
    let mesh = text.replace(
        r#"<box size="0.1 0 0.1"/>"#,
        r#"<mesh filename="nowhere.stl"/>"#,
    );
    let e = message(RobotGeometry::from_urdf_str(&mesh, Path::new("."), &robot).unwrap_err());
    assert!(e.contains("link `arm`") && e.contains("nowhere.stl"), "{e}");
}

#[test]
fn allowed_collisions_follow_moveit_and_round_trip() {
    let (robot, g) = ur5();
    let a = AllowedCollisions::compute(&robot, &g, 300, 7).unwrap();
    let b = AllowedCollisions::compute(&robot, &g, 300, 7).unwrap();
    assert_eq!(a, b, "same seed, same set");
    // Every adjacent pair is allowed, with that reason.
    for (i, body) in g.bodies.iter().enumerate() {
        if let Some(p) = body.parent {
            assert!(
                a.allows(&g.bodies[p].name, &body.name),
                "{i}: {} – {}",
                g.bodies[p].name,
                body.name
            );
        }
    }
    // The shoulder's sphere always overlaps the base's column; some pairs stay checked.
    let r = a
        .pairs
        .iter()
        .find(|p| p.links == ["base_link".to_string(), "shoulder_lift_link".to_string()]);
    assert_eq!(r.map(|p| p.reason.as_str()), Some("always"));
    let n = g.bodies.len();
    assert!(a.pairs.len() < n * (n - 1) / 2);
    let text = a.to_toml_string().unwrap();
    let back = AllowedCollisions::from_str(&text, "acm.toml", &g).unwrap();
    assert_eq!(back.pairs, a.pairs);
    let bad = "robot = \"ur5\"\n[[allow]]\nlinks = [\"base_link\", \"forearm\"]\n";
    let e = message(AllowedCollisions::from_str(bad, "acm.toml", &g).unwrap_err());
    assert!(
        e.contains("acm.toml") && e.contains("link `forearm`"),
        "{e}"
    );
}

#[test]
fn self_collision_is_detected_between_non_allowed_links() {
    let (robot, g) = ur5();
    let acm = AllowedCollisions::compute(&robot, &g, 300, 1).unwrap();
    let model = CollisionModel::new(&robot, g, Scene::empty(), Some(&acm), true, 0.0).unwrap();
    let mut ws = model.workspace(&robot);
    // Elbow folded fully back: the forearm lies on the upper arm.
    let folded = model
        .check(&robot, &[0.0, -1.5, 3.1, 0.0, 0.0, 0.0], &mut ws)
        .unwrap();
    assert!(!folded.collision_free, "{folded:?}");
    let names = folded.closest_pair.unwrap();
    assert!(!acm.allows(&names[0], &names[1]));
    let straight = model
        .check(&robot, &[0.0, -1.5, 0.0, -1.5, 0.0, 0.0], &mut ws)
        .unwrap();
    assert!(straight.collision_free, "{straight:?}");
}

fn solve_many(
    robot: &Robot,
    model: &CollisionModel,
    algorithm: CollisionAlgorithm,
    n: usize,
) -> usize {
    let cases = swarmik::collision::bench::make_collision_free_cases(robot, model, n, 11).unwrap();
    let sc = SolverConfig {
        timeout_ms: Some(200.0),
        ..Default::default()
    };
    let cfg = CollisionSolveConfig {
        algorithm,
        ..Default::default()
    };
    let mut ws = model.workspace(robot);
    let mut ok = 0;
    for (i, c) in cases.iter().enumerate() {
        let goal = Goal::full_pose(c.targets.clone());
        let r = solve_collision_free(robot, &goal, model, &sc, &cfg, i as u64).unwrap();
        // Every claimed success re-checked from scratch.
        let again = model.check(robot, &r.solve.joints, &mut ws).unwrap();
        assert_eq!(again, r.clearance);
        if r.solve.success {
            assert!(again.collision_free && robot.within_limits(&r.solve.joints));
            let reached = robot.fk(&r.solve.joints).unwrap()[0];
            assert!((reached.translation() - c.targets[0].translation()).norm() < 1e-6);
            ok += 1;
        }
    }
    ok
}

#[test]
fn the_solver_finds_verified_collision_free_answers() {
    for (robot, g, file) in [
        {
            let (r, g) = ur5();
            (r, g, "ur5_table.toml")
        },
        {
            let (r, g) = panda();
            (r, g, "panda7_table.toml")
        },
    ] {
        let s = scene(&robot, &g, file);
        let acm = AllowedCollisions::compute(&robot, &g, 300, 1).unwrap();
        let model = CollisionModel::new(&robot, g, s, Some(&acm), true, 0.01).unwrap();
        for alg in [
            CollisionAlgorithm::Branches,
            CollisionAlgorithm::Lm,
            CollisionAlgorithm::Hybrid,
        ] {
            let ok = solve_many(&robot, &model, alg, 20);
            assert!(ok >= 18, "{} {alg:?}: {ok}/20", robot.name());
        }
    }
}

#[test]
fn an_obstacle_pose_moves_its_shape() {
    let (robot, g) = one_ball_robot();
    let st = "[[obstacle]]\nname = \"bar\"\nshape = \"capsule\"\nsize = [0.05, 1.0]\nxyz = [0.0, 0.0, 2.0]\nrpy = [0.0, 1.5707963267948966, 0.0]\n";
    let s = Scene::from_str(st, "s", Path::new("."), robot.unit(), &g).unwrap();
    // Turned onto x, the bar's axis passes through (0, 0, 2): the ball at z = 1.5 is 0.35 away.
    let model = CollisionModel::new(&robot, g, s, None, false, 0.0).unwrap();
    let mut ws = model.workspace(&robot);
    let d = model
        .check(&robot, &[1.5], &mut ws)
        .unwrap()
        .min_clearance
        .unwrap();
    assert!((d - 0.35).abs() < 1e-9, "{d}");
}

fn model_of(robot: &Robot, g: RobotGeometry, file: &str, clearance: f64) -> CollisionModel {
    let s = scene(robot, &g, file);
    let acm = AllowedCollisions::compute(robot, &g, 300, 1).unwrap();
    CollisionModel::new(robot, g, s, Some(&acm), true, clearance).unwrap()
}

#[test]
fn the_cheap_collision_test_agrees_with_the_exact_minimum() {
    use rand::{Rng, SeedableRng};
    for (robot, g, file) in [
        {
            let (r, g) = ur5();
            (r, g, "ur5_table.toml")
        },
        {
            let (r, g) = panda();
            (r, g, "panda7_table.toml")
        },
    ] {
        let model = model_of(&robot, g, file, 0.0);
        let mut ws = model.workspace(&robot);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (lo, hi) = (robot.lower(), robot.upper());
        let (mut hits, mut n) = (0, 0);
        for _ in 0..400 {
            let q: Vec<f64> = lo
                .iter()
                .zip(&hi)
                .map(|(a, b)| rng.random_range(*a..=*b))
                .collect();
            model.pose(&robot, &q, &mut ws);
            let exact = model.closest(&mut ws, f64::INFINITY).map(|c| c.distance);
            for below in [0.0, 0.01, 0.05] {
                let cheap = model.collides(&mut ws, below);
                let truth = exact.is_some_and(|d| d < below || d <= 0.0);
                assert_eq!(
                    cheap,
                    truth,
                    "{} q={q:?} below={below} exact={exact:?}",
                    robot.name()
                );
                hits += cheap as usize;
                n += 1;
            }
        }
        // Both outcomes occur, so the comparison tests something.
        assert!(hits > 0 && hits < n, "{}: {hits}/{n}", robot.name());
    }
}

#[test]
fn every_solution_is_collision_free_and_the_closed_form_misses_none() {
    let (robot, g) = ur5();
    let model = model_of(&robot, g, "ur5_table.toml", 0.0);
    let mut ws = model.workspace(&robot);
    let cases = swarmik::collision::bench::make_collision_free_cases(&robot, &model, 8, 3).unwrap();
    let ik = swarmik::analytic::AnalyticIk::new(&robot).unwrap();
    for (i, c) in cases.iter().enumerate() {
        let goal = Goal::full_pose(c.targets.clone());
        let sc = SolverConfig {
            solutions: 0,
            timeout_ms: Some(500.0),
            ..Default::default()
        };
        let cfg = CollisionSolveConfig::default();
        let r = solve_collision_free(&robot, &goal, &model, &sc, &cfg, i as u64).unwrap();
        assert!(r.solve.success);
        assert_eq!(r.solve.solutions.len(), r.solution_clearances.len());
        for (s, cr) in r.solve.solutions.iter().zip(&r.solution_clearances) {
            let again = model.check(&robot, &s.joints, &mut ws).unwrap();
            assert!(again.collision_free && again == *cr);
            let reached = robot.fk(&s.joints).unwrap()[0];
            assert!((reached.translation() - c.targets[0].translation()).norm() < 1e-6);
        }
        // Independently: every lift of every branch, filtered by the exact check.
        let all = ik.solve(
            &c.targets[0],
            &swarmik::analytic::AnalyticOptions::default(),
        );
        let clear = all
            .solutions
            .iter()
            .filter(|s| model.check(&robot, &s.q, &mut ws).unwrap().collision_free)
            .count();
        assert!(clear > 0, "case {i}: the target's own joints are clear");
        assert_eq!(r.solve.solutions.len(), clear, "case {i}");
    }
    // A redundant arm: several distinct clear solutions.
    let (robot, g) = panda();
    let model = model_of(&robot, g, "panda7_table.toml", 0.01);
    let mut ws = model.workspace(&robot);
    let cases = swarmik::collision::bench::make_collision_free_cases(&robot, &model, 3, 4).unwrap();
    for (i, c) in cases.iter().enumerate() {
        let goal = Goal::full_pose(c.targets.clone());
        let sc = SolverConfig {
            solutions: 4,
            timeout_ms: Some(500.0),
            ..Default::default()
        };
        let r = solve_collision_free(
            &robot,
            &goal,
            &model,
            &sc,
            &CollisionSolveConfig::default(),
            i as u64,
        )
        .unwrap();
        assert_eq!(r.solve.solutions.len(), 4, "case {i}");
        for (k, s) in r.solve.solutions.iter().enumerate() {
            let again = model.check(&robot, &s.joints, &mut ws).unwrap();
            assert!(again.collision_free && again.min_clearance.unwrap() >= 0.01);
            for t in &r.solve.solutions[..k] {
                assert!(!swarmik::ik::solutions::same_solution(
                    &robot, &t.joints, &s.joints, 1e-3
                ));
            }
        }
    }
}

#[test]
fn tracking_keeps_every_pose_collision_free_and_continuous() {
    for (robot, g, file) in [
        {
            let (r, g) = ur5();
            (r, g, "ur5_table.toml")
        },
        {
            let (r, g) = panda();
            (r, g, "panda7_table.toml")
        },
    ] {
        let model = model_of(&robot, g, file, 0.0);
        let mut ws = model.workspace(&robot);
        // A straight joint-space path between two clear configurations, clear all along.
        let cases =
            swarmik::collision::bench::make_collision_free_cases(&robot, &model, 40, 9).unwrap();
        let mut path = None;
        'search: for a in &cases {
            for b in &cases {
                let qs: Vec<Vec<f64>> = (0..=20)
                    .map(|k| {
                        let t = k as f64 / 20.0;
                        a.q_true
                            .iter()
                            .zip(&b.q_true)
                            .map(|(x, y)| x + t * (y - x) * 0.3)
                            .collect()
                    })
                    .collect();
                if qs
                    .iter()
                    .all(|q| model.check(&robot, q, &mut ws).unwrap().collision_free)
                {
                    path = Some(qs);
                    break 'search;
                }
            }
        }
        let qs = path.expect("a clear path");
        let goals: Vec<Goal> = qs
            .iter()
            .map(|q| Goal::from_fk(&robot, q).unwrap())
            .collect();
        let sc = SolverConfig {
            timeout_ms: Some(200.0),
            ..Default::default()
        };
        let poses = swarmik::collision::track_collision_free(
            &robot,
            &goals,
            &model,
            &sc,
            &CollisionSolveConfig::default(),
            0.2,
            Some(&qs[0]),
            1,
        )
        .unwrap();
        assert_eq!(poses.len(), goals.len());
        for (i, p) in poses.iter().enumerate() {
            assert!(
                p.pose.converged && p.pose.continuous,
                "{} pose {i}: {p:?}",
                robot.name()
            );
            let again = model.check(&robot, &p.pose.q, &mut ws).unwrap();
            assert!(again.collision_free && again == p.clearance);
        }
    }
    // A bad step bound is an error, not a panic.
    let (robot, g) = ur5();
    let model = model_of(&robot, g, "ur5_table.toml", 0.0);
    let goal = Goal::from_fk(&robot, &robot.middle()).unwrap();
    let e = swarmik::collision::track_collision_free(
        &robot,
        &[goal],
        &model,
        &SolverConfig::default(),
        &CollisionSolveConfig::default(),
        f64::NAN,
        None,
        1,
    );
    assert!(e.is_err());
}
