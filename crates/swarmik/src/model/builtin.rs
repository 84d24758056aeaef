//! The six built-in robots of the paper, and loading a robot by name or path.
//!
//! The built-ins are the files under the repository's `robots/` (reached through the crate's
//! `robots` link, so `cargo package` ships them), embedded at compile time, so
//! `--robot stanford6` works from any directory.

use super::file::RobotFile;
use crate::error::{Error, Result};
use crate::model::Robot;
use std::path::Path;

/// The built-in robots: `(name, TOML text)`.
pub const BUILTIN: &[(&str, &str)] = &[
    ("scara4", include_str!("../../robots/scara4.toml")),
    (
        "articulated3",
        include_str!("../../robots/articulated3.toml"),
    ),
    (
        "articulated6_small",
        include_str!("../../robots/articulated6_small.toml"),
    ),
    (
        "articulated6_big",
        include_str!("../../robots/articulated6_big.toml"),
    ),
    ("stanford6", include_str!("../../robots/stanford6.toml")),
    ("dual_arm17", include_str!("../../robots/dual_arm17.toml")),
];

/// Names of the built-in robots.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// Loads a built-in robot by name.
pub fn builtin(name: &str) -> Result<Robot> {
    match BUILTIN.iter().find(|(n, _)| *n == name) {
        Some((n, text)) => RobotFile::parse(text, &format!("<builtin {n}>"))?.build(),
        None => Err(Error::UnknownRobot {
            name: name.to_string(),
            known: builtin_names().join(", "),
        }),
    }
}

/// Reads a robot file (`.toml`) from disk.
pub fn from_file(path: &Path) -> Result<Robot> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    RobotFile::parse(&text, &path.display().to_string())?.build()
}

/// Resolves `--robot` values: a built-in name, or a path to a `.toml` file.
///
/// (URDF files need a base and tips; see [`crate::model::urdf`].)
pub fn load(name_or_path: &str) -> Result<Robot> {
    if BUILTIN.iter().any(|(n, _)| *n == name_or_path) {
        return builtin(name_or_path);
    }
    let path = Path::new(name_or_path);
    let looks_like_path =
        name_or_path.contains('/') || name_or_path.contains('\\') || path.extension().is_some();
    if looks_like_path || path.exists() {
        from_file(path)
    } else {
        Err(Error::UnknownRobot {
            name: name_or_path.to_string(),
            known: builtin_names().join(", "),
        })
    }
}

impl Robot {
    /// The built-in robot `name` (`scara4`, `articulated3`, `articulated6_small`,
    /// `articulated6_big`, `stanford6`, `dual_arm17`).
    pub fn builtin(name: &str) -> Result<Robot> {
        builtin(name)
    }

    /// Reads a robot file (`.toml`).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Robot> {
        from_file(path.as_ref())
    }
}
