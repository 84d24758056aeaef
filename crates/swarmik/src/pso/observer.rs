//! Observers of the swarm loop (argmin-style): the driver calls them once per iteration.

/// What an observer sees after each iteration (iteration 0 is the initial swarm).
#[derive(Clone, Copy, Debug)]
pub struct IterationState<'a> {
    /// Completed iterations (0 = after initialisation).
    pub iteration: usize,
    /// Best fitness so far.
    pub best_fitness: f64,
    /// The best point so far.
    pub best: &'a [f64],
    /// Mean distance of the particles to their centroid divided by the box diagonal; computed
    /// only when the observer [wants it](Observer::wants_diversity) or mutation needs it.
    pub diversity: Option<f64>,
    /// Inertia weight used in this iteration.
    pub w: f64,
    /// Cognitive coefficient used in this iteration.
    pub c1: f64,
    /// Social coefficient used in this iteration.
    pub c2: f64,
    /// Fitness evaluations so far.
    pub evaluations: u64,
    /// Whether the mutation step ran in this iteration.
    pub mutated: bool,
}

/// Watches the run; it must not allocate per call if the run is to stay allocation-free.
pub trait Observer {
    /// Whether [`IterationState::diversity`] should be computed for this observer.
    fn wants_diversity(&self) -> bool {
        false
    }
    /// Called once after initialisation and once after every iteration.
    fn observe(&mut self, state: &IterationState<'_>);
}

/// The observer that does nothing (zero cost: the call inlines away).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    #[inline(always)]
    fn observe(&mut self, _state: &IterationState<'_>) {}
}

impl<T: Observer + ?Sized> Observer for &mut T {
    #[inline]
    fn wants_diversity(&self) -> bool {
        (**self).wants_diversity()
    }
    #[inline]
    fn observe(&mut self, state: &IterationState<'_>) {
        (**self).observe(state)
    }
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    #[inline]
    fn wants_diversity(&self) -> bool {
        self.0.wants_diversity() || self.1.wants_diversity()
    }
    #[inline]
    fn observe(&mut self, state: &IterationState<'_>) {
        self.0.observe(state);
        self.1.observe(state);
    }
}

/// Records the best fitness after every iteration (index = iteration), for convergence plots;
/// optionally the diversity too.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CurveRecorder {
    /// Best fitness after iteration `i` at index `i`.
    pub best_fitness: Vec<f64>,
    /// Diversity after iteration `i` (empty unless built with [`CurveRecorder::with_diversity`]).
    pub diversity: Vec<f64>,
    record_diversity: bool,
}

impl CurveRecorder {
    /// An empty recorder of the best fitness.
    pub fn new() -> Self {
        Self::default()
    }

    /// A recorder with room for `iterations + 1` points (no reallocation during the run).
    pub fn with_capacity(iterations: usize) -> Self {
        Self {
            best_fitness: Vec::with_capacity(iterations + 1),
            ..Self::default()
        }
    }

    /// A recorder of both the best fitness and the diversity.
    pub fn with_diversity(iterations: usize) -> Self {
        Self {
            best_fitness: Vec::with_capacity(iterations + 1),
            diversity: Vec::with_capacity(iterations + 1),
            record_diversity: true,
        }
    }
}

impl Observer for CurveRecorder {
    fn wants_diversity(&self) -> bool {
        self.record_diversity
    }
    fn observe(&mut self, state: &IterationState<'_>) {
        self.best_fitness.push(state.best_fitness);
        if self.record_diversity {
            self.diversity.push(state.diversity.unwrap_or(f64::NAN));
        }
    }
}
