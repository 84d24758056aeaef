//! The swarm loop (docs/swarm.md): global-best topology, synchronous update, per-dimension random
//! coefficients, velocity clamp, boundary handling, optional MuPSO mutation and polish hook.
//!
//! One run is single-threaded and draws every random number from one `ChaCha8Rng` seeded with
//! the run's `u64` seed, so a run gives the same bits whatever else runs beside it; callers run
//! many seeds in parallel. All buffers are allocated before the first iteration: the loop itself
//! does not allocate (checked by `tests/pso_alloc.rs`).

use std::time::{Duration, Instant};

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::{BoundaryMode, SwarmConfig, ValidSwarmConfig};
use super::mutation::{standard_normal, MutationConfig, StagnationDetector};
use super::objective::Objective;
use super::observer::{IterationState, NoObserver, Observer};
use super::polish::{NoPolish, Polish};
use super::words::RunRng;
use crate::aligned::Aligned;
use crate::error::{Error, Result};

pub use crate::stop::StopReason;

/// The result of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwarmOutcome {
    /// The best point found.
    pub best: Vec<f64>,
    /// Its fitness (with the penalty in [`BoundaryMode::Penalty`]).
    pub best_fitness: f64,
    /// Iterations completed (0 if the initial swarm already met the goal).
    pub iterations: usize,
    /// Iteration of the last improvement of the global best (0 = initial swarm).
    pub last_improvement: usize,
    /// Iteration at which `Objective::goal_reached` first held.
    pub goal_iteration: Option<usize>,
    /// Fitness evaluations spent by the swarm (initialisation, iterations, mutation trials).
    pub evaluations: u64,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Wall time of the run.
    pub elapsed: Duration,
    /// Number of mutation events.
    pub mutations: usize,
}

/// The swarm optimiser: a checked configuration, reusable for any number of runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Swarm {
    config: SwarmConfig,
}

/// Minimises `obj` with the default configuration (SPSO, 40 particles, T = 3000).
pub fn run_simple<O: Objective>(obj: &O, seed: u64) -> Result<SwarmOutcome> {
    let swarm = Swarm::new(SwarmConfig::default().check()?);
    swarm.run(obj, seed, &mut NoObserver, &mut NoPolish)
}

/// Checks that the objective's box is usable: `dim ≥ 1`, `dim` finite bounds each side,
/// `lower ≤ upper`.
pub fn check_box<O: Objective>(obj: &O) -> Result<()> {
    let d = obj.dim();
    let (lo, hi) = (obj.lower(), obj.upper());
    if d == 0 {
        return Err(Error::InvalidObjective("dimension is 0".into()));
    }
    if lo.len() != d || hi.len() != d {
        return Err(Error::InvalidObjective(format!(
            "dimension {d} but {} lower and {} upper bounds",
            lo.len(),
            hi.len()
        )));
    }
    for j in 0..d {
        if !(lo[j].is_finite() && hi[j].is_finite() && lo[j] <= hi[j]) {
            return Err(Error::InvalidObjective(format!(
                "bounds of variable {j} are [{}, {}]; need finite lower <= upper",
                lo[j], hi[j]
            )));
        }
        if !(hi[j] - lo[j]).is_finite() {
            return Err(Error::InvalidObjective(format!(
                "bounds of variable {j} are [{}, {}]: the width overflows",
                lo[j], hi[j]
            )));
        }
    }
    Ok(())
}

impl Swarm {
    /// A swarm with this configuration.
    pub fn new(config: ValidSwarmConfig) -> Self {
        Self {
            config: config.into_inner(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &SwarmConfig {
        &self.config
    }

    /// One run from `seed`, with a fresh workspace.
    pub fn run<O, Ob, P>(
        &self,
        obj: &O,
        seed: u64,
        observer: &mut Ob,
        polish: &mut P,
    ) -> Result<SwarmOutcome>
    where
        O: Objective,
        Ob: Observer,
        P: Polish<O>,
    {
        check_box(obj)?;
        let mut ws = obj.workspace();
        self.run_with_workspace(obj, &mut ws, seed, observer, polish)
    }

    /// One run from `seed`, reusing a workspace (e.g. one per thread).
    pub fn run_with_workspace<O, Ob, P>(
        &self,
        obj: &O,
        ws: &mut O::Workspace,
        seed: u64,
        observer: &mut Ob,
        polish: &mut P,
    ) -> Result<SwarmOutcome>
    where
        O: Objective,
        Ob: Observer,
        P: Polish<O>,
    {
        check_box(obj)?;
        let start = Instant::now();
        let cfg = &self.config;
        let mut run = Run::new(cfg, obj, ws, seed);
        let want_div = observer.wants_diversity()
            || cfg.mutation.as_ref().is_some_and(|m| m.min_diversity > 0.0);
        let big_t = cfg.iterations;
        let deadline = cfg.max_time();
        let polish_every = polish.every().filter(|&k| k > 0);

        run.initialise();
        let (w, c1, c2) = cfg.schedule.at(0.0);
        let diversity = want_div.then(|| run.diversity());
        run.observe(observer, diversity, w, c1, c2, false);
        let mut stop = run.stop_now();

        while stop.is_none() {
            if run.t >= big_t {
                stop = Some(StopReason::MaxIterations);
                break;
            }
            if let Some(me) = cfg.max_evaluations {
                if run.evaluations + run.n as u64 > me {
                    stop = Some(StopReason::MaxEvaluations);
                    break;
                }
            }
            if let Some(dl) = deadline {
                if start.elapsed() >= dl {
                    stop = Some(StopReason::Timeout);
                    break;
                }
            }
            run.t += 1;
            let tau = run.t as f64 / big_t as f64;
            let (w, c1, c2) = cfg.schedule.at(tau);
            run.step(w, c1, c2);
            let diversity = want_div.then(|| run.diversity());
            let mut mutated = false;
            if let Some(m) = &cfg.mutation {
                run.stagnation
                    .record(run.gbest_f, m.min_relative_improvement);
                if run.stagnation.stagnated(m, diversity) {
                    run.mutate(m, tau);
                    mutated = true;
                }
            }
            if polish_every.is_some_and(|k| run.t.is_multiple_of(k)) {
                run.polish(polish);
            }
            run.observe(observer, diversity, w, c1, c2, mutated);
            stop = run.stop_now();
        }
        let mut stop = stop.unwrap_or(StopReason::MaxIterations);
        if stop != StopReason::GoalReached && polish.at_end() {
            let had_goal = run.goal_iteration.is_some();
            run.polish(polish);
            if cfg.stop_on_goal && !had_goal && run.goal_iteration.is_some() {
                stop = StopReason::GoalReached;
            }
        }
        Ok(SwarmOutcome {
            best: run.gbest.clone(),
            best_fitness: run.gbest_f,
            iterations: run.t,
            last_improvement: run.last_improvement,
            goal_iteration: run.goal_iteration,
            evaluations: run.evaluations,
            stop,
            elapsed: start.elapsed(),
            mutations: run.mutations,
        })
    }
}

/// How the move step treats a coordinate leaving the search box.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Edge {
    Clamp,
    Reflect,
    Resample,
}

/// The state of one run; every buffer is allocated in [`Run::new`].
struct Run<'a, O: Objective> {
    cfg: &'a SwarmConfig,
    obj: &'a O,
    ws: &'a mut O::Workspace,
    /// The run's generator, with its bulk fills.
    rng: RunRng,
    n: usize,
    d: usize,
    edge: Edge,
    penalty: Option<f64>,
    /// The objective's box.
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// The search box (the objective's box, widened in penalty mode).
    slo: Vec<f64>,
    shi: Vec<f64>,
    range: Vec<f64>,
    vmax: Vec<f64>,
    diagonal: f64,
    /// Point-major `n × d` positions, velocities and personal bests.
    x: Aligned<f64>,
    v: Aligned<f64>,
    pbest: Aligned<f64>,
    pbest_f: Vec<f64>,
    f: Vec<f64>,
    gbest: Vec<f64>,
    gbest_f: f64,
    /// The particle whose personal best is the global best, if any.
    owner: Option<usize>,
    scratch: Vec<f64>,
    /// The per-dimension values of the buffered move repeated once per particle, so that
    /// the move runs as one loop over all `n·d` coordinates.
    tiles: Tiles,
    centroid: Vec<f64>,
    order: Vec<usize>,
    stagnation: StagnationDetector,
    t: usize,
    evaluations: u64,
    last_improvement: usize,
    goal_iteration: Option<usize>,
    mutations: usize,
}

impl<'a, O: Objective> Run<'a, O> {
    fn new(cfg: &'a SwarmConfig, obj: &'a O, ws: &'a mut O::Workspace, seed: u64) -> Self {
        let n = cfg.swarm_size;
        let d = obj.dim();
        let lo = obj.lower().to_vec();
        let hi = obj.upper().to_vec();
        let range: Vec<f64> = lo.iter().zip(&hi).map(|(l, h)| h - l).collect();
        let (edge, penalty, widen) = match cfg.boundary {
            BoundaryMode::Clamp => (Edge::Clamp, None, 0.0),
            BoundaryMode::Reflect => (Edge::Reflect, None, 0.0),
            BoundaryMode::Resample => (Edge::Resample, None, 0.0),
            BoundaryMode::Penalty { penalty, widen } => (Edge::Clamp, Some(penalty), widen),
        };
        let slo: Vec<f64> = lo.iter().zip(&range).map(|(l, r)| l - widen * r).collect();
        let shi: Vec<f64> = hi.iter().zip(&range).map(|(h, r)| h + widen * r).collect();
        let vmax: Vec<f64> = range.iter().map(|r| cfg.velocity_clamp * r).collect();
        let tiles = Tiles::new(n, &vmax, &slo, &shi);
        // The largest bulk draw: the initialisation's 2·n·d 64-bit words, or a move's.
        let words = (4 * n * d).max(move_words(n * d));
        let rng = RunRng::new(ChaCha8Rng::seed_from_u64(seed), words);
        let diagonal = range.iter().map(|r| r * r).sum::<f64>().sqrt();
        Self {
            cfg,
            obj,
            ws,
            rng,
            n,
            d,
            edge,
            penalty,
            lo,
            hi,
            slo,
            shi,
            range,
            vmax,
            diagonal,
            x: Aligned::new(n * d, 0.0),
            v: Aligned::new(n * d, 0.0),
            pbest: Aligned::new(n * d, 0.0),
            pbest_f: vec![f64::INFINITY; n],
            f: vec![f64::INFINITY; n],
            gbest: vec![0.0; d],
            gbest_f: f64::INFINITY,
            owner: None,
            scratch: vec![0.0; d],
            tiles,
            centroid: vec![0.0; d],
            order: (0..n).collect(),
            stagnation: StagnationDetector::new(),
            t: 0,
            evaluations: 0,
            last_improvement: 0,
            goal_iteration: None,
            mutations: 0,
        }
    }

    /// `x ~ U(lo, hi)`, `v ~ U(−v_max, v_max)`, evaluate, set the bests. The `2·n·d` draws
    /// (`x` then `v` of each coordinate, particle by particle, each `rng.random::<f64>()`,
    /// which is `next_u64()`: two 32-bit words, the first the low half) come from one bulk
    /// fill: the same numbers in the same order ([`unit_f64`], [`word64`]).
    fn initialise(&mut self) {
        let d = self.d;
        let words = self.rng.words(4 * self.n * d);
        for (k, w) in words.chunks_exact(4).enumerate() {
            let j = k % d;
            self.x[k] = self.lo[j] + self.range[j] * unit_f64(word64(w[0], w[1]));
            self.v[k] = self.vmax[j] * (2.0 * unit_f64(word64(w[2], w[3])) - 1.0);
        }
        self.evaluate_swarm();
        if self.update_bests() {
            self.improved();
        }
        self.stagnation.reset(self.gbest_f);
    }

    /// The velocity and position update of every particle, then evaluation and best update.
    fn step(&mut self, w: f64, c1: f64, c2: f64) {
        match self.edge {
            Edge::Clamp => self.move_buffered::<false>(w, c1, c2),
            Edge::Reflect => self.move_buffered::<true>(w, c1, c2),
            Edge::Resample => self.move_resample(w, c1, c2),
        }
        self.evaluate_swarm();
        if self.update_bests() {
            self.improved();
        }
    }

    /// The move for the clamp (`REFLECT = false`) and reflect edges. Their edge handling
    /// draws no random number, so every `r1, r2` of the step is drawn up front in one bulk
    /// fill of `2·n·d` 32-bit words (`r1, r2` of each coordinate in turn: the same numbers in
    /// the same order as one `next_u32` at a time, [`unit_u32`]), and the move is one
    /// loop over all `n·d` coordinates (the per-dimension values tiled per particle), with
    /// selects instead of branches (particles cross the edges too irregularly for branch
    /// prediction).
    fn move_buffered<const REFLECT: bool>(&mut self, w: f64, c1: f64, c2: f64) {
        self.tiles.set_gbest(&self.gbest);
        let words = self.rng.words(move_words(self.n * self.d));
        self.tiles
            .move_all::<REFLECT>(&mut self.x, &mut self.v, &self.pbest, words, [w, c1, c2]);
    }

    /// The move for the re-sampling edge, whose re-draws interleave with `r1, r2`.
    fn move_resample(&mut self, w: f64, c1: f64, c2: f64) {
        let d = self.d;
        let rng = self.rng.rng();
        let rows = self
            .x
            .chunks_exact_mut(d)
            .zip(self.v.chunks_exact_mut(d))
            .zip(self.pbest.chunks_exact(d));
        for ((x, v), p) in rows {
            let coords = x
                .iter_mut()
                .zip(v.iter_mut())
                .zip(p)
                .zip(&self.gbest)
                .zip(&self.vmax)
                .zip(self.slo.iter().zip(&self.shi));
            for (((((xj, vj), &pj), &gj), &vmax), (&lo, &hi)) in coords {
                let r1 = unit_u32(rng.next_u32());
                let r2 = unit_u32(rng.next_u32());
                let mut vn = w * *vj + c1 * r1 * (pj - *xj) + c2 * r2 * (gj - *xj);
                vn = vn.max(-vmax).min(vmax);
                let mut xn = *xj + vn;
                if xn < lo || xn > hi {
                    xn = lo + (hi - lo) * rng.random::<f64>();
                    vn = vmax * (2.0 * rng.random::<f64>() - 1.0);
                }
                if xn.is_nan() {
                    xn = lo;
                }
                *xj = xn;
                *vj = vn;
            }
        }
    }

    /// Evaluates the whole swarm in one batch call, sanitises NaN and adds the penalty.
    fn evaluate_swarm(&mut self) {
        self.obj.evaluate(self.ws, &self.x, &mut self.f);
        self.evaluations += self.n as u64;
        if self.penalty.is_none() {
            // `penalised` without a penalty, as one loop the compiler vectorises.
            for f in &mut self.f {
                *f = if f.is_nan() { f64::INFINITY } else { *f };
            }
            return;
        }
        for (f, xi) in self.f.iter_mut().zip(self.x.chunks_exact(self.d)) {
            *f = penalised(*f, xi, &self.lo, &self.hi, self.penalty);
        }
    }

    /// Synchronous personal- and global-best update; returns whether gbest improved. (The
    /// personal bests are written as selects, which the compiler turns into a minimum and a
    /// conditional copy of the row; a bit-mask blend over all `n·d` coordinates, to avoid
    /// that branch, measured 11 % slower per evaluation, and masked AVX-512 row copies 2 %
    /// slower.)
    fn update_bests(&mut self) -> bool {
        let d = self.d;
        let mut best = None;
        let mut best_f = self.gbest_f;
        let rows = self
            .pbest
            .chunks_exact_mut(d)
            .zip(self.x.chunks_exact(d))
            .zip(self.pbest_f.iter_mut().zip(&self.f));
        for ((p, x), (pf, &fi)) in rows {
            let better = fi < *pf;
            *pf = if better { fi } else { *pf };
            for (p, &x) in p.iter_mut().zip(x) {
                *p = if better { x } else { *p };
            }
        }
        for (i, &fi) in self.f.iter().enumerate() {
            if fi < best_f {
                best_f = fi;
                best = Some(i);
            }
        }
        match best {
            Some(i) => {
                self.gbest_f = best_f;
                self.gbest.copy_from_slice(&self.x[i * d..(i + 1) * d]);
                self.owner = Some(i);
                true
            }
            None => false,
        }
    }

    /// Bookkeeping after a gbest improvement: last improvement, goal test.
    fn improved(&mut self) {
        self.last_improvement = self.t;
        if self.goal_iteration.is_none()
            && inside(&self.gbest, &self.lo, &self.hi)
            && self.obj.goal_reached(self.ws, &self.gbest, self.gbest_f)
        {
            self.goal_iteration = Some(self.t);
        }
    }

    /// Accepts `scratch` (fitness `fs`) as the new gbest if better.
    fn offer_scratch(&mut self, fs: f64) {
        if fs < self.gbest_f {
            self.gbest_f = fs;
            self.gbest.copy_from_slice(&self.scratch);
            if let Some(i) = self.owner {
                if fs < self.pbest_f[i] {
                    self.pbest_f[i] = fs;
                    self.pbest[i * self.d..(i + 1) * self.d].copy_from_slice(&self.scratch);
                }
            }
            self.improved();
        }
    }

    /// Mean distance to the centroid divided by the box diagonal.
    fn diversity(&mut self) -> f64 {
        let (n, d) = (self.n, self.d);
        self.centroid.fill(0.0);
        for i in 0..n {
            for (c, x) in self.centroid.iter_mut().zip(&self.x[i * d..(i + 1) * d]) {
                *c += x;
            }
        }
        for c in &mut self.centroid {
            *c /= n as f64;
        }
        let mut sum = 0.0;
        for i in 0..n {
            let r2: f64 = self
                .centroid
                .iter()
                .zip(&self.x[i * d..(i + 1) * d])
                .map(|(c, x)| (x - c) * (x - c))
                .sum();
            sum += r2.sqrt();
        }
        if self.diagonal > 0.0 {
            sum / n as f64 / self.diagonal
        } else {
            0.0
        }
    }

    /// MuPSO step 2 and 3 (docs/swarm.md, MuPSO).
    fn mutate(&mut self, m: &MutationConfig, tau: f64) {
        let (n, d) = (self.n, self.d);
        // Worst particles by personal best; ties broken by index, so the order is unique.
        let pf = &self.pbest_f;
        self.order
            .sort_unstable_by(|&a, &b| pf[a].total_cmp(&pf[b]).then(a.cmp(&b)));
        let count = m.resample_count(n);
        for r in n - count..n {
            let i = self.order[r];
            for j in 0..d {
                let k = i * d + j;
                let rng = self.rng.rng();
                self.x[k] = self.lo[j] + self.range[j] * rng.random::<f64>();
                self.v[k] = self.vmax[j] * (2.0 * rng.random::<f64>() - 1.0);
            }
            if m.reset_pbest {
                self.pbest[i * d..(i + 1) * d].copy_from_slice(&self.x[i * d..(i + 1) * d]);
                self.pbest_f[i] = f64::INFINITY;
                if self.owner == Some(i) {
                    self.owner = None;
                }
            }
        }
        let sigma = m.sigma_factor(tau);
        for _ in 0..m.gbest_trials {
            if let Some(me) = self.cfg.max_evaluations {
                if self.evaluations >= me {
                    break;
                }
            }
            for j in 0..d {
                let step = sigma * self.range[j] * standard_normal(self.rng.rng());
                self.scratch[j] = (self.gbest[j] + step).max(self.slo[j]).min(self.shi[j]);
            }
            let mut out = [f64::INFINITY];
            self.obj.evaluate(self.ws, &self.scratch, &mut out);
            self.evaluations += 1;
            let fs = penalised(out[0], &self.scratch, &self.lo, &self.hi, self.penalty);
            self.offer_scratch(fs);
        }
        self.stagnation.reset(self.gbest_f);
        self.mutations += 1;
    }

    /// Applies the polish hook to a copy of gbest and keeps the result if it is better.
    fn polish<P: Polish<O>>(&mut self, polish: &mut P) {
        self.scratch.copy_from_slice(&self.gbest);
        let fp = polish.polish(self.obj, self.ws, &mut self.scratch);
        let in_search_box = self
            .scratch
            .iter()
            .zip(self.slo.iter().zip(&self.shi))
            .all(|(x, (l, h))| x.is_finite() && l <= x && x <= h);
        if in_search_box {
            let fp = penalised(fp, &self.scratch, &self.lo, &self.hi, self.penalty);
            self.offer_scratch(fp);
        }
    }

    fn observe<Ob: Observer>(
        &self,
        observer: &mut Ob,
        diversity: Option<f64>,
        w: f64,
        c1: f64,
        c2: f64,
        mutated: bool,
    ) {
        observer.observe(&IterationState {
            iteration: self.t,
            best_fitness: self.gbest_f,
            best: &self.gbest,
            diversity,
            w,
            c1,
            c2,
            evaluations: self.evaluations,
            mutated,
        });
    }

    /// Goal and target tests after an iteration.
    fn stop_now(&self) -> Option<StopReason> {
        if self.cfg.stop_on_goal && self.goal_iteration.is_some() {
            Some(StopReason::GoalReached)
        } else if self.cfg.target_fitness.is_some_and(|t| self.gbest_f <= t) {
            Some(StopReason::TargetFitness)
        } else {
            None
        }
    }
}

/// `Tiles::$name`: [`Tiles::move_loop`] compiled for the CPU features `$features` (only
/// callable where the CPU has them).
macro_rules! move_compiled_for {
    ($name:ident, $features:literal) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        fn $name<const REFLECT: bool>(
            &self,
            x: &mut [f64],
            v: &mut [f64],
            p: &[f64],
            r: &[u32],
            wc: [f64; 3],
        ) {
            self.move_loop::<REFLECT>(x, v, p, r, wc);
        }
    };
}

/// Particles per tile: the clamp and reflect moves run over groups of this many particles.
const TILE_PARTICLES: usize = 8;

/// The per-dimension values of the clamp and reflect moves, each repeated once per particle
/// of a group of [`TILE_PARTICLES`] (point-major like the positions), so that a group's
/// move is one loop over its coordinates. One group's worth, not the swarm's: the move then
/// streams only positions, velocities, personal bests and random words through the cache
/// (with tiles for the whole swarm, 2.8 % slower per `dual_arm17` evaluation). Only the
/// global best changes during a run.
struct Tiles {
    gbest: Aligned<f64>,
    vmax: Aligned<f64>,
    slo: Aligned<f64>,
    shi: Aligned<f64>,
}

impl Tiles {
    fn new(n: usize, vmax: &[f64], slo: &[f64], shi: &[f64]) -> Self {
        let n = n.min(TILE_PARTICLES);
        let tile = |v: &[f64]| Aligned::repeat(v, n);
        Self {
            gbest: Aligned::new(n * vmax.len(), 0.0),
            vmax: tile(vmax),
            slo: tile(slo),
            shi: tile(shi),
        }
    }

    /// Repeats the current global best once per particle: one row, then the filled part
    /// copied onto the rest, doubling (a handful of copies rather than one per particle).
    fn set_gbest(&mut self, gbest: &[f64]) {
        let len = self.gbest.len();
        if gbest.is_empty() || len < gbest.len() {
            return;
        }
        // Unchanged since the last move (the tiles always hold one value repeated): nothing
        // to do.
        let same = |a: &f64, b: &f64| a.to_bits() == b.to_bits();
        if self.gbest.iter().zip(gbest).all(|(a, b)| same(a, b)) {
            return;
        }
        self.gbest[..gbest.len()].copy_from_slice(gbest);
        let mut filled = gbest.len();
        while filled < len {
            let n = filled.min(len - filled);
            self.gbest.copy_within(..n, filled);
            filled += n;
        }
    }
}

impl Tiles {
    /// The clamp (`REFLECT = false`) or reflect move of every coordinate: positions `x`,
    /// velocities `v`, personal bests `p` (all `n·d`, point-major) and the random words `r`
    /// ([`move_words`] of them: coordinate `k` takes `r[k]` for `r1` and `r[n·d + k]` for
    /// `r2`); `wc = [w, c1, c2]`. On a CPU with
    /// AVX-512 (F, DQ, VL), or else AVX2 and FMA, the same loop runs compiled for it, eight
    /// or four coordinates at a time;
    /// the compiler keeps every IEEE-754 operation as written (its fused multiply-adds are
    /// the loop's `mul_add`s, and it fuses nothing on its own), so all give the same bits.
    fn move_all<const REFLECT: bool>(
        &self,
        x: &mut [f64],
        v: &mut [f64],
        p: &[f64],
        r: &[u32],
        wc: [f64; 3],
    ) {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::has_avx512() {
            // SAFETY: the CPU has the features `move_avx512` is compiled for.
            #[allow(unsafe_code)]
            unsafe {
                self.move_avx512::<REFLECT>(x, v, p, r, wc)
            };
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::has_avx2() {
            // SAFETY: the CPU has the features `move_avx2` is compiled for.
            #[allow(unsafe_code)]
            unsafe {
                self.move_avx2::<REFLECT>(x, v, p, r, wc)
            };
            return;
        }
        self.move_loop::<REFLECT>(x, v, p, r, wc);
    }

    move_compiled_for!(move_avx2, "avx2,fma");
    move_compiled_for!(move_avx512, "avx512f,avx512dq,avx512vl");

    /// The loop of [`Tiles::move_all`]: the groups of [`TILE_PARTICLES`] particles (the
    /// last one possibly shorter) one after another.
    #[inline(always)]
    fn move_loop<const REFLECT: bool>(
        &self,
        x: &mut [f64],
        v: &mut [f64],
        p: &[f64],
        r: &[u32],
        wc: [f64; 3],
    ) {
        let len = x.len();
        let (v, p, r) = (&mut v[..len], &p[..len], &r[..move_words(len)]);
        let (r1, r2) = r.split_at(len);
        let wc = scaled(wc);
        let group = self.gbest.len().max(1);
        let mut start = 0;
        while start < len {
            let end = (start + group).min(len);
            let words = (&r1[start..end], &r2[start..end]);
            let (x, v, p) = (&mut x[start..end], &mut v[start..end], &p[start..end]);
            self.move_group::<REFLECT>(x, v, p, words, wc);
            start = end;
        }
    }

    /// The move of one group (at most one tile of coordinates, starting at a particle):
    /// plain indexed loads over slices of one length (no bounds checks left), which the
    /// compiler vectorises.
    #[inline(always)]
    fn move_group<const REFLECT: bool>(
        &self,
        x: &mut [f64],
        v: &mut [f64],
        p: &[f64],
        (r1, r2): (&[u32], &[u32]),
        wc: [f64; 3],
    ) {
        let len = x.len();
        let (v, p, r1, r2) = (&mut v[..len], &p[..len], &r1[..len], &r2[..len]);
        let (gbest, vmax) = (&self.gbest[..len], &self.vmax[..len]);
        let (slo, shi) = (&self.slo[..len], &self.shi[..len]);
        for k in 0..len {
            (x[k], v[k]) = move_one::<REFLECT>(
                x[k], v[k], p[k], gbest[k], vmax[k], slo[k], shi[k], r1[k], r2[k], wc,
            );
        }
    }
}

/// `[w, c1·2⁻³², c2·2⁻³²]` from `[w, c1, c2]`: [`move_one`] multiplies each word by its
/// scaled coefficient, the same number as the coefficient times `r = word·2⁻³²`, with one
/// multiplication less.
fn scaled([w, c1, c2]: [f64; 3]) -> [f64; 3] {
    const SCALE: f64 = 1.0 / (1u64 << 32) as f64;
    [w, c1 * SCALE, c2 * SCALE]
}

/// The words of a clamp or reflect move of `len` coordinates: coordinate `k` takes word `k`
/// of the move's fill for `r1` and word `len + k` for `r2`.
fn move_words(len: usize) -> usize {
    2 * len
}

/// The clamp (`REFLECT = false`) or reflect move of one coordinate: position `xk`,
/// velocity `vk`, personal and global best `pk`, `gk`, velocity limit `vm`, box
/// `[lo, hi]`, the words of `r1, r2`, `[w, c1, c2]` [`scaled`]; returns the new position and
/// velocity.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn move_one<const REFLECT: bool>(
    xk: f64,
    vk: f64,
    pk: f64,
    gk: f64,
    vm: f64,
    lo: f64,
    hi: f64,
    r1: u32,
    r2: u32,
    [w, c1, c2]: [f64; 3],
) -> (f64, f64) {
    // `c1·r1` as `(c1·2⁻³²)·word`: the same number (scaling by a power of two is exact).
    let (a1, a2) = (c1 * f64::from(r1), c2 * f64::from(r2));
    let vn = a2.mul_add(gk - xk, a1.mul_add(pk - xk, w * vk));
    // Selects rather than `clamp` (which panics on NaN) or `max`/`min` (whose NaN handling
    // costs a compare and a blend each): a NaN velocity fails the first comparison and
    // becomes −v_max.
    let vn = if vn > -vm { vn } else { -vm };
    let vn = if vn < vm { vn } else { vm };
    let xn = xk + vn;
    let (below, above) = (xn < lo, xn > hi);
    let (xe, ve) = if REFLECT {
        let xr = if below { 2.0 * lo - xn } else { 2.0 * hi - xn };
        (xr.max(lo).min(hi), -vn)
    } else {
        (if below { lo } else { hi }, vn * -0.5)
    };
    let out = below | above;
    // No NaN can arise: positions start inside the finite box ([`check_box`]), the clamped
    // velocity is finite, so is their sum.
    (if out { xe } else { xn }, if out { ve } else { vn })
}

/// A word as `rng.random::<f64>()` turns it into a number in `[0, 1)` (the top 53 bits).
#[inline(always)]
fn unit_f64(word: u64) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    SCALE * (word >> 11) as f64
}

/// The 64-bit word of two consecutive 32-bit words of the stream, as `next_u64` makes it.
#[inline(always)]
fn word64(lo: u32, hi: u32) -> u64 {
    u64::from(lo) | (u64::from(hi) << 32)
}

/// A 32-bit draw as the coefficient `r ∈ [0, 1)` of the move: `word · 2⁻³²`, exact (a
/// coefficient's resolution of 2⁻³² is far below anything the swarm resolves, and it halves
/// the random words per move against 53-bit draws).
#[inline(always)]
fn unit_u32(word: u32) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 32) as f64;
    SCALE * f64::from(word)
}

/// NaN becomes +∞; in penalty mode adds `penalty` per coordinate outside `[lo, hi]`.
#[inline]
fn penalised(f: f64, x: &[f64], lo: &[f64], hi: &[f64], penalty: Option<f64>) -> f64 {
    let f = if f.is_nan() { f64::INFINITY } else { f };
    match penalty {
        None => f,
        Some(p) => {
            let out = x
                .iter()
                .zip(lo.iter().zip(hi))
                .filter(|(x, (l, h))| x < l || x > h)
                .count();
            if out == 0 {
                f
            } else {
                f + p * out as f64
            }
        }
    }
}

/// Whether `x` lies in the box `[lo, hi]`.
#[inline]
fn inside(x: &[f64], lo: &[f64], hi: &[f64]) -> bool {
    x.iter()
        .zip(lo.iter().zip(hi))
        .all(|(x, (l, h))| l <= x && x <= h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `unit_f64` gives the numbers `rng.random::<f64>()` gives for the same words (so the
    /// bulk initialisation draws what one draw at a time would), and `(word >> 11) · 2⁻⁵³`
    /// at the edges.
    #[test]
    fn unit_f64_is_rands_conversion() {
        let mut words = ChaCha8Rng::seed_from_u64(11);
        let mut floats = words.clone();
        for _ in 0..10_000 {
            let w: u64 = words.random();
            let f: f64 = floats.random();
            assert_eq!(unit_f64(w).to_bits(), f.to_bits(), "word {w:#x}");
        }
        for w in [0, 1 << 11, (1 << 11) - 1, 1 << 43, u64::MAX, 1 << 63] {
            let plain = (w >> 11) as f64 / (1u64 << 53) as f64;
            assert_eq!(unit_f64(w).to_bits(), plain.to_bits(), "word {w:#x}");
        }
        assert!(unit_f64(u64::MAX) < 1.0);
        // `word64` of two `next_u32` is `next_u64`, at every alignment.
        for skip in 0..3 {
            let mut halves = ChaCha8Rng::seed_from_u64(12);
            for _ in 0..skip {
                halves.next_u32();
            }
            let mut whole = halves.clone();
            for _ in 0..1001 {
                let (lo, hi) = (halves.next_u32(), halves.next_u32());
                assert_eq!(word64(lo, hi), whole.next_u64(), "skip {skip}");
            }
        }
    }

    /// `unit_u32` is `word / 2³²`, exactly, and below 1.
    #[test]
    fn unit_u32_is_the_word_over_2_32() {
        for w in [0, 1, 1 << 31, u32::MAX - 1, u32::MAX] {
            let plain = f64::from(w) / 4_294_967_296.0;
            assert_eq!(unit_u32(w).to_bits(), plain.to_bits(), "word {w:#x}");
        }
        assert!(unit_u32(u32::MAX) < 1.0);
    }

    /// The move compiled for AVX-512 (when this CPU has it) gives the bits of the portable
    /// loop, for both edges, on coordinates inside, across and far outside the box, with NaN
    /// velocities, and for lengths that leave every remainder of the 8-wide loop.
    #[test]
    fn move_kernels_agree_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for len in [1usize, 6, 7, 8, 9, 17, 240, 241] {
            let d = 1 + len % 7;
            let n = len.div_ceil(d);
            let len = n * d;
            let lo: Vec<f64> = (0..d).map(|j| -1.0 - j as f64).collect();
            let hi: Vec<f64> = (0..d).map(|j| 0.5 + j as f64).collect();
            let vmax: Vec<f64> = (0..d).map(|j| 0.2 * (hi[j] - lo[j])).collect();
            let mut tiles = Tiles::new(n, &vmax, &lo, &hi);
            let gbest: Vec<f64> = (0..d).map(|j| lo[j] + 0.3 * (hi[j] - lo[j])).collect();
            tiles.set_gbest(&gbest);
            let mut x: Vec<f64> = (0..len).map(|_| 6.0 * rng.random::<f64>() - 3.0).collect();
            let mut v: Vec<f64> = (0..len).map(|_| 4.0 * rng.random::<f64>() - 2.0).collect();
            let p: Vec<f64> = (0..len).map(|_| 6.0 * rng.random::<f64>() - 3.0).collect();
            let r: Vec<u32> = (0..move_words(len)).map(|_| rng.random()).collect();
            v[0] = f64::NAN;
            if len > 3 {
                x[3] = 1e300;
                v[2] = -0.0;
            }
            for reflect in [false, true] {
                let wc = [0.7, 1.5, 1.5];
                let (mut xa, mut va) = (x.clone(), v.clone());
                let (mut xb, mut vb) = (x.clone(), v.clone());
                if reflect {
                    tiles.move_loop::<true>(&mut xa, &mut va, &p, &r, wc);
                    tiles.move_all::<true>(&mut xb, &mut vb, &p, &r, wc);
                } else {
                    tiles.move_loop::<false>(&mut xa, &mut va, &p, &r, wc);
                    tiles.move_all::<false>(&mut xb, &mut vb, &p, &r, wc);
                }
                let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                // Coordinate by coordinate from the per-dimension values: the tiles and
                // groups index them right.
                let (mut xr, mut vr) = (x.clone(), v.clone());
                let (r1, r2) = r.split_at(len);
                for k in 0..len {
                    let j = k % d;
                    let args = (x[k], v[k], p[k], gbest[j], vmax[j], lo[j], hi[j]);
                    let (xk, vk, pk, gk, vm, l, h) = args;
                    (xr[k], vr[k]) = if reflect {
                        move_one::<true>(xk, vk, pk, gk, vm, l, h, r1[k], r2[k], scaled(wc))
                    } else {
                        move_one::<false>(xk, vk, pk, gk, vm, l, h, r1[k], r2[k], scaled(wc))
                    };
                }
                assert_eq!(
                    bits(&xa),
                    bits(&xr),
                    "reference, len {len}, reflect {reflect}"
                );
                assert_eq!(
                    bits(&va),
                    bits(&vr),
                    "reference, len {len}, reflect {reflect}"
                );
                assert_eq!(
                    bits(&xa),
                    bits(&xb),
                    "positions, len {len}, reflect {reflect}"
                );
                assert_eq!(
                    bits(&va),
                    bits(&vb),
                    "velocities, len {len}, reflect {reflect}"
                );
                let inside = xa
                    .iter()
                    .enumerate()
                    .all(|(k, x)| lo[k % d] <= *x && *x <= hi[k % d]);
                assert!(inside, "every position ends in the box, len {len}");
            }
        }
    }
}
