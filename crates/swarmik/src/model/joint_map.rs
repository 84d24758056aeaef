//! The joint map: how every joint of a model gets its value from the joint variables the IK
//! solves for.
//!
//! A model's joints are of three kinds ([`JointRole`]):
//!
//! - a **variable** of the IK (`q[i]`);
//! - a **mimic** follower, `value = multiplier · leader + offset` (URDF `<mimic>`), whose
//!   leader is a variable;
//! - a **locked** joint, held at a constant (`--lock`, [`crate::Robot::lock`]).
//!
//! Together this is the affine map `q_model = M · q + c` from the variables to the model's
//! joint vector. The robot applies it before its forward kinematics by folding it into its
//! segments: a follower's segment is moved by the leader's variable with the multiplier as its
//! joint-variable scale ([`crate::model::Segment::scale`]) and the offset added to its
//! constant θ (or d); a locked joint's segment becomes a constant one. The Jacobian's column of
//! a variable sums the motions of every segment it moves, each times its scale, which is the
//! chain rule `J_q = J_model · M`. So every FK (scalar and batch), the Jacobian, the swarm and
//! the refinement see the variables only, and nothing per evaluation expands vectors.

use super::joint::Joint;
use crate::error::{Error, Result};

/// How one joint of a model gets its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointRole {
    /// Joint variable `i` of the IK.
    Variable(usize),
    /// `multiplier · value(leader) + offset`, where `leader` is the model index of a joint
    /// whose role is [`JointRole::Variable`].
    Mimic {
        /// Model index of the leader.
        leader: usize,
        /// Multiplier.
        multiplier: f64,
        /// Offset (radians, or the robot's length unit).
        offset: f64,
    },
    /// Held at this value.
    Locked(f64),
}

/// One joint of a model: as declared (its own limits) and its role.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelJoint {
    /// The joint as declared in the robot file, URDF or MJCF (name, kind, declared limits).
    pub joint: Joint,
    /// How it gets its value.
    pub role: JointRole,
}

/// A mimic relation as given to [`crate::Robot::with_mimic`]: `follower = multiplier · leader
/// + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// The follower joint's name.
    pub follower: String,
    /// The leader joint's name.
    pub leader: String,
    /// Multiplier (finite).
    pub multiplier: f64,
    /// Offset (finite; radians, or the robot's length unit).
    pub offset: f64,
}

/// The affine map from the joint variables to every joint of the model (see the
/// [module documentation](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct JointMap {
    joints: Vec<ModelJoint>,
}

impl JointMap {
    /// Every joint a variable, in order.
    pub fn identity(joints: &[Joint]) -> JointMap {
        JointMap {
            joints: joints
                .iter()
                .enumerate()
                .map(|(i, j)| ModelJoint {
                    joint: j.clone(),
                    role: JointRole::Variable(i),
                })
                .collect(),
        }
    }

    /// Builds a map from its joints (roles must refer to valid variables; the robot checks).
    pub(crate) fn from_joints(joints: Vec<ModelJoint>) -> JointMap {
        JointMap { joints }
    }

    /// The model's joints in declaration order.
    pub fn joints(&self) -> &[ModelJoint] {
        &self.joints
    }

    /// Whether every joint is a variable (no mimic, no locked joint).
    pub fn is_identity(&self) -> bool {
        self.joints
            .iter()
            .all(|m| matches!(m.role, JointRole::Variable(_)))
    }

    /// Model index of the joint called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|m| m.joint.name == name)
    }

    /// The value of every model joint for the variables `q` (`q` must have one value per
    /// variable).
    pub fn expand(&self, q: &[f64]) -> Vec<f64> {
        self.joints.iter().map(|m| self.value(m.role, q)).collect()
    }

    fn value(&self, role: JointRole, q: &[f64]) -> f64 {
        match role {
            JointRole::Variable(i) => q[i],
            JointRole::Mimic {
                leader,
                multiplier,
                offset,
            } => match self.joints[leader].role {
                JointRole::Variable(i) => multiplier * q[i] + offset,
                _ => f64::NAN, // never: leaders are variables
            },
            JointRole::Locked(v) => v,
        }
    }

    /// Model indices of the joints that results list: the variables and the locked joints, in
    /// declaration order (mimic followers are left out: they follow from their leaders).
    pub fn listed(&self) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&i| !matches!(self.joints[i].role, JointRole::Mimic { .. }))
            .collect()
    }

    /// The values of the [`JointMap::listed`] joints for the variables `q`.
    pub fn listed_values(&self, q: &[f64]) -> Vec<f64> {
        self.listed()
            .into_iter()
            .map(|i| self.value(self.joints[i].role, q))
            .collect()
    }

    /// Whether some joints are locked (then [`JointMap::listed`] is longer than the variables).
    pub fn has_locked(&self) -> bool {
        self.joints
            .iter()
            .any(|m| matches!(m.role, JointRole::Locked(_)))
    }

    /// The variables from a vector of the [`JointMap::listed`] joints: the locked joints'
    /// values must equal their locked values (within 1e-9 relative), a clear error otherwise.
    pub fn variables_from_listed(&self, values: &[f64]) -> Result<Vec<f64>> {
        let listed = self.listed();
        if values.len() != listed.len() {
            return Err(Error::JointCount {
                expected: listed.len(),
                got: values.len(),
            });
        }
        let n_var = self
            .joints
            .iter()
            .filter(|m| matches!(m.role, JointRole::Variable(_)))
            .count();
        let mut q = vec![0.0; n_var];
        for (&i, &v) in listed.iter().zip(values) {
            match self.joints[i].role {
                JointRole::Variable(k) => q[k] = v,
                JointRole::Locked(x) => {
                    if (v - x).abs() > 1e-9 * (1.0 + x.abs()) {
                        return Err(Error::InvalidTarget(format!(
                            "joint `{}` is locked at {x}, but the joint vector gives {v}",
                            self.joints[i].joint.name
                        )));
                    }
                }
                JointRole::Mimic { .. } => {}
            }
        }
        Ok(q)
    }

    /// `M` of `q_model = M·q + c`, row-major: `rows × cols` = model joints × variables.
    pub fn matrix(&self, n_variables: usize) -> Vec<Vec<f64>> {
        self.joints
            .iter()
            .map(|m| {
                let mut row = vec![0.0; n_variables];
                match m.role {
                    JointRole::Variable(i) => row[i] = 1.0,
                    JointRole::Mimic {
                        leader, multiplier, ..
                    } => {
                        if let JointRole::Variable(i) = self.joints[leader].role {
                            row[i] = multiplier;
                        }
                    }
                    JointRole::Locked(_) => {}
                }
                row
            })
            .collect()
    }
}
