//! Reading IK targets: `--target FILE.json`, `--targets FILE.jsonl` (the format is the
//! library's [`swarmik::Target`]).

use crate::args::{parse_lock, RobotArgs};
use anyhow::{bail, Result};
use serde_json::Value;
use std::borrow::Cow;
use swarmik::{Goal, Robot, Solver, Target};

/// Builds a checked goal from one JSON target value, for the commands that solve every target
/// on one robot (`track`, `solve --scene`): a per-target `lock` is refused there.
pub fn goal_from_json(robot: &Robot, v: &Value) -> Result<Goal> {
    let t = Target::from_json(v)?;
    if !t.lock.is_empty() {
        bail!("a per-target `lock` is read by `solve` (without --scene) only: hold joints with --lock here");
    }
    Ok(t.to_goal(robot)?)
}

/// The robots of `solve`'s targets: the robot as loaded, the `--lock` joints, and the robot
/// with them held. A target without its own `lock` is solved on the latter (as without target
/// locks); a target with one on the loaded robot with `--lock` and the target's `lock` merged
/// ([`Target::merged_lock`]: the target's value wins).
pub struct TargetRobots {
    /// The robot without `--lock`.
    unlocked: Robot,
    /// The `--lock` joints, in order.
    locks: Vec<(String, f64)>,
    /// `unlocked` with `locks` held.
    locked: Robot,
}

impl TargetRobots {
    /// Loads `--robot` and applies `--lock`.
    pub fn load(a: &RobotArgs) -> Result<TargetRobots> {
        let unlocked = crate::args::load_robot_with(&RobotArgs {
            lock: None,
            ..a.clone()
        })?;
        let locks = match &a.lock {
            Some(l) => parse_lock(l)?,
            None => Vec::new(),
        };
        let locked = if a.lock.is_some() {
            unlocked.lock(&locks)?
        } else {
            unlocked.clone()
        };
        Ok(TargetRobots {
            unlocked,
            locks,
            locked,
        })
    }

    /// The robot with `--lock` held (the robot of targets without their own `lock`).
    pub fn robot(&self) -> &Robot {
        &self.locked
    }

    /// Reads one JSON target: the robot to solve it on and its checked goal.
    pub fn goal(&self, v: &Value) -> Result<(Cow<'_, Robot>, Goal)> {
        let t = Target::from_json(v)?;
        if t.lock.is_empty() {
            let goal = t.to_goal(&self.locked)?;
            return Ok((Cow::Borrowed(&self.locked), goal));
        }
        let robot = t.locked_robot(&self.unlocked, &self.locks)?;
        let goal = t.to_goal(&robot)?;
        Ok((Cow::Owned(robot), goal))
    }

    /// `solver` for a target's `robot`: with `--near` and a target of its own locks, `near`
    /// is moved to that robot's variables (each joint's `--near` value; a joint `--lock`
    /// held takes its locked value).
    pub fn solver_for<'a>(&self, solver: &'a Solver, robot: &Robot) -> Cow<'a, Solver> {
        let Some(near) = &solver.config().near else {
            return Cow::Borrowed(solver);
        };
        if std::ptr::eq(robot, &self.locked) {
            return Cow::Borrowed(solver);
        }
        let map = self.locked.joint_map();
        let listed = map.listed();
        let values = map.listed_values(near);
        let q: Vec<f64> = robot
            .joints()
            .iter()
            .map(|j| {
                listed
                    .iter()
                    .zip(&values)
                    .find(|&(&i, _)| map.joints()[i].joint.name == j.name)
                    .map_or_else(|| j.middle(), |(_, &v)| v.clamp(j.lower, j.upper))
            })
            .collect();
        Cow::Owned(solver.clone().near(q))
    }
}
