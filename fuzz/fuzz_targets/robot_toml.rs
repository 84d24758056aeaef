//! A robot file (TOML) from arbitrary bytes: parsed and built, or a typed error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(robot) = swarmik::model::RobotFile::parse(text, "<fuzz>").and_then(|f| f.build())
        {
            let _ = robot.fk(&robot.middle());
        }
    }
});
