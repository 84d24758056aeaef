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
