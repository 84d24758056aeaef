//! Writes the TRAC-IK-protocol benchmark targets as JSON Lines for the Python peers in
//! `bench/peers/` (format: [`swarmik::bench_ik::CaseRecord`], all lengths in metres).
//!
//! ```text
//! cargo run -p swarmik --example bench_ik_targets -- OUT_DIR [SAMPLES] [SEED]
//! ```
//!
//! One file `OUT_DIR/<robot>.jsonl` per robot of `robots/urdf/` (base `base_link`).

use std::io::BufWriter;
use swarmik::bench_ik::{make_cases, write_cases_jsonl, URDF_ROBOTS as ROBOTS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .ok_or("usage: bench_ik_targets OUT_DIR [SAMPLES] [SEED]")?;
    let samples: usize = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(10_000);
    let seed: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(0);
    std::fs::create_dir_all(&out)?;
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf");
    for (name, tips) in ROBOTS {
        let robot =
            swarmik::model::urdf::from_file(format!("{dir}/{name}.urdf"), "base_link", tips)?;
        let cases = make_cases(&robot, samples, seed);
        let path = format!("{out}/{name}.jsonl");
        write_cases_jsonl(
            &robot,
            &cases,
            BufWriter::new(std::fs::File::create(&path)?),
        )?;
        println!("wrote {path} ({samples} targets, seed {seed})");
    }
    Ok(())
}
