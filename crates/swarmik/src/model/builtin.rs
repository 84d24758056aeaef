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

/// What a robot file is, told by its content (not its name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A robot file (TOML, `docs/robot-files.md`).
    Toml,
    /// A URDF document (root element `<robot>`), whatever its extension (`.urdf`, `.xml`).
    Urdf,
    /// An MJCF document (root element `<mujoco>`).
    Mjcf,
}

/// Tells the kind of a robot file from its text; a xacro file, or XML that is neither URDF
/// nor MJCF, is an error saying so. `file` names the source in messages.
pub fn file_kind(text: &str, file: &str) -> Result<FileKind> {
    match crate::model::urdf::root_element(text) {
        None => Ok(FileKind::Toml),
        Some(_) if crate::model::urdf::is_xacro(text) => Err(Error::Urdf(format!(
            "{file} is a xacro file (it uses xacro: macros or properties): expand it with `xacro {file} > robot.urdf` first"
        ))),
        Some("robot") => Ok(FileKind::Urdf),
        Some("mujoco") => Ok(FileKind::Mjcf),
        Some(other) => Err(Error::RobotFile {
            file: file.to_string(),
            message: format!(
                "an XML file with root element <{other}>: expected <robot> (URDF) or <mujoco> (MJCF)"
            ),
        }),
    }
}

/// Loads `--robot` with optional `base` and `tips`: a built-in name, or a robot file, URDF or
/// MJCF file told apart by content ([`file_kind`]).
///
/// For a URDF, `base` defaults to the root link and `tips` to every leaf link; for an MJCF,
/// `base` to the world body and `tips` to every leaf body (sites as `site:NAME`). Built-in
/// robots and robot files take neither.
pub fn load_with(name_or_path: &str, base: Option<&str>, tips: &[&str]) -> Result<Robot> {
    let builtin_name = BUILTIN.iter().any(|(n, _)| *n == name_or_path);
    let path = Path::new(name_or_path);
    if builtin_name || !(path.exists() || name_or_path.contains(['/', '\\'])) {
        if base.is_some() || !tips.is_empty() {
            return Err(Error::InvalidRobot(format!(
                "`{name_or_path}`: a base and tips apply only to URDF and MJCF files"
            )));
        }
        return load(name_or_path);
    }
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    let file = path.display().to_string();
    match file_kind(&text, &file)? {
        FileKind::Toml => {
            if base.is_some() || !tips.is_empty() {
                return Err(Error::InvalidRobot(format!(
                    "{file}: a base and tips apply only to URDF and MJCF files"
                )));
            }
            RobotFile::parse(&text, &file)?.build()
        }
        FileKind::Urdf => {
            let with_file = |e: Error| match e {
                Error::Urdf(m) => Error::Urdf(format!("{file}: {m}")),
                other => other,
            };
            let (root, leaves) = crate::model::urdf::root_and_leaves(&text).map_err(with_file)?;
            let base = base.unwrap_or(&root);
            let tips: Vec<&str> = if tips.is_empty() {
                leaves.iter().map(String::as_str).collect()
            } else {
                tips.to_vec()
            };
            crate::model::urdf::from_str(&text, base, &tips).map_err(with_file)
        }
        FileKind::Mjcf => crate::model::mjcf::from_str(&text, base, tips).map_err(|e| match e {
            Error::Mjcf(m) => Error::Mjcf(format!("{file}: {m}")),
            other => other,
        }),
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
