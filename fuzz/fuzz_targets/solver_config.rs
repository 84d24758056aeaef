//! A solver configuration file (TOML) from arbitrary bytes: parsed and checked.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(table) = toml::from_str::<toml::Table>(text) {
            if let Ok(cfg) = swarmik::SolverConfig::from_overrides(table) {
                let _ = swarmik::Solver::new(cfg);
            }
        }
    }
});
