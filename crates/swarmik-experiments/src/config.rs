//! The experiments as data: which cells (robot × algorithm × parameters) and how many runs.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use swarmik::seed::{derive_named, fnv1a64};

/// The robots of the paper's tables, in the paper's row order.
pub const PAPER_ROBOTS: [&str; 6] = [
    "articulated3",
    "scara4",
    "stanford6",
    "articulated6_small",
    "articulated6_big",
    "dual_arm17",
];

/// The algorithm names the cells use; the executor maps each to a swarm configuration.
///
/// - `pso`: constant parameters from the cell (`w`, `c1`, `c2`), as in Tables 7–14;
/// - `spso`: Clerc–Kennedy constriction (docs/swarm.md), the paper's "PSO" of Tables 17–18;
/// - `pso1` … `pso13`: the thirteen adaptive variants (docs/swarm.md, schedules), `w` from `w_start` to `w_end`;
/// - `mupso`: SPSO with the mutation of docs/swarm.md (MuPSO);
/// - `mldiw`, `mu-mldiw`: MLDIW variant `variant` (knots of docs/swarm.md (schedules)) without/with mutation,
///   `w` from `w_start` to `w_end`, `c1 = c2 = 2.05`;
/// - `nldiw`, `mu-nldiw`: NLDIW with exponent `n` without/with mutation, same ranges.
pub const ALGORITHMS: [&str; 20] = [
    "pso", "spso", "pso1", "pso2", "pso3", "pso4", "pso5", "pso6", "pso7", "pso8", "pso9", "pso10",
    "pso11", "pso12", "pso13", "mupso", "mldiw", "mu-mldiw", "nldiw", "mu-nldiw",
];

/// One experiment family, after the paper's tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExperimentKind {
    /// Tables 7–10: constant `w` per table, `c1 = c2 = c` swept.
    SweepC,
    /// Tables 11–14: constant `c` per table, `w` swept.
    SweepW,
    /// Tables 15–16: PSO1–PSO13 with `w` from 2.1 to 0.6.
    Adaptive,
    /// Table 17: the mutation against its base algorithm.
    Mutation,
    /// Table 18: the joints identified for the ideal targets, MuPSO against SPSO.
    Identify,
}

impl ExperimentKind {
    /// Every kind, in table order (what `paper` expands to).
    pub const ALL: [ExperimentKind; 5] = [
        ExperimentKind::SweepC,
        ExperimentKind::SweepW,
        ExperimentKind::Adaptive,
        ExperimentKind::Mutation,
        ExperimentKind::Identify,
    ];

    /// The command-line name (`sweep-c`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ExperimentKind::SweepC => "sweep-c",
            ExperimentKind::SweepW => "sweep-w",
            ExperimentKind::Adaptive => "adaptive",
            ExperimentKind::Mutation => "mutation",
            ExperimentKind::Identify => "identify",
        }
    }

    /// Parses an experiment name; `paper` gives all of them.
    pub fn parse(name: &str) -> Result<Vec<ExperimentKind>> {
        if name == "paper" {
            return Ok(Self::ALL.to_vec());
        }
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.name() == name)
            .map(|k| vec![k])
            .ok_or_else(|| {
                Error::InvalidConfig(format!(
                    "unknown experiment `{name}` (known: sweep-c, sweep-w, adaptive, mutation, identify, paper)"
                ))
            })
    }
}

/// Where the targets of a cell's runs come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TargetMode {
    /// `FK(q*)` of the robot's ideal joints (the paper's protocol).
    Ideal,
    /// A fresh reachable target per run (`FK` of random joints within the limits).
    Random,
}

/// The target of one run, handed to the executor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum TargetChoice {
    /// `FK(q*)` of the robot's ideal joints.
    Ideal,
    /// `FK(q)` with `q` drawn uniformly within the limits from this seed.
    ///
    /// The seed depends on the master seed, the robot and the run index only, so every
    /// algorithm of a comparison faces the same target in run `r`.
    Random {
        /// Seed of the random joints.
        seed: u64,
    },
}

/// One cell of a table: a robot, an algorithm and its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Robot name (as the caller knows it, e.g. `scara4`).
    pub robot: String,
    /// Algorithm name, one of [`ALGORITHMS`].
    pub algorithm: String,
    /// Algorithm parameters, e.g. `{"w": 0.7, "c1": 1.5, "c2": 1.5}` or
    /// `{"w_start": 2.1, "w_end": 0.6}`.
    pub params: BTreeMap<String, f64>,
    /// Where the targets come from.
    pub target: TargetMode,
    /// Human-readable label for progress bars and tables (`w=0.7 c=1.5`).
    pub label: String,
}

impl Cell {
    /// The canonical identity of the cell: robot, algorithm, parameters (IEEE bits) and target
    /// mode. Two cells with the same key are the same cell, whatever experiment asked for them.
    pub fn key(&self) -> String {
        let params: Vec<String> = self
            .params
            .iter()
            .map(|(k, v)| format!("{k}={}", canonical_f64(*v)))
            .collect();
        let target = match self.target {
            TargetMode::Ideal => "ideal",
            TargetMode::Random => "random",
        };
        format!(
            "{}|{}|{}|{}",
            self.robot,
            self.algorithm,
            params.join(";"),
            target
        )
    }

    /// A parameter, if present.
    pub fn param(&self, name: &str) -> Option<f64> {
        self.params.get(name).copied()
    }
}

/// Everything that defines an experiment. Plain data: build it, then [`ExperimentConfig::check`].
///
/// The fingerprint of this struct is stored in `experiment.json`; a folder only accepts runs
/// of the configuration it was started with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// The experiment families to run.
    pub experiments: Vec<ExperimentKind>,
    /// The robots (rows of every table).
    pub robots: Vec<String>,
    /// Independent runs per cell (paper: 30).
    pub runs: usize,
    /// Iterations per run `T` (paper: 3000).
    pub iterations: usize,
    /// Particles per swarm (OURS: 40).
    pub swarm: usize,
    /// Master seed; every run's seed is derived from it and the run's identity.
    pub master_seed: u64,
    /// A fresh reachable target per run instead of the ideal target (not for `identify`).
    pub random_targets: bool,
    /// Ask the executor for the best-fitness curve of the runs that are plotted as convergence
    /// curves (`adaptive`, `mutation`, `identify`; the sweeps never record curves).
    pub record_curves: bool,
    /// Points kept of each curve: the curve is stored at iterations `0, s, 2s, …` with stride
    /// `s = ⌈iterations / curve_points⌉`, which keeps the records small (default 300).
    pub curve_points: usize,
    /// `sweep-c`: the constant inertia weights, one table each (paper: 0.7, 1.1, 1.5).
    pub sweep_c_w: Vec<f64>,
    /// `sweep-c`: the values of `c1 = c2 = c` (paper: 1.5, 1.8, …, 3.9).
    pub sweep_c_values: Vec<f64>,
    /// `sweep-w`: the constant `c1 = c2 = c`, one table each (paper: 1.4, 2.0, 2.6).
    pub sweep_w_c: Vec<f64>,
    /// `sweep-w`: the values of `w` (paper: 0.6, 0.9, …, 3.0).
    pub sweep_w_values: Vec<f64>,
    /// `adaptive`: the inertia weight's start value (paper: 2.1).
    pub adaptive_w_start: f64,
    /// `adaptive`: the inertia weight's end value (paper: 0.6).
    pub adaptive_w_end: f64,
    /// `mutation`: start of `w` for MLDIW/NLDIW (OURS: the literature's 0.9).
    pub mutation_w_start: f64,
    /// `mutation`: end of `w` for MLDIW/NLDIW (OURS: the literature's 0.4).
    pub mutation_w_end: f64,
    /// `mutation`: which MLDIW (1–5) is compared (OURS: 3, the paper's choice for robots).
    pub mldiw_variant: u32,
    /// `mutation`: the NLDIW exponent (OURS: 3, the paper's choice for robots).
    pub nldiw_n: f64,
    /// The paper's joint-limit mode (docs/kinematics.md (pose error), OURS): particles may leave the limits inside a
    /// box widened by half the range per side, with a penalty of 2 per joint out of range.
    /// Off by default: particles never leave the limits.
    pub paper_limits: bool,
}

fn tenths(start: u32, step: u32, count: u32) -> Vec<f64> {
    (0..count)
        .map(|i| f64::from(start + step * i) / 10.0)
        .collect()
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            experiments: ExperimentKind::ALL.to_vec(),
            robots: PAPER_ROBOTS.iter().map(|s| s.to_string()).collect(),
            runs: 30,
            iterations: 3000,
            swarm: 40,
            master_seed: 2020,
            random_targets: false,
            record_curves: true,
            curve_points: 300,
            sweep_c_w: vec![0.7, 1.1, 1.5],
            sweep_c_values: tenths(15, 3, 9),
            sweep_w_c: vec![1.4, 2.0, 2.6],
            sweep_w_values: tenths(6, 3, 9),
            adaptive_w_start: 2.1,
            adaptive_w_end: 0.6,
            mutation_w_start: 0.9,
            mutation_w_end: 0.4,
            mldiw_variant: 3,
            nldiw_n: 3.0,
            paper_limits: false,
        }
    }
}

/// The pairs of Table 17: (with mutation, without).
pub const MUTATION_PAIRS: [(&str, &str); 3] = [
    ("mupso", "spso"),
    ("mu-mldiw", "mldiw"),
    ("mu-nldiw", "nldiw"),
];

fn check_list(name: &str, values: &[f64], lo: f64, hi: f64) -> Result<()> {
    if values.is_empty() {
        return Err(Error::InvalidConfig(format!("`{name}` is empty")));
    }
    for v in values {
        if !v.is_finite() || *v < lo || *v > hi {
            return Err(Error::InvalidConfig(format!(
                "`{name}` holds {v}, outside [{lo}, {hi}]"
            )));
        }
    }
    let distinct: BTreeSet<String> = values.iter().map(|v| canonical_f64(*v)).collect();
    if distinct.len() != values.len() {
        return Err(Error::InvalidConfig(format!(
            "`{name}` holds a value twice"
        )));
    }
    Ok(())
}

fn fmt_num(v: f64) -> String {
    format!("{v:?}")
}

impl ExperimentConfig {
    /// Checks the configuration against the robots the caller knows.
    ///
    /// Errors: no experiment, an unknown or repeated robot, `runs`, `iterations` or `swarm`
    /// zero, an empty or non-finite parameter list, `w_end > w_start`, MLDIW variant not 1–5.
    pub fn check(&self, known_robots: &[&str]) -> Result<()> {
        if self.experiments.is_empty() {
            return Err(Error::InvalidConfig("no experiment selected".into()));
        }
        if self.robots.is_empty() {
            return Err(Error::InvalidConfig("no robot selected".into()));
        }
        let mut seen = BTreeSet::new();
        for r in &self.robots {
            if !known_robots.contains(&r.as_str()) {
                return Err(Error::InvalidConfig(format!(
                    "unknown robot `{r}` (known: {})",
                    known_robots.join(", ")
                )));
            }
            if !seen.insert(r) {
                return Err(Error::InvalidConfig(format!("robot `{r}` listed twice")));
            }
        }
        if self.runs == 0 {
            return Err(Error::InvalidConfig("`runs` must be at least 1".into()));
        }
        if self.iterations == 0 {
            return Err(Error::InvalidConfig(
                "`iterations` must be at least 1".into(),
            ));
        }
        if self.swarm < 2 {
            return Err(Error::InvalidConfig("`swarm` must be at least 2".into()));
        }
        if self.record_curves && self.curve_points < 2 {
            return Err(Error::InvalidConfig(
                "`curve_points` must be at least 2".into(),
            ));
        }
        let has = |k| self.experiments.contains(&k);
        if has(ExperimentKind::SweepC) {
            check_list("sweep_c_w", &self.sweep_c_w, 0.0, 10.0)?;
            check_list("sweep_c_values", &self.sweep_c_values, 0.0, 10.0)?;
        }
        if has(ExperimentKind::SweepW) {
            check_list("sweep_w_c", &self.sweep_w_c, 0.0, 10.0)?;
            check_list("sweep_w_values", &self.sweep_w_values, 0.0, 10.0)?;
        }
        if has(ExperimentKind::Adaptive) {
            check_list("adaptive_w_start", &[self.adaptive_w_start], 0.0, 10.0)?;
            check_list("adaptive_w_end", &[self.adaptive_w_end], 0.0, 10.0)?;
            if self.adaptive_w_end > self.adaptive_w_start {
                return Err(Error::InvalidConfig(
                    "`adaptive_w_end` is above `adaptive_w_start`".into(),
                ));
            }
        }
        if has(ExperimentKind::Mutation) {
            check_list("mutation_w_start", &[self.mutation_w_start], 0.0, 10.0)?;
            check_list("mutation_w_end", &[self.mutation_w_end], 0.0, 10.0)?;
            if self.mutation_w_end > self.mutation_w_start {
                return Err(Error::InvalidConfig(
                    "`mutation_w_end` is above `mutation_w_start`".into(),
                ));
            }
            if !(1..=5).contains(&self.mldiw_variant) {
                return Err(Error::InvalidConfig(format!(
                    "`mldiw_variant` is {}, not 1–5",
                    self.mldiw_variant
                )));
            }
            check_list("nldiw_n", &[self.nldiw_n], 0.01, 100.0)?;
        }
        Ok(())
    }

    fn target_mode(&self) -> TargetMode {
        if self.random_targets {
            TargetMode::Random
        } else {
            TargetMode::Ideal
        }
    }

    /// The cells one experiment family asks for, in table order.
    pub fn cells_of(&self, kind: ExperimentKind) -> Vec<Cell> {
        let target = self.target_mode();
        let mut out = Vec::new();
        let mk =
            |robot: &str, algorithm: &str, params: &[(&str, f64)], target, label: String| Cell {
                robot: robot.to_string(),
                algorithm: algorithm.to_string(),
                params: params.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
                target,
                label,
            };
        for robot in &self.robots {
            match kind {
                ExperimentKind::SweepC => {
                    for &w in &self.sweep_c_w {
                        for &c in &self.sweep_c_values {
                            out.push(mk(
                                robot,
                                "pso",
                                &[("w", w), ("c1", c), ("c2", c)],
                                target,
                                format!("{robot} w={} c={}", fmt_num(w), fmt_num(c)),
                            ));
                        }
                    }
                }
                ExperimentKind::SweepW => {
                    for &c in &self.sweep_w_c {
                        for &w in &self.sweep_w_values {
                            out.push(mk(
                                robot,
                                "pso",
                                &[("w", w), ("c1", c), ("c2", c)],
                                target,
                                format!("{robot} w={} c={}", fmt_num(w), fmt_num(c)),
                            ));
                        }
                    }
                }
                ExperimentKind::Adaptive => {
                    for i in 1..=13 {
                        out.push(mk(
                            robot,
                            &format!("pso{i}"),
                            &[
                                ("w_start", self.adaptive_w_start),
                                ("w_end", self.adaptive_w_end),
                            ],
                            target,
                            format!("{robot} PSO{i}"),
                        ));
                    }
                }
                ExperimentKind::Mutation => {
                    let ws = ("w_start", self.mutation_w_start);
                    let we = ("w_end", self.mutation_w_end);
                    let var = ("variant", f64::from(self.mldiw_variant));
                    let n = ("n", self.nldiw_n);
                    for (alg, params) in [
                        ("mupso", vec![]),
                        ("spso", vec![]),
                        ("mu-mldiw", vec![ws, we, var]),
                        ("mldiw", vec![ws, we, var]),
                        ("mu-nldiw", vec![ws, we, n]),
                        ("nldiw", vec![ws, we, n]),
                    ] {
                        out.push(mk(
                            robot,
                            alg,
                            &params,
                            target,
                            format!("{robot} {}", display_algorithm(alg)),
                        ));
                    }
                }
                ExperimentKind::Identify => {
                    for alg in ["mupso", "spso"] {
                        out.push(mk(
                            robot,
                            alg,
                            &[],
                            TargetMode::Ideal,
                            format!("{robot} {} (ideal target)", display_algorithm(alg)),
                        ));
                    }
                }
            }
        }
        out
    }

    /// All distinct cells of the configuration, sorted by [`Cell::key`].
    ///
    /// A cell asked for by two experiments (e.g. MuPSO on the ideal target in `mutation` and
    /// `identify`) is run once and reported in both.
    pub fn cells(&self) -> Vec<Cell> {
        let mut map = BTreeMap::new();
        for kind in &self.experiments {
            for cell in self.cells_of(*kind) {
                map.entry(cell.key()).or_insert(cell);
            }
        }
        map.into_values().collect()
    }

    /// Keys of the cells whose runs record a best-fitness curve.
    pub fn curve_cells(&self) -> BTreeSet<String> {
        if !self.record_curves {
            return BTreeSet::new();
        }
        self.experiments
            .iter()
            .filter(|k| !matches!(k, ExperimentKind::SweepC | ExperimentKind::SweepW))
            .flat_map(|k| self.cells_of(*k))
            .map(|c| c.key())
            .collect()
    }

    /// The stride at which curves are stored (see [`ExperimentConfig::curve_points`]).
    pub fn curve_stride(&self) -> usize {
        self.iterations.div_ceil(self.curve_points.max(1)).max(1)
    }

    /// The seed of run `run` of `cell`: derived from the master seed and the run's identity
    /// (robot, algorithm, parameters, target mode, run index), never from scheduling.
    pub fn run_seed(&self, cell: &Cell, run: usize) -> u64 {
        derive_named(self.master_seed, &format!("run|{}|{run}", cell.key()))
    }

    /// The target of run `run` of `cell`.
    pub fn target_of(&self, cell: &Cell, run: usize) -> TargetChoice {
        match cell.target {
            TargetMode::Ideal => TargetChoice::Ideal,
            TargetMode::Random => TargetChoice::Random {
                seed: derive_named(self.master_seed, &format!("target|{}|{run}", cell.robot)),
            },
        }
    }

    /// Stable fingerprint of the configuration (FNV-1a of its JSON), 16 hex digits.
    pub fn fingerprint(&self) -> String {
        let json = serde_json::to_string(self).unwrap_or_default();
        format!("{:016x}", fnv1a64(json.as_bytes()))
    }
}

/// Parses a comma-separated list of numbers (`"0.7,1.1,1.5"`), as the command line's `--w` and
/// `--c` take them. Empty items, non-numbers and non-finite values are errors.
pub fn parse_list(name: &str, text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|item| {
            let item = item.trim();
            match item.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(Error::InvalidConfig(format!(
                    "`{name}`: `{item}` is not a finite number (expected e.g. 0.7,1.1,1.5)"
                ))),
            }
        })
        .collect()
}

/// The paper's name of an algorithm (`mupso` → `MuPSO`).
pub fn display_algorithm(alg: &str) -> String {
    match alg {
        "pso" => "PSO".into(),
        "spso" => "PSO".into(),
        "mupso" => "MuPSO".into(),
        "mldiw" => "MLDIW".into(),
        "mu-mldiw" => "Mu-MLDIW".into(),
        "nldiw" => "NLDIW".into(),
        "mu-nldiw" => "Mu-NLDIW".into(),
        other => other.to_uppercase(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn known() -> Vec<&'static str> {
        PAPER_ROBOTS.to_vec()
    }

    #[test]
    fn defaults_match_the_paper() {
        let c = ExperimentConfig::default();
        c.check(&known()).expect("default config is valid");
        assert_eq!(
            c.sweep_c_values,
            vec![1.5, 1.8, 2.1, 2.4, 2.7, 3.0, 3.3, 3.6, 3.9]
        );
        assert_eq!(
            c.sweep_w_values,
            vec![0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4, 2.7, 3.0]
        );
        assert_eq!(c.cells_of(ExperimentKind::SweepC).len(), 6 * 27);
        assert_eq!(c.cells_of(ExperimentKind::SweepW).len(), 6 * 27);
        assert_eq!(c.cells_of(ExperimentKind::Adaptive).len(), 6 * 13);
        assert_eq!(c.cells_of(ExperimentKind::Mutation).len(), 6 * 6);
        // identify's two cells are the same as mutation's mupso/spso on the ideal target
        assert_eq!(c.cells().len(), 6 * (27 + 27 + 13 + 6));
    }

    #[test]
    fn random_targets_keep_identify_on_ideal() {
        let c = ExperimentConfig {
            random_targets: true,
            ..Default::default()
        };
        assert_eq!(c.cells().len(), 6 * (27 + 27 + 13 + 6 + 2));
        let id = c.cells_of(ExperimentKind::Identify);
        assert!(id.iter().all(|cell| cell.target == TargetMode::Ideal));
        let m = &c.cells_of(ExperimentKind::Mutation)[0];
        let m2 = &c.cells_of(ExperimentKind::Mutation)[1];
        // same robot, same run: same target for every algorithm
        assert_eq!(c.target_of(m, 4), c.target_of(m2, 4));
        assert_ne!(c.target_of(m, 4), c.target_of(m, 5));
    }

    #[test]
    fn validation_rejects_bad_values() {
        let k = known();
        let bad = |f: &dyn Fn(&mut ExperimentConfig)| {
            let mut c = ExperimentConfig::default();
            f(&mut c);
            c.check(&k).is_err()
        };
        assert!(bad(&|c| c.runs = 0));
        assert!(bad(&|c| c.iterations = 0));
        assert!(bad(&|c| c.swarm = 1));
        assert!(bad(&|c| c.robots = vec!["r2d2".into()]));
        assert!(bad(&|c| c.robots = vec!["scara4".into(), "scara4".into()]));
        assert!(bad(&|c| c.robots.clear()));
        assert!(bad(&|c| c.experiments.clear()));
        assert!(bad(&|c| c.sweep_c_w.clear()));
        assert!(bad(&|c| c.sweep_w_values = vec![f64::NAN]));
        assert!(bad(&|c| c.sweep_w_c = vec![2.0, 2.0]));
        assert!(bad(&|c| c.adaptive_w_end = 3.0));
        assert!(bad(&|c| c.mldiw_variant = 6));
        // an empty list of an experiment that is not selected is fine
        assert!(!bad(&|c| {
            c.experiments = vec![ExperimentKind::Adaptive];
            c.sweep_c_w.clear();
        }));
        let msg = ExperimentConfig {
            robots: vec!["r2d2".into()],
            ..Default::default()
        }
        .check(&k)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
        assert!(msg.contains("r2d2") && msg.contains("scara4"), "{msg}");
    }

    #[test]
    fn lists_parse() {
        assert_eq!(
            parse_list("w", "0.7, 1.1,1.5").ok(),
            Some(vec![0.7, 1.1, 1.5])
        );
        assert!(parse_list("w", "").is_err());
        assert!(parse_list("w", "0.7,,1.5").is_err());
        assert!(parse_list("w", "0.7,inf").is_err());
        assert!(parse_list("w", "abc").is_err());
    }

    #[test]
    fn experiment_names_parse() {
        assert_eq!(
            ExperimentKind::parse("paper").map(|v| v.len()).ok(),
            Some(5)
        );
        assert_eq!(
            ExperimentKind::parse("sweep-w").ok(),
            Some(vec![ExperimentKind::SweepW])
        );
        assert!(ExperimentKind::parse("sweep-x").is_err());
    }

    #[test]
    fn seeds_depend_on_identity_only() {
        let c = ExperimentConfig::default();
        let cells = c.cells();
        let s1 = c.run_seed(&cells[3], 7);
        assert_eq!(s1, c.run_seed(&cells[3].clone(), 7));
        assert_ne!(s1, c.run_seed(&cells[3], 8));
        assert_ne!(s1, c.run_seed(&cells[4], 7));
        // the label is not part of the identity
        let mut relabelled = cells[3].clone();
        relabelled.label = "x".into();
        assert_eq!(s1, c.run_seed(&relabelled, 7));
        let c2 = ExperimentConfig {
            master_seed: 1,
            ..Default::default()
        };
        assert_ne!(s1, c2.run_seed(&cells[3], 7));
    }

    #[test]
    fn config_round_trips_through_json() {
        let c = ExperimentConfig::default();
        let s = serde_json::to_string(&c).expect("encode");
        let back: ExperimentConfig = serde_json::from_str(&s).expect("decode");
        assert_eq!(back, c);
        assert_eq!(back.fingerprint(), c.fingerprint());
        let other = ExperimentConfig {
            runs: 29,
            ..Default::default()
        };
        assert_ne!(other.fingerprint(), c.fingerprint());
    }
}

/// Canonical text of an `f64` for identities: the IEEE bits in hex (`-0.0` folded into `0.0`).
pub fn canonical_f64(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{:016x}", v.to_bits())
}

#[cfg(test)]
mod canonical_tests {
    use super::canonical_f64;

    #[test]
    fn negative_zero_is_canonicalised() {
        assert_eq!(canonical_f64(-0.0), canonical_f64(0.0));
        assert_ne!(canonical_f64(0.7), canonical_f64(0.70000001));
    }
}
