//! IPOP-CMA-ES: the covariance matrix adaptation evolution strategy with restarts of doubling
//! population (Hansen & Ostermeier 2001; Auger & Hansen 2005), on any box-bounded
//! [`Objective`], evaluated one generation per batch call.
//!
//! It is the gradient-free peer the robust swarm ([`super::robust`]) is measured against, and
//! its core (`CmaCore`) is the robust swarm's covariance sampling step. The algorithm and its
//! constants are those of Hansen's tutorial ("The CMA Evolution Strategy: A Tutorial", 2016)
//! with positive recombination weights; the variables are scaled to the unit box, the
//! covariance is kept as its Cholesky factor `A` (`C = A·Aᵀ`, refactored every generation),
//! and a sample outside the box is mirrored back into it (the repaired point is the one
//! evaluated and the one the update learns from). See `docs/swarm.md`.

use super::objective::Objective;
use super::swarm::{check_box, StopReason, SwarmOutcome};
use crate::error::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings of [`Cmaes`] (plain data; [`CmaesConfig::check`] validates them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmaesConfig {
    /// Population of the first run; 0 = the default `4 + ⌊3 ln d⌋`.
    pub population: usize,
    /// Largest population a restart may double to.
    pub max_population: usize,
    /// Initial step size, as a fraction of each variable's range.
    pub sigma0: f64,
    /// Fitness evaluation budget of the whole solve (all restarts).
    pub max_evaluations: u64,
    /// Restart when the best fitness improved by less than this fraction over the last
    /// `10 + ⌈30 d / λ⌉` generations.
    pub tol_stagnation: f64,
    /// Restart when the step size (in units of the range) times the largest axis of `C` falls
    /// below this.
    pub tol_x: f64,
    /// Stop as soon as the objective's goal is met.
    pub stop_on_goal: bool,
    /// Wall-time budget (milliseconds), checked once per generation.
    pub max_time_ms: Option<f64>,
}

impl Default for CmaesConfig {
    fn default() -> Self {
        CmaesConfig {
            population: 0,
            max_population: 2048,
            sigma0: 0.3,
            max_evaluations: 120_000,
            tol_stagnation: 1e-6,
            tol_x: 1e-13,
            stop_on_goal: true,
            max_time_ms: None,
        }
    }
}

impl CmaesConfig {
    /// Validates every field.
    pub fn check(&self) -> Result<()> {
        if self.max_population < 2 || (self.population != 0 && self.population < 2) {
            return Err(Error::InvalidConfig(format!(
                "CMA-ES population must be at least 2 (or 0 for the default) and \
                 max_population at least 2, got {} and {}",
                self.population, self.max_population
            )));
        }
        if self.population > self.max_population {
            return Err(Error::InvalidConfig(format!(
                "CMA-ES population {} exceeds max_population {}",
                self.population, self.max_population
            )));
        }
        if !(self.sigma0.is_finite() && self.sigma0 > 0.0) {
            return Err(Error::InvalidConfig(format!(
                "CMA-ES sigma0 must be positive and finite, got {}",
                self.sigma0
            )));
        }
        if self.max_evaluations == 0 {
            return Err(Error::InvalidConfig(
                "CMA-ES max_evaluations must be at least 1".into(),
            ));
        }
        for (name, v) in [
            ("tol_stagnation", self.tol_stagnation),
            ("tol_x", self.tol_x),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidConfig(format!(
                    "CMA-ES {name} must be finite and ≥ 0, got {v}"
                )));
            }
        }
        if self.max_time_ms.is_some_and(|t| t.is_nan() || t <= 0.0) {
            return Err(Error::InvalidConfig(
                "CMA-ES max_time_ms must be > 0".into(),
            ));
        }
        Ok(())
    }
}

/// The default CMA-ES population for dimension `d`: `4 + ⌊3 ln d⌋`.
pub fn default_population(d: usize) -> usize {
    4 + (3.0 * (d.max(1) as f64).ln()).floor() as usize
}

/// Mirrors `u` into `[0, 1]` (reflection at both ends, repeated for far-away points).
#[inline]
pub(crate) fn mirror_unit(u: f64) -> f64 {
    if (0.0..=1.0).contains(&u) {
        return u;
    }
    if !u.is_finite() {
        return 0.5;
    }
    let r = u.rem_euclid(2.0);
    if r > 1.0 {
        2.0 - r
    } else {
        r
    }
}

/// Samples per block of the triangular products in [`CmaCore::sample`].
const LANES: usize = 4;

/// Why one CMA-ES run (between restarts) ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CoreStop {
    /// Keep going.
    Running,
    /// The best fitness stagnated, the step size collapsed, or `C` lost definiteness.
    Converged,
}

/// The state of one CMA-ES run in the unit box, all buffers sized once for the largest
/// population (no allocation per generation).
#[derive(Debug, Clone)]
pub(crate) struct CmaCore {
    d: usize,
    lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    mueff: f64,
    cs: f64,
    ds: f64,
    cc: f64,
    c1: f64,
    cmu: f64,
    chi_d: f64,
    /// Mean (unit box).
    pub mean: Vec<f64>,
    /// Step size (unit box).
    pub sigma: f64,
    c: Vec<f64>,
    a: Vec<f64>,
    ps: Vec<f64>,
    pc: Vec<f64>,
    /// Samples of the current generation, unit box, point-major (`lambda × d`).
    pub u: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// One block of `z`, transposed (`zt[j][l]` = coordinate `j` of the block's sample `l`).
    zt: Vec<[f64; LANES]>,
    yw: Vec<f64>,
    zw: Vec<f64>,
    order: Vec<usize>,
    repaired: Vec<bool>,
    history: Vec<f64>,
    hist_len: usize,
    hist_pos: usize,
    hist_filled: usize,
    generation: usize,
    tol_stagnation: f64,
    tol_x: f64,
}

impl CmaCore {
    /// Buffers for dimension `d` and populations up to `max_lambda`.
    pub fn new(d: usize, max_lambda: usize, tol_stagnation: f64, tol_x: f64) -> CmaCore {
        let max_lambda = max_lambda.max(2);
        CmaCore {
            d,
            lambda: 2,
            mu: 1,
            weights: Vec::with_capacity(max_lambda),
            mueff: 1.0,
            cs: 0.0,
            ds: 1.0,
            cc: 0.0,
            c1: 0.0,
            cmu: 0.0,
            chi_d: 1.0,
            mean: vec![0.5; d],
            sigma: 0.3,
            c: vec![0.0; d * d],
            a: vec![0.0; d * d],
            ps: vec![0.0; d],
            pc: vec![0.0; d],
            u: vec![0.0; max_lambda * d],
            y: vec![0.0; max_lambda * d],
            z: vec![0.0; max_lambda * d],
            zt: vec![[0.0; LANES]; d],
            yw: vec![0.0; d],
            zw: vec![0.0; d],
            order: Vec::with_capacity(max_lambda),
            repaired: vec![false; max_lambda],
            history: vec![0.0; 10 + 30 * d + 1],
            hist_len: 1,
            hist_pos: 0,
            hist_filled: 0,
            generation: 0,
            tol_stagnation,
            tol_x,
        }
    }

    /// Population of the current run.
    pub fn lambda(&self) -> usize {
        self.lambda
    }

    /// Starts a run of population `lambda` (at most the buffers' size) at `mean` with step
    /// `sigma`; `cov`, if given, is the initial covariance (`d × d`, row-major; it is
    /// regularised and falls back to the identity if not positive definite).
    pub fn start(&mut self, lambda: usize, mean: &[f64], sigma: f64, cov: Option<&[f64]>) {
        let d = self.d;
        let df = d as f64;
        let lambda = lambda.clamp(2, self.u.len() / d.max(1));
        self.lambda = lambda;
        self.mu = lambda / 2;
        self.weights.clear();
        let base = ((lambda as f64 + 1.0) / 2.0).ln();
        for i in 0..self.mu {
            self.weights.push(base - ((i + 1) as f64).ln());
        }
        let s: f64 = self.weights.iter().sum();
        for w in &mut self.weights {
            *w /= s;
        }
        self.mueff = 1.0 / self.weights.iter().map(|w| w * w).sum::<f64>();
        let mueff = self.mueff;
        self.cs = (mueff + 2.0) / (df + mueff + 5.0);
        self.ds = 1.0 + 2.0 * (((mueff - 1.0) / (df + 1.0)).sqrt() - 1.0).max(0.0) + self.cs;
        self.cc = (4.0 + mueff / df) / (df + 4.0 + 2.0 * mueff / df);
        self.c1 = 2.0 / ((df + 1.3).powi(2) + mueff);
        self.cmu =
            (1.0 - self.c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((df + 2.0).powi(2) + mueff));
        self.chi_d = df.sqrt() * (1.0 - 1.0 / (4.0 * df) + 1.0 / (21.0 * df * df));
        self.mean.copy_from_slice(mean);
        self.sigma = sigma;
        self.ps.fill(0.0);
        self.pc.fill(0.0);
        self.c.fill(0.0);
        match cov {
            Some(cv) => {
                self.c.copy_from_slice(cv);
                let tr = (0..d).map(|j| cv[j * d + j]).sum::<f64>() / df;
                let eps = 1e-3 * tr.max(1e-300);
                for j in 0..d {
                    self.c[j * d + j] += eps;
                }
            }
            None => {
                for j in 0..d {
                    self.c[j * d + j] = 1.0;
                }
            }
        }
        if !self.factor() {
            self.c.fill(0.0);
            for j in 0..d {
                self.c[j * d + j] = 1.0;
            }
            self.factor();
        }
        self.hist_len = (10 + (30 * d).div_ceil(lambda)).min(self.history.len());
        self.hist_pos = 0;
        self.hist_filled = 0;
        self.generation = 0;
    }

    /// Cholesky factor of `c` into `a` (lower triangle); false if `c` is not positive definite.
    fn factor(&mut self) -> bool {
        let d = self.d;
        self.a.fill(0.0);
        for i in 0..d {
            for j in 0..=i {
                let mut s = self.c[i * d + j];
                for k in 0..j {
                    s -= self.a[i * d + k] * self.a[j * d + k];
                }
                if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return false;
                    }
                    self.a[i * d + i] = s.sqrt();
                } else {
                    self.a[i * d + j] = s / self.a[j * d + j];
                }
            }
        }
        true
    }

    /// Draws the generation into `u` (mirrored into the unit box).
    ///
    /// The normals are drawn sample by sample, and the triangular products `A·z` run on
    /// [`LANES`] samples at once (one sample per lane, each lane's sum in the same order as
    /// a scalar loop's, so the same bits), with the block's `z` transposed into `zt`.
    pub fn sample(&mut self, rng: &mut ChaCha8Rng) {
        let d = self.d;
        let mut k0 = 0;
        while k0 < self.lambda {
            let nb = (self.lambda - k0).min(LANES);
            for k in k0..k0 + nb {
                for zj in &mut self.z[k * d..(k + 1) * d] {
                    *zj = rng.sample(StandardNormal);
                }
            }
            for j in 0..d {
                let mut lane = [0.0; LANES];
                for (l, v) in lane.iter_mut().enumerate().take(nb) {
                    *v = self.z[(k0 + l) * d + j];
                }
                self.zt[j] = lane;
            }
            let mut repaired = [false; LANES];
            for i in 0..d {
                let mut s = [0.0; LANES];
                for (aij, zj) in self.a[i * d..i * d + i + 1].iter().zip(&self.zt) {
                    for l in 0..LANES {
                        s[l] += aij * zj[l];
                    }
                }
                for l in 0..nb {
                    let v = self.mean[i] + self.sigma * s[l];
                    let m = mirror_unit(v);
                    repaired[l] |= m != v;
                    self.u[(k0 + l) * d + i] = m;
                }
            }
            self.repaired[k0..k0 + nb].copy_from_slice(&repaired[..nb]);
            k0 += nb;
        }
    }

    /// Updates the distribution from the fitness of the generation's samples (`fit[k]` of
    /// `u[k]`); returns whether the run has converged (then restart).
    pub fn update(&mut self, fit: &[f64]) -> CoreStop {
        let (d, lambda, mu) = (self.d, self.lambda, self.mu);
        self.order.clear();
        self.order.extend(0..lambda);
        self.order
            .sort_unstable_by(|&i, &j| fit[i].total_cmp(&fit[j]).then(i.cmp(&j)));
        // y = (u − m)/σ of the samples; for a repaired one also z = A⁻¹y (forward
        // substitution; an unrepaired sample keeps the z it was drawn from).
        for k in 0..lambda {
            for i in 0..d {
                self.y[k * d + i] = (self.u[k * d + i] - self.mean[i]) / self.sigma;
            }
            if !self.repaired[k] {
                continue;
            }
            for i in 0..d {
                let mut s = self.y[k * d + i];
                for j in 0..i {
                    s -= self.a[i * d + j] * self.z[k * d + j];
                }
                self.z[k * d + i] = s / self.a[i * d + i];
            }
        }
        self.yw.fill(0.0);
        self.zw.fill(0.0);
        for (r, &k) in self.order[..mu].iter().enumerate() {
            let w = self.weights[r];
            for i in 0..d {
                self.yw[i] += w * self.y[k * d + i];
                self.zw[i] += w * self.z[k * d + i];
            }
        }
        for i in 0..d {
            self.mean[i] += self.sigma * self.yw[i];
        }
        let g = self.generation as f64 + 1.0;
        let a_s = (self.cs * (2.0 - self.cs) * self.mueff).sqrt();
        for i in 0..d {
            self.ps[i] = (1.0 - self.cs) * self.ps[i] + a_s * self.zw[i];
        }
        let ps_norm = self.ps.iter().map(|v| v * v).sum::<f64>().sqrt();
        let hs = ps_norm / (1.0 - (1.0 - self.cs).powf(2.0 * g)).sqrt()
            < (1.4 + 2.0 / (d as f64 + 1.0)) * self.chi_d;
        let hs = if hs { 1.0 } else { 0.0 };
        let a_c = (self.cc * (2.0 - self.cc) * self.mueff).sqrt();
        for i in 0..d {
            self.pc[i] = (1.0 - self.cc) * self.pc[i] + hs * a_c * self.yw[i];
        }
        let decay = 1.0 - self.c1 - self.cmu + (1.0 - hs) * self.c1 * self.cc * (2.0 - self.cc);
        // C ← decay·C + c1·pc·pcᵀ + cμ·Σ w_r·y_r·y_rᵀ, lower triangle, row by row (the inner
        // loops run over contiguous memory), then mirrored.
        for i in 0..d {
            let s1 = self.c1 * self.pc[i];
            let row = &mut self.c[i * d..i * d + i + 1];
            for (cij, pj) in row.iter_mut().zip(&self.pc) {
                *cij = decay * *cij + s1 * pj;
            }
        }
        // Four ranks per pass over C: each c_ij still adds the ranks' terms one by one in
        // rank order (the same bits as one pass per rank), with a quarter of the loads and
        // stores of C.
        let mut r0 = 0;
        while r0 + 4 <= mu {
            let ks = [
                self.order[r0],
                self.order[r0 + 1],
                self.order[r0 + 2],
                self.order[r0 + 3],
            ];
            let w = [
                self.cmu * self.weights[r0],
                self.cmu * self.weights[r0 + 1],
                self.cmu * self.weights[r0 + 2],
                self.cmu * self.weights[r0 + 3],
            ];
            let y0 = &self.y[ks[0] * d..(ks[0] + 1) * d];
            let y1 = &self.y[ks[1] * d..(ks[1] + 1) * d];
            let y2 = &self.y[ks[2] * d..(ks[2] + 1) * d];
            let y3 = &self.y[ks[3] * d..(ks[3] + 1) * d];
            for i in 0..d {
                let s = [w[0] * y0[i], w[1] * y1[i], w[2] * y2[i], w[3] * y3[i]];
                let row = &mut self.c[i * d..i * d + i + 1];
                for (j, cij) in row.iter_mut().enumerate() {
                    let mut v = *cij;
                    v += s[0] * y0[j];
                    v += s[1] * y1[j];
                    v += s[2] * y2[j];
                    v += s[3] * y3[j];
                    *cij = v;
                }
            }
            r0 += 4;
        }
        for (r, &k) in self.order[..mu].iter().enumerate().skip(r0) {
            let wk = self.cmu * self.weights[r];
            let yk = &self.y[k * d..(k + 1) * d];
            for i in 0..d {
                let s = wk * yk[i];
                let row = &mut self.c[i * d..i * d + i + 1];
                for (cij, yj) in row.iter_mut().zip(yk) {
                    *cij += s * yj;
                }
            }
        }
        for i in 0..d {
            for j in 0..i {
                self.c[j * d + i] = self.c[i * d + j];
            }
        }
        self.sigma *= ((self.cs / self.ds) * (ps_norm / self.chi_d - 1.0))
            .min(1.0)
            .exp();
        self.generation += 1;
        // Stop tests.
        let best = fit[self.order[0]];
        self.history[self.hist_pos] = best;
        self.hist_pos = (self.hist_pos + 1) % self.hist_len;
        self.hist_filled = (self.hist_filled + 1).min(self.hist_len);
        if !self.factor() {
            return CoreStop::Converged;
        }
        let max_axis = (0..d)
            .map(|i| self.c[i * d + i])
            .fold(0.0f64, f64::max)
            .sqrt();
        let spread = self.sigma * max_axis;
        if spread.is_nan() || spread <= self.tol_x || !self.sigma.is_finite() {
            return CoreStop::Converged;
        }
        if self.hist_filled == self.hist_len {
            let h = &self.history[..self.hist_len];
            let hi = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = h.iter().copied().fold(f64::INFINITY, f64::min);
            let gain = hi - lo;
            if gain.is_nan() || gain <= self.tol_stagnation * lo.abs() {
                return CoreStop::Converged;
            }
        }
        CoreStop::Running
    }
}

/// Evaluation plumbing shared by the CMA-ES and the robust swarm: the unit-box ↔ objective-box
/// map, the batch evaluation and the run's best.
pub(crate) struct Evaluator<'o, O: Objective> {
    pub obj: &'o O,
    pub lo: Vec<f64>,
    pub width: Vec<f64>,
    pub xs: Vec<f64>,
    pub fit: Vec<f64>,
    pub best: Vec<f64>,
    pub best_fitness: f64,
    pub evaluations: u64,
    pub goal: bool,
    pub goal_at: Option<usize>,
    pub last_improvement: usize,
}

impl<'o, O: Objective> Evaluator<'o, O> {
    pub fn new(obj: &'o O, max_points: usize) -> Result<Self> {
        check_box(obj)?;
        let d = obj.dim();
        let lo = obj.lower().to_vec();
        let width: Vec<f64> = obj.upper().iter().zip(&lo).map(|(h, l)| h - l).collect();
        Ok(Evaluator {
            obj,
            lo,
            width,
            xs: vec![0.0; max_points * d],
            fit: vec![0.0; max_points],
            best: vec![0.0; d],
            best_fitness: f64::INFINITY,
            evaluations: 0,
            goal: false,
            goal_at: None,
            last_improvement: 0,
        })
    }

    /// Evaluates the first `n` points of `u` (unit box) into `fit[..n]`; updates the best
    /// (strictly better only) and asks the goal on improvement. `iteration` labels the
    /// improvement.
    pub fn eval_unit(&mut self, ws: &mut O::Workspace, u: &[f64], n: usize, iteration: usize) {
        let d = self.lo.len();
        for k in 0..n {
            for j in 0..d {
                let x = self.lo[j] + self.width[j] * u[k * d + j];
                self.xs[k * d + j] = x.min(self.lo[j] + self.width[j]);
            }
        }
        self.obj.evaluate(ws, &self.xs[..n * d], &mut self.fit[..n]);
        self.evaluations += n as u64;
        let mut arg = None;
        for k in 0..n {
            if self.fit[k].is_nan() {
                self.fit[k] = f64::INFINITY;
            }
            if self.fit[k] < self.best_fitness
                && arg.is_none_or(|a: usize| self.fit[k] < self.fit[a])
            {
                arg = Some(k);
            }
        }
        if let Some(k) = arg {
            self.best_fitness = self.fit[k];
            self.best.copy_from_slice(&self.xs[k * d..(k + 1) * d]);
            self.last_improvement = iteration;
            if !self.goal && self.obj.goal_reached(ws, &self.best, self.best_fitness) {
                self.goal = true;
                self.goal_at = Some(iteration);
            }
        }
    }
}

/// The set-up and plumbing one run of the CMA-ES or the robust swarm shares: the start time
/// and deadline, the evaluator, the CMA core, the run's generator, the budget and the goal
/// switch.
pub(crate) struct RunCtx<'o, O: Objective> {
    pub t0: Instant,
    pub deadline: Option<Instant>,
    pub ev: Evaluator<'o, O>,
    pub core: CmaCore,
    pub rng: ChaCha8Rng,
    pub max_evaluations: u64,
    pub stop_on_goal: bool,
    /// Iterations (swarm moves and CMA generations) so far.
    pub iterations: usize,
    /// Restarts so far.
    pub restarts: usize,
}

/// What [`RunCtx::new`] needs from a configuration.
pub(crate) struct RunLimits {
    pub max_points: usize,
    pub max_evaluations: u64,
    pub tol_stagnation: f64,
    pub tol_x: f64,
    pub stop_on_goal: bool,
    pub max_time_ms: Option<f64>,
}

impl<'o, O: Objective> RunCtx<'o, O> {
    /// Checks the objective's box and sizes every buffer for `max_points` points.
    pub fn new(obj: &'o O, seed: u64, l: &RunLimits) -> Result<Self> {
        let t0 = Instant::now();
        let d = obj.dim();
        let ev = Evaluator::new(obj, l.max_points)?;
        let core = CmaCore::new(d, l.max_points, l.tol_stagnation, l.tol_x);
        let rng = ChaCha8Rng::seed_from_u64(seed);
        let deadline = l
            .max_time_ms
            .and_then(super::config::duration_from_ms)
            .and_then(|d| t0.checked_add(d));
        Ok(RunCtx {
            t0,
            deadline,
            ev,
            core,
            rng,
            max_evaluations: l.max_evaluations,
            stop_on_goal: l.stop_on_goal,
            iterations: 0,
            restarts: 0,
        })
    }

    /// The stop before a batch of `n` points: the budget, then the deadline.
    pub fn before_batch(&self, n: usize) -> Option<StopReason> {
        if self.ev.evaluations + n as u64 > self.max_evaluations {
            return Some(StopReason::MaxEvaluations);
        }
        if self.deadline.is_some_and(|t| Instant::now() >= t) {
            return Some(StopReason::Timeout);
        }
        None
    }

    /// Evaluates `u[..n]` (unit box) as the current iteration; the goal stop if it is met.
    pub fn eval(&mut self, ws: &mut O::Workspace, u: &[f64], n: usize) -> Option<StopReason> {
        self.ev.eval_unit(ws, u, n, self.iterations);
        (self.ev.goal && self.stop_on_goal).then_some(StopReason::GoalReached)
    }

    /// Runs CMA generations from the core's current start until it converges (`None`) or
    /// the run stops (`Some(reason)`); `seen` sees each generation's points and fitness
    /// before the update.
    pub fn cma_phase(
        &mut self,
        ws: &mut O::Workspace,
        mut seen: impl FnMut(&[f64], &[f64]),
    ) -> Option<StopReason> {
        loop {
            let m = self.core.lambda();
            if let Some(stop) = self.before_batch(m) {
                return Some(stop);
            }
            self.core.sample(&mut self.rng);
            self.iterations += 1;
            self.ev.eval_unit(ws, &self.core.u, m, self.iterations);
            if self.ev.goal && self.stop_on_goal {
                return Some(StopReason::GoalReached);
            }
            seen(&self.core.u, &self.ev.fit[..m]);
            if self.core.update(&self.ev.fit[..m]) == CoreStop::Converged {
                return None;
            }
        }
    }

    /// The run's outcome.
    pub fn outcome(self, stop: StopReason) -> SwarmOutcome {
        SwarmOutcome {
            best: self.ev.best,
            best_fitness: self.ev.best_fitness,
            iterations: self.iterations,
            last_improvement: self.ev.last_improvement,
            goal_iteration: self.ev.goal_at,
            evaluations: self.ev.evaluations,
            stop,
            elapsed: self.t0.elapsed(),
            mutations: self.restarts,
        }
    }
}

/// IPOP-CMA-ES with a checked configuration, reusable for any number of runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Cmaes {
    config: CmaesConfig,
}

impl Cmaes {
    /// Checks the configuration.
    pub fn new(config: CmaesConfig) -> Result<Cmaes> {
        config.check()?;
        Ok(Cmaes { config })
    }

    /// The configuration.
    pub fn config(&self) -> &CmaesConfig {
        &self.config
    }

    /// Minimises `obj` from `seed` with a fresh workspace.
    pub fn run<O: Objective>(&self, obj: &O, seed: u64) -> Result<SwarmOutcome> {
        let mut ws = obj.workspace();
        self.run_with_workspace(obj, &mut ws, seed)
    }

    /// Minimises `obj` from `seed`. The outcome's `iterations` counts generations (all
    /// restarts), `mutations` the restarts.
    pub fn run_with_workspace<O: Objective>(
        &self,
        obj: &O,
        ws: &mut O::Workspace,
        seed: u64,
    ) -> Result<SwarmOutcome> {
        let c = &self.config;
        let d = obj.dim();
        let lambda0 = if c.population == 0 {
            default_population(d).min(c.max_population)
        } else {
            c.population
        };
        let mut run = RunCtx::new(
            obj,
            seed,
            &RunLimits {
                max_points: c.max_population,
                max_evaluations: c.max_evaluations,
                tol_stagnation: c.tol_stagnation,
                tol_x: c.tol_x,
                stop_on_goal: c.stop_on_goal,
                max_time_ms: c.max_time_ms,
            },
        )?;
        let mut mean = vec![0.0; d];
        let mut lambda = lambda0;
        let stop = loop {
            for m in mean.iter_mut() {
                *m = run.rng.random::<f64>();
            }
            run.core.start(lambda, &mean, c.sigma0, None);
            if let Some(stop) = run.cma_phase(ws, |_, _| {}) {
                break stop;
            }
            run.restarts += 1;
            lambda = (lambda * 2).min(c.max_population);
        };
        Ok(run.outcome(stop))
    }
}
