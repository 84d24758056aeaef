//! `swarmik experiment NAME ...` and `swarmik experiment merge DIR...`.

use crate::args::parse_list;
use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use swarmik_experiments::executor::SwarmExecutor;
use swarmik_experiments::{
    ExperimentConfig, ExperimentKind, Progress, ReportOptions, RunOptions, Shard,
};

/// Arguments of `swarmik experiment`.
#[derive(Args)]
pub struct ExperimentArgs {
    /// sweep-c (Tables 7–10), sweep-w (11–14), adaptive (15–16), mutation (17), identify (18),
    /// paper (all), robust (the robust swarm beside the paper's swarms and CMA-ES), merge
    /// (combine folders), or report (rebuild tables and plots of --out).
    name: String,
    /// For `merge`: the folders to combine (the result goes to --out).
    dirs: Vec<PathBuf>,
    /// Output folder (records, tables, plots); default `results/NAME` for a run, required for
    /// `merge` and `report`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Independent runs per cell (paper: 30).
    #[arg(long)]
    runs: Option<usize>,
    /// Iterations per run T (paper: 3000).
    #[arg(long)]
    iterations: Option<usize>,
    /// Particles per swarm (40).
    #[arg(long)]
    swarm: Option<usize>,
    /// Robots (comma-separated; default: the six paper robots).
    #[arg(long)]
    robots: Option<String>,
    /// Master seed.
    #[arg(long)]
    seed: Option<u64>,
    /// A fresh reachable target per run instead of the ideal target.
    #[arg(long)]
    random_targets: bool,
    /// The paper's joint-limit mode: leave the limits with a penalty of 2 per joint.
    #[arg(long)]
    paper_limits: bool,
    /// sweep-c: the constant inertia weights (default 0.7,1.1,1.5).
    #[arg(long)]
    w: Option<String>,
    /// sweep-w: the constant learning coefficients c1 = c2 (default 1.4,2.0,2.6).
    #[arg(long)]
    c: Option<String>,
    /// Do not record best-fitness curves (smaller records, no convergence plots).
    #[arg(long)]
    no_curves: bool,
    /// Run only slice I of N (0-based), e.g. --shard $SLURM_ARRAY_TASK_ID/$N.
    #[arg(long)]
    shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Skip the plots (tables and CSV only).
    #[arg(long)]
    no_plots: bool,
    /// The paper's averaging rule: failed runs that escaped stagnation count as 5.5.
    #[arg(long)]
    escaped_as_5_5: bool,
    /// robust: random reachable targets per robot (0 skips that part).
    #[arg(long, default_value_t = 200)]
    target_count: usize,
    /// robust: targets just outside the workspace per paper robot (0 skips that part).
    #[arg(long, default_value_t = 10)]
    outside_count: usize,
    /// robust: seeded LM restarts behind each outside target's reference error.
    #[arg(long, default_value_t = 1000)]
    lm_restarts: usize,
    /// robust: a further robot for the random targets, FILE.urdf:BASE:TIP (repeatable).
    #[arg(long)]
    urdf: Vec<String>,
    /// robust: the parts to run, comma-separated: ideal (paper protocol), random, cost,
    /// outside, or all.
    #[arg(long, default_value = "all")]
    parts: String,
    /// robust: only the robust swarm and CMA-ES in the paper-protocol part (no MuPSO, SPSO,
    /// PSO1–PSO13).
    #[arg(long)]
    no_paper_swarms: bool,
    /// robust: settings of the robust swarm, comma-separated KEY=VALUE (fields of
    /// `RobustConfig`, TOML values), e.g. `swarm_stall=10,identity_weight=0.3`.
    #[arg(long)]
    robust_set: Option<String>,
}

fn run_robust(a: &ExperimentArgs) -> Result<ExitCode> {
    let robots: Vec<String> = match &a.robots {
        Some(r) => r
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect(),
        None => swarmik_experiments::PAPER_ROBOTS
            .iter()
            .map(|s| s.to_string())
            .collect(),
    };
    for r in &robots {
        swarmik::model::builtin(r)?;
    }
    let mut extra = Vec::new();
    for u in &a.urdf {
        let parts: Vec<&str> = u.split(':').collect();
        let [path, base, tip] = parts[..] else {
            bail!("--urdf takes FILE.urdf:BASE:TIP, got `{u}`");
        };
        let robot = swarmik::model::urdf::from_file(path, base, &[tip])
            .with_context(|| format!("loading {path}"))?;
        let label = std::path::Path::new(path)
            .file_stem()
            .map_or(path.to_string(), |s| s.to_string_lossy().into_owned());
        extra.push((label, robot));
    }
    let o = swarmik_experiments::robust::RobustOptions {
        runs: a.runs.unwrap_or(30),
        iterations: a.iterations.unwrap_or(3000),
        swarm: a.swarm.unwrap_or(40),
        random_targets: a.target_count,
        outside_targets: a.outside_count,
        lm_restarts: a.lm_restarts,
        robots,
        extra,
        seed: a.seed.unwrap_or(2020),
        parts: swarmik_experiments::robust::RobustParts::parse(&a.parts)
            .map_err(anyhow::Error::msg)?,
        paper_swarms: !a.no_paper_swarms,
        robust: match &a.robust_set {
            None => swarmik::pso::RobustConfig::default(),
            Some(set) => {
                let rc: swarmik::pso::RobustConfig = toml::from_str(&set.replace(',', "\n"))
                    .with_context(|| format!("--robust-set `{set}`"))?;
                rc.check()?;
                rc
            }
        },
    };
    if o.runs == 0 || o.iterations == 0 || o.swarm == 0 || o.lm_restarts == 0 {
        bail!("--runs, --iterations, --swarm and --lm-restarts must be at least 1");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| std::path::PathBuf::from("results/robust"));
    let md = pool
        .install(|| swarmik_experiments::robust::run_robust(&o, &out))
        .map_err(anyhow::Error::msg)?;
    crate::outln!("{}", md.trim_end())?;
    crate::outln!("written: {}", out.join("robust.md").display())?;
    Ok(ExitCode::SUCCESS)
}

struct Bar(ProgressBar);

impl Progress for Bar {
    fn start(&self, total: usize, done: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
        self.0.reset_eta();
    }
    fn advance(&self, done: usize, _total: usize, label: &str) {
        self.0.set_position(done as u64);
        self.0.set_message(short_label(label));
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// The progress line's widest label (characters), so the line stays within 80 columns.
const LABEL_WIDTH: usize = 20;

/// `label`, cut to [`LABEL_WIDTH`] characters with `…`.
fn short_label(label: &str) -> String {
    if label.chars().count() <= LABEL_WIDTH {
        label.to_string()
    } else {
        let head: String = label.chars().take(LABEL_WIDTH - 1).collect();
        format!("{head}…")
    }
}

/// The flags that only a run uses, with whether each was given.
fn run_flags(a: &ExperimentArgs) -> [(&'static str, bool); 12] {
    [
        ("--runs", a.runs.is_some()),
        ("--iterations", a.iterations.is_some()),
        ("--swarm", a.swarm.is_some()),
        ("--robots", a.robots.is_some()),
        ("--seed", a.seed.is_some()),
        ("--random-targets", a.random_targets),
        ("--paper-limits", a.paper_limits),
        ("--w", a.w.is_some()),
        ("--c", a.c.is_some()),
        ("--no-curves", a.no_curves),
        ("--shard", a.shard.is_some()),
        ("--threads", a.threads.is_some()),
    ]
}

/// Refuses the flags `a.name` does not use (they would be silently ignored).
fn check_flags(a: &ExperimentArgs, kinds: &[ExperimentKind]) -> Result<()> {
    let unused: Vec<&str> = match a.name.as_str() {
        "merge" | "report" => run_flags(a)
            .iter()
            .filter(|(_, given)| *given)
            .map(|(f, _)| *f)
            .collect(),
        _ => {
            let mut v = Vec::new();
            if a.w.is_some() && !kinds.contains(&ExperimentKind::SweepC) {
                v.push("--w");
            }
            if a.c.is_some() && !kinds.contains(&ExperimentKind::SweepW) {
                v.push("--c");
            }
            if a.random_targets && kinds.iter().all(|k| *k == ExperimentKind::Identify) {
                v.push("--random-targets");
            }
            v
        }
    };
    if !unused.is_empty() {
        bail!("experiment `{}` does not use {}", a.name, unused.join(", "));
    }
    if a.name == "report" && !a.dirs.is_empty() {
        bail!("experiment report takes no folders (give the folder with --out)");
    }
    Ok(())
}

fn report_options(a: &ExperimentArgs) -> ReportOptions {
    ReportOptions {
        escaped_value: a
            .escaped_as_5_5
            .then_some(swarmik_experiments::report::PAPER_ESCAPED_VALUE),
        svg: !a.no_plots,
        png: !a.no_plots,
    }
}

fn print_report(p: &swarmik_experiments::ReportPaths) -> Result<()> {
    for w in &p.warnings {
        crate::output::warn(format_args!("warning: {w}"));
    }
    crate::outln!("tables: {}", p.markdown.display())?;
    crate::outln!("csv: {} files, plots: {} files", p.csv.len(), p.plots.len())
}

/// Runs, merges or reports an experiment.
pub fn run(a: ExperimentArgs) -> Result<ExitCode> {
    // `robust` is not a record-based experiment: its own runner, its own flags.
    if a.name == "robust" {
        if a.threads == Some(0) {
            bail!("--threads must be at least 1 (leave it out for all cores)");
        }
        return run_robust(&a);
    }
    let kinds = match a.name.as_str() {
        "merge" | "report" => Vec::new(),
        name => ExperimentKind::parse(name)?,
    };
    check_flags(&a, &kinds)?;
    if a.threads == Some(0) {
        bail!("--threads must be at least 1 (leave it out for all cores)");
    }
    let out = match (&a.out, a.name.as_str()) {
        (Some(o), _) => o.clone(),
        (None, "merge") => {
            bail!("experiment merge needs --out: swarmik experiment merge DIR... --out OUT")
        }
        (None, "report") => bail!("experiment report needs the folder: --out DIR"),
        (None, name) => PathBuf::from("results").join(name),
    };
    match a.name.as_str() {
        "merge" => {
            if a.dirs.is_empty() {
                bail!("experiment merge needs the folders to combine: swarmik experiment merge DIR... --out OUT");
            }
            let s = swarmik_experiments::merge(&a.dirs, &out)?;
            for w in &s.warnings {
                crate::output::warn(format_args!("warning: {w}"));
            }
            crate::outln!(
                "merged {} runs into {} ({} duplicates, {} missing)",
                s.records,
                out.display(),
                s.duplicates,
                s.missing
            )?;
            print_report(&swarmik_experiments::report(&out, &report_options(&a))?)?;
            return Ok(ExitCode::SUCCESS);
        }
        "report" => {
            print_report(&swarmik_experiments::report(&out, &report_options(&a))?)?;
            return Ok(ExitCode::SUCCESS);
        }
        _ => {}
    }
    if !a.dirs.is_empty() {
        bail!(
            "unexpected arguments {:?} (only `experiment merge` takes folders)",
            a.dirs
        );
    }
    let mut cfg = ExperimentConfig {
        experiments: kinds,
        ..ExperimentConfig::default()
    };
    if let Some(r) = a.runs {
        cfg.runs = r;
    }
    if let Some(t) = a.iterations {
        cfg.iterations = t;
    }
    if let Some(s) = a.swarm {
        cfg.swarm = s;
    }
    if let Some(s) = a.seed {
        cfg.master_seed = s;
    }
    if let Some(r) = &a.robots {
        cfg.robots = r
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect();
        if cfg.robots.is_empty() {
            bail!("--robots is empty");
        }
    }
    if let Some(w) = &a.w {
        cfg.sweep_c_w = if w.trim().is_empty() {
            Vec::new()
        } else {
            parse_list(w, "--w")?
        };
    }
    if let Some(c) = &a.c {
        cfg.sweep_w_c = if c.trim().is_empty() {
            Vec::new()
        } else {
            parse_list(c, "--c")?
        };
    }
    cfg.random_targets = a.random_targets;
    cfg.paper_limits = a.paper_limits;
    cfg.record_curves = !a.no_curves;
    // Robots must load (a clear error names the unknown one) before anything is written.
    let executor = SwarmExecutor::new(&cfg.robots, cfg.paper_limits)?;
    for name in &cfg.robots {
        let robot = crate::args::load_robot(name)?;
        swarmik::pso::config::check_swarm_size(cfg.swarm, robot.dof())?;
    }
    let known: Vec<&str> = cfg.robots.iter().map(String::as_str).collect();
    cfg.check(&known)?;
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:16}] {pos}/{len} runs, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let opts = RunOptions {
        shard,
        threads: a.threads,
        max_new_runs: None,
    };
    let summary = swarmik_experiments::run_experiment(&cfg, &out, &executor, &Bar(bar), opts)
        .with_context(|| format!("experiment `{}` in {}", a.name, out.display()))?;
    for w in &summary.warnings {
        crate::output::warn(format_args!("warning: {w}"));
    }
    crate::outln!(
        "{} runs: {} already recorded, {} run now, {} remaining",
        summary.total,
        summary.already_done,
        summary.executed,
        summary.remaining
    )?;
    if shard.is_none() || summary.remaining == 0 {
        print_report(&swarmik_experiments::report(&out, &report_options(&a))?)?;
    }
    Ok(ExitCode::SUCCESS)
}
