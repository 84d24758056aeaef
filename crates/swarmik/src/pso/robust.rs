//! The robust swarm: swarmik's own gradient-free, population-based optimiser (PSO at its
//! heart) for box-bounded objectives, built to reach strict IK tolerances where the paper's
//! swarms stall.
//!
//! Each *restart* `r` runs a swarm of `n_r = n_0·2^r` particles (IPOP-style growth, Auger &
//! Hansen 2005) in two phases:
//!
//! 1. **Swarm phase.** Constriction PSO (Clerc & Kennedy 2002) on the unit box with a *ring
//!    topology* (each particle follows the best personal best among itself and its two ring
//!    neighbours: Li 2010's parameter-free niching, which keeps several basins alive) and
//!    *reflecting* edges (a coordinate that leaves the box is mirrored back and its velocity
//!    reversed, so no particle sits pinned on a limit). Every restart starts uniformly in the
//!    box (`archive_fraction` can put a share of the particles around the archived bests of
//!    earlier restarts instead; off by default, as it pulled restarts back into the basins
//!    they were meant to leave). The phase ends when the swarm's best has not improved by
//!    `swarm_tol` (relative) in `swarm_stall` iterations, or after `swarm_iterations`.
//! 2. **Covariance sampling phase.** The stagnated swarm's knowledge is turned into a search
//!    distribution: the mean is the swarm's best, the covariance the rank-weighted scatter of
//!    the elite half of the personal bests around it, and from there a CMA-ES with population
//!    `n_r` (Hansen's update of mean, paths, covariance and step size; [`super::cmaes`])
//!    converges the basin to the tolerance. When it stagnates, the restart ends, its best
//!    goes to the archive and the next restart doubles the swarm.
//!
//! Every random number comes from one ChaCha8 stream per run (same seed, same bits); all
//! buffers are sized for the largest swarm when the run starts, so no iteration allocates.
//! See `docs/swarm.md` for the measurements behind each choice.

use super::cmaes::{default_population, mirror_unit, RunCtx, RunLimits};
use super::objective::Objective;
use super::swarm::{StopReason, SwarmOutcome};
use crate::error::{Error, Result};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Settings of [`RobustSwarm`] (plain data; [`RobustConfig::check`] validates them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobustConfig {
    /// Particles of the first restart; 0 = `max(8, 4 + ⌊3 ln d⌋)`.
    pub swarm_size: usize,
    /// Largest swarm a restart may double to.
    pub max_swarm_size: usize,
    /// Fitness evaluation budget of the whole run (all restarts).
    pub max_evaluations: u64,
    /// Inertia weight of the swarm phase (constriction χ for φ = 4.1).
    pub w: f64,
    /// Cognitive and social coefficients of the swarm phase (χ·φ/2).
    pub c: f64,
    /// Velocity clamp, as a fraction of each variable's range.
    pub velocity_clamp: f64,
    /// The swarm phase ends after this many iterations without a `swarm_tol` improvement.
    pub swarm_stall: usize,
    /// Relative improvement of the swarm's best that counts as progress.
    pub swarm_tol: f64,
    /// Longest swarm phase (iterations).
    pub swarm_iterations: usize,
    /// Fraction of a restart's particles placed around archived bests (none in the first).
    pub archive_fraction: f64,
    /// Standard deviation of those placements, as a fraction of each variable's range.
    pub archive_sigma: f64,
    /// Archived restart bests (the best ones are kept).
    pub archive_size: usize,
    /// Weight of the identity in the covariance phase's initial shape
    /// `(1 − α)·elite scatter + α·I` (both normalised to unit mean variance).
    pub identity_weight: f64,
    /// Floor of the covariance phase's initial step size (fraction of the range).
    pub min_sigma: f64,
    /// Ceiling of the covariance phase's initial step size (fraction of the range).
    pub max_sigma: f64,
    /// The covariance phase ends when the best fitness improved by less than this fraction
    /// over its last `10 + ⌈30 d / n⌉` generations.
    pub tol_stagnation: f64,
    /// … or when its step size times the largest axis falls below this (fraction of range).
    pub tol_x: f64,
    /// Stop as soon as the objective's goal is met.
    pub stop_on_goal: bool,
    /// Wall-time budget (milliseconds), checked once per iteration.
    pub max_time_ms: Option<f64>,
}

impl Default for RobustConfig {
    fn default() -> Self {
        let chi = super::schedule::constriction_factor(4.1).unwrap_or(0.729_843_788_128_357);
        RobustConfig {
            swarm_size: 0,
            max_swarm_size: 1280,
            max_evaluations: 120_000,
            w: chi,
            c: chi * 2.05,
            velocity_clamp: 0.2,
            swarm_stall: 3,
            swarm_tol: 0.05,
            swarm_iterations: 200,
            archive_fraction: 0.0,
            archive_sigma: 0.05,
            archive_size: 8,
            identity_weight: 0.5,
            min_sigma: 1e-3,
            max_sigma: 0.3,
            tol_stagnation: 3e-2,
            tol_x: 1e-13,
            stop_on_goal: true,
            max_time_ms: None,
        }
    }
}

impl RobustConfig {
    /// Validates every field (sizes and budgets at least 1, constants finite and in range).
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidConfig(format!("robust swarm: {m}")));
        if self.swarm_size == 1 || (self.swarm_size == 0 && self.max_swarm_size < 8) {
            return bad(format!(
                "swarm_size must be at least 2 (or 0 for the default), got {}",
                self.swarm_size
            ));
        }
        if self.max_swarm_size < 2 || self.swarm_size > self.max_swarm_size {
            return bad(format!(
                "max_swarm_size must be at least 2 and at least swarm_size, got {} (swarm_size {})",
                self.max_swarm_size, self.swarm_size
            ));
        }
        if self.max_evaluations == 0 {
            return bad("max_evaluations must be at least 1".into());
        }
        if self.swarm_stall == 0 || self.swarm_iterations == 0 || self.archive_size == 0 {
            return bad(format!(
                "swarm_stall, swarm_iterations and archive_size must be at least 1, got {}, {}, {}",
                self.swarm_stall, self.swarm_iterations, self.archive_size
            ));
        }
        for (name, v, lo, hi) in [
            ("w", self.w, 0.0, 1.0),
            ("c", self.c, 0.0, 4.0),
            ("velocity_clamp", self.velocity_clamp, 0.0, 1.0),
            ("swarm_tol", self.swarm_tol, 0.0, 1.0),
            ("archive_fraction", self.archive_fraction, 0.0, 1.0),
            ("archive_sigma", self.archive_sigma, 0.0, 1.0),
            ("identity_weight", self.identity_weight, 0.0, 1.0),
            ("min_sigma", self.min_sigma, 0.0, 1.0),
            ("max_sigma", self.max_sigma, 0.0, 1.0),
            ("tol_stagnation", self.tol_stagnation, 0.0, 1.0),
            ("tol_x", self.tol_x, 0.0, 1.0),
        ] {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return bad(format!(
                    "{name} must be finite and in [{lo}, {hi}], got {v}"
                ));
            }
        }
        if !(self.velocity_clamp > 0.0 && self.min_sigma > 0.0 && self.max_sigma >= self.min_sigma)
        {
            return bad(format!(
                "velocity_clamp and min_sigma must be positive and max_sigma ≥ min_sigma, got {}, {}, {}",
                self.velocity_clamp, self.min_sigma, self.max_sigma
            ));
        }
        if self.max_time_ms.is_some_and(|t| t.is_nan() || t <= 0.0) {
            return bad("max_time_ms must be > 0".into());
        }
        Ok(())
    }
}

/// The robust swarm with a checked configuration, reusable for any number of runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustSwarm {
    config: RobustConfig,
}

impl RobustSwarm {
    /// Checks the configuration.
    pub fn new(config: RobustConfig) -> Result<RobustSwarm> {
        config.check()?;
        Ok(RobustSwarm { config })
    }

    /// The configuration.
    pub fn config(&self) -> &RobustConfig {
        &self.config
    }

    /// Minimises `obj` from `seed` with a fresh workspace.
    pub fn run<O: Objective>(&self, obj: &O, seed: u64) -> Result<SwarmOutcome> {
        let mut ws = obj.workspace();
        self.run_with_workspace(obj, &mut ws, seed)
    }

    /// Minimises `obj` from `seed`. The outcome's `iterations` counts swarm iterations plus
    /// covariance generations (all restarts; the initial evaluation of a restart's swarm is
    /// not an iteration), `mutations` the restarts.
    pub fn run_with_workspace<O: Objective>(
        &self,
        obj: &O,
        ws: &mut O::Workspace,
        seed: u64,
    ) -> Result<SwarmOutcome> {
        let c = &self.config;
        let d = obj.dim();
        let n0 = if c.swarm_size == 0 {
            default_population(d).max(8).min(c.max_swarm_size)
        } else {
            c.swarm_size
        };
        let nmax = c.max_swarm_size;
        let mut run = RunCtx::new(
            obj,
            seed,
            &RunLimits {
                max_points: nmax,
                max_evaluations: c.max_evaluations,
                tol_stagnation: c.tol_stagnation,
                tol_x: c.tol_x,
                stop_on_goal: c.stop_on_goal,
                max_time_ms: c.max_time_ms,
            },
        )?;
        let mut st = State::new(d, nmax, c.archive_size);
        let mut n = n0;
        let stop = 'run: loop {
            let remaining = c.max_evaluations - run.ev.evaluations;
            let n_r = (n as u64).min(remaining) as usize;
            if n_r < 2 {
                break StopReason::MaxEvaluations;
            }
            st.restart_best_f = f64::INFINITY;
            // ---- swarm phase ----
            st.init(c, n_r, &mut run.rng);
            if let Some(stop) = run.eval(ws, &st.x, n_r) {
                break stop;
            }
            st.absorb_initial(&run.ev.fit[..n_r]);
            let mut reference = st.swarm_best_f();
            let mut stall = 0usize;
            for _ in 0..c.swarm_iterations {
                if let Some(stop) = run.before_batch(n_r) {
                    break 'run stop;
                }
                st.step(c, n_r, &mut run.rng);
                run.iterations += 1;
                if let Some(stop) = run.eval(ws, &st.x, n_r) {
                    break 'run stop;
                }
                st.absorb(&run.ev.fit[..n_r]);
                let f = st.swarm_best_f();
                if f < reference * (1.0 - c.swarm_tol) || (reference.is_infinite() && f.is_finite())
                {
                    reference = f;
                    stall = 0;
                } else {
                    stall += 1;
                    if stall >= c.swarm_stall {
                        break;
                    }
                }
            }
            // ---- covariance sampling phase ----
            let sigma = st.elite_covariance(n_r, &core_weights(n_r), c.identity_weight);
            let sigma = sigma.clamp(c.min_sigma, c.max_sigma);
            let gbest = st.swarm_best();
            st.mean.copy_from_slice(&st.p[gbest * d..(gbest + 1) * d]);
            run.core.start(n_r, &st.mean, sigma, Some(&st.cov));
            if let Some(stop) = run.cma_phase(ws, |u, fit| st.note_restart_best(u, fit)) {
                break stop;
            }
            st.archive_restart_best();
            run.restarts += 1;
            n = (n * 2).min(nmax);
        };
        Ok(run.outcome(stop))
    }
}

/// CMA's positive log-rank weights for the best half of `n` (summing to 1), as a fixed-size
/// iterator-free computation: weight of rank `r` (0-based) among `μ = n/2`.
fn core_weights(n: usize) -> impl Fn(usize) -> f64 {
    let mu = (n / 2).max(1);
    let base = ((n as f64 + 1.0) / 2.0).ln();
    let sum: f64 = (0..mu).map(|i| base - ((i + 1) as f64).ln()).sum();
    move |r| (base - ((r + 1) as f64).ln()) / sum
}

/// The swarm's buffers (unit box, point-major), sized for the largest swarm.
struct State {
    d: usize,
    x: Vec<f64>,
    v: Vec<f64>,
    p: Vec<f64>,
    pf: Vec<f64>,
    order: Vec<usize>,
    mean: Vec<f64>,
    cov: Vec<f64>,
    archive: Vec<f64>,
    archive_f: Vec<f64>,
    archive_len: usize,
    restart_best: Vec<f64>,
    restart_best_f: f64,
}

impl State {
    fn new(d: usize, nmax: usize, archive: usize) -> State {
        State {
            d,
            x: vec![0.0; nmax * d],
            v: vec![0.0; nmax * d],
            p: vec![0.0; nmax * d],
            pf: vec![f64::INFINITY; nmax],
            order: Vec::with_capacity(nmax),
            mean: vec![0.0; d],
            cov: vec![0.0; d * d],
            archive: vec![0.0; archive * d],
            archive_f: vec![f64::INFINITY; archive],
            archive_len: 0,
            restart_best: vec![0.0; d],
            restart_best_f: f64::INFINITY,
        }
    }

    /// Positions (a share around archived bests, the rest uniform) and velocities.
    fn init(&mut self, c: &RobustConfig, n: usize, rng: &mut ChaCha8Rng) {
        let d = self.d;
        let seeded = if self.archive_len > 0 {
            ((n as f64) * c.archive_fraction).floor() as usize
        } else {
            0
        };
        for k in 0..n {
            if k < seeded {
                let a = k % self.archive_len;
                for j in 0..d {
                    let z: f64 = rng.sample(StandardNormal);
                    self.x[k * d + j] = mirror_unit(self.archive[a * d + j] + c.archive_sigma * z);
                }
            } else {
                for j in 0..d {
                    self.x[k * d + j] = rng.random::<f64>();
                }
            }
            for j in 0..d {
                self.v[k * d + j] = c.velocity_clamp * (2.0 * rng.random::<f64>() - 1.0);
            }
        }
    }

    fn absorb_initial(&mut self, fit: &[f64]) {
        let d = self.d;
        let n = fit.len();
        self.p[..n * d].copy_from_slice(&self.x[..n * d]);
        self.pf[..n].copy_from_slice(fit);
        // Slots beyond this restart's swarm never win `swarm_best`.
        for f in &mut self.pf[n..] {
            *f = f64::INFINITY;
        }
        self.note_restart_best_from_x(fit);
    }

    fn absorb(&mut self, fit: &[f64]) {
        let d = self.d;
        for (k, &f) in fit.iter().enumerate() {
            if f < self.pf[k] {
                self.pf[k] = f;
                self.p[k * d..(k + 1) * d].copy_from_slice(&self.x[k * d..(k + 1) * d]);
            }
        }
        self.note_restart_best_from_x(fit);
    }

    fn note_restart_best_from_x(&mut self, fit: &[f64]) {
        let d = self.d;
        for (k, &f) in fit.iter().enumerate() {
            if f < self.restart_best_f {
                self.restart_best_f = f;
                self.restart_best
                    .copy_from_slice(&self.x[k * d..(k + 1) * d]);
            }
        }
    }

    fn note_restart_best(&mut self, u: &[f64], fit: &[f64]) {
        let d = self.d;
        for (k, &f) in fit.iter().enumerate() {
            if f < self.restart_best_f {
                self.restart_best_f = f;
                self.restart_best.copy_from_slice(&u[k * d..(k + 1) * d]);
            }
        }
    }

    fn swarm_best(&self) -> usize {
        let n = self.pf.len().min(self.x.len() / self.d.max(1));
        let mut b = 0;
        for k in 1..n {
            if self.pf[k] < self.pf[b] {
                b = k;
            }
        }
        b
    }

    fn swarm_best_f(&self) -> f64 {
        self.pf[self.swarm_best()]
    }

    /// One ring-topology constriction move with reflecting edges.
    fn step(&mut self, c: &RobustConfig, n: usize, rng: &mut ChaCha8Rng) {
        let d = self.d;
        let vmax = c.velocity_clamp;
        for k in 0..n {
            let left = if k == 0 { n - 1 } else { k - 1 };
            let right = if k + 1 == n { 0 } else { k + 1 };
            let mut l = k;
            if self.pf[left] < self.pf[l] {
                l = left;
            }
            if self.pf[right] < self.pf[l] {
                l = right;
            }
            for j in 0..d {
                let i = k * d + j;
                let (r1, r2) = (rng.random::<f64>(), rng.random::<f64>());
                let x = self.x[i];
                let mut v = c.w * self.v[i]
                    + c.c * r1 * (self.p[i] - x)
                    + c.c * r2 * (self.p[l * d + j] - x);
                v = v.clamp(-vmax, vmax);
                let mut y = x + v;
                if !(0.0..=1.0).contains(&y) {
                    y = mirror_unit(y);
                    v = -v;
                }
                self.x[i] = y;
                self.v[i] = v;
            }
        }
    }

    /// The rank-weighted scatter of the elite half of the personal bests around the best one,
    /// normalised to unit mean variance into `cov`; returns the step size (its RMS spread).
    fn elite_covariance(&mut self, n: usize, weight: &impl Fn(usize) -> f64, alpha: f64) -> f64 {
        let d = self.d;
        self.order.clear();
        self.order.extend(0..n);
        let pf = &self.pf;
        self.order
            .sort_unstable_by(|&a, &b| pf[a].total_cmp(&pf[b]).then(a.cmp(&b)));
        let g = self.order[0];
        self.cov.fill(0.0);
        let mu = (n / 2).max(1);
        for r in 0..mu {
            let k = self.order[r];
            let w = weight(r);
            for i in 0..d {
                let di = self.p[k * d + i] - self.p[g * d + i];
                for j in 0..=i {
                    self.cov[i * d + j] += w * di * (self.p[k * d + j] - self.p[g * d + j]);
                }
            }
        }
        for i in 0..d {
            for j in 0..i {
                self.cov[j * d + i] = self.cov[i * d + j];
            }
        }
        let var = (0..d).map(|i| self.cov[i * d + i]).sum::<f64>() / d as f64;
        if var > 0.0 && var.is_finite() {
            for v in &mut self.cov {
                *v *= (1.0 - alpha) / var;
            }
            for i in 0..d {
                self.cov[i * d + i] += alpha;
            }
            var.sqrt()
        } else {
            self.cov.fill(0.0);
            for i in 0..d {
                self.cov[i * d + i] = 1.0;
            }
            0.0
        }
    }

    /// Keeps the restart's best among the archive's best `archive_size`.
    fn archive_restart_best(&mut self) {
        let d = self.d;
        let cap = self.archive_f.len();
        let f = self.restart_best_f;
        if !f.is_finite() {
            return;
        }
        let slot = if self.archive_len < cap {
            self.archive_len += 1;
            self.archive_len - 1
        } else {
            let (worst, wf) = self.archive_f.iter().copied().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |a, (i, v)| if v > a.1 { (i, v) } else { a },
            );
            if f >= wf {
                return;
            }
            worst
        };
        self.archive_f[slot] = f;
        self.archive[slot * d..(slot + 1) * d].copy_from_slice(&self.restart_best);
    }
}
