//! What a swarm minimises: a box-bounded objective evaluated in batches.

/// A box-bounded objective to minimise, evaluated many points per call.
///
/// The objective itself is immutable and shared between threads; everything a thread mutates
/// while evaluating lives in its [`Objective::Workspace`].
pub trait Objective: Sync {
    /// Scratch space one evaluating thread needs (e.g. a batch-FK buffer).
    type Workspace: Send;

    /// Number of variables.
    fn dim(&self) -> usize;
    /// Lower bounds of the feasible box (`dim` values).
    fn lower(&self) -> &[f64];
    /// Upper bounds of the feasible box (`dim` values).
    fn upper(&self) -> &[f64];
    /// A fresh workspace.
    fn workspace(&self) -> Self::Workspace;
    /// Evaluates `xs.len() / dim` points stored one after another (point-major) into `out`.
    fn evaluate(&self, ws: &mut Self::Workspace, xs: &[f64], out: &mut [f64]);
    /// Whether `x` (fitness `f`) meets the objective's own goal (e.g. pose tolerances).
    /// Called only when the global best improves. The default never stops early.
    fn goal_reached(&self, _ws: &mut Self::Workspace, _x: &[f64], _f: f64) -> bool {
        false
    }
}

/// An [`Objective`] from a plain function of one point over a box: the quickest way to run a
/// swarm on anything that is not a robot.
///
/// ```
/// use swarmik::pso::{FnObjective, NoObserver, NoPolish, Swarm, SwarmConfig};
///
/// // The sphere function on [-5, 5]³.
/// let obj = FnObjective::new(vec![-5.0; 3], vec![5.0; 3], |x: &[f64]| {
///     x.iter().map(|v| v * v).sum()
/// });
/// let config = SwarmConfig { iterations: 500, ..Default::default() }.with_preset("spso")?;
/// let outcome = Swarm::new(config.check()?).run(&obj, 42, &mut NoObserver, &mut NoPolish)?;
/// assert!(outcome.best_fitness < 1e-10);
/// # Ok::<(), swarmik::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct FnObjective<F> {
    lower: Vec<f64>,
    upper: Vec<f64>,
    f: F,
}

impl<F: Fn(&[f64]) -> f64 + Sync> FnObjective<F> {
    /// `f` over the box `[lower, upper]` (one bound per variable; the swarm checks them when a
    /// run starts).
    pub fn new(lower: Vec<f64>, upper: Vec<f64>, f: F) -> Self {
        FnObjective { lower, upper, f }
    }
}

impl<F: Fn(&[f64]) -> f64 + Sync> Objective for FnObjective<F> {
    type Workspace = ();

    fn dim(&self) -> usize {
        self.lower.len()
    }

    fn lower(&self) -> &[f64] {
        &self.lower
    }

    fn upper(&self) -> &[f64] {
        &self.upper
    }

    fn workspace(&self) {}

    fn evaluate(&self, _: &mut (), xs: &[f64], out: &mut [f64]) {
        let d = self.dim().max(1);
        for (x, o) in xs.chunks_exact(d).zip(out) {
            *o = (self.f)(x);
        }
    }
}
