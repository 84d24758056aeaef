//! MJCF (MuJoCo XML) import of the kinematic tree: a base body and tips (bodies, or sites as
//! `site:NAME`) become a [`Robot`]. The reference is `docs/mjcf.md`.
//!
//! ```
//! let text = r#"<mujoco model="one">
//!   <compiler angle="radian"/>
//!   <worldbody>
//!     <body name="link1" pos="0 0 0.1">
//!       <joint name="q1" axis="0 0 1" range="-1 1"/>
//!       <site name="tip" pos="0.5 0 0"/>
//!     </body>
//!   </worldbody>
//! </mujoco>"#;
//! let robot = swarmik::model::mjcf::from_str(text, None, &["site:tip"]).unwrap();
//! assert_eq!(robot.dof(), 1);
//! let pose = &robot.fk(&[std::f64::consts::FRAC_PI_2]).unwrap()[0];
//! assert!((pose.p[1] - 0.5).abs() < 1e-12 && (pose.p[2] - 0.1).abs() < 1e-12);
//! ```
//!
//! What is read: `<compiler angle= eulerseq=>`; bodies' `pos` and orientation (`quat`,
//! `euler`, `axisangle`, `xyaxes`, `zaxis`); hinge and slide joints' `axis`, `pos`, `range`,
//! `limited` and `ref`; `<default>` classes (nested, with `class` and `childclass`) for joints
//! and sites; sites' `pos` and orientation. Everything else (geoms, inertia, actuators,
//! sensors, ...) is ignored. Free and ball joints, `<freejoint>`, `<frame>` and `<include>`
//! are clear errors naming the body.

use crate::error::{Error, Result};
use crate::model::{
    EndEffectorSpec, FixedTransform, Frame, Joint, JointKind, LengthUnit, Motion, Robot, Segment,
};
use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// Reads an MJCF file and builds the robot from body `base` (the world body if `None`) to the
/// `tips` (body names, or `site:NAME`).
pub fn from_file(path: impl AsRef<Path>, base: Option<&str>, tips: &[&str]) -> Result<Robot> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    from_str(&text, base, tips).map_err(|e| match e {
        Error::Mjcf(m) => Error::Mjcf(format!("{}: {m}", path.display())),
        other => other,
    })
}

/// Parses MJCF text and builds the robot from body `base` (the world body if `None`) to the
/// `tips` (body names, or `site:NAME`). With no tips, every leaf body below the base is one.
pub fn from_str(text: &str, base: Option<&str>, tips: &[&str]) -> Result<Robot> {
    let root = parse_xml(text)?;
    if root.tag != "mujoco" {
        return err(format!(
            "the root element is <{}>, not <mujoco>: not an MJCF file",
            root.tag
        ));
    }
    Model::new(&root)?.build(base, tips)
}

fn err<T>(message: String) -> Result<T> {
    Err(Error::Mjcf(message))
}

/// One XML element.
#[derive(Debug, Clone)]
struct El {
    tag: String,
    attrs: Vec<(String, String)>,
    children: Vec<El>,
}

impl El {
    fn attr(&self, k: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(a, _)| a == k)
            .map(|(_, v)| v.as_str())
    }
    fn kids<'a>(&'a self, tag: &'a str) -> impl Iterator<Item = &'a El> + 'a {
        self.children.iter().filter(move |c| c.tag == tag)
    }
}

fn parse_xml(text: &str) -> Result<El> {
    use quick_xml::events::{BytesStart, Event};
    let mut reader = quick_xml::Reader::from_str(text);
    let element = |e: &BytesStart<'_>| -> Result<El> {
        let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        let mut attrs = Vec::new();
        for a in e.attributes() {
            let a = a.map_err(|x| Error::Mjcf(format!("malformed attribute in <{tag}>: {x}")))?;
            let k = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            let v = a
                .unescape_value()
                .map_err(|x| Error::Mjcf(format!("malformed value of `{k}` in <{tag}>: {x}")))?
                .into_owned();
            attrs.push((k, v));
        }
        Ok(El {
            tag,
            attrs,
            children: Vec::new(),
        })
    };
    let mut stack: Vec<El> = Vec::new();
    loop {
        let ev = reader.read_event().map_err(|e| {
            Error::Mjcf(format!(
                "malformed XML near byte {}: {e}",
                reader.buffer_position()
            ))
        })?;
        match ev {
            Event::Start(e) => stack.push(element(&e)?),
            Event::Empty(e) => {
                let el = element(&e)?;
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => return Ok(el),
                }
            }
            Event::End(_) => {
                let Some(el) = stack.pop() else {
                    return err("malformed XML: a closing tag without an opening one".into());
                };
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => return Ok(el),
                }
            }
            Event::Eof => return err("malformed XML: the document ends inside an element".into()),
            _ => {}
        }
    }
}

/// Angle unit and Euler sequence of `<compiler>`.
#[derive(Debug, Clone)]
struct Compiler {
    /// Radians per file angle unit.
    angle: f64,
    eulerseq: [u8; 3],
}

/// An element's attributes, `(name, value)`.
type Attrs = Vec<(String, String)>;

/// `<default>` classes: per class, its parent and its attribute sets per element tag.
#[derive(Debug, Default)]
struct Defaults {
    classes: HashMap<String, (Option<String>, HashMap<String, Attrs>)>,
}

impl Defaults {
    fn read(&mut self, el: &El, parent: Option<&str>) -> Result<()> {
        let name = match (el.attr("class"), parent) {
            (Some(c), _) => c.to_string(),
            (None, None) => "main".to_string(),
            (None, Some(_)) => return err("a nested <default> has no `class`".into()),
        };
        if self.classes.contains_key(&name) {
            return err(format!("default class `{name}` is defined twice"));
        }
        let mut sets = HashMap::new();
        for c in &el.children {
            if c.tag != "default" {
                sets.insert(c.tag.clone(), c.attrs.clone());
            }
        }
        self.classes
            .insert(name.clone(), (parent.map(str::to_string), sets));
        for c in el.kids("default") {
            self.read(c, Some(&name))?;
        }
        Ok(())
    }

    /// Attribute `k` of a `<tag>` element of class `class` (the element's own first).
    fn get<'a>(&'a self, el: &'a El, class: &str, k: &str) -> Option<&'a str> {
        if let Some(v) = el.attr(k) {
            return Some(v);
        }
        let mut cur = Some(class.to_string());
        let mut steps = 0;
        while let Some(c) = cur {
            let (parent, sets) = self.classes.get(&c)?;
            if let Some(v) = sets
                .get(&el.tag)
                .and_then(|a| a.iter().find(|(n, _)| n == k).map(|(_, v)| v.as_str()))
            {
                return Some(v);
            }
            cur = parent.clone();
            steps += 1;
            if steps > self.classes.len() {
                return None;
            }
        }
        None
    }
}

struct Model<'a> {
    world: &'a El,
    compiler: Compiler,
    defaults: Defaults,
    name: String,
}

/// Where a body's frame sits: the segment it is attached to and the offset from it.
type Placed = (Option<usize>, Frame);

impl<'a> Model<'a> {
    fn new(root: &'a El) -> Result<Model<'a>> {
        if root.kids("include").next().is_some() {
            return err("<include> is not supported: merge the included files first".into());
        }
        let mut compiler = Compiler {
            angle: std::f64::consts::PI / 180.0,
            eulerseq: *b"xyz",
        };
        for c in root.kids("compiler") {
            if let Some(a) = c.attr("angle") {
                compiler.angle = match a {
                    "radian" => 1.0,
                    "degree" => std::f64::consts::PI / 180.0,
                    other => {
                        return err(format!(
                            "<compiler angle=\"{other}\">: expected \"radian\" or \"degree\""
                        ))
                    }
                };
            }
            if let Some(s) = c.attr("eulerseq") {
                let b = s.as_bytes();
                let ok = b.len() == 3
                    && b.iter().all(|c| b"xyzXYZ".contains(c))
                    && (0..2).all(|i| !b[i].eq_ignore_ascii_case(&b[i + 1]));
                if !ok {
                    return err(format!(
                        "<compiler eulerseq=\"{s}\">: expected three axes from x, y, z (X, Y, Z), no two consecutive alike"
                    ));
                }
                compiler.eulerseq = [b[0], b[1], b[2]];
            }
        }
        let mut defaults = Defaults::default();
        for d in root.kids("default") {
            defaults.read(d, None)?;
        }
        let mut worlds = root.kids("worldbody");
        let Some(world) = worlds.next() else {
            return err("no <worldbody>".into());
        };
        if worlds.next().is_some() {
            return err("several <worldbody> elements are not supported".into());
        }
        let name = root.attr("model").unwrap_or("mjcf").to_string();
        Ok(Model {
            world,
            compiler,
            defaults,
            name,
        })
    }

    fn numbers(&self, what: &str, text: &str, n: usize) -> Result<Vec<f64>> {
        let v: Vec<f64> = text
            .split_whitespace()
            .map(|t| t.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| Error::Mjcf(format!("{what}: `{text}` is not a list of numbers")))?;
        if v.len() != n {
            return err(format!(
                "{what}: needs {n} numbers, got {} (`{text}`)",
                v.len()
            ));
        }
        if !v.iter().all(|x| x.is_finite()) {
            return err(format!("{what}: `{text}` has a non-finite number"));
        }
        Ok(v)
    }

    /// The frame of a body or site from its `pos` and orientation attributes.
    fn frame_of(&self, el: &El, class: &str, what: &str) -> Result<Frame> {
        let get = |k: &str| self.defaults.get(el, class, k);
        let pos = match get("pos") {
            Some(t) => self.numbers(&format!("{what} `pos`"), t, 3)?,
            None => vec![0.0; 3],
        };
        let given: Vec<&str> = ["quat", "euler", "axisangle", "xyaxes", "zaxis"]
            .into_iter()
            .filter(|k| el.attr(k).is_some())
            .collect();
        if given.len() > 1 {
            return err(format!(
                "{what}: give one orientation, not {}",
                given.join(" and ")
            ));
        }
        let ang = self.compiler.angle;
        let r: Matrix3<f64> = match given.first().copied() {
            None => match get("quat") {
                Some(t) => quat(&self.numbers(&format!("{what} `quat`"), t, 4)?, what)?,
                None => Matrix3::identity(),
            },
            Some("quat") => quat(
                &self.numbers(&format!("{what} `quat`"), el.attr("quat").unwrap_or(""), 4)?,
                what,
            )?,
            Some("euler") => {
                let e = self.numbers(
                    &format!("{what} `euler`"),
                    el.attr("euler").unwrap_or(""),
                    3,
                )?;
                let mut r = Matrix3::identity();
                for (i, &axis) in self.compiler.eulerseq.iter().enumerate() {
                    let u = match axis.to_ascii_lowercase() {
                        b'x' => Vector3::x_axis(),
                        b'y' => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    let ri = *Rotation3::from_axis_angle(&u, e[i] * ang).matrix();
                    // Lower case: axes that turn with the frame (intrinsic); upper case: fixed.
                    r = if axis.is_ascii_lowercase() {
                        r * ri
                    } else {
                        ri * r
                    };
                }
                r
            }
            Some("axisangle") => {
                let v = self.numbers(
                    &format!("{what} `axisangle`"),
                    el.attr("axisangle").unwrap_or(""),
                    4,
                )?;
                let Some(u) = Unit::try_new(Vector3::new(v[0], v[1], v[2]), 1e-12) else {
                    return err(format!("{what}: `axisangle` has a zero axis"));
                };
                *Rotation3::from_axis_angle(&u, v[3] * ang).matrix()
            }
            Some("xyaxes") => {
                let v = self.numbers(
                    &format!("{what} `xyaxes`"),
                    el.attr("xyaxes").unwrap_or(""),
                    6,
                )?;
                let x = Vector3::new(v[0], v[1], v[2]);
                let y = Vector3::new(v[3], v[4], v[5]);
                let (Some(x), true) = (x.try_normalize(1e-12), y.norm() > 1e-12) else {
                    return err(format!("{what}: `xyaxes` has a zero axis"));
                };
                let Some(y) = (y - x * x.dot(&y)).try_normalize(1e-12) else {
                    return err(format!("{what}: `xyaxes` has parallel axes"));
                };
                Matrix3::from_columns(&[x, y, x.cross(&y)])
            }
            _ => {
                let v = self.numbers(
                    &format!("{what} `zaxis`"),
                    el.attr("zaxis").unwrap_or(""),
                    3,
                )?;
                let Some(z) = Unit::try_new(Vector3::new(v[0], v[1], v[2]), 1e-12) else {
                    return err(format!("{what}: `zaxis` is zero"));
                };
                *align_z_to(&z).matrix()
            }
        };
        Ok(Frame::from_parts(&r, &Vector3::new(pos[0], pos[1], pos[2])))
    }

    fn build(&self, base: Option<&str>, tips: &[&str]) -> Result<Robot> {
        // Every body, with its parent (None: the world body) and its class for children.
        let mut bodies: Vec<(&El, Option<usize>, String)> = Vec::new();
        collect(self.world, None, "main", &mut bodies)?;
        let body_index = |name: &str| {
            bodies
                .iter()
                .position(|(b, _, _)| b.attr("name") == Some(name))
        };
        let base_index = match base {
            None | Some("world") | Some("worldbody") => None,
            Some(b) => Some(
                body_index(b)
                    .ok_or_else(|| Error::Mjcf(format!("base body `{b}` is not in the model")))?,
            ),
        };
        let below = |mut i: Option<usize>| -> bool {
            loop {
                if i == base_index {
                    return true;
                }
                match i {
                    None => return false,
                    Some(k) => i = bodies[k].1,
                }
            }
        };
        // Tips: (name, body, site element).
        let mut tip_list: Vec<(String, usize, Option<&El>)> = Vec::new();
        let default_tips: Vec<String>;
        let tips: Vec<&str> = if tips.is_empty() {
            default_tips = (0..bodies.len())
                .filter(|&i| Some(i) != base_index && below(Some(i)))
                .filter(|&i| !bodies.iter().any(|(_, p, _)| *p == Some(i)))
                .map(|i| {
                    bodies[i]
                        .0
                        .attr("name")
                        .map(str::to_string)
                        .unwrap_or_else(|| format!("body{i}"))
                })
                .collect();
            default_tips.iter().map(String::as_str).collect()
        } else {
            tips.to_vec()
        };
        for (k, t) in tips.iter().enumerate() {
            if tips[..k].contains(t) {
                return err(format!("tip `{t}` is given twice"));
            }
            if let Some(site) = t.strip_prefix("site:") {
                let found = bodies.iter().enumerate().find_map(|(i, (b, _, _))| {
                    b.kids("site")
                        .find(|s| s.attr("name") == Some(site))
                        .map(|s| (i, s))
                });
                let Some((i, s)) = found else {
                    return err(format!("tip site `{site}` is not in the model"));
                };
                tip_list.push((site.to_string(), i, Some(s)));
            } else {
                let Some(i) = body_index(t).or_else(|| {
                    t.strip_prefix("body")
                        .and_then(|n| n.parse::<usize>().ok())
                        .filter(|&n| n < bodies.len() && bodies[n].0.attr("name").is_none())
                }) else {
                    return err(format!(
                        "tip body `{t}` is not in the model (a site is given as `site:NAME`)"
                    ));
                };
                tip_list.push((t.to_string(), i, None));
            }
        }
        if tip_list.is_empty() {
            return err("no tip: the base body has no body below it".into());
        }
        // The bodies on the paths base → tips, in document order (MuJoCo's joint order).
        let mut used = vec![false; bodies.len()];
        for (name, b, _) in &tip_list {
            if Some(*b) == base_index {
                return err(format!("tip `{name}` is on the base body itself"));
            }
            if !below(Some(*b)) {
                return err(format!(
                    "tip `{name}` is not below base body `{}`",
                    base.unwrap_or("world")
                ));
            }
            let mut cur = Some(*b);
            while cur != base_index {
                let Some(k) = cur else { break };
                used[k] = true;
                cur = bodies[k].1;
            }
        }
        let mut placed: Vec<Option<Placed>> = vec![None; bodies.len()];
        let mut joints: Vec<Joint> = Vec::new();
        let mut segments: Vec<Segment> = Vec::new();
        for i in 0..bodies.len() {
            if !used[i] {
                continue;
            }
            let (el, parent, _) = &bodies[i];
            let bname = el
                .attr("name")
                .map(|n| format!("body `{n}`"))
                .unwrap_or_else(|| format!("body {i} (unnamed)"));
            let (mut seg, off) = match parent {
                p if *p == base_index => (None, Frame::IDENTITY),
                Some(p) => placed[*p].ok_or_else(|| {
                    Error::Mjcf(format!("internal: the parent of {bname} is not placed"))
                })?,
                None => (None, Frame::IDENTITY),
            };
            // The body's own class (for its attributes) is its parent's childclass.
            let own_class = match parent {
                Some(p) => bodies[*p].2.clone(),
                None => "main".to_string(),
            };
            let class = el.attr("class").unwrap_or(&own_class).to_string();
            if el.attr("class").is_some() && !self.defaults.classes.contains_key(&class) {
                return err(format!("{bname}: unknown class `{class}`"));
            }
            let mut off = off.compose(&self.frame_of(el, &class, &bname)?);
            for c in &el.children {
                match c.tag.as_str() {
                    "freejoint" => {
                        return err(format!(
                            "{bname} has a free joint: only hinge and slide joints are supported (fix the base in the model)"
                        ))
                    }
                    "frame" => {
                        return err(format!("{bname}: <frame> elements are not supported"))
                    }
                    "joint" => {}
                    _ => continue,
                }
                let jclass = c.attr("class").unwrap_or(&bodies[i].2).to_string();
                if c.attr("class").is_some() && !self.defaults.classes.contains_key(&jclass) {
                    return err(format!("{bname}: joint class `{jclass}` is unknown"));
                }
                let get = |k: &str| self.defaults.get(c, &jclass, k);
                let jname = match c.attr("name") {
                    Some(n) => n.to_string(),
                    None => format!("joint{}", joints.len() + 1),
                };
                let what = format!("joint `{jname}` of {bname}");
                let kind = match get("type").unwrap_or("hinge") {
                    "hinge" => JointKind::Revolute,
                    "slide" => JointKind::Prismatic,
                    other => {
                        return err(format!(
                            "{what} is a {other} joint: only hinge and slide joints are supported"
                        ))
                    }
                };
                if joints.iter().any(|j| j.name == jname) {
                    return err(format!("{what}: duplicate joint name"));
                }
                let axis = match get("axis") {
                    Some(t) => self.numbers(&format!("{what} `axis`"), t, 3)?,
                    None => vec![0.0, 0.0, 1.0],
                };
                let Some(axis) = Unit::try_new(Vector3::new(axis[0], axis[1], axis[2]), 1e-12)
                else {
                    return err(format!("{what} has a zero axis"));
                };
                let pos = match get("pos") {
                    Some(t) => self.numbers(&format!("{what} `pos`"), t, 3)?,
                    None => vec![0.0; 3],
                };
                let unit = if kind == JointKind::Revolute {
                    self.compiler.angle
                } else {
                    1.0
                };
                let reference = match get("ref") {
                    Some(t) => self.numbers(&format!("{what} `ref`"), t, 1)?[0] * unit,
                    None => 0.0,
                };
                let limited = match get("limited") {
                    None | Some("auto") => get("range").is_some(),
                    Some("true") => true,
                    Some("false") => false,
                    Some(o) => {
                        return err(format!(
                            "{what}: `limited=\"{o}\"`: expected true, false or auto"
                        ))
                    }
                };
                let (lower, upper) = if limited {
                    let Some(t) = get("range") else {
                        return err(format!("{what} is limited but has no `range`"));
                    };
                    let r = self.numbers(&format!("{what} `range`"), t, 2)?;
                    if r[0] >= r[1] {
                        return err(format!(
                            "{what} has `range=\"{t}\"`: the lower end must be below the upper"
                        ));
                    }
                    (r[0] * unit, r[1] * unit)
                } else if kind == JointKind::Revolute {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                } else {
                    return err(format!("{what} is an unlimited slide joint: give `range`"));
                };
                let a = align_z_to(&axis);
                let p = Vector3::new(pos[0], pos[1], pos[2]);
                let af = Frame::from_parts(a.matrix(), &p);
                let pre = off.compose(&af);
                let post = Frame::from_parts(&a.matrix().transpose(), &Vector3::zeros())
                    .compose(&Frame::from_parts(&Matrix3::identity(), &(-p)));
                let post = if post == Frame::IDENTITY {
                    FixedTransform::Identity
                } else {
                    FixedTransform::General(post)
                };
                let index = joints.len();
                joints.push(Joint {
                    name: jname.clone(),
                    kind,
                    lower,
                    upper,
                });
                // MuJoCo measures a joint from its `ref`: the motion is q − ref.
                let (theta, d, motion) = match kind {
                    JointKind::Revolute => (-reference, 0.0, Motion::Revolute(index)),
                    JointKind::Prismatic => (0.0, -reference, Motion::Prismatic(index)),
                };
                segments.push(Segment::new(
                    jname,
                    seg,
                    FixedTransform::General(pre),
                    theta,
                    d,
                    motion,
                    post,
                ));
                seg = Some(segments.len() - 1);
                off = Frame::IDENTITY;
            }
            placed[i] = Some((seg, off));
        }
        let mut ees = Vec::new();
        for (name, b, site) in &tip_list {
            let (seg, mut tool) = placed[*b]
                .ok_or_else(|| Error::Mjcf(format!("internal: tip `{name}` is not placed")))?;
            if let Some(s) = site {
                let sclass = s.attr("class").unwrap_or(&bodies[*b].2).to_string();
                tool = tool.compose(&self.frame_of(s, &sclass, &format!("site `{name}`"))?);
            }
            let (segment, tool) = match seg {
                Some(s) => (s, tool),
                None => {
                    segments.push(Segment::new(
                        name.clone(),
                        None,
                        FixedTransform::General(tool),
                        0.0,
                        0.0,
                        Motion::Fixed,
                        FixedTransform::Identity,
                    ));
                    (segments.len() - 1, Frame::IDENTITY)
                }
            };
            ees.push(EndEffectorSpec {
                name: name.clone(),
                segment,
                tool,
            });
        }
        if joints.is_empty() {
            return err(format!(
                "no hinge or slide joint between base `{}` and the tips",
                base.unwrap_or("world")
            ));
        }
        let robot = Robot::try_new(
            self.name.clone(),
            LengthUnit::Metre,
            joints,
            segments,
            ees,
            Frame::IDENTITY,
        )
        .map_err(|e| Error::Mjcf(e.to_string()))?;
        let tips: Vec<&str> = tip_list.iter().map(|t| t.0.as_str()).collect();
        Ok(robot.with_description(format!(
            "imported from MJCF: base `{}`, tips {tips:?}",
            base.unwrap_or("world")
        )))
    }
}

/// Every body below `el` in document order: (element, parent body, class its children use).
fn collect<'a>(
    el: &'a El,
    parent: Option<usize>,
    class: &str,
    out: &mut Vec<(&'a El, Option<usize>, String)>,
) -> Result<()> {
    for c in &el.children {
        match c.tag.as_str() {
            "body" => {
                let child_class = c.attr("childclass").unwrap_or(class).to_string();
                out.push((c, parent, child_class.clone()));
                let me = out.len() - 1;
                collect(c, Some(me), &child_class, out)?;
            }
            "frame" => {
                return err(format!(
                    "<frame> elements are not supported ({})",
                    c.attr("name").unwrap_or("unnamed")
                ))
            }
            _ => {}
        }
    }
    Ok(())
}

/// A rotation from MuJoCo's `quat = "w x y z"` (normalised, as MuJoCo does).
fn quat(q: &[f64], what: &str) -> Result<Matrix3<f64>> {
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n < 1e-12 {
        return err(format!("{what}: `quat` is zero"));
    }
    let uq = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]));
    Ok(*uq.to_rotation_matrix().matrix())
}

/// A rotation `A` with `A·ẑ = axis`: the shortest turn.
fn align_z_to(axis: &Unit<Vector3<f64>>) -> Rotation3<f64> {
    let z = Vector3::z();
    let cross = z.cross(axis);
    let (sin, cos) = (cross.norm(), z.dot(axis));
    if sin == 0.0 {
        if cos > 0.0 {
            return Rotation3::identity();
        }
        return Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    }
    Rotation3::from_axis_angle(&Unit::new_unchecked(cross / sin), sin.atan2(cos))
}
