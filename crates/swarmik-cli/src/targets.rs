//! Reading IK targets: `--target FILE.json`, `--targets FILE.jsonl` (the format is the
//! library's [`swarmik::Target`]).

use anyhow::Result;
use serde_json::Value;
use swarmik::{Goal, Robot, Target};

/// Builds a checked goal from one JSON target value.
pub fn goal_from_json(robot: &Robot, v: &Value) -> Result<Goal> {
    Ok(Target::from_json(v)?.to_goal(robot)?)
}
