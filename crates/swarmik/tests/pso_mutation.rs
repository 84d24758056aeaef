//! MuPSO (docs/swarm.md, MuPSO): stagnation detection, and rescue of a swarm that plain PSO lets stagnate.

use swarmik::pso::{
    FnObjective, IterationState, MutationConfig, NoObserver, NoPolish, Objective, Observer,
    Schedule, StagnationDetector, Swarm, SwarmConfig, SwarmOutcome,
};

/// Rastrigin on `[-5.12, 5.12]^d`: many regularly spaced local minima around the global one
/// at the origin.
fn rastrigin(d: usize) -> FnObjective<impl Fn(&[f64]) -> f64 + Sync> {
    let tau = std::f64::consts::TAU;
    FnObjective::new(vec![-5.12; d], vec![5.12; d], move |x: &[f64]| {
        x.iter()
            .map(|v| v * v - 10.0 * (tau * v).cos() + 10.0)
            .sum()
    })
}

fn run(config: &SwarmConfig, obj: &impl Objective, seed: u64) -> SwarmOutcome {
    Swarm::new(config.check().expect("valid"))
        .run(obj, seed, &mut NoObserver, &mut NoPolish)
        .expect("run")
}

/// A swarm that collapses early: small inertia and small coefficients.
fn stagnating(mutation: Option<MutationConfig>) -> SwarmConfig {
    SwarmConfig {
        swarm_size: 20,
        iterations: 1500,
        schedule: Schedule::constant(0.4, 0.8, 0.8),
        mutation,
        ..Default::default()
    }
}

#[test]
fn mupso_rescues_a_stagnating_swarm() {
    let obj = rastrigin(6);
    let seeds = 0..12u64;
    let mut wins = 0;
    let (mut plain_sum, mut mu_sum) = (0.0, 0.0);
    let mut mutations = 0;
    for seed in seeds.clone() {
        let plain = run(&stagnating(None), &obj, seed);
        let mu = run(&stagnating(Some(MutationConfig::default())), &obj, seed);
        assert_eq!(plain.mutations, 0);
        mutations += mu.mutations;
        plain_sum += plain.best_fitness;
        mu_sum += mu.best_fitness;
        if mu.best_fitness < plain.best_fitness {
            wins += 1;
        }
    }
    let n = seeds.count();
    assert!(mutations > n, "mutation fired only {mutations} times");
    assert!(wins * 4 >= n * 3, "MuPSO better in only {wins}/{n} runs");
    assert!(
        mu_sum < 0.75 * plain_sum,
        "mean {} (MuPSO) vs {} (plain)",
        mu_sum / n as f64,
        plain_sum / n as f64
    );
}

/// Watches the best fitness: it must never get worse, even across mutations.
#[derive(Default)]
struct Monotone {
    last: f64,
    worse: usize,
    mutated: usize,
    started: bool,
}

impl Observer for Monotone {
    fn observe(&mut self, s: &IterationState<'_>) {
        if self.started && s.best_fitness > self.last {
            self.worse += 1;
        }
        self.started = true;
        self.last = s.best_fitness;
        self.mutated += usize::from(s.mutated);
    }
}

#[test]
fn best_so_far_is_never_lost() {
    let obj = rastrigin(4);
    // Aggressive mutation: every 3 stalled iterations, re-sample everything but the best.
    let m = MutationConfig {
        stall_iterations: 3,
        resample_fraction: 1.0,
        ..Default::default()
    };
    let config = SwarmConfig {
        iterations: 400,
        mutation: Some(m),
        ..Default::default()
    };
    let swarm = Swarm::new(config.check().expect("valid"));
    for seed in 0..5 {
        let mut watch = Monotone::default();
        let o = swarm
            .run(&obj, seed, &mut watch, &mut NoPolish)
            .expect("run");
        assert_eq!(watch.worse, 0, "seed {seed}: best fitness got worse");
        assert!(watch.mutated > 10 && watch.mutated == o.mutations);
        assert_eq!(watch.last, o.best_fitness);
        // Mutation trials are counted: one per event on top of 40 per iteration.
        assert_eq!(
            o.evaluations,
            40 * (o.iterations as u64 + 1) + o.mutations as u64
        );
    }
}

#[test]
fn stagnation_detector_counts_insignificant_improvements() {
    let cfg = MutationConfig {
        stall_iterations: 3,
        ..Default::default()
    };
    let mut d = StagnationDetector::new();
    assert!(d.record(10.0, 1e-6), "the first value is an improvement");
    assert!(
        !d.record(10.0 - 1e-6, 1e-6),
        "relative 1e-7 is not significant"
    );
    assert!(!d.record(10.0 - 2e-6, 1e-6));
    assert!(!d.stagnated(&cfg, None));
    assert!(!d.record(10.0 - 3e-6, 1e-6));
    assert_eq!(d.stalled(), 3);
    assert!(d.stagnated(&cfg, None));
    assert!(d.record(9.0, 1e-6), "relative 0.1 is significant");
    assert!(!d.stagnated(&cfg, None));
    assert!(d.stagnated(&cfg, Some(9e-4)), "diversity below 1e-3");
    assert!(!d.stagnated(&cfg, Some(1e-3)));
    d.reset(1.0);
    assert_eq!(d.stalled(), 0);
    assert!(!d.record(1.0, 1e-6));
}

#[test]
fn sigma_decays_from_0_11_to_0_01() {
    let m = MutationConfig::default();
    assert!((m.sigma_factor(0.0) - 0.11).abs() < 1e-15);
    assert!((m.sigma_factor(0.5) - 0.06).abs() < 1e-15);
    assert!((m.sigma_factor(1.0) - 0.01).abs() < 1e-15);
}
