//! The paper's named swarm algorithms (SPSO, PSO1–PSO13, MuPSO and the named inertia laws),
//! as a closed enum, [`SwarmPreset`], and the schedule and mutation each one stands for.

use super::mutation::MutationConfig;
use super::schedule::{
    CoefficientLaw, InertiaLaw, MldiwVariant, Schedule, LIT_W_END, LIT_W_START, PAPER_C,
    PAPER_W_END, PAPER_W_START,
};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A preset whose inertia range can be moved (every one but SPSO and MuPSO).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RangedPreset {
    /// PSO1: linearly decreasing inertia (LDIW), constant coefficients.
    Pso1,
    /// PSO2: non-linearly decreasing inertia with exponent 1.2.
    Pso2,
    /// PSO3: non-linearly decreasing inertia with exponent 3.
    Pso3,
    /// PSO4: the inertia of Eq. 15, constant coefficients 2.24.
    Pso4,
    /// PSO5: MLDIW variant 5.
    Pso5,
    /// PSO6: MLDIW variant 3.
    Pso6,
    /// PSO7: LDIW with time-varying acceleration coefficients (TVAC).
    Pso7,
    /// PSO8: LDIW with the coefficients of Eqs. 16–17.
    Pso8,
    /// PSO9: NLDIW (exponent 1.2) with Eqs. 16–17.
    Pso9,
    /// PSO10: NLDIW (exponent 3) with Eqs. 16–17.
    Pso10,
    /// PSO11: Eq. 15 with Eqs. 16–17.
    Pso11,
    /// PSO12: MLDIW variant 5 with Eqs. 16–17.
    Pso12,
    /// PSO13: MLDIW variant 3 with Eqs. 16–17.
    Pso13,
    /// LDIW (the same schedule as PSO1).
    Ldiw,
    /// NLDIW (the same schedule as PSO3).
    Nldiw,
    /// MLDIW (the same schedule as PSO6).
    Mldiw,
    /// MLDIW with MuPSO's mutation.
    MuMldiw,
    /// NLDIW with MuPSO's mutation.
    MuNldiw,
}

/// Every [`RangedPreset`] with its name.
const RANGED: [(RangedPreset, &str); 18] = [
    (RangedPreset::Pso1, "pso1"),
    (RangedPreset::Pso2, "pso2"),
    (RangedPreset::Pso3, "pso3"),
    (RangedPreset::Pso4, "pso4"),
    (RangedPreset::Pso5, "pso5"),
    (RangedPreset::Pso6, "pso6"),
    (RangedPreset::Pso7, "pso7"),
    (RangedPreset::Pso8, "pso8"),
    (RangedPreset::Pso9, "pso9"),
    (RangedPreset::Pso10, "pso10"),
    (RangedPreset::Pso11, "pso11"),
    (RangedPreset::Pso12, "pso12"),
    (RangedPreset::Pso13, "pso13"),
    (RangedPreset::Ldiw, "ldiw"),
    (RangedPreset::Nldiw, "nldiw"),
    (RangedPreset::Mldiw, "mldiw"),
    (RangedPreset::MuMldiw, "mu-mldiw"),
    (RangedPreset::MuNldiw, "mu-nldiw"),
];

impl RangedPreset {
    /// The preset's name (`pso1`, ..., `mu-nldiw`).
    pub fn name(self) -> &'static str {
        RANGED
            .iter()
            .find(|(p, _)| *p == self)
            .map_or("?", |(_, n)| n)
    }

    /// The preset with its inertia running from `w_start` to `w_end`.
    pub fn with_range(self, w_start: f64, w_end: f64) -> Preset {
        let c = CoefficientLaw::Constant {
            c1: PAPER_C,
            c2: PAPER_C,
        };
        let ldiw = InertiaLaw::Ldiw { w_start, w_end };
        let nldiw = |n: f64| InertiaLaw::Nldiw { w_start, w_end, n };
        let eq15 = InertiaLaw::Eq15 {
            w_start,
            w_end,
            n_w: 3.0,
        };
        let mldiw = |variant| InertiaLaw::Mldiw {
            variant,
            w_start,
            w_end,
        };
        // PSO4: Eq. 16 only, "not adaptive": c1 = c2 = 2.24 (our reading, docs/swarm.md).
        let eq16 = CoefficientLaw::Constant { c1: 2.24, c2: 2.24 };
        let e1617 = CoefficientLaw::eqs16_17();
        use RangedPreset as R;
        let (inertia, coefficients, mutated) = match self {
            R::Pso1 | R::Ldiw => (ldiw, c, false),
            R::Pso2 => (nldiw(1.2), c, false),
            R::Pso3 | R::Nldiw => (nldiw(3.0), c, false),
            R::MuNldiw => (nldiw(3.0), c, true),
            R::Pso4 => (eq15, eq16, false),
            R::Pso5 => (mldiw(MldiwVariant::Mldiw5), c, false),
            R::Pso6 | R::Mldiw => (mldiw(MldiwVariant::Mldiw3), c, false),
            R::MuMldiw => (mldiw(MldiwVariant::Mldiw3), c, true),
            R::Pso7 => (ldiw, CoefficientLaw::tvac(), false),
            R::Pso8 => (ldiw, e1617, false),
            R::Pso9 => (nldiw(1.2), e1617, false),
            R::Pso10 => (nldiw(3.0), e1617, false),
            R::Pso11 => (eq15, e1617, false),
            R::Pso12 => (mldiw(MldiwVariant::Mldiw5), e1617, false),
            R::Pso13 => (mldiw(MldiwVariant::Mldiw3), e1617, false),
        };
        Preset {
            schedule: Schedule {
                inertia,
                coefficients,
            },
            mutation: mutated.then(MutationConfig::default),
        }
    }
}

impl FromStr for RangedPreset {
    type Err = Error;

    fn from_str(s: &str) -> Result<RangedPreset> {
        let lower = s.trim().to_ascii_lowercase();
        RANGED
            .iter()
            .find(|(_, n)| *n == lower)
            .map(|(p, _)| *p)
            .ok_or_else(|| unknown(s))
    }
}

/// A named swarm algorithm of the paper: `spso`, `mupso`, or a ranged preset with the paper's
/// inertia range 2.1 → 0.6, or the literature's 0.9 → 0.4 (the `-lit` suffix).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum SwarmPreset {
    /// Standard PSO (constriction form).
    Spso,
    /// MuPSO: SPSO with stagnation-triggered mutation.
    Mupso,
    /// A ranged preset.
    Ranged {
        /// Which schedule.
        preset: RangedPreset,
        /// The literature inertia range 0.9 → 0.4 instead of the paper's 2.1 → 0.6.
        literature_range: bool,
    },
}

/// A named algorithm: a schedule and, for the mutating variants, a mutation configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    /// The parameter schedule.
    pub schedule: Schedule,
    /// `Some` for MuPSO-style variants.
    pub mutation: Option<MutationConfig>,
}

/// Suffix selecting the literature inertia range 0.9 → 0.4 instead of the paper's 2.1 → 0.6.
pub const LIT_SUFFIX: &str = "-lit";

impl SwarmPreset {
    /// Every preset, in the order of [`preset_names`].
    pub fn all() -> Vec<SwarmPreset> {
        let mut v = vec![SwarmPreset::Spso, SwarmPreset::Mupso];
        for literature_range in [false, true] {
            v.extend(RANGED.iter().map(|(preset, _)| SwarmPreset::Ranged {
                preset: *preset,
                literature_range,
            }));
        }
        v
    }

    /// The schedule and mutation this preset stands for.
    pub fn preset(self) -> Preset {
        match self {
            SwarmPreset::Spso => Preset {
                schedule: Schedule::spso(),
                mutation: None,
            },
            SwarmPreset::Mupso => Preset {
                schedule: Schedule::spso(),
                mutation: Some(MutationConfig::default()),
            },
            SwarmPreset::Ranged {
                preset,
                literature_range: false,
            } => preset.with_range(PAPER_W_START, PAPER_W_END),
            SwarmPreset::Ranged {
                preset,
                literature_range: true,
            } => preset.with_range(LIT_W_START, LIT_W_END),
        }
    }
}

impl fmt::Display for SwarmPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SwarmPreset::Spso => f.write_str("spso"),
            SwarmPreset::Mupso => f.write_str("mupso"),
            SwarmPreset::Ranged {
                preset,
                literature_range,
            } => {
                f.write_str(preset.name())?;
                if *literature_range {
                    f.write_str(LIT_SUFFIX)?;
                }
                Ok(())
            }
        }
    }
}

impl FromStr for SwarmPreset {
    type Err = Error;

    /// Parses a preset name (case-insensitive, surrounding spaces ignored).
    fn from_str(s: &str) -> Result<SwarmPreset> {
        let lower = s.trim().to_ascii_lowercase();
        match lower.as_str() {
            "spso" => return Ok(SwarmPreset::Spso),
            "mupso" => return Ok(SwarmPreset::Mupso),
            _ => {}
        }
        let (base, literature_range) = match lower.strip_suffix(LIT_SUFFIX) {
            Some(base) => (base, true),
            None => (lower.as_str(), false),
        };
        let preset = base.parse::<RangedPreset>().map_err(|_| unknown(s))?;
        Ok(SwarmPreset::Ranged {
            preset,
            literature_range,
        })
    }
}

impl TryFrom<String> for SwarmPreset {
    type Error = Error;

    fn try_from(s: String) -> Result<SwarmPreset> {
        s.parse()
    }
}

impl From<SwarmPreset> for String {
    fn from(p: SwarmPreset) -> String {
        p.to_string()
    }
}

/// Every valid preset name: `spso`, `mupso`, the ranged presets (paper range) and the same
/// with the `-lit` suffix (literature range).
pub fn preset_names() -> Vec<String> {
    SwarmPreset::all().iter().map(|p| p.to_string()).collect()
}

/// The preset called `name` (case-insensitive). Ranged presets use the paper's `w` range
/// 2.1 → 0.6, or 0.9 → 0.4 with the `-lit` suffix. Unknown names give
/// [`Error::InvalidConfig`] listing the valid ones.
pub fn preset(name: &str) -> Result<Preset> {
    Ok(name.parse::<SwarmPreset>()?.preset())
}

/// A ranged preset (a name of [`preset_names`] without the `-lit` suffix, not `spso`/`mupso`)
/// with its inertia moved to `w_start → w_end`.
pub fn preset_with_range(name: &str, w_start: f64, w_end: f64) -> Result<Preset> {
    Ok(name.parse::<RangedPreset>()?.with_range(w_start, w_end))
}

fn unknown(name: &str) -> Error {
    Error::InvalidConfig(format!(
        "unknown algorithm `{name}`; valid names are: {}",
        preset_names().join(", ")
    ))
}
