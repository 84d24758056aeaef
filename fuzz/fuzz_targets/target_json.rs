//! A target file (JSON) and a targets file (JSON lines) from arbitrary bytes, read with the
//! library's `Target` as the command line reads them, for a 3-joint and a two-arm robot, with
//! the target's own `lock` applied.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for name in ["articulated3", "dual_arm17"] {
        let Ok(robot) = swarmik::model::builtin(name) else {
            return;
        };
        let mut values: Vec<serde_json::Value> = text
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect();
        if let Ok(v) = serde_json::from_str(text) {
            values.push(v);
        }
        for v in &values {
            if let Ok(t) = swarmik::Target::from_json(v) {
                let _ = t.to_goal(&robot);
                // The target's own `lock`, merged over a command-line one.
                if let Ok(locked) = t.locked_robot(&robot, &[("j1".to_string(), 0.1)]) {
                    let _ = t.to_goal(&locked);
                }
            }
        }
    }
});
