//! Collision shapes: the primitives of URDF `<collision>` elements and scene files, and
//! triangle meshes (STL, OBJ), turned into parry3d shapes.
//!
//! Cylinders and capsules run along their local z axis, centred on their origin (the URDF
//! convention); parry's own run along y, so they carry a fixed quarter turn about x. A mesh is
//! checked (not empty, finite, manifold) and replaced by its convex hull: distances to the hull
//! are lower bounds of the distances to the mesh, so a clearance verified against the hull holds
//! for the mesh too (no false success), and hull–hull queries give exact penetration depths.

use crate::error::{Error, Result};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d_f64::shape::{SharedShape, TriMesh, TriMeshFlags};
use std::path::{Path, PathBuf};

/// A collision shape as written in a file (lengths in the robot's unit).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeSpec {
    /// A box with these full extents along x, y, z.
    Box {
        /// Full extents.
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A cylinder along the local z axis, centred on the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
    },
    /// A capsule (a cylinder with hemispherical caps) along z: `length` between the caps'
    /// centres, centred on the origin.
    Capsule {
        /// Radius.
        radius: f64,
        /// Distance between the centres of the two caps.
        length: f64,
    },
    /// A triangle mesh from an STL or OBJ file, scaled per axis (replaced by its convex hull).
    Mesh {
        /// The file.
        path: PathBuf,
        /// Scale per axis (all positive).
        scale: [f64; 3],
    },
}

/// A built shape: the parry3d shape and the fixed transform from the element's origin to the
/// shape's own frame (a quarter turn for cylinders, the identity otherwise).
#[derive(Clone)]
pub struct BuiltShape {
    /// The parry3d shape.
    pub shape: SharedShape,
    /// Element origin → shape frame.
    pub local: Isometry3<f64>,
}

impl std::fmt::Debug for BuiltShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuiltShape")
            .field("shape", &self.shape.shape_type())
            .field("local", &self.local)
            .finish()
    }
}

fn bad<T>(what: &str, message: impl std::fmt::Display) -> Result<T> {
    Err(Error::Collision(format!("{what}: {message}")))
}

fn positive(what: &str, label: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        bad(
            what,
            format!("{label} must be a positive finite number, got {v}"),
        )
    }
}

impl ShapeSpec {
    /// Checks the sizes and builds the shape; `what` names the item in error messages
    /// (e.g. ``obstacle `table` `` or ``link `wrist_1_link` collision 2``).
    pub fn build(&self, what: &str) -> Result<BuiltShape> {
        let id = Isometry3::identity();
        match self {
            ShapeSpec::Box { size } => {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    positive(what, &format!("box size along {axis}"), size[k])?;
                }
                Ok(BuiltShape {
                    shape: SharedShape::cuboid(0.5 * size[0], 0.5 * size[1], 0.5 * size[2]),
                    local: id,
                })
            }
            ShapeSpec::Sphere { radius } => Ok(BuiltShape {
                shape: SharedShape::ball(positive(what, "sphere radius", *radius)?),
                local: id,
            }),
            ShapeSpec::Cylinder { radius, length } => {
                let r = positive(what, "cylinder radius", *radius)?;
                let l = positive(what, "cylinder length", *length)?;
                Ok(BuiltShape {
                    shape: SharedShape::cylinder(0.5 * l, r),
                    // parry's cylinder runs along y: turn y onto z.
                    local: Isometry3::from_parts(
                        nalgebra::Translation3::identity(),
                        UnitQuaternion::from_axis_angle(
                            &Vector3::x_axis(),
                            std::f64::consts::FRAC_PI_2,
                        ),
                    ),
                })
            }
            ShapeSpec::Capsule { radius, length } => {
                let r = positive(what, "capsule radius", *radius)?;
                let l = positive(what, "capsule length", *length)?;
                Ok(BuiltShape {
                    shape: SharedShape::capsule_z(0.5 * l, r),
                    local: id,
                })
            }
            ShapeSpec::Mesh { path, scale } => {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    positive(what, &format!("mesh scale along {axis}"), scale[k])?;
                }
                let (vertices, triangles) = read_mesh(path, what)?;
                Ok(BuiltShape {
                    shape: hull_of_mesh(vertices, triangles, scale, path, what)?,
                    local: id,
                })
            }
        }
    }
}

/// Vertices and triangles (vertex indices) of a mesh file.
type MeshData = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// Reads the vertices and triangles of an STL (ASCII or binary) or OBJ file.
fn read_mesh(path: &Path, what: &str) -> Result<MeshData> {
    let shown = path.display();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "stl" => {
            let mut file = std::fs::File::open(path).map_err(|e| {
                Error::Collision(format!("{what}: cannot read mesh `{shown}`: {e}"))
            })?;
            let mesh = stl_io::read_stl(&mut file).map_err(|e| {
                Error::Collision(format!(
                    "{what}: mesh `{shown}` is not a valid STL file: {e}"
                ))
            })?;
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| [f64::from(v.0[0]), f64::from(v.0[1]), f64::from(v.0[2])])
                .collect();
            let mut triangles = Vec::with_capacity(mesh.faces.len());
            for f in &mesh.faces {
                let t = f.vertices;
                let idx = |k: usize| u32::try_from(t[k]).unwrap_or(u32::MAX);
                triangles.push([idx(0), idx(1), idx(2)]);
            }
            Ok((vertices, triangles))
        }
        "obj" => {
            if let Err(e) = std::fs::metadata(path) {
                return bad(what, format!("cannot read mesh `{shown}`: {e}"));
            }
            let opts = tobj::LoadOptions {
                triangulate: true,
                single_index: true,
                ..Default::default()
            };
            let (models, _materials) = tobj::load_obj(path, &opts).map_err(|e| {
                Error::Collision(format!(
                    "{what}: mesh `{shown}` is not a valid OBJ file: {e}"
                ))
            })?;
            let mut vertices = Vec::new();
            let mut triangles = Vec::new();
            for m in &models {
                let base = vertices.len() as u32;
                for p in m.mesh.positions.chunks_exact(3) {
                    vertices.push([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
                }
                for t in m.mesh.indices.chunks_exact(3) {
                    triangles.push([base + t[0], base + t[1], base + t[2]]);
                }
            }
            Ok((vertices, triangles))
        }
        _ => bad(
            what,
            format!("mesh `{shown}` has an unsupported format (give an .stl or .obj file)"),
        ),
    }
}

/// Checks a triangle mesh (not empty, finite, indices in range, manifold with consistently
/// oriented triangles) and returns the convex hull of its scaled vertices.
fn hull_of_mesh(
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    scale: &[f64; 3],
    path: &Path,
    what: &str,
) -> Result<SharedShape> {
    let shown = path.display();
    if vertices.is_empty() || triangles.is_empty() {
        return bad(what, format!("mesh `{shown}` is empty (no triangles)"));
    }
    if let Some(v) = vertices.iter().find(|v| !v.iter().all(|c| c.is_finite())) {
        return bad(
            what,
            format!("mesh `{shown}` has a non-finite vertex {v:?}"),
        );
    }
    let n = vertices.len() as u32;
    if triangles.iter().any(|t| t.iter().any(|&i| i >= n)) {
        return bad(
            what,
            format!("mesh `{shown}` has a triangle with a vertex index out of range"),
        );
    }
    let points: Vec<Point3<f64>> = vertices
        .iter()
        .map(|v| Point3::new(v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]))
        .collect();
    let mut mesh = TriMesh::new(points.clone(), triangles)
        .map_err(|e| Error::Collision(format!("{what}: mesh `{shown}`: {e}")))?;
    mesh.set_flags(TriMeshFlags::MERGE_DUPLICATE_VERTICES | TriMeshFlags::HALF_EDGE_TOPOLOGY)
        .map_err(|e| Error::Collision(format!("{what}: mesh `{shown}` is not manifold: {e}")))?;
    SharedShape::convex_hull(&points).ok_or_else(|| {
        Error::Collision(format!(
            "{what}: mesh `{shown}` is flat or degenerate (it has no convex hull with volume)"
        ))
    })
}

/// A rigid transform from a translation and roll–pitch–yaw angles (radians,
/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`), checked finite.
pub fn isometry_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3], what: &str) -> Result<Isometry3<f64>> {
    if !xyz.iter().chain(&rpy).all(|v| v.is_finite()) {
        return bad(
            what,
            format!("origin is not finite (xyz {xyz:?}, rpy {rpy:?})"),
        );
    }
    Ok(crate::model::Frame::from_xyz_rpy(xyz, rpy).to_isometry())
}
