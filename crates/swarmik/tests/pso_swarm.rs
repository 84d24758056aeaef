//! The swarm loop on test functions: convergence (N seeded runs against a success rate),
//! determinism, stop reasons, boundary modes, observers and the polish hook.

use rayon::prelude::*;
use swarmik::pso::{
    BoundaryMode, CurveRecorder, FnObjective, IterationState, NoObserver, NoPolish, Objective,
    Observer, Polish, Schedule, StopReason, Swarm, SwarmConfig, SwarmOutcome,
};
use swarmik::Error;

/// Sum of squares around `centre`, on a box; records the widest evaluated point in the workspace.
struct Sphere {
    lo: Vec<f64>,
    hi: Vec<f64>,
    centre: f64,
    goal: Option<f64>,
}

impl Sphere {
    fn new(d: usize, half: f64) -> Self {
        Self {
            lo: vec![-half; d],
            hi: vec![half; d],
            centre: 0.0,
            goal: None,
        }
    }
}

/// Workspace: the extreme coordinates ever evaluated.
#[derive(Default)]
struct Seen {
    min: f64,
    max: f64,
}

impl Objective for Sphere {
    type Workspace = Seen;
    fn dim(&self) -> usize {
        self.lo.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lo
    }
    fn upper(&self) -> &[f64] {
        &self.hi
    }
    fn workspace(&self) -> Seen {
        Seen {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
    fn evaluate(&self, ws: &mut Seen, xs: &[f64], out: &mut [f64]) {
        for (x, f) in xs.chunks_exact(self.dim()).zip(out) {
            *f = x
                .iter()
                .map(|v| (v - self.centre) * (v - self.centre))
                .sum();
            for &v in x {
                ws.min = ws.min.min(v);
                ws.max = ws.max.max(v);
            }
        }
    }
    fn goal_reached(&self, _ws: &mut Seen, _x: &[f64], f: f64) -> bool {
        self.goal.is_some_and(|g| f < g)
    }
}

/// Rosenbrock's function on `[lo, hi]^d` (minimum 0 at (1, …, 1)).
fn rosenbrock(d: usize, lo: f64, hi: f64) -> FnObjective<impl Fn(&[f64]) -> f64 + Sync> {
    FnObjective::new(vec![lo; d], vec![hi; d], |x: &[f64]| {
        x.windows(2)
            .map(|p| 100.0 * (p[1] - p[0] * p[0]).powi(2) + (1.0 - p[0]).powi(2))
            .sum()
    })
}

fn swarm(f: impl FnOnce(&mut SwarmConfig)) -> Swarm {
    let mut c = SwarmConfig::default();
    f(&mut c);
    Swarm::new(c.check().expect("valid test config"))
}

fn run<O: Objective>(s: &Swarm, obj: &O, seed: u64) -> SwarmOutcome {
    s.run(obj, seed, &mut NoObserver, &mut NoPolish)
        .expect("valid objective")
}

#[test]
fn spso_minimises_the_10d_sphere() {
    let obj = Sphere::new(10, 5.0);
    let s = swarm(|c| c.iterations = 1500);
    let hits = (0..10u64)
        .filter(|&seed| run(&s, &obj, seed).best_fitness < 1e-8)
        .count();
    assert!(hits >= 9, "{hits}/10 runs below 1e-8");
}

#[test]
fn spso_on_the_10d_rosenbrock() {
    let obj = rosenbrock(10, -5.0, 10.0);
    let s = swarm(|_| {});
    let results: Vec<f64> = (0..10u64)
        .map(|seed| run(&s, &obj, seed).best_fitness)
        .collect();
    // Random points have f ~ 1e5..1e6; the 10-D function has a local minimum near 3.99.
    let good = results.iter().filter(|&&f| f < 4.5).count();
    assert!(good >= 7, "{good}/10 runs below 4.5: {results:?}");
}

fn same(a: &SwarmOutcome, b: &SwarmOutcome) -> bool {
    a.best
        .iter()
        .map(|v| v.to_bits())
        .eq(b.best.iter().map(|v| v.to_bits()))
        && a.best_fitness.to_bits() == b.best_fitness.to_bits()
        && a.iterations == b.iterations
        && a.last_improvement == b.last_improvement
        && a.evaluations == b.evaluations
        && a.mutations == b.mutations
        && a.stop == b.stop
}

#[test]
fn runs_are_bit_identical_for_a_seed() {
    let obj = rosenbrock(6, -5.0, 10.0);
    for name in ["spso", "pso11", "mupso"] {
        let s = swarm(|c| {
            c.iterations = 300;
            *c = c.clone().with_preset(name).expect("preset");
        });
        let a = run(&s, &obj, 7);
        let b = run(&s, &obj, 7);
        assert!(same(&a, &b), "{name}: repeated runs differ");
        let c = run(&s, &obj, 8);
        assert!(!same(&a, &c), "{name}: seeds 7 and 8 give the same run");
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let obj = rosenbrock(6, -5.0, 10.0);
    let s = swarm(|c| {
        c.iterations = 200;
        c.mutation = Some(Default::default());
    });
    let in_pool = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            (0..24u64)
                .into_par_iter()
                .map(|seed| run(&s, &obj, 1000 + seed))
                .collect::<Vec<_>>()
        })
    };
    let one = in_pool(1);
    let two = in_pool(2);
    assert_eq!(one.len(), two.len());
    for (a, b) in one.iter().zip(&two) {
        assert!(same(a, b));
    }
}

#[test]
fn stops_on_goal_target_and_budgets() {
    let mut obj = Sphere::new(4, 5.0);
    obj.goal = Some(1e-4);
    let s = swarm(|_| {});
    let o = run(&s, &obj, 1);
    assert_eq!(o.stop, StopReason::GoalReached);
    assert_eq!(o.goal_iteration, Some(o.iterations));
    assert_eq!(o.last_improvement, o.iterations);
    assert!(o.best_fitness < 1e-4 && o.iterations < 3000);
    assert_eq!(o.evaluations, 40 * (o.iterations as u64 + 1));

    // Without stopping on the goal, the run goes on and only records when it was met.
    let s = swarm(|c| {
        c.stop_on_goal = false;
        c.iterations = 400;
    });
    let o2 = run(&s, &obj, 1);
    assert_eq!(o2.stop, StopReason::MaxIterations);
    assert_eq!(o2.iterations, 400);
    assert_eq!(
        o2.goal_iteration,
        Some(o.iterations),
        "same run up to the goal"
    );
    assert!(o2.best_fitness < o.best_fitness);

    // A goal the initial swarm already meets: no iteration runs.
    obj.goal = Some(1e9);
    let o = run(&swarm(|_| {}), &obj, 1);
    assert_eq!(o.stop, StopReason::GoalReached);
    assert_eq!(
        (o.iterations, o.goal_iteration, o.evaluations),
        (0, Some(0), 40)
    );

    let plain = Sphere::new(4, 5.0);
    let s = swarm(|c| c.target_fitness = Some(1e-3));
    let o = run(&s, &plain, 2);
    assert_eq!(o.stop, StopReason::TargetFitness);
    assert!(o.best_fitness <= 1e-3);
    assert_eq!(o.goal_iteration, None);

    let s = swarm(|c| c.max_evaluations = Some(1000));
    let o = run(&s, &plain, 3);
    assert_eq!(o.stop, StopReason::MaxEvaluations);
    assert!(o.evaluations <= 1000 && o.evaluations + 40 > 1000);

    let s = swarm(|c| {
        c.iterations = usize::MAX / 2;
        c.max_time_ms = Some(30.0);
    });
    let o = run(&s, &plain, 4);
    assert_eq!(o.stop, StopReason::Timeout);
    assert!(o.elapsed.as_millis() >= 30);
}

#[test]
fn boundary_modes_keep_particles_in_their_box() {
    // Optimum outside the box at 1.5 (box [-1, 1]).
    let mut obj = Sphere::new(3, 1.0);
    obj.centre = 1.5;
    for mode in [
        BoundaryMode::Clamp,
        BoundaryMode::Reflect,
        BoundaryMode::Resample,
    ] {
        let s = swarm(|c| {
            c.iterations = 300;
            c.boundary = mode.clone();
        });
        let mut ws = obj.workspace();
        let o = s
            .run_with_workspace(&obj, &mut ws, 5, &mut NoObserver, &mut NoPolish)
            .expect("run");
        assert!(
            ws.min >= -1.0 && ws.max <= 1.0,
            "{mode:?}: [{}, {}]",
            ws.min,
            ws.max
        );
        assert!(o.best.iter().all(|x| (-1.0..=1.0).contains(x)));
        // The constrained optimum is the corner (1, 1, 1) with f = 3·0.25. Re-sampling never
        // lands exactly on the bound, so it only gets near.
        let tol = if mode == BoundaryMode::Resample {
            0.2
        } else {
            1e-6
        };
        assert!(
            o.best_fitness >= 0.75 - 1e-12,
            "{mode:?}: {}",
            o.best_fitness
        );
        assert!(o.best_fitness < 0.75 + tol, "{mode:?}: {}", o.best_fitness);
    }
}

#[test]
fn penalty_mode_widens_the_box_and_penalises() {
    let mut obj = Sphere::new(2, 1.0);
    obj.centre = 1.5;
    // With a penalty larger than the gain, the best stays inside; points outside were tried.
    let s = swarm(|c| {
        c.iterations = 300;
        c.boundary = BoundaryMode::penalty();
    });
    let mut ws = obj.workspace();
    let o = s
        .run_with_workspace(&obj, &mut ws, 6, &mut NoObserver, &mut NoPolish)
        .expect("run");
    assert!(
        ws.max > 1.0 && ws.max <= 2.0 && ws.min >= -2.0,
        "[{}, {}]",
        ws.min,
        ws.max
    );
    assert!((o.best_fitness - 0.5).abs() < 1e-6, "{}", o.best_fitness);
    // With no penalty the best leaves the box, but never counts as the goal.
    obj.goal = Some(1e-6);
    let s = swarm(|c| {
        c.iterations = 300;
        c.boundary = BoundaryMode::Penalty {
            penalty: 0.0,
            widen: 0.5,
        };
    });
    let o = run(&s, &obj, 6);
    assert!(
        o.best.iter().all(|x| (x - 1.5).abs() < 1e-3),
        "{:?}",
        o.best
    );
    assert_eq!(o.goal_iteration, None);
    assert_eq!(o.stop, StopReason::MaxIterations);
    // One coordinate out costs exactly the penalty.
    let s = swarm(|c| {
        c.iterations = 300;
        c.boundary = BoundaryMode::Penalty {
            penalty: 0.01,
            widen: 0.5,
        };
    });
    let o = run(&s, &obj, 6);
    assert!((o.best_fitness - 0.02).abs() < 1e-6, "{}", o.best_fitness);
}

/// Checks what the observer sees against the schedule.
struct Checker {
    schedule: Schedule,
    big_t: usize,
    seen: usize,
    last_best: f64,
    problems: Vec<String>,
}

impl Observer for Checker {
    fn wants_diversity(&self) -> bool {
        true
    }
    fn observe(&mut self, s: &IterationState<'_>) {
        let (w, c1, c2) = self.schedule.at(s.iteration as f64 / self.big_t as f64);
        if s.iteration != self.seen
            || (w, c1, c2) != (s.w, s.c1, s.c2)
            || s.best_fitness > self.last_best
            || s.evaluations != 40 * (s.iteration as u64 + 1)
            || !s.diversity.is_some_and(|d| (0.0..=1.0).contains(&d))
        {
            self.problems.push(format!("{}: {s:?}", self.seen));
        }
        self.seen += 1;
        self.last_best = s.best_fitness;
    }
}

#[test]
fn observers_see_every_iteration() {
    let obj = Sphere::new(5, 5.0);
    let preset = swarmik::pso::preset("pso7").expect("pso7");
    let s = swarm(|c| {
        c.iterations = 200;
        c.schedule = preset.schedule.clone();
    });
    let mut checker = Checker {
        schedule: preset.schedule.clone(),
        big_t: 200,
        seen: 0,
        last_best: f64::INFINITY,
        problems: vec![],
    };
    let mut curve = CurveRecorder::with_diversity(200);
    let o = s
        .run(&obj, 9, &mut (&mut checker, &mut curve), &mut NoPolish)
        .expect("run");
    assert!(checker.problems.is_empty(), "{:?}", &checker.problems[..1]);
    assert_eq!(checker.seen, 201);
    assert_eq!(curve.best_fitness.len(), 201);
    assert_eq!(curve.diversity.len(), 201);
    assert_eq!(curve.best_fitness.last().copied(), Some(o.best_fitness));
    assert!(curve.best_fitness.windows(2).all(|p| p[1] <= p[0]));
    assert!(
        curve.diversity[200] < curve.diversity[0],
        "the swarm contracts"
    );
    // The same run without observers.
    assert!(same(&o, &run(&s, &obj, 9)));
}

/// A polish that jumps to `target` and claims fitness `claim`.
struct Jump {
    every: Option<usize>,
    target: Vec<f64>,
    claim: f64,
    calls: usize,
}

impl<O: Objective> Polish<O> for Jump {
    fn every(&self) -> Option<usize> {
        self.every
    }
    fn polish(&mut self, _obj: &O, _ws: &mut O::Workspace, x: &mut [f64]) -> f64 {
        self.calls += 1;
        x.copy_from_slice(&self.target);
        self.claim
    }
}

#[test]
fn polish_is_accepted_only_if_better_and_in_the_box() {
    let obj = Sphere::new(3, 5.0);
    let s = swarm(|c| c.iterations = 100);
    let mut good = Jump {
        every: Some(10),
        target: vec![0.0; 3],
        claim: 0.0,
        calls: 0,
    };
    let o = s.run(&obj, 11, &mut NoObserver, &mut good).expect("run");
    assert_eq!(good.calls, 11, "10 in the loop and one at the end");
    assert_eq!(o.best_fitness, 0.0);
    assert_eq!(o.best, vec![0.0; 3]);
    assert!(o.last_improvement <= 10);

    let baseline = run(&s, &obj, 11);
    let mut worse = Jump {
        every: Some(10),
        target: vec![4.0; 3],
        claim: 48.0,
        calls: 0,
    };
    let o = s.run(&obj, 11, &mut NoObserver, &mut worse).expect("run");
    assert!(same(&o, &baseline), "a worse polish changes nothing");
    let mut outside = Jump {
        every: None,
        target: vec![6.0; 3],
        claim: -1.0,
        calls: 0,
    };
    let o = s.run(&obj, 11, &mut NoObserver, &mut outside).expect("run");
    assert_eq!(outside.calls, 1, "only at the end");
    assert!(same(&o, &baseline), "a point outside the box is rejected");
}

#[test]
fn bad_objectives_are_errors_not_panics() {
    let s = swarm(|c| c.iterations = 10);
    let mut obj = Sphere::new(2, 1.0);
    obj.lo[1] = 2.0;
    assert!(matches!(
        s.run(&obj, 0, &mut NoObserver, &mut NoPolish),
        Err(Error::InvalidObjective(_))
    ));
    let mut obj = Sphere::new(2, 1.0);
    obj.hi.pop();
    assert!(s.run(&obj, 0, &mut NoObserver, &mut NoPolish).is_err());
    let mut obj = Sphere::new(2, 1.0);
    obj.hi[0] = f64::NAN;
    assert!(s.run(&obj, 0, &mut NoObserver, &mut NoPolish).is_err());
    assert!(s
        .run(&Sphere::new(0, 1.0), 0, &mut NoObserver, &mut NoPolish)
        .is_err());
    // Finite bounds whose width overflows to infinity.
    let mut obj = Sphere::new(2, 1.0);
    obj.lo[1] = -f64::MAX;
    obj.hi[1] = f64::MAX;
    match s.run(&obj, 0, &mut NoObserver, &mut NoPolish) {
        Err(Error::InvalidObjective(m)) => assert!(m.contains("overflows"), "{m}"),
        other => panic!(
            "expected an invalid-objective error, got {:?}",
            other.map(|o| o.best)
        ),
    }
    // A fixed coordinate (lower == upper) is fine.
    let mut obj = Sphere::new(2, 1.0);
    obj.lo[0] = 0.5;
    obj.hi[0] = 0.5;
    let o = run(&s, &obj, 0);
    assert_eq!(o.best[0], 0.5);
}

/// NaN everywhere except near the origin.
struct Holes;

impl Objective for Holes {
    type Workspace = ();
    fn dim(&self) -> usize {
        2
    }
    fn lower(&self) -> &[f64] {
        &[-1.0, -1.0]
    }
    fn upper(&self) -> &[f64] {
        &[1.0, 1.0]
    }
    fn workspace(&self) {}
    fn evaluate(&self, _: &mut (), xs: &[f64], out: &mut [f64]) {
        for (x, f) in xs.chunks_exact(2).zip(out) {
            let r = x[0] * x[0] + x[1] * x[1];
            *f = if r < 0.5 { r } else { f64::NAN };
        }
    }
}

#[test]
fn nan_fitness_is_never_accepted() {
    let s = swarm(|c| {
        c.iterations = 200;
        c.mutation = Some(Default::default());
    });
    for seed in 0..5 {
        let o = run(&s, &Holes, seed);
        assert!(o.best_fitness.is_finite() && o.best_fitness < 1e-6, "{o:?}");
    }
}
