//! Configuration validation on both sides of every boundary.

use swarmik::pso::{
    BoundaryMode, CoefficientLaw, InertiaLaw, MutationConfig, Schedule, SwarmConfig,
};
use swarmik::Error;

fn ok(c: &SwarmConfig) {
    if let Err(e) = c.check() {
        panic!("should be valid: {e}; {c:?}");
    }
}

fn rejects(c: &SwarmConfig, field: &str) {
    match c.check() {
        Err(Error::InvalidConfig(msg)) => assert!(msg.contains(field), "`{msg}` lacks `{field}`"),
        other => panic!("{field}: expected InvalidConfig, got {other:?}"),
    }
}

fn with(f: impl FnOnce(&mut SwarmConfig)) -> SwarmConfig {
    let mut c = SwarmConfig::default();
    f(&mut c);
    c
}

#[test]
fn defaults_are_valid_and_as_specified() {
    let c = SwarmConfig::default();
    ok(&c);
    assert_eq!(c.swarm_size, 40);
    assert_eq!(c.iterations, 3000);
    assert_eq!(c.velocity_clamp, 0.2);
    assert_eq!(c.boundary, BoundaryMode::Clamp);
    assert_eq!(c.schedule, Schedule::spso());
    assert!(c.mutation.is_none());
    let m = MutationConfig::default();
    assert_eq!(m.stall_iterations, 50);
    assert_eq!(m.min_relative_improvement, 1e-6);
    assert_eq!(m.min_diversity, 1e-3);
    assert_eq!(m.resample_fraction, 0.5);
    assert_eq!(
        BoundaryMode::penalty(),
        BoundaryMode::Penalty {
            penalty: 2.0,
            widen: 0.5
        }
    );
}

#[test]
fn swarm_size_and_iterations() {
    rejects(&with(|c| c.swarm_size = 1), "swarm_size");
    rejects(&with(|c| c.swarm_size = 0), "swarm_size");
    ok(&with(|c| c.swarm_size = 2));
    rejects(&with(|c| c.iterations = 0), "iterations");
    ok(&with(|c| c.iterations = 1));
}

#[test]
fn velocity_clamp() {
    for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        rejects(&with(|c| c.velocity_clamp = bad), "velocity_clamp");
    }
    ok(&with(|c| c.velocity_clamp = 1e-9));
}

#[test]
fn penalty_mode() {
    let pen = |penalty, widen| with(|c| c.boundary = BoundaryMode::Penalty { penalty, widen });
    rejects(&pen(-1e-9, 0.5), "boundary.penalty");
    rejects(&pen(f64::NAN, 0.5), "boundary.penalty");
    ok(&pen(0.0, 0.5));
    rejects(&pen(2.0, -1e-9), "boundary.widen");
    ok(&pen(2.0, 0.0));
}

#[test]
fn budgets() {
    rejects(&with(|c| c.max_evaluations = Some(39)), "max_evaluations");
    ok(&with(|c| c.max_evaluations = Some(40)));
    rejects(&with(|c| c.max_time_ms = Some(0.0)), "max_time_ms");
    ok(&with(|c| c.max_time_ms = Some(1.0)));
    rejects(&with(|c| c.max_time_ms = Some(f64::NAN)), "max_time_ms");
    rejects(&with(|c| c.max_time_ms = Some(-1.0)), "max_time_ms");
    ok(&with(|c| c.max_time_ms = Some(0.05)));
    ok(&with(|c| c.max_time_ms = Some(1e300)));
    rejects(
        &with(|c| c.target_fitness = Some(f64::NAN)),
        "target_fitness",
    );
    rejects(
        &with(|c| c.target_fitness = Some(f64::NEG_INFINITY)),
        "target_fitness",
    );
    ok(&with(|c| c.target_fitness = Some(-1.0)));
}

#[test]
fn schedule_constants() {
    rejects(
        &with(|c| c.schedule = Schedule::constant(-1e-9, 1.0, 1.0)),
        "schedule.inertia.w",
    );
    ok(&with(|c| c.schedule = Schedule::constant(0.0, 0.0, 0.0)));
    rejects(
        &with(|c| c.schedule = Schedule::constant(1.0, f64::NAN, 1.0)),
        "schedule.coefficients.c1",
    );
    let nldiw = |n| {
        with(|c| {
            c.schedule.inertia = InertiaLaw::Nldiw {
                w_start: 0.9,
                w_end: 0.4,
                n,
            }
        })
    };
    rejects(&nldiw(0.0), "schedule.inertia.n");
    ok(&nldiw(1e-3));
    let eq17 = |m| {
        with(|c| {
            c.schedule.coefficients = CoefficientLaw::Eqs16And17 {
                c1: 2.24,
                c2_start: 1.8,
                c2_end: 3.9,
                m,
            }
        })
    };
    rejects(&eq17(-1.0), "schedule.coefficients.m");
    ok(&eq17(2.0));
    let knots = |k: Vec<[f64; 2]>| {
        with(|c| {
            c.schedule.inertia = InertiaLaw::Piecewise {
                w_start: 0.9,
                w_end: 0.4,
                knots: k,
            }
        })
    };
    rejects(&knots(vec![]), "schedule.inertia.knots");
    rejects(&knots(vec![[0.0, 1.0], [0.6, 0.5], [0.5, 0.0]]), "knots[2]");
    rejects(&knots(vec![[0.0, 1.0], [1.1, 0.0]]), "knots[1]");
    ok(&knots(vec![[0.0, 1.0], [1.0, 0.0]]));
}

#[test]
fn mutation_constants() {
    let m = |f: fn(&mut MutationConfig)| {
        let mut mc = MutationConfig::default();
        f(&mut mc);
        with(move |c| c.mutation = Some(mc))
    };
    rejects(&m(|m| m.stall_iterations = 0), "mutation.stall_iterations");
    ok(&m(|m| m.stall_iterations = 1));
    rejects(
        &m(|m| m.resample_fraction = 1.01),
        "mutation.resample_fraction",
    );
    rejects(
        &m(|m| m.resample_fraction = -0.01),
        "mutation.resample_fraction",
    );
    ok(&m(|m| m.resample_fraction = 1.0));
    ok(&m(|m| m.resample_fraction = 0.0));
    rejects(&m(|m| m.min_diversity = -1e-9), "mutation.min_diversity");
    rejects(
        &m(|m| m.min_relative_improvement = f64::NAN),
        "mutation.min_relative_improvement",
    );
    rejects(&m(|m| m.sigma_scale = -0.1), "mutation.sigma_scale");
    rejects(
        &m(|m| m.sigma_floor = f64::INFINITY),
        "mutation.sigma_floor",
    );
    ok(&m(|m| m.sigma_floor = 0.0));
    assert_eq!(MutationConfig::default().resample_count(40), 20);
    let all = MutationConfig {
        resample_fraction: 1.0,
        ..Default::default()
    };
    assert_eq!(
        all.resample_count(40),
        39,
        "the best particle is never re-sampled"
    );
}

#[test]
fn serde_rejects_unknown_fields_and_fills_defaults() {
    let c: SwarmConfig = toml::from_str("swarm_size = 10\n[boundary]\nmode = \"penalty\"\n")
        .expect("partial config");
    assert_eq!(c.swarm_size, 10);
    assert_eq!(c.iterations, 3000);
    assert_eq!(c.boundary, BoundaryMode::penalty());
    assert!(toml::from_str::<SwarmConfig>("swarm_sise = 10\n").is_err());
    assert!(toml::from_str::<SwarmConfig>("[mutation]\nk = 3\n").is_err());
    let json = serde_json::to_string(&SwarmConfig::default()).expect("json");
    let back: SwarmConfig = serde_json::from_str(&json).expect("json back");
    assert_eq!(back, SwarmConfig::default());
    let p = SwarmConfig::default()
        .with_preset("mu-mldiw")
        .expect("preset");
    assert!(p.mutation.is_some());
    assert!(SwarmConfig::default().with_preset("nope").is_err());
}
