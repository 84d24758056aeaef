//! The polish hook of the memetic hybrid: a local search applied to the global best.

use super::objective::Objective;

/// A local improvement step applied to the global best every [`Polish::every`] iterations and,
/// if [`Polish::at_end`], once after the loop (unless the goal was already reached).
///
/// The swarm passes a copy of gbest in `x`; the polished point is accepted into gbest (and the
/// owning particle's personal best) only if its fitness is lower and every coordinate is finite
/// and inside the search box. In [`super::BoundaryMode::Penalty`] the swarm adds the penalty
/// for coordinates outside the objective's box itself. Evaluations the polish spends are not
/// counted in [`super::SwarmOutcome::evaluations`].
pub trait Polish<O: Objective> {
    /// Polish every this many iterations; `None` never during the loop.
    fn every(&self) -> Option<usize>;
    /// Whether to polish once after the loop too (default: yes).
    fn at_end(&self) -> bool {
        true
    }
    /// Improves `x` in place and returns its new (objective) fitness.
    fn polish(&mut self, obj: &O, ws: &mut O::Workspace, x: &mut [f64]) -> f64;
}

/// No polishing at all.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoPolish;

impl<O: Objective> Polish<O> for NoPolish {
    #[inline(always)]
    fn every(&self) -> Option<usize> {
        None
    }
    #[inline(always)]
    fn at_end(&self) -> bool {
        false
    }
    #[inline(always)]
    fn polish(&mut self, _obj: &O, _ws: &mut O::Workspace, _x: &mut [f64]) -> f64 {
        f64::INFINITY
    }
}

impl<O: Objective, P: Polish<O> + ?Sized> Polish<O> for &mut P {
    fn every(&self) -> Option<usize> {
        (**self).every()
    }
    fn at_end(&self) -> bool {
        (**self).at_end()
    }
    fn polish(&mut self, obj: &O, ws: &mut O::Workspace, x: &mut [f64]) -> f64 {
        (**self).polish(obj, ws, x)
    }
}
