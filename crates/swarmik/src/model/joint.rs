//! Joints: the variables of a robot.

use serde::{Deserialize, Serialize};

/// The kind of motion a joint produces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about the joint axis; the variable is an angle in radians.
    Revolute,
    /// Translation along the joint axis; the variable is a length in the robot's unit.
    Prismatic,
}

impl JointKind {
    /// Lower-case name as used in robot files.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// One joint variable: name, kind and limits (radians or robot length unit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// Name, unique within the robot.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Lower limit of the joint variable.
    pub lower: f64,
    /// Upper limit of the joint variable.
    pub upper: f64,
}

impl Joint {
    /// Midpoint of the joint range.
    pub fn middle(&self) -> f64 {
        0.5 * (self.lower + self.upper)
    }

    /// Whether `q` lies inside the limits (inclusive).
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
}
