//! A target file (JSON) and a targets file (JSON lines) from arbitrary bytes, read as the
//! command line reads them, for a 3-joint and a two-arm robot.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/swarmik-cli/src/targets.rs"]
#[allow(dead_code)]
mod targets;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for name in ["articulated3", "dual_arm17"] {
        let Ok(robot) = swarmik::robots::builtin(name) else {
            return;
        };
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(text) {
            let _ = targets::goal_from_json(&robot, &v);
        }
        for line in text.lines() {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(line) {
                let _ = targets::goal_from_json(&robot, &v);
            }
        }
    }
});
