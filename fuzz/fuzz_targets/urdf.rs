//! A URDF from arbitrary bytes, imported between links `base` and `tip`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(robot) = swarmik::model::urdf::from_str(text, "base", &["tip"]) {
            let _ = robot.fk(&robot.middle());
        }
    }
});
