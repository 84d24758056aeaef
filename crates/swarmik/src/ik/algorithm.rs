//! The IK algorithms a [`Solver`](super::Solver) runs, as a closed enum that parses from (and
//! prints as) the CLI's names.

use crate::error::{Error, Result};
use crate::pso::SwarmPreset;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// An IK algorithm.
///
/// ```
/// use swarmik::ik::Algorithm;
/// let a: Algorithm = "mupso".parse()?;
/// assert_eq!(a.to_string(), "mupso");
/// assert_eq!(Algorithm::default(), Algorithm::Hybrid);
/// # Ok::<(), swarmik::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
#[non_exhaustive]
pub enum Algorithm {
    /// LM from the start point and seeded random restarts, then, if they fail, the robust
    /// swarm's global search (the default; `hybrid`).
    #[default]
    Hybrid,
    /// Levenberg–Marquardt with seeded random restarts (`lm`).
    Lm,
    /// Every branch in closed form where the robot's kinematic family allows it, the hybrid
    /// otherwise (`analytic`; see `docs/analytic.md`).
    Analytic,
    /// swarmik's own gradient-free robust swarm (`robust-swarm`, `pso::robust`).
    RobustSwarm,
    /// IPOP-CMA-ES, the gradient-free peer (`cma-es`, `pso::cmaes`).
    CmaEs,
    /// One of the paper's swarms, unchanged: a pure swarm, no gradient step (`spso`,
    /// `pso1`..`pso13`, `mupso`, ...).
    Swarm(SwarmPreset),
}

impl Algorithm {
    /// Every algorithm, in the order of [`Algorithm::names`].
    pub fn all() -> Vec<Algorithm> {
        let mut v = vec![
            Algorithm::Hybrid,
            Algorithm::Lm,
            Algorithm::Analytic,
            Algorithm::RobustSwarm,
            Algorithm::CmaEs,
        ];
        v.extend(SwarmPreset::all().into_iter().map(Algorithm::Swarm));
        v
    }

    /// Every valid name.
    pub fn names() -> Vec<String> {
        Algorithm::all().iter().map(|a| a.to_string()).collect()
    }

    /// The swarm preset, for the pure swarm algorithms.
    pub fn swarm_preset(self) -> Option<SwarmPreset> {
        match self {
            Algorithm::Swarm(p) => Some(p),
            _ => None,
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Algorithm::Hybrid => f.write_str("hybrid"),
            Algorithm::Lm => f.write_str("lm"),
            Algorithm::Analytic => f.write_str("analytic"),
            Algorithm::RobustSwarm => f.write_str("robust-swarm"),
            Algorithm::CmaEs => f.write_str("cma-es"),
            Algorithm::Swarm(p) => p.fmt(f),
        }
    }
}

impl FromStr for Algorithm {
    type Err = Error;

    /// Parses a name (case-insensitive, surrounding spaces ignored).
    fn from_str(s: &str) -> Result<Algorithm> {
        match s.trim().to_ascii_lowercase().as_str() {
            "hybrid" => Ok(Algorithm::Hybrid),
            "lm" => Ok(Algorithm::Lm),
            "analytic" => Ok(Algorithm::Analytic),
            "robust-swarm" => Ok(Algorithm::RobustSwarm),
            "cma-es" => Ok(Algorithm::CmaEs),
            other => other
                .parse::<SwarmPreset>()
                .map(Algorithm::Swarm)
                .map_err(|_| {
                    Error::InvalidConfig(format!(
                        "unknown algorithm `{s}`; valid names are: {}",
                        Algorithm::names().join(", ")
                    ))
                }),
        }
    }
}

impl TryFrom<String> for Algorithm {
    type Error = Error;

    fn try_from(s: String) -> Result<Algorithm> {
        s.parse()
    }
}

impl From<Algorithm> for String {
    fn from(a: Algorithm) -> String {
        a.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_round_trips() -> Result<()> {
        for a in Algorithm::all() {
            assert_eq!(a.to_string().parse::<Algorithm>()?, a);
        }
        assert_eq!(" PSO7-LIT ".parse::<Algorithm>()?.to_string(), "pso7-lit");
        Ok(())
    }

    #[test]
    fn unknown_names_list_the_valid_ones() {
        for bad in ["", "pso14", "spso-lit", "hybrid2"] {
            let e = bad.parse::<Algorithm>().err().map(|e| e.to_string());
            assert!(
                e.as_deref().is_some_and(
                    |m| m.contains("valid names are: hybrid, lm,") && m.contains("spso")
                ),
                "{bad}: {e:?}"
            );
        }
    }
}
