//! Scenes: named obstacles in the robot's base frame and length unit, read from TOML.
//!
//! ```toml
//! unit = "m"                 # optional; must be the robot's unit when given
//! [[obstacle]]
//! name = "table"
//! shape = "box"              # box | sphere | cylinder | capsule | mesh
//! size = [1.2, 0.8, 0.04]    # box: full extents; sphere: [R]; cylinder, capsule: [R, L]
//! xyz = [0.5, 0.0, -0.02]
//! rpy = [0.0, 0.0, 0.0]      # radians
//! allow = ["base_link"]      # links allowed to touch this obstacle (optional)
//! # mesh: file = "part.stl", scale = [1, 1, 1]   (path relative to the scene file)
//! ```
//!
//! The frame is the one [`crate::Robot::fk`] reports poses in (the robot's base transform
//! included). Cylinders and capsules run along their local z axis, centred on `xyz`.

use super::bodies::RobotGeometry;
use super::geometry::{isometry_xyz_rpy, ShapeSpec};
use crate::error::{Error, Result};
use crate::model::LengthUnit;
use nalgebra::{Isometry3, Point3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One obstacle as written in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name (unique in the scene).
    pub name: String,
    /// `box`, `sphere`, `cylinder`, `capsule` or `mesh`.
    pub shape: String,
    /// Box: full extents `[x, y, z]`; sphere: `[R]`; cylinder and capsule: `[R, L]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub size: Vec<f64>,
    /// Position of the shape's centre.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (radians).
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Mesh file (relative to the scene file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Mesh scale per axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<[f64; 3]>,
    /// Robot links allowed to touch this obstacle (e.g. the base standing on a table).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub allow: Vec<String>,
}

/// A scene file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// The length unit of the file (optional; checked against the robot's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<LengthUnit>,
    /// The obstacles.
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<ObstacleSpec>,
}

/// One obstacle, built.
#[derive(Clone)]
pub struct Obstacle {
    /// Name.
    pub name: String,
    /// Pose of the shape in the base frame.
    pub pose: Isometry3<f64>,
    /// The shape.
    pub shape: SharedShape,
    /// Centre of a bounding sphere, base frame.
    pub bound_centre: Point3<f64>,
    /// Its radius.
    pub bound_radius: f64,
    /// Robot bodies allowed to touch it (indices into [`RobotGeometry::bodies`]).
    pub allowed_bodies: Vec<usize>,
    /// The spec it was built from.
    pub spec: ObstacleSpec,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle")
            .field("name", &self.name)
            .field("pose", &self.pose)
            .field("shape", &self.shape.shape_type())
            .finish()
    }
}

/// A checked scene: obstacles built against one robot's geometry.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
}

impl Scene {
    /// An empty scene (self-collision only).
    pub fn empty() -> Scene {
        Scene::default()
    }

    /// Parses scene TOML; `file` names the source in messages, `dir` resolves mesh paths.
    pub fn from_str(
        text: &str,
        file: &str,
        dir: &Path,
        unit: LengthUnit,
        geometry: &RobotGeometry,
    ) -> Result<Scene> {
        let spec: SceneFile = toml::from_str(text).map_err(|e| {
            Error::Collision(format!(
                "malformed scene `{file}`: {}",
                e.to_string().trim_end()
            ))
        })?;
        if let Some(u) = spec.unit {
            if u != unit {
                return Err(Error::Collision(format!(
                    "scene `{file}` is in {u} but the robot is in {unit}"
                )));
            }
        }
        let mut obstacles: Vec<Obstacle> = Vec::with_capacity(spec.obstacles.len());
        for (k, o) in spec.obstacles.iter().enumerate() {
            let what = format!("scene `{file}` obstacle {} (`{}`)", k + 1, o.name);
            if o.name.trim().is_empty() {
                return Err(Error::Collision(format!("{what}: the name is empty")));
            }
            if obstacles.iter().any(|p| p.name == o.name) {
                return Err(Error::Collision(format!(
                    "{what}: another obstacle has the same name"
                )));
            }
            obstacles.push(build_obstacle(o, &what, dir, geometry)?);
        }
        Ok(Scene { obstacles })
    }

    /// Reads a scene file (mesh paths relative to it).
    pub fn from_file(
        path: impl AsRef<Path>,
        unit: LengthUnit,
        geometry: &RobotGeometry,
    ) -> Result<Scene> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Scene::from_str(&text, &path.display().to_string(), dir, unit, geometry)
    }
}

fn build_obstacle(
    o: &ObstacleSpec,
    what: &str,
    dir: &Path,
    geometry: &RobotGeometry,
) -> Result<Obstacle> {
    let bad = |m: String| Error::Collision(format!("{what}: {m}"));
    let need = |n: usize, form: &str| -> Result<()> {
        if o.size.len() == n {
            Ok(())
        } else {
            Err(bad(format!(
                "a {} needs size = {form}, got {} value(s)",
                o.shape,
                o.size.len()
            )))
        }
    };
    let no_mesh_keys = || -> Result<()> {
        if o.file.is_some() || o.scale.is_some() {
            Err(bad(format!(
                "`file` and `scale` apply only to meshes, not to a {}",
                o.shape
            )))
        } else {
            Ok(())
        }
    };
    let spec = match o.shape.as_str() {
        "box" => {
            need(3, "[x, y, z] (full extents)")?;
            no_mesh_keys()?;
            ShapeSpec::Box {
                size: [o.size[0], o.size[1], o.size[2]],
            }
        }
        "sphere" => {
            need(1, "[R]")?;
            no_mesh_keys()?;
            ShapeSpec::Sphere { radius: o.size[0] }
        }
        "cylinder" | "capsule" => {
            need(2, "[R, L]")?;
            no_mesh_keys()?;
            let (radius, length) = (o.size[0], o.size[1]);
            if o.shape == "cylinder" {
                ShapeSpec::Cylinder { radius, length }
            } else {
                ShapeSpec::Capsule { radius, length }
            }
        }
        "mesh" => {
            if !o.size.is_empty() {
                return Err(bad("a mesh takes `scale`, not `size`".into()));
            }
            let file = o
                .file
                .as_ref()
                .ok_or_else(|| bad("a mesh needs `file = \"...\"`".into()))?;
            let p = PathBuf::from(file);
            ShapeSpec::Mesh {
                path: if p.is_absolute() { p } else { dir.join(p) },
                scale: o.scale.unwrap_or([1.0; 3]),
            }
        }
        other => {
            return Err(bad(format!(
                "unknown shape `{other}` (known: box, sphere, cylinder, capsule, mesh)"
            )))
        }
    };
    let built = spec.build(what)?;
    let pose = isometry_xyz_rpy(o.xyz, o.rpy, what)? * built.local;
    let b = built.shape.compute_local_bounding_sphere();
    let mut allowed_bodies = Vec::with_capacity(o.allow.len());
    for l in &o.allow {
        match geometry.body_index(l) {
            Some(i) => allowed_bodies.push(i),
            None => {
                return Err(bad(format!(
                    "`allow` names link `{l}`, which is not a robot link with collision geometry (links: {})",
                    geometry
                        .bodies
                        .iter()
                        .map(|b| b.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )))
            }
        }
    }
    Ok(Obstacle {
        name: o.name.clone(),
        pose,
        bound_centre: pose * b.center,
        bound_radius: b.radius,
        shape: built.shape,
        allowed_bodies,
        spec: o.clone(),
    })
}
