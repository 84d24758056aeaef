//! `swarmik`: the command-line interface. Each subcommand parses its arguments, calls one
//! library function, and prints the result.

mod args;
mod batch;
mod cmd_bench;
mod cmd_bench_budget;
mod cmd_bench_scene;
mod cmd_experiment;
mod cmd_fk;
mod cmd_robots;
mod cmd_solve;
mod cmd_solve_collision;
mod cmd_track;
mod collision_args;
mod output;
mod targets;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Robot inverse kinematics with particle swarms.
#[derive(Parser)]
#[command(name = "swarmik", version, about, long_about = None, after_help = output::EXIT_CODES_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in robots (DOF, joints, limits, unit).
    Robots(cmd_robots::RobotsArgs),
    /// Forward kinematics: print every end-effector pose for a joint vector.
    Fk(cmd_fk::FkArgs),
    /// Inverse kinematics: find joints that reach a target pose (exit 0 solved, 3 not, 1 error).
    #[command(after_help = output::EXIT_CODES_HELP)]
    Solve(cmd_solve::SolveArgs),
    /// Solve a trajectory of poses with warm starts and branch continuity.
    #[command(after_help = output::EXIT_CODES_HELP)]
    Track(cmd_track::TrackArgs),
    /// Benchmarks: `bench ik` runs the TRAC-IK protocol; `bench budget` measures how well
    /// each algorithm keeps a time budget.
    Bench(cmd_bench::BenchArgs),
    /// Reproduce the paper's experiments (Tables 7–18) with records, tables and plots.
    Experiment(cmd_experiment::ExperimentArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to standard output (exit 0), usage errors to standard error
            // (exit 2); a closed pipe is no reason to panic.
            let _ = e.print();
            return output::exit(if e.use_stderr() {
                output::EXIT_USAGE
            } else {
                output::EXIT_OK
            });
        }
    };
    // A misspelt kernel level would otherwise be ignored silently.
    if let Err(e) = swarmik::simd::requested_level() {
        eprintln!("error: {e}");
        return output::exit(output::EXIT_ERROR);
    }
    let result = match cli.command {
        Command::Robots(a) => cmd_robots::run(a),
        Command::Fk(a) => cmd_fk::run(a),
        Command::Solve(a) => cmd_solve::run(a),
        Command::Track(a) => cmd_track::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Experiment(a) => cmd_experiment::run(a),
    };
    let result = result.and_then(|code| output::flush().map(|_| code));
    match result {
        Ok(code) => code,
        // The reader of standard output has gone (`| head -1`): it has what it wanted.
        Err(e) if output::is_closed_pipe(&e) => output::exit(output::EXIT_OK),
        Err(e) => {
            output::warn(format_args!("error: {}", output::error_text(&e)));
            output::exit(output::EXIT_ERROR)
        }
    }
}
