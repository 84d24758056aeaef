//! Property tests: invariants of the schedules and of the swarm on random boxes.

use proptest::prelude::*;
use swarmik::pso::{
    preset, preset_names, BoundaryMode, NoObserver, NoPolish, Objective, Swarm, SwarmConfig,
};

/// A shifted sphere on a random box; the workspace records whether any evaluated point left it.
#[derive(Debug)]
struct Boxed {
    lo: Vec<f64>,
    hi: Vec<f64>,
    centre: Vec<f64>,
}

impl Objective for Boxed {
    type Workspace = bool;
    fn dim(&self) -> usize {
        self.lo.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lo
    }
    fn upper(&self) -> &[f64] {
        &self.hi
    }
    fn workspace(&self) -> bool {
        false
    }
    fn evaluate(&self, left: &mut bool, xs: &[f64], out: &mut [f64]) {
        for (x, f) in xs.chunks_exact(self.dim()).zip(out) {
            *f = 0.0;
            for (j, &xj) in x.iter().enumerate() {
                *f += (xj - self.centre[j]).powi(2);
                *left |= xj < self.lo[j] || xj > self.hi[j];
            }
        }
    }
}

fn boxed() -> impl Strategy<Value = Boxed> {
    prop::collection::vec((-100.0f64..100.0, 0.0f64..50.0, -2.0f64..3.0), 1..5).prop_map(|v| {
        Boxed {
            lo: v.iter().map(|t| t.0).collect(),
            hi: v.iter().map(|t| t.0 + t.1).collect(),
            // Centre anywhere from inside to well outside the box.
            centre: v.iter().map(|t| t.0 + t.2 * t.1).collect(),
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn clamp_reflect_resample_never_leave_the_box(
        obj in boxed(),
        seed in any::<u64>(),
        mode in 0usize..3,
    ) {
        let boundary = [BoundaryMode::Clamp, BoundaryMode::Reflect, BoundaryMode::Resample][mode].clone();
        let config = SwarmConfig { swarm_size: 8, iterations: 60, boundary, ..Default::default() };
        let swarm = Swarm::new(config.check().expect("valid"));
        let mut left = obj.workspace();
        let o = swarm
            .run_with_workspace(&obj, &mut left, seed, &mut NoObserver, &mut NoPolish)
            .expect("valid box");
        prop_assert!(!left);
        prop_assert!(o.best.iter().zip(obj.lower().iter().zip(obj.upper()))
            .all(|(x, (l, h))| l <= x && x <= h));
        prop_assert!(o.last_improvement <= o.iterations);
        prop_assert_eq!(o.iterations, 60);
    }

    #[test]
    fn decreasing_inertia_stays_between_its_ends(tau in 0.0f64..=1.0, k in 0usize..100) {
        let names = preset_names();
        let name = &names[k % names.len()];
        let s = preset(name).expect("listed").schedule;
        let (w, c1, c2) = s.at(tau);
        let (w0, w1) = (s.at(0.0).0, s.at(1.0).0);
        prop_assert!(w <= w0.max(w1) + 1e-12 && w >= w0.min(w1) - 1e-12, "{name}: {w}");
        // Monotone non-increasing in τ.
        prop_assert!(s.at((tau + 0.01).min(1.0)).0 <= w + 1e-12, "{name}");
        prop_assert!(c1 >= 0.0 && c2 >= 0.0 && c1.is_finite() && c2.is_finite());
    }
}
