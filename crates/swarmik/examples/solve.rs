//! Solve inverse kinematics from Rust: a built-in robot, a target pose, the default solver,
//! then a configured one, and a target read from the JSON the CLI reads.
//!
//! Run: `cargo run --release -p swarmik --example solve`

use swarmik::{Algorithm, Goal, Robot, Solver, Target};

fn main() -> Result<(), swarmik::Error> {
    // The paper's big 6-DOF arm (lengths in mm); a reachable pose from known joints.
    let robot = Robot::builtin("articulated6_big")?;
    let q_true = [1.396, 0.349, -1.047, -1.571, 0.873, 0.175];
    let pose = robot.fk(&q_true)?[0];

    // The default: the hybrid solver, seed 0, 1 µm / 1 µrad.
    let sol = swarmik::ik(&robot, &Goal::pose(pose))?;
    println!(
        "hybrid: success {} in {:.0} µs, joints {:.4?}, position error {:.2e} {}",
        sol.success,
        sol.time_us,
        sol.joints,
        sol.position_error[0],
        robot.unit()
    );

    // A configured solver: LM only, a 5 ms budget, looser tolerances, another seed.
    let lm = Solver::with_algorithm(Algorithm::Lm)
        .timeout_ms(5.0)
        .tolerances(1e-5, 1e-5)
        .seed(42);
    let sol = lm.solve(&robot, &Goal::pose(pose))?;
    println!("lm: success {}, stop {}", sol.success, sol.stop);

    // A target as the CLI's target files hold it.
    let target: Target =
        r#"{"joints": [0.3, 0.2, -0.5, 0.4, 0.6, 0.1], "position_only": true}"#.parse()?;
    let sol = Solver::default().solve(&robot, &target.to_goal(&robot)?)?;
    println!("position-only: success {}", sol.success);
    Ok(())
}
