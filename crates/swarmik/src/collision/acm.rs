//! The allowed-collision set: pairs of robot links that self-collision checks skip, computed
//! the way MoveIt's setup assistant does, and kept in an editable TOML file.
//!
//! A pair is allowed when it is
//!
//! * `adjacent`: one link hangs from the other in the link tree (the nearest ancestor with
//!   geometry, so links without geometry in between are skipped);
//! * `always`: the two are in contact in every one of `samples` seeded random joint vectors
//!   (uniform inside the limits) — e.g. links bolted together;
//! * `never`: they are in contact in none of them (the arm cannot bring them together; the
//!   check would only cost time).
//!
//! Contact here is intersection (signed distance ≤ 0). The file lists every allowed pair with
//! its reason; pairs can be removed or added by hand (reason `user`) and the file passed back.
//!
//! ```toml
//! robot = "ur5"
//! samples = 1000
//! seed = 1
//! [[allow]]
//! links = ["shoulder_pan_link", "shoulder_lift_link"]
//! reason = "adjacent"
//! ```

use super::bodies::RobotGeometry;
use super::check::CollisionModel;
use super::scene::Scene;
use crate::error::{Error, Result};
use crate::model::Robot;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::path::Path;

/// One allowed pair.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllowedPair {
    /// The two link names.
    pub links: [String; 2],
    /// `adjacent`, `always`, `never` or `user`.
    #[serde(default = "user_reason")]
    pub reason: String,
}

fn user_reason() -> String {
    "user".into()
}

/// The allowed-collision set of one robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllowedCollisions {
    /// The robot it was made for.
    pub robot: String,
    /// Random joint vectors sampled.
    #[serde(default)]
    pub samples: usize,
    /// The sampling seed.
    #[serde(default)]
    pub seed: u64,
    /// The allowed pairs.
    #[serde(default, rename = "allow")]
    pub pairs: Vec<AllowedPair>,
    #[serde(skip)]
    set: HashSet<(String, String)>,
}

fn key(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_string(), b.to_string())
    } else {
        (b.to_string(), a.to_string())
    }
}

impl AllowedCollisions {
    /// Computes the set for `robot` and its geometry from `samples` random joint vectors drawn
    /// from `seed`.
    pub fn compute(
        robot: &Robot,
        geometry: &RobotGeometry,
        samples: usize,
        seed: u64,
    ) -> Result<AllowedCollisions> {
        if samples == 0 {
            return Err(Error::Collision(
                "the allowed-collision set needs at least one sample".into(),
            ));
        }
        let n = geometry.bodies.len();
        let model = CollisionModel::new(robot, geometry.clone(), Scene::empty(), None, true, 0.0)?;
        let mut ws = model.workspace(robot);
        let mut hits = vec![0usize; n * n];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (lo, hi) = (robot.lower(), robot.upper());
        let mut q = vec![0.0; robot.dof()];
        let mut contact = vec![false; n * n];
        for _ in 0..samples {
            for (j, v) in q.iter_mut().enumerate() {
                *v = if hi[j] > lo[j] {
                    rng.random_range(lo[j]..=hi[j])
                } else {
                    lo[j]
                };
            }
            model.pose(robot, &q, &mut ws);
            model.body_contacts(&mut ws, &mut contact);
            for (h, &c) in hits.iter_mut().zip(&contact) {
                *h += c as usize;
            }
        }
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let (bi, bj) = (&geometry.bodies[i], &geometry.bodies[j]);
                let reason = if bj.parent == Some(i) || bi.parent == Some(j) {
                    "adjacent"
                } else if hits[i * n + j] == samples {
                    "always"
                } else if hits[i * n + j] == 0 {
                    "never"
                } else {
                    continue;
                };
                pairs.push(AllowedPair {
                    links: [bi.name.clone(), bj.name.clone()],
                    reason: reason.into(),
                });
            }
        }
        let mut acm = AllowedCollisions {
            robot: robot.name().to_string(),
            samples,
            seed,
            pairs,
            set: HashSet::new(),
        };
        acm.index();
        Ok(acm)
    }

    fn index(&mut self) {
        self.set = self
            .pairs
            .iter()
            .map(|p| key(&p.links[0], &p.links[1]))
            .collect();
    }

    /// Whether the pair of links is allowed to collide.
    pub fn allows(&self, a: &str, b: &str) -> bool {
        self.set.contains(&key(a, b))
    }

    /// Parses the TOML form and checks every link name against `geometry`; `file` names the
    /// source in messages.
    pub fn from_str(text: &str, file: &str, geometry: &RobotGeometry) -> Result<AllowedCollisions> {
        let mut acm: AllowedCollisions = toml::from_str(text).map_err(|e| {
            Error::Collision(format!(
                "malformed allowed-collision file `{file}`: {}",
                e.to_string().trim_end()
            ))
        })?;
        for (k, p) in acm.pairs.iter().enumerate() {
            for l in &p.links {
                if geometry.body_index(l).is_none() {
                    return Err(Error::Collision(format!(
                        "allowed-collision file `{file}` pair {} names link `{l}`, which is not a robot link with collision geometry (links: {})",
                        k + 1,
                        geometry
                            .bodies
                            .iter()
                            .map(|b| b.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
            }
            if !["adjacent", "always", "never", "user"].contains(&p.reason.as_str()) {
                return Err(Error::Collision(format!(
                    "allowed-collision file `{file}` pair {}: unknown reason `{}` (adjacent, always, never or user)",
                    k + 1,
                    p.reason
                )));
            }
        }
        acm.index();
        Ok(acm)
    }

    /// Reads an allowed-collision file.
    pub fn from_file(
        path: impl AsRef<Path>,
        geometry: &RobotGeometry,
    ) -> Result<AllowedCollisions> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        AllowedCollisions::from_str(&text, &path.display().to_string(), geometry)
    }

    /// The TOML form.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string_pretty(self)
            .map_err(|e| Error::Collision(format!("cannot write the allowed-collision set: {e}")))
    }
}
