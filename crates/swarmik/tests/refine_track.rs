//! Trajectories with warm starts and branch continuity.

use swarmik::goal::Goal;
use swarmik::ik::track::{track, TrackConfig};
use swarmik::lm::RefineConfig;
use swarmik::model::builtin;

type R = Result<(), Box<dyn std::error::Error>>;

fn lerp(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
}

#[test]
fn smooth_path_stays_on_its_branch() -> R {
    let robot = builtin("articulated6_big")?;
    let cfg = RefineConfig::default().check()?;
    let qa = [0.3, 0.2, -0.5, 0.4, 0.6, 0.1];
    let qb = [-0.4, 0.5, -0.9, -0.3, 1.0, 0.8];
    let n = 60;
    let path: Vec<Vec<f64>> = (0..=n)
        .map(|i| lerp(&qa, &qb, i as f64 / n as f64))
        .collect();
    let goals = path
        .iter()
        .map(|q| Goal::from_fk(&robot, q))
        .collect::<Result<Vec<_>, _>>()?;
    let rep = track(&robot, &goals, &cfg, &TrackConfig::default(), Some(&qa))?;
    assert!(rep.all_converged);
    assert!(rep.discontinuities.is_empty(), "{:?}", rep.discontinuities);
    let path_step = qa
        .iter()
        .zip(&qb)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / n as f64;
    assert!(
        rep.max_step <= 1.5 * path_step,
        "{} vs {path_step}",
        rep.max_step
    );
    for (p, q) in rep.poses.iter().zip(&path) {
        let dev =
            p.q.iter()
                .zip(q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        assert!(dev < 1e-4, "left the branch by {dev}");
        assert!(robot.within_limits(&p.q));
    }
    Ok(())
}

#[test]
fn jumps_and_failures_are_flagged() -> R {
    let robot = builtin("articulated6_big")?;
    let cfg = RefineConfig::default().check()?;
    let qa = [0.3, 0.2, -0.5, 0.4, 0.6, 0.1];
    let qb = [-0.9, 0.9, -1.2, -1.0, 1.2, 1.3];
    let mut unreachable = Goal::from_fk(&robot, &qa)?;
    unreachable.targets[0].pose.p[0] += 1e4;
    let goals = vec![
        Goal::from_fk(&robot, &qa)?,
        Goal::from_fk(&robot, &qb)?,
        unreachable,
        Goal::from_fk(&robot, &qb)?,
    ];
    let tcfg = TrackConfig {
        fallback: swarmik::lm::LmBudget {
            max_attempts: 20,
            time_limit: None,
        },
        ..Default::default()
    };
    let rep = track(&robot, &goals, &cfg, &tcfg, Some(&qa))?;
    assert_eq!(rep.discontinuities, vec![1, 2]);
    assert!(rep.poses[1].converged && rep.poses[1].step > tcfg.max_step);
    assert!(!rep.poses[2].converged);
    assert!(!rep.all_converged);
    // The trajectory recovers after the unreachable pose (warm start from pose 1).
    assert!(rep.poses[3].converged && rep.poses[3].continuous);
    for p in &rep.poses {
        assert!(robot.within_limits(&p.q));
    }
    Ok(())
}
