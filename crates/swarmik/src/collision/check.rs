//! Clearance queries: the robot's bodies posed by FK, against the scene's obstacles and each
//! other (the pairs the allowed-collision set does not exempt), by parry3d.
//!
//! Every pair first gets a lower bound from the two shapes' bounding spheres
//! (`|c₁ − c₂| − r₁ − r₂`); pairs are then measured exactly in increasing order of that bound,
//! and the search stops at the first pair whose bound is not below the closest distance found
//! so far — so the minimum is exact while most pairs cost one subtraction. Distances are
//! signed: `parry3d`'s contact query gives the separation of disjoint shapes and minus the
//! penetration depth of intersecting ones.

use super::acm::AllowedCollisions;
use super::bodies::{Placement, RobotGeometry};
use super::scene::Scene;
use crate::error::{Error, Result};
use crate::kinematics::FkWorkspace;
use crate::model::{Frame, Motion, Robot};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::Contact;
use parry3d_f64::shape::{Capsule, Shape};
use serde::{Deserialize, Serialize};

/// What the second member of a checked pair is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Other {
    /// A part of another robot body (flat part index).
    Part(usize),
    /// A scene obstacle.
    Obstacle(usize),
}

#[derive(Debug, Clone, Copy)]
struct Pair {
    a: usize,
    b: Other,
}

/// A robot with collision geometry in a scene: the pairs to check and the clearance to keep.
#[derive(Debug, Clone)]
pub struct CollisionModel {
    geometry: RobotGeometry,
    scene: Scene,
    /// `(body, part)` of every flat part index.
    parts: Vec<(usize, usize)>,
    pairs: Vec<Pair>,
    clearance: f64,
    self_collision: bool,
    /// The joints that move each segment (its ancestors' and its own).
    segment_joints: Vec<Vec<(usize, usize)>>,
    /// Axis-aligned bounding box of every obstacle, base frame (`[min, max]`).
    obstacle_boxes: Vec<[Point3<f64>; 2]>,
    /// The robot's closed-form branch generator, if it has one.
    closed_form: Option<super::solve::ClosedForm>,
}

/// The clearance of one joint vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClearanceReport {
    /// `min_clearance ≥ clearance` (the required clearance of the model).
    pub collision_free: bool,
    /// The smallest signed distance over the checked pairs (robot unit; negative = penetration
    /// depth); `None` when no pair is checked.
    pub min_clearance: Option<f64>,
    /// The pair at `min_clearance`: a robot link and an obstacle or another link.
    pub closest_pair: Option<[String; 2]>,
}

/// The closest checked pair found by [`CollisionModel::closest`].
#[derive(Debug, Clone, Copy)]
pub struct Closest {
    pair: usize,
    /// Signed distance (negative = penetration depth).
    pub distance: f64,
    contact: Contact,
}

#[derive(Debug, Clone, Copy)]
struct Posed {
    iso: Isometry3<f64>,
    capsule: Option<Capsule>,
    centre: Point3<f64>,
    radius: f64,
}

/// Scratch space for the queries of one thread.
#[derive(Debug, Clone)]
pub struct CollisionWorkspace {
    fk: FkWorkspace,
    ees: Vec<Frame>,
    posed: Vec<Posed>,
    order: Vec<(f64, u32)>,
    /// The pair [`CollisionModel::collides`] found last (checked first next time).
    last_hit: Option<u32>,
}

/// A frame as an isometry (the FK frames are orthonormal to rounding).
pub(crate) fn frame_iso(f: &Frame) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(f.rotation_matrix());
    Isometry3::from_parts(
        Translation3::from(f.translation()),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

impl CollisionModel {
    /// The model of `robot` with `geometry` in `scene`: every body against every obstacle
    /// (except the links an obstacle allows), and, with `self_collision`, every pair of bodies
    /// that `allowed` does not exempt. Success will need every checked distance `≥ clearance`
    /// (robot unit, `≥ 0`).
    pub fn new(
        robot: &Robot,
        geometry: RobotGeometry,
        scene: Scene,
        allowed: Option<&AllowedCollisions>,
        self_collision: bool,
        clearance: f64,
    ) -> Result<CollisionModel> {
        if !(clearance.is_finite() && clearance >= 0.0) {
            return Err(Error::Collision(format!(
                "the clearance must be a finite number ≥ 0, got {clearance}"
            )));
        }
        for b in &geometry.bodies {
            let bad_segment = |s: usize| s >= robot.segments().len();
            let ok = b.segment.is_none_or(|s| !bad_segment(s))
                && b.parts.iter().all(|p| match p {
                    Placement::Rigid { segment, .. } => segment.is_none_or(|s| !bad_segment(s)),
                    Placement::Capsule { from, to, .. } => {
                        !bad_segment(*to) && from.is_none_or(|s| !bad_segment(s))
                    }
                });
            if !ok {
                return Err(Error::Collision(format!(
                    "body `{}` refers to a segment robot `{}` does not have",
                    b.name,
                    robot.name()
                )));
            }
        }
        let mut parts = Vec::new();
        let mut first_part = Vec::with_capacity(geometry.bodies.len());
        for (bi, b) in geometry.bodies.iter().enumerate() {
            first_part.push(parts.len());
            for pi in 0..b.parts.len() {
                parts.push((bi, pi));
            }
        }
        let mut pairs = Vec::new();
        for (oi, o) in scene.obstacles.iter().enumerate() {
            for (fp, &(bi, _)) in parts.iter().enumerate() {
                if !o.allowed_bodies.contains(&bi) {
                    pairs.push(Pair {
                        a: fp,
                        b: Other::Obstacle(oi),
                    });
                }
            }
        }
        if self_collision {
            let n = geometry.bodies.len();
            for i in 0..n {
                for j in i + 1..n {
                    if allowed.is_some_and(|a| {
                        a.allows(&geometry.bodies[i].name, &geometry.bodies[j].name)
                    }) {
                        continue;
                    }
                    for pa in 0..geometry.bodies[i].parts.len() {
                        for pb in 0..geometry.bodies[j].parts.len() {
                            pairs.push(Pair {
                                a: first_part[i] + pa,
                                b: Other::Part(first_part[j] + pb),
                            });
                        }
                    }
                }
            }
        }
        let mut segment_joints: Vec<Vec<(usize, usize)>> =
            Vec::with_capacity(robot.segments().len());
        for s in robot.segments() {
            let mut js = s
                .parent
                .map_or_else(Vec::new, |p| segment_joints[p].clone());
            if let Some(j) = s.motion.joint() {
                js.push((segment_joints.len(), j));
            }
            segment_joints.push(js);
        }
        let obstacle_boxes = scene
            .obstacles
            .iter()
            .map(|o| {
                let b = o.shape.compute_aabb(&o.pose);
                [b.mins, b.maxs]
            })
            .collect();
        Ok(CollisionModel {
            geometry,
            scene,
            parts,
            pairs,
            clearance,
            self_collision,
            segment_joints,
            obstacle_boxes,
            closed_form: super::solve::ClosedForm::of(robot),
        })
    }

    /// The closed-form branch generator of the robot the model was built for.
    pub(crate) fn closed_form(&self) -> Option<&super::solve::ClosedForm> {
        self.closed_form.as_ref()
    }

    /// The robot's bodies.
    pub fn geometry(&self) -> &RobotGeometry {
        &self.geometry
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The clearance every checked pair must keep (robot unit).
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// Whether pairs of robot bodies are checked.
    pub fn self_collision(&self) -> bool {
        self.self_collision
    }

    /// Number of checked part pairs.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// A workspace for `robot`.
    pub fn workspace(&self, robot: &Robot) -> CollisionWorkspace {
        let posed = Posed {
            iso: Isometry3::identity(),
            capsule: None,
            centre: Point3::origin(),
            radius: 0.0,
        };
        CollisionWorkspace {
            fk: FkWorkspace::new(robot),
            ees: vec![Frame::IDENTITY; robot.end_effectors().len()],
            posed: vec![posed; self.parts.len()],
            order: Vec::with_capacity(self.pairs.len()),
            last_hit: None,
        }
    }

    /// Places every part for joint vector `q` (`robot.dof()` finite values, not checked).
    pub fn pose(&self, robot: &Robot, q: &[f64], ws: &mut CollisionWorkspace) {
        robot.fk_into(q, &mut ws.fk, &mut ws.ees);
        let frames = ws.fk.segment_frames();
        let base = robot.base();
        for (fp, &(bi, pi)) in self.parts.iter().enumerate() {
            let out = &mut ws.posed[fp];
            match &self.geometry.bodies[bi].parts[pi] {
                Placement::Rigid {
                    segment,
                    offset,
                    bound_centre,
                    bound_radius,
                    ..
                } => {
                    let f = segment.map_or(base, |s| &frames[s]);
                    out.iso = frame_iso(f) * offset;
                    out.capsule = None;
                    out.centre = out.iso * bound_centre;
                    out.radius = *bound_radius;
                }
                Placement::Capsule { from, to, radius } => {
                    let a = Point3::from(from.map_or(base.p, |s| frames[s].p));
                    let b = Point3::from(frames[*to].p);
                    out.iso = Isometry3::identity();
                    out.capsule = Some(Capsule::new(a, b, *radius));
                    out.centre = nalgebra::center(&a, &b);
                    out.radius = 0.5 * (b - a).norm() + radius;
                }
            }
        }
    }

    fn shape_of<'a>(&'a self, posed: &'a Posed, fp: usize) -> &'a dyn Shape {
        if let Some(c) = &posed.capsule {
            return c;
        }
        let (bi, pi) = self.parts[fp];
        match &self.geometry.bodies[bi].parts[pi] {
            Placement::Rigid { shape, .. } => shape.as_ref(),
            // Unreachable: a capsule part always has its posed capsule.
            Placement::Capsule { .. } => posed.capsule.as_ref().map_or(&EMPTY_BALL, |c| c),
        }
    }

    /// A lower bound of the signed distance of pair `k` for the posed parts `posed`: the two
    /// bounding spheres' gap, and for an obstacle also the gap between the part's bounding
    /// sphere and the obstacle's bounding box (a large flat table's sphere says little).
    fn lower_bound(&self, posed: &[Posed], k: usize) -> f64 {
        let p = self.pairs[k];
        let a = &posed[p.a];
        match p.b {
            Other::Part(b) => {
                let b = &posed[b];
                (a.centre - b.centre).norm() - a.radius - b.radius
            }
            Other::Obstacle(o) => {
                let ob = &self.scene.obstacles[o];
                let sphere = (a.centre - ob.bound_centre).norm() - a.radius - ob.bound_radius;
                // The signed distance from the sphere's centre to the box (minus the depth to
                // the nearest face inside): penetration depth only grows with the shapes, so
                // it minus the radius bounds the signed distance from below.
                let [lo, hi] = &self.obstacle_boxes[o];
                let (mut d2, mut inside) = (0.0, f64::INFINITY);
                for i in 0..3 {
                    let c = a.centre[i];
                    let e = (lo[i] - c).max(c - hi[i]);
                    if e > 0.0 {
                        d2 += e * e;
                    }
                    inside = inside.min(-e);
                }
                let sd = if d2 > 0.0 { d2.sqrt() } else { -inside };
                sphere.max(sd - a.radius)
            }
        }
    }

    /// The two posed shapes of pair `k`.
    fn pair_shapes<'a>(
        &'a self,
        posed: &'a [Posed],
        k: usize,
    ) -> (
        &'a Isometry3<f64>,
        &'a dyn Shape,
        &'a Isometry3<f64>,
        &'a dyn Shape,
    ) {
        let p = self.pairs[k];
        let a = &posed[p.a];
        let sa = self.shape_of(a, p.a);
        match p.b {
            Other::Part(b) => {
                let pb = &posed[b];
                (&a.iso, sa, &pb.iso, self.shape_of(pb, b))
            }
            Other::Obstacle(o) => {
                let o = &self.scene.obstacles[o];
                (&a.iso, sa, &o.pose, o.shape.as_ref())
            }
        }
    }

    /// Whether some checked pair is closer than `below` (`≥ 0`) for the pose set by
    /// [`CollisionModel::pose`]: pairs whose lower bound is below `below` are measured by
    /// parry3d's distance query (GJK, no penetration depth) until one is closer, the pair hit
    /// last time first. A pair at distance 0 (touching or intersecting) counts as closer, so
    /// `false` implies [`CollisionModel::closest`]`(ws, below)` is `None` up to rounding; the
    /// solver tests candidates with it and verifies its answer exactly.
    pub fn collides(&self, ws: &mut CollisionWorkspace, below: f64) -> bool {
        let hit = |k: usize, posed: &[Posed]| -> bool {
            if self.lower_bound(posed, k) >= below.max(f64::MIN_POSITIVE) {
                return false;
            }
            let (ia, sa, ib, sb) = self.pair_shapes(posed, k);
            match parry3d_f64::query::distance(ia, sa, ib, sb) {
                Ok(d) => d < below || d <= 0.0,
                Err(_) => true,
            }
        };
        if let Some(k) = ws.last_hit {
            if (k as usize) < self.pairs.len() && hit(k as usize, &ws.posed) {
                return true;
            }
        }
        for k in 0..self.pairs.len() {
            if Some(k as u32) != ws.last_hit && hit(k, &ws.posed) {
                ws.last_hit = Some(k as u32);
                return true;
            }
        }
        false
    }

    /// The closest checked pair whose signed distance is below `below`, for the pose set by
    /// [`CollisionModel::pose`]; `None` if every pair is at least `below` apart (or there are no
    /// pairs). `below = f64::INFINITY` gives the exact minimum over all pairs.
    pub fn closest(&self, ws: &mut CollisionWorkspace, below: f64) -> Option<Closest> {
        ws.order.clear();
        for k in 0..self.pairs.len() {
            let lb = self.lower_bound(&ws.posed, k);
            if lb < below {
                ws.order.push((lb, k as u32));
            }
        }
        ws.order
            .sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut best: Option<Closest> = None;
        let mut limit = below;
        for &(lb, k) in &ws.order {
            if lb >= limit {
                break;
            }
            let p = self.pairs[k as usize];
            let a = &ws.posed[p.a];
            let sa = self.shape_of(a, p.a);
            let (iso_b, sb, ub) = match p.b {
                Other::Part(b) => {
                    let pb = &ws.posed[b];
                    (
                        pb.iso,
                        self.shape_of(pb, b),
                        (a.centre - pb.centre).norm() + a.radius + pb.radius,
                    )
                }
                Other::Obstacle(o) => {
                    let o = &self.scene.obstacles[o];
                    (
                        o.pose,
                        o.shape.as_ref(),
                        (a.centre - o.bound_centre).norm() + a.radius + o.bound_radius,
                    )
                }
            };
            // The prediction distance: contacts up to it are reported; no two points of the
            // pair are further apart than `ub`.
            let prediction = limit.min(ub).max(0.0);
            match parry3d_f64::query::contact(&a.iso, sa, &iso_b, sb, prediction) {
                Ok(Some(c)) if c.dist < limit => {
                    limit = c.dist;
                    best = Some(Closest {
                        pair: k as usize,
                        distance: c.dist,
                        contact: c,
                    });
                }
                Ok(_) => {}
                Err(_) => {
                    // Every shape built here is convex, which parry3d supports; a pair it
                    // cannot measure is reported as a collision rather than passed.
                    let c = Contact::new(
                        a.centre,
                        a.centre,
                        Vector3::x_axis(),
                        -Vector3::x_axis(),
                        f64::NEG_INFINITY,
                    );
                    return Some(Closest {
                        pair: k as usize,
                        distance: f64::NEG_INFINITY,
                        contact: c,
                    });
                }
            }
        }
        best
    }

    /// Calls `f` with the body name, pose and shape of every robot part placed by
    /// [`CollisionModel::pose`] (e.g. to draw the robot), in body order.
    pub fn for_each_part(
        &self,
        ws: &CollisionWorkspace,
        mut f: impl FnMut(&str, &Isometry3<f64>, &dyn Shape),
    ) {
        for (fp, &(bi, _)) in self.parts.iter().enumerate() {
            let p = &ws.posed[fp];
            f(&self.geometry.bodies[bi].name, &p.iso, self.shape_of(p, fp));
        }
    }

    /// The names of a pair: the robot link, then the obstacle or the other link.
    pub fn pair_names(&self, c: &Closest) -> [String; 2] {
        let p = self.pairs[c.pair];
        let a = self.geometry.bodies[self.parts[p.a].0].name.clone();
        let b = match p.b {
            Other::Part(b) => self.geometry.bodies[self.parts[b].0].name.clone(),
            Other::Obstacle(o) => self.scene.obstacles[o].name.clone(),
        };
        [a, b]
    }

    /// The exact clearance of joint vector `q` (checked: length and finiteness).
    pub fn check(
        &self,
        robot: &Robot,
        q: &[f64],
        ws: &mut CollisionWorkspace,
    ) -> Result<ClearanceReport> {
        robot.check_joints_ignoring_limits(q)?;
        self.pose(robot, q, ws);
        Ok(self.report(ws))
    }

    /// The clearance report for the pose set by [`CollisionModel::pose`].
    pub fn report(&self, ws: &mut CollisionWorkspace) -> ClearanceReport {
        match self.closest(ws, f64::INFINITY) {
            None => ClearanceReport {
                collision_free: true,
                min_clearance: None,
                closest_pair: None,
            },
            Some(c) => ClearanceReport {
                collision_free: c.distance >= self.clearance,
                min_clearance: Some(c.distance),
                closest_pair: Some(self.pair_names(&c)),
            },
        }
    }

    /// Adds `w · ∂d/∂q` to `grad`, where `d` is the signed distance of the pair `c` (found for
    /// the pose in `ws`): the relative velocity of the two closest points along the normal.
    pub fn add_gradient(
        &self,
        robot: &Robot,
        ws: &CollisionWorkspace,
        c: &Closest,
        w: f64,
        grad: &mut [f64],
    ) {
        let p = self.pairs[c.pair];
        let n = c.contact.normal1.into_inner();
        // Moving point 1 along +n (towards shape 2) shrinks d; moving point 2 along +n grows it.
        self.add_point_velocity(robot, ws, p.a, &c.contact.point1, &n, -w, grad);
        if let Other::Part(b) = p.b {
            self.add_point_velocity(robot, ws, b, &c.contact.point2, &n, w, grad);
        }
    }

    /// Adds `w · nᵀ · ∂x/∂q` for the point `x` of flat part `fp`.
    #[allow(clippy::too_many_arguments)]
    fn add_point_velocity(
        &self,
        robot: &Robot,
        ws: &CollisionWorkspace,
        fp: usize,
        x: &Point3<f64>,
        n: &Vector3<f64>,
        w: f64,
        grad: &mut [f64],
    ) {
        let (bi, pi) = self.parts[fp];
        match &self.geometry.bodies[bi].parts[pi] {
            Placement::Rigid { segment, .. } => {
                if let Some(s) = segment {
                    self.add_segment_point(robot, ws, *s, x, n, w, grad);
                }
            }
            Placement::Capsule { from, to, .. } => {
                // x = (1 − t)·o_from + t·o_to + r·u: both ends' velocities, blended.
                let frames = ws.fk.segment_frames();
                let a = Point3::from(from.map_or(robot.base().p, |s| frames[s].p));
                let b = Point3::from(frames[*to].p);
                let ab = b - a;
                let t = if ab.norm_squared() > 0.0 {
                    ((x - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.5
                };
                if let Some(s) = from {
                    self.add_segment_point(robot, ws, *s, &a, n, w * (1.0 - t), grad);
                }
                self.add_segment_point(robot, ws, *to, &b, n, w * t, grad);
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn add_segment_point(
        &self,
        robot: &Robot,
        ws: &CollisionWorkspace,
        s: usize,
        x: &Point3<f64>,
        n: &Vector3<f64>,
        w: f64,
        grad: &mut [f64],
    ) {
        let jf = ws.fk.joint_frames();
        for &(seg, j) in &self.segment_joints[s] {
            let f = &jf[seg];
            let z = Vector3::from(f.z);
            let v = match robot.segments()[seg].motion {
                Motion::Revolute(_) => z.cross(&(x - Point3::from(f.p))),
                Motion::Prismatic(_) => z,
                Motion::Fixed => Vector3::zeros(),
            };
            // A flipped or mimic joint moves its segment by `scale · q[j]` (chain rule).
            grad[j] += w * robot.segments()[seg].scale() * n.dot(&v);
        }
    }
}

static EMPTY_BALL: parry3d_f64::shape::Ball = parry3d_f64::shape::Ball { radius: 0.0 };

impl CollisionModel {
    /// For the pose in `ws`, marks `contact[i·n + j]` (`i < j`, `n` bodies) when bodies `i` and
    /// `j` intersect. Only meaningful for a model built with self-collision and no allowed
    /// set (every pair present).
    pub(crate) fn body_contacts(&self, ws: &mut CollisionWorkspace, contact: &mut [bool]) {
        contact.fill(false);
        let n = self.geometry.bodies.len();
        for p in &self.pairs {
            let Other::Part(b) = p.b else { continue };
            let (i, j) = (self.parts[p.a].0, self.parts[b].0);
            if contact[i * n + j] {
                continue;
            }
            let (pa, pb) = (&ws.posed[p.a], &ws.posed[b]);
            if (pa.centre - pb.centre).norm() > pa.radius + pb.radius {
                continue;
            }
            let hit = parry3d_f64::query::intersection_test(
                &pa.iso,
                self.shape_of(pa, p.a),
                &pb.iso,
                self.shape_of(pb, b),
            )
            .unwrap_or(true);
            contact[i * n + j] = hit;
        }
    }
}
