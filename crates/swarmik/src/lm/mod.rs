//! Damped least squares (Levenberg–Marquardt) refinement of a joint vector, and LM with seeded
//! random restarts.
//!
//! [`refine`] polishes one joint vector in place: it minimises the weighted residual
//! `F(q) = ½ Σ_i (s_i e_i(q))²`, where `e` stacks, per end-effector, the position difference
//! `p* − p(q)` (robot unit) and the rotation vector `ω` with `R* = exp([ω]×)·R(q)` (rad), and
//! `s_i` are the row weights (position 1, orientation λ in length per rad, per-axis tolerances
//! and position-only goals rescale or zero rows). Each iteration solves
//!
//! ```text
//! (JᵀSJ + μ·D) δ = JᵀS e          J: geometric Jacobian, S = diag(s²), D = Marquardt scaling
//! ```
//!
//! by an in-place Cholesky factorisation (for robots with more joints than residual rows, such
//! as the dual arm, through the equivalent `rows×rows` system `(J W Jᵀ + μI) y = r`,
//! `δ = W Jᵀ y`, `W = D⁻¹`), projects `q + δ` onto the joint box, and adapts `μ`
//! with Nielsen's gain-ratio rule. On such redundant robots the joint weights also grow for
//! joints driven towards a nearby limit, and steps leaving the box are shortened before the
//! projection. Joints sitting on a limit whose step points outwards are
//! removed from the system (active set) so that the other joints still move. Nothing is
//! allocated per iteration: everything lives in a [`RefineWorkspace`].
//!
//! [`solve_lm`] runs [`refine`] from `q0` (or the middle of the limits), then from uniform
//! random joint vectors drawn from a `ChaCha8Rng` seeded with `seed`, until a run converges or
//! the [`LmBudget`] is spent. See `docs/refinement.md` for the details and the reasoning.
//!
//! ```
//! use swarmik::goal::Goal;
//! use swarmik::lm::{refine, solve_lm, LmBudget, RefineConfig, RefineWorkspace};
//!
//! let robot = swarmik::model::builtin("articulated6_big")?;
//! let goal = Goal::from_fk(&robot, &[0.3, 0.2, -0.5, 0.4, 0.6, 0.1])?;
//! let cfg = RefineConfig::default().check()?;
//!
//! // Polish one joint vector in place (e.g. a swarm particle).
//! let mut ws = RefineWorkspace::new(&robot);
//! let mut q = vec![0.32, 0.18, -0.52, 0.41, 0.58, 0.12];
//! let out = refine(&robot, &goal, &mut q, &cfg, &mut ws)?;
//! assert!(out.converged && out.position_error[0] < 1e-3);
//!
//! // Or solve from scratch with seeded random restarts.
//! let report = solve_lm(&robot, &goal, None, &cfg, 42, &LmBudget::default())?;
//! assert!(report.converged);
//! # Ok::<(), swarmik::Error>(())
//! ```

mod config;
mod linalg;
mod refine;
mod restarts;

pub use config::{RefineConfig, ValidRefineConfig};
pub(crate) use refine::refine_unchecked;
pub use refine::{refine, RefineOutcome, RefineStop, RefineWorkspace};
pub(crate) use restarts::random_joints;
pub use restarts::{solve_lm, solve_lm_with, LmBudget, LmReport, LmStop};
