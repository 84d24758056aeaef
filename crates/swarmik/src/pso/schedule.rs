//! Parameter schedules `(w, c1, c2)` as functions of the normalised time `τ = t/T` (docs/swarm.md, schedules),
//! and the named presets of the paper (`spso`, `pso1`…`pso13`, `mupso`, …).
//!
//! Formulas, sources (LIT / PAPER / OURS) and the preset table are in `docs/swarm.md`.

use serde::{Deserialize, Serialize};

use super::check::{nonneg, positive};
use crate::error::{Error, Result};

/// Start of the inertia range the paper uses for every adaptive variant of Table 15 (PAPER).
pub const PAPER_W_START: f64 = 2.1;
/// End of the paper's inertia range (PAPER).
pub const PAPER_W_END: f64 = 0.6;
/// Start of the literature inertia range (LIT, Shi & Eberhart).
pub const LIT_W_START: f64 = 0.9;
/// End of the literature inertia range (LIT).
pub const LIT_W_END: f64 = 0.4;
/// The acceleration coefficient PSO1–PSO7 keep constant (PAPER).
pub const PAPER_C: f64 = 2.05;
/// Clerc–Kennedy `φ = c1 + c2` of SPSO (LIT).
pub const SPSO_PHI: f64 = 4.1;

/// Clerc–Kennedy constriction factor `χ = 2 / |2 − φ − √(φ² − 4φ)|` (LIT); `φ > 4`.
///
/// Returns `None` when `φ ≤ 4` or is not finite (the formula has no real value there).
pub fn constriction_factor(phi: f64) -> Option<f64> {
    if !phi.is_finite() || phi <= 4.0 {
        return None;
    }
    Some(2.0 / (2.0 - phi - (phi * phi - 4.0 * phi).sqrt()).abs())
}

/// The five multi-stage linearly decreasing inertia laws (OURS reconstruction of Xin, Chen &
/// Hai 2009; docs/swarm.md (schedules)). Each is a list of knots `(τ, s)` with `w = w_end + s·(w_start − w_end)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MldiwVariant {
    /// Knots (0,1) (0.25,0.4) (1,0).
    Mldiw1,
    /// Knots (0,1) (0.75,0.6) (1,0).
    Mldiw2,
    /// Knots (0,1) (0.2,1) (0.8,0) (1,0).
    Mldiw3,
    /// Knots (0,1) (1/3,0.8) (2/3,0.2) (1,0).
    Mldiw4,
    /// Knots (0,1) (1/3,0.4) (2/3,0.1) (1,0).
    Mldiw5,
}

impl MldiwVariant {
    /// The variant numbered `n` (exactly 1, 2, 3, 4 or 5; anything else is `None`).
    pub fn from_number(n: f64) -> Option<MldiwVariant> {
        [
            MldiwVariant::Mldiw1,
            MldiwVariant::Mldiw2,
            MldiwVariant::Mldiw3,
            MldiwVariant::Mldiw4,
            MldiwVariant::Mldiw5,
        ]
        .into_iter()
        .zip(1..)
        .find(|&(_, k)| f64::from(k) == n)
        .map(|(v, _)| v)
    }

    /// The knots `(τ, s)` of this variant, `τ` increasing from 0 to 1.
    pub fn knots(self) -> &'static [[f64; 2]] {
        const M1: [[f64; 2]; 3] = [[0.0, 1.0], [0.25, 0.4], [1.0, 0.0]];
        const M2: [[f64; 2]; 3] = [[0.0, 1.0], [0.75, 0.6], [1.0, 0.0]];
        const M3: [[f64; 2]; 4] = [[0.0, 1.0], [0.2, 1.0], [0.8, 0.0], [1.0, 0.0]];
        const M4: [[f64; 2]; 4] = [[0.0, 1.0], [1.0 / 3.0, 0.8], [2.0 / 3.0, 0.2], [1.0, 0.0]];
        const M5: [[f64; 2]; 4] = [[0.0, 1.0], [1.0 / 3.0, 0.4], [2.0 / 3.0, 0.1], [1.0, 0.0]];
        match self {
            Self::Mldiw1 => &M1,
            Self::Mldiw2 => &M2,
            Self::Mldiw3 => &M3,
            Self::Mldiw4 => &M4,
            Self::Mldiw5 => &M5,
        }
    }
}

/// Piecewise-linear interpolation of `s(τ)` through `knots` (sorted by `τ`); constant outside.
fn piecewise(knots: &[[f64; 2]], tau: f64) -> f64 {
    let Some(first) = knots.first() else {
        return 0.0;
    };
    if tau <= first[0] {
        return first[1];
    }
    for pair in knots.windows(2) {
        let ([t0, s0], [t1, s1]) = (pair[0], pair[1]);
        if tau <= t1 {
            if t1 <= t0 {
                return s1;
            }
            return s0 + (s1 - s0) * (tau - t0) / (t1 - t0);
        }
    }
    knots.last().map_or(0.0, |k| k[1])
}

fn default_n_w() -> f64 {
    3.0
}

fn default_m() -> f64 {
    2.0
}

/// How the inertia weight `w` varies with `τ = t/T` (docs/swarm.md, schedules).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum InertiaLaw {
    /// `w` constant (LIT; SPSO's `w = χ`).
    Constant {
        /// The inertia weight.
        w: f64,
    },
    /// LDIW `w = w_end + (w_start − w_end)(1 − τ)` (LIT, Shi & Eberhart).
    Ldiw {
        /// `w` at `τ = 0`.
        w_start: f64,
        /// `w` at `τ = 1`.
        w_end: f64,
    },
    /// NLDIW(n) `w = w_end + (w_start − w_end)(1 − τ)^n` (LIT, Chatterjee & Siarry 2006).
    Nldiw {
        /// `w` at `τ = 0`.
        w_start: f64,
        /// `w` at `τ = 1`.
        w_end: f64,
        /// Exponent (paper: 1.2 and 3).
        n: f64,
    },
    /// The paper's Eq. 15 (OURS reconstruction): `w = w_end + (w_start − w_end)(1 − τ)^n_w`.
    Eq15 {
        /// `w` at `τ = 0`.
        w_start: f64,
        /// `w` at `τ = 1`.
        w_end: f64,
        /// Exponent, default 3.
        #[serde(default = "default_n_w")]
        n_w: f64,
    },
    /// MLDIW1–5 (OURS knots, docs/swarm.md (schedules)): `w = w_end + s(τ)·(w_start − w_end)`.
    Mldiw {
        /// Which of the five knot sets.
        variant: MldiwVariant,
        /// `w` at `τ = 0`.
        w_start: f64,
        /// `w` at `τ = 1`.
        w_end: f64,
    },
    /// A user-defined piecewise-linear law through knots `[τ, s]`,
    /// `w = w_end + s(τ)·(w_start − w_end)`.
    Piecewise {
        /// `w` where `s = 1`.
        w_start: f64,
        /// `w` where `s = 0`.
        w_end: f64,
        /// Knots `[τ, s]`, `τ` non-decreasing in `[0, 1]`.
        knots: Vec<[f64; 2]>,
    },
}

impl InertiaLaw {
    /// `w(τ)`; `τ` is clamped to `[0, 1]`.
    #[inline]
    pub fn at(&self, tau: f64) -> f64 {
        let tau = tau.clamp(0.0, 1.0);
        match *self {
            Self::Constant { w } => w,
            Self::Ldiw { w_start, w_end } => w_end + (w_start - w_end) * (1.0 - tau),
            Self::Nldiw { w_start, w_end, n } => w_end + (w_start - w_end) * (1.0 - tau).powf(n),
            Self::Eq15 {
                w_start,
                w_end,
                n_w,
            } => w_end + (w_start - w_end) * (1.0 - tau).powf(n_w),
            Self::Mldiw {
                variant,
                w_start,
                w_end,
            } => w_end + piecewise(variant.knots(), tau) * (w_start - w_end),
            Self::Piecewise {
                w_start,
                w_end,
                ref knots,
            } => w_end + piecewise(knots, tau) * (w_start - w_end),
        }
    }

    /// The same law moved to the range `w_start → w_end` (a constant law is left alone).
    pub fn with_range(mut self, start: f64, end: f64) -> Self {
        match &mut self {
            Self::Constant { .. } => {}
            Self::Ldiw { w_start, w_end }
            | Self::Nldiw { w_start, w_end, .. }
            | Self::Eq15 { w_start, w_end, .. }
            | Self::Mldiw { w_start, w_end, .. }
            | Self::Piecewise { w_start, w_end, .. } => {
                *w_start = start;
                *w_end = end;
            }
        }
        self
    }

    fn check(&self) -> Result<()> {
        let p = "schedule.inertia";
        match self {
            Self::Constant { w } => nonneg(&format!("{p}.w"), *w),
            Self::Ldiw { w_start, w_end } => {
                nonneg(&format!("{p}.w_start"), *w_start)?;
                nonneg(&format!("{p}.w_end"), *w_end)
            }
            Self::Nldiw { w_start, w_end, n } => {
                nonneg(&format!("{p}.w_start"), *w_start)?;
                nonneg(&format!("{p}.w_end"), *w_end)?;
                positive(&format!("{p}.n"), *n)
            }
            Self::Eq15 {
                w_start,
                w_end,
                n_w,
            } => {
                nonneg(&format!("{p}.w_start"), *w_start)?;
                nonneg(&format!("{p}.w_end"), *w_end)?;
                positive(&format!("{p}.n_w"), *n_w)
            }
            Self::Mldiw { w_start, w_end, .. } => {
                nonneg(&format!("{p}.w_start"), *w_start)?;
                nonneg(&format!("{p}.w_end"), *w_end)
            }
            Self::Piecewise {
                w_start,
                w_end,
                knots,
            } => {
                nonneg(&format!("{p}.w_start"), *w_start)?;
                nonneg(&format!("{p}.w_end"), *w_end)?;
                if knots.is_empty() {
                    return Err(Error::InvalidConfig(format!(
                        "{p}.knots must have at least one knot"
                    )));
                }
                let mut prev = 0.0;
                for (i, &[t, s]) in knots.iter().enumerate() {
                    if !(0.0..=1.0).contains(&t) || t < prev {
                        return Err(Error::InvalidConfig(format!(
                            "{p}.knots[{i}]: τ = {t} must lie in [0, 1] and not decrease"
                        )));
                    }
                    nonneg(&format!("{p}.knots[{i}].s"), s)?;
                    prev = t;
                }
                Ok(())
            }
        }
    }
}

/// How the acceleration coefficients `c1` (cognitive) and `c2` (social) vary with `τ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum CoefficientLaw {
    /// `c1`, `c2` constant.
    Constant {
        /// Cognitive coefficient.
        c1: f64,
        /// Social coefficient.
        c2: f64,
    },
    /// The paper's Eqs. 16–17 (OURS form, PAPER endpoints): `c1` constant (2.24),
    /// `c2 = c2_start + (c2_end − c2_start)·τ^m` (1.8 → 3.9, `m = 2`).
    #[serde(rename = "eqs16_17")]
    Eqs16And17 {
        /// Constant cognitive coefficient (2.24).
        c1: f64,
        /// `c2` at `τ = 0` (1.8).
        c2_start: f64,
        /// `c2` at `τ = 1` (3.9).
        c2_end: f64,
        /// Exponent, default 2.
        #[serde(default = "default_m")]
        m: f64,
    },
    /// TVAC (LIT, Ratnaweera 2004): `c1` and `c2` linear in `τ` (2.5 → 0.5 and 0.5 → 2.5).
    Tvac {
        /// `c1` at `τ = 0`.
        c1_start: f64,
        /// `c1` at `τ = 1`.
        c1_end: f64,
        /// `c2` at `τ = 0`.
        c2_start: f64,
        /// `c2` at `τ = 1`.
        c2_end: f64,
    },
}

impl CoefficientLaw {
    /// The paper's Eqs. 16–17 with their default constants.
    pub fn eqs16_17() -> Self {
        Self::Eqs16And17 {
            c1: 2.24,
            c2_start: 1.8,
            c2_end: 3.9,
            m: 2.0,
        }
    }

    /// TVAC with the literature constants.
    pub fn tvac() -> Self {
        Self::Tvac {
            c1_start: 2.5,
            c1_end: 0.5,
            c2_start: 0.5,
            c2_end: 2.5,
        }
    }

    /// `(c1, c2)` at `τ`, clamped to `[0, 1]`.
    #[inline]
    pub fn at(&self, tau: f64) -> (f64, f64) {
        let tau = tau.clamp(0.0, 1.0);
        match *self {
            Self::Constant { c1, c2 } => (c1, c2),
            Self::Eqs16And17 {
                c1,
                c2_start,
                c2_end,
                m,
            } => (c1, c2_start + (c2_end - c2_start) * tau.powf(m)),
            Self::Tvac {
                c1_start,
                c1_end,
                c2_start,
                c2_end,
            } => (
                c1_start + (c1_end - c1_start) * tau,
                c2_start + (c2_end - c2_start) * tau,
            ),
        }
    }

    fn check(&self) -> Result<()> {
        let p = "schedule.coefficients";
        match self {
            Self::Constant { c1, c2 } => {
                nonneg(&format!("{p}.c1"), *c1)?;
                nonneg(&format!("{p}.c2"), *c2)
            }
            Self::Eqs16And17 {
                c1,
                c2_start,
                c2_end,
                m,
            } => {
                nonneg(&format!("{p}.c1"), *c1)?;
                nonneg(&format!("{p}.c2_start"), *c2_start)?;
                nonneg(&format!("{p}.c2_end"), *c2_end)?;
                positive(&format!("{p}.m"), *m)
            }
            Self::Tvac {
                c1_start,
                c1_end,
                c2_start,
                c2_end,
            } => {
                nonneg(&format!("{p}.c1_start"), *c1_start)?;
                nonneg(&format!("{p}.c1_end"), *c1_end)?;
                nonneg(&format!("{p}.c2_start"), *c2_start)?;
                nonneg(&format!("{p}.c2_end"), *c2_end)
            }
        }
    }
}

/// A full parameter schedule: an inertia law and a coefficient law.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// `w(τ)`.
    pub inertia: InertiaLaw,
    /// `(c1(τ), c2(τ))`.
    pub coefficients: CoefficientLaw,
}

impl Default for Schedule {
    /// SPSO.
    fn default() -> Self {
        Self::spso()
    }
}

impl Schedule {
    /// SPSO: Clerc–Kennedy constriction with `φ = 4.1` (`w ≈ 0.7298`, `c1 = c2 ≈ 1.49618`).
    pub fn spso() -> Self {
        // φ = 4.1 > 4, so the factor exists.
        Self::constriction(SPSO_PHI).unwrap_or(Self {
            inertia: InertiaLaw::Constant { w: 0.729_843_788 },
            coefficients: CoefficientLaw::Constant {
                c1: 1.496_179_765,
                c2: 1.496_179_765,
            },
        })
    }

    /// Constriction schedule for `φ > 4`: `w = χ`, `c1 = c2 = χ·φ/2`; `None` for `φ ≤ 4`.
    pub fn constriction(phi: f64) -> Option<Self> {
        let chi = constriction_factor(phi)?;
        let c = chi * phi / 2.0;
        Some(Self {
            inertia: InertiaLaw::Constant { w: chi },
            coefficients: CoefficientLaw::Constant { c1: c, c2: c },
        })
    }

    /// Constant `w`, `c1`, `c2`.
    pub fn constant(w: f64, c1: f64, c2: f64) -> Self {
        Self {
            inertia: InertiaLaw::Constant { w },
            coefficients: CoefficientLaw::Constant { c1, c2 },
        }
    }

    /// `(w, c1, c2)` at `τ = t/T` (clamped to `[0, 1]`).
    #[inline]
    pub fn at(&self, tau: f64) -> (f64, f64, f64) {
        let w = self.inertia.at(tau);
        let (c1, c2) = self.coefficients.at(tau);
        (w, c1, c2)
    }

    /// Rejects negative, NaN or infinite constants and malformed knots.
    pub fn check(&self) -> Result<()> {
        self.inertia.check()?;
        self.coefficients.check()
    }
}
