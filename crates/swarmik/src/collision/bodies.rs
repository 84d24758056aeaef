//! The robot's collision bodies: one per link that has geometry, each attached to the segment
//! that moves it.
//!
//! * From a URDF file ([`RobotGeometry::from_urdf_file`]): every `<collision>` element of a
//!   link the model moves, with its `<origin>`. A link reached from its moving joint's child
//!   link through fixed joints (a flange, a tool) is attached to that segment with the fixed
//!   joints' transforms; links below the base reached only through fixed joints are attached to
//!   the base. Links the model does not contain (not below the base, or beyond a moving joint
//!   that is on no base→tip path) carry no geometry.
//! * From a robot file ([`RobotGeometry::from_robot_file`]): a row with
//!   `collision = { radius = R }` gets a capsule of radius `R` from the origin of the frame the
//!   row starts from (the previous row's frame, or the base) to the origin of the row's own
//!   frame. Its ends are placed from the FK frames every time, so the capsule follows any
//!   convention and a prismatic row's changing length.

use super::geometry::{isometry_xyz_rpy, ShapeSpec};
use crate::error::{Error, Result};
use crate::model::{Robot, RobotFile};
use nalgebra::Isometry3;
use parry3d_f64::shape::SharedShape;
use std::collections::HashMap;
use std::path::Path;

/// How one part of a body is placed.
#[derive(Clone)]
pub enum Placement {
    /// A shape fixed in the frame of a segment (`None`: the robot's base frame).
    Rigid {
        /// The segment it moves with.
        segment: Option<usize>,
        /// Segment frame → shape frame.
        offset: Isometry3<f64>,
        /// The shape.
        shape: SharedShape,
        /// Centre of a sphere bounding the shape, in the shape's frame.
        bound_centre: nalgebra::Point3<f64>,
        /// Radius of that sphere.
        bound_radius: f64,
    },
    /// A capsule between the origins of two segment frames (`from = None`: the base frame).
    Capsule {
        /// The frame the capsule starts at.
        from: Option<usize>,
        /// The frame it ends at.
        to: usize,
        /// Its radius.
        radius: f64,
    },
}

impl std::fmt::Debug for Placement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Placement::Rigid {
                segment,
                offset,
                shape,
                ..
            } => f
                .debug_struct("Rigid")
                .field("segment", segment)
                .field("offset", offset)
                .field("shape", &shape.shape_type())
                .finish(),
            Placement::Capsule { from, to, radius } => f
                .debug_struct("Capsule")
                .field("from", from)
                .field("to", to)
                .field("radius", radius)
                .finish(),
        }
    }
}

/// One collision body of the robot (a link with geometry).
#[derive(Debug, Clone)]
pub struct Body {
    /// The link's (or DH row's) name.
    pub name: String,
    /// The segment it moves with (`None`: fixed to the base).
    pub segment: Option<usize>,
    /// The body this one hangs from in the link tree (the nearest ancestor with geometry),
    /// which makes the pair adjacent.
    pub parent: Option<usize>,
    /// Its shapes.
    pub parts: Vec<Placement>,
}

/// The collision geometry of a robot: its bodies in link-tree order.
#[derive(Debug, Clone, Default)]
pub struct RobotGeometry {
    /// The bodies.
    pub bodies: Vec<Body>,
}

fn bound_of(shape: &SharedShape) -> (nalgebra::Point3<f64>, f64) {
    let b = shape.compute_local_bounding_sphere();
    (b.center, b.radius)
}

/// A rigid part from a built shape and the element's origin in the segment frame.
pub(crate) fn rigid_part(
    segment: Option<usize>,
    origin: Isometry3<f64>,
    spec: &ShapeSpec,
    what: &str,
) -> Result<Placement> {
    let built = spec.build(what)?;
    let (bound_centre, bound_radius) = bound_of(&built.shape);
    Ok(Placement::Rigid {
        segment,
        offset: origin * built.local,
        shape: built.shape,
        bound_centre,
        bound_radius,
    })
}

impl RobotGeometry {
    /// Whether the robot has any collision geometry.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Index of the body named `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The geometry of a robot built from the URDF text `text` by [`crate::model::urdf`]; mesh file
    /// names are resolved against `dir` (the URDF's directory).
    pub fn from_urdf_str(text: &str, dir: &Path, robot: &Robot) -> Result<RobotGeometry> {
        let urdf = urdf_rs::read_from_string(text)
            .map_err(|e| Error::Urdf(format!("cannot parse the URDF: {e}")))?;
        let segment_of: HashMap<&str, usize> = robot
            .segments()
            .iter()
            .enumerate()
            .map(|(i, s)| (s.name.as_str(), i))
            .collect();
        let parent_joint: HashMap<&str, &urdf_rs::Joint> = urdf
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        // The model's base link: the root reached by walking up from any segment's link.
        let base = robot.segments().first().and_then(|s| {
            let mut cur = s.name.as_str();
            let mut steps = 0;
            while let Some(j) = parent_joint.get(cur) {
                if steps > urdf.joints.len() {
                    return None;
                }
                steps += 1;
                cur = j.parent.link.as_str();
            }
            Some(cur.to_string())
        });
        // Where each link is attached: (segment, offset), following fixed joints up to a
        // segment's link or the base link.
        let attach = |link: &str| -> Option<(Option<usize>, Isometry3<f64>)> {
            let mut offset = Isometry3::identity();
            let mut cur = link;
            for _ in 0..=urdf.joints.len() {
                if let Some(&s) = segment_of.get(cur) {
                    // A tip with only fixed joints above it is a fixed segment of the model.
                    return Some((Some(s), offset));
                }
                if base.as_deref() == Some(cur) {
                    return Some((None, offset));
                }
                let j = parent_joint.get(cur)?;
                if j.joint_type != urdf_rs::JointType::Fixed {
                    return None;
                }
                let o =
                    crate::model::Frame::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0).to_isometry();
                offset = o * offset;
                cur = j.parent.link.as_str();
            }
            None
        };
        let mut bodies: Vec<Body> = Vec::new();
        let mut body_of_link: HashMap<&str, usize> = HashMap::new();
        // Links in tree order: parents first (sort by depth).
        let depth = |l: &str| {
            let (mut d, mut cur) = (0usize, l);
            while let Some(j) = parent_joint.get(cur) {
                d += 1;
                cur = j.parent.link.as_str();
                if d > urdf.joints.len() {
                    break;
                }
            }
            d
        };
        let mut links: Vec<&urdf_rs::Link> = urdf.links.iter().collect();
        links.sort_by_key(|l| depth(&l.name));
        for link in links {
            if link.collision.is_empty() {
                continue;
            }
            let Some((segment, offset)) = attach(&link.name) else {
                continue;
            };
            let mut parts = Vec::new();
            for (k, c) in link.collision.iter().enumerate() {
                let what = format!("link `{}` collision {}", link.name, k + 1);
                let origin = isometry_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0, &what)?;
                let spec = match &c.geometry {
                    urdf_rs::Geometry::Box { size } => ShapeSpec::Box { size: size.0 },
                    urdf_rs::Geometry::Sphere { radius } => ShapeSpec::Sphere { radius: *radius },
                    urdf_rs::Geometry::Cylinder { radius, length } => ShapeSpec::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Capsule { radius, length } => ShapeSpec::Capsule {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Mesh { filename, scale } => ShapeSpec::Mesh {
                        path: resolve_mesh(filename, dir, &what)?,
                        scale: scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]),
                    },
                };
                parts.push(rigid_part(segment, offset * origin, &spec, &what)?);
            }
            // The nearest ancestor link with geometry.
            let mut parent = None;
            let mut cur = link.name.as_str();
            while let Some(j) = parent_joint.get(cur) {
                cur = j.parent.link.as_str();
                if let Some(&b) = body_of_link.get(cur) {
                    parent = Some(b);
                    break;
                }
            }
            body_of_link.insert(link.name.as_str(), bodies.len());
            bodies.push(Body {
                name: link.name.clone(),
                segment,
                parent,
                parts,
            });
        }
        Ok(RobotGeometry { bodies })
    }

    /// [`RobotGeometry::from_urdf_str`] for a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>, robot: &Robot) -> Result<RobotGeometry> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_urdf_str(&text, dir, robot).map_err(|e| match e {
            Error::Urdf(m) => Error::Urdf(format!("{}: {m}", path.display())),
            Error::Collision(m) => Error::Collision(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// The capsules of a robot file's rows with `collision = { radius = R }` (the robot built
    /// from that file by [`RobotFile::build`]).
    pub fn from_robot_file(file: &RobotFile, robot: &Robot) -> Result<RobotGeometry> {
        let rows: Vec<(String, &crate::model::RowSpec)> = if file.chains.is_empty() {
            file.joints
                .iter()
                .enumerate()
                .map(|(i, r)| (format!("chain_{}", i + 1), r))
                .collect()
        } else {
            file.chains
                .iter()
                .flat_map(|c| {
                    c.joints
                        .iter()
                        .enumerate()
                        .map(move |(i, r)| (format!("{}_{}", c.name, i + 1), r))
                })
                .collect()
        };
        let mut bodies = Vec::new();
        let mut body_of_segment: HashMap<usize, usize> = HashMap::new();
        let mut specs: Vec<(usize, f64, String)> = Vec::new();
        for (default_name, row) in rows {
            let Some(c) = &row.collision else { continue };
            let name = row.name.clone().unwrap_or(default_name);
            let matches: Vec<usize> = robot
                .segments()
                .iter()
                .enumerate()
                .filter(|(_, s)| s.name == name)
                .map(|(i, _)| i)
                .collect();
            let seg = match matches.as_slice() {
                [s] => *s,
                _ => {
                    return Err(Error::Collision(format!(
                        "robot `{}`: row `{name}` with a collision capsule does not name exactly one segment",
                        file.name
                    )))
                }
            };
            let what = format!("robot `{}` row `{name}`", file.name);
            super::geometry::ShapeSpec::Sphere { radius: c.radius }.build(&what)?;
            specs.push((seg, c.radius, name));
        }
        specs.sort_by_key(|s| s.0);
        for (seg, radius, name) in specs {
            let from = robot.segments()[seg].parent;
            let mut parent = None;
            let mut cur = from;
            while let Some(s) = cur {
                if let Some(&b) = body_of_segment.get(&s) {
                    parent = Some(b);
                    break;
                }
                cur = robot.segments()[s].parent;
            }
            body_of_segment.insert(seg, bodies.len());
            bodies.push(Body {
                name,
                segment: Some(seg),
                parent,
                parts: vec![Placement::Capsule {
                    from,
                    to: seg,
                    radius,
                }],
            });
        }
        Ok(RobotGeometry { bodies })
    }
}

/// A URDF mesh file name as a path: `file://` URIs and plain paths (relative to the URDF's
/// directory); `package://` URIs cannot be resolved without a ROS package index.
fn resolve_mesh(filename: &str, dir: &Path, what: &str) -> Result<std::path::PathBuf> {
    if let Some(rest) = filename.strip_prefix("file://") {
        return Ok(std::path::PathBuf::from(rest));
    }
    if filename.starts_with("package://") {
        return Err(Error::Collision(format!(
            "{what}: mesh `{filename}`: package:// URIs are not resolved; give a path relative to the URDF file"
        )));
    }
    let p = Path::new(filename);
    Ok(if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    })
}
