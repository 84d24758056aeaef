//! Rigid transforms in the compact form used by forward kinematics.
//!
//! A [`Frame`] is a rotation (three column vectors) and a translation: the 3×4 upper part of a
//! homogeneous matrix. Composition with the DH building blocks `Rz(θ)·Tz(d)` and
//! `Tx(a)·Rx(α)` is written out in closed form, so no multiplication by a structural zero is
//! ever performed.

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A rigid transform: rotation columns `x`, `y`, `z` and translation `p`.
///
/// `repr(C)`: twelve `f64` in field order, no padding (the batch FK kernel stores whole
/// vector registers into it).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct Frame {
    /// First rotation column (image of the x axis).
    pub x: [f64; 3],
    /// Second rotation column.
    pub y: [f64; 3],
    /// Third rotation column (the joint axis for a DH frame).
    pub z: [f64; 3],
    /// Translation.
    pub p: [f64; 3],
}

/// Adds `a + s·b` component-wise.
#[inline(always)]
fn axpy(a: [f64; 3], s: f64, b: [f64; 3]) -> [f64; 3] {
    [
        s.mul_add(b[0], a[0]),
        s.mul_add(b[1], a[1]),
        s.mul_add(b[2], a[2]),
    ]
}

/// `s·a + t·b` component-wise.
#[inline(always)]
fn lin2(s: f64, a: [f64; 3], t: f64, b: [f64; 3]) -> [f64; 3] {
    [
        s.mul_add(a[0], t * b[0]),
        s.mul_add(a[1], t * b[1]),
        s.mul_add(a[2], t * b[2]),
    ]
}

impl Frame {
    /// The identity transform.
    pub const IDENTITY: Frame = Frame {
        x: [1.0, 0.0, 0.0],
        y: [0.0, 1.0, 0.0],
        z: [0.0, 0.0, 1.0],
        p: [0.0, 0.0, 0.0],
    };

    /// `self · Rz(θ) · Tz(d)` given `c = cos θ`, `s = sin θ`.
    #[inline(always)]
    pub fn rot_z_trans_z(&self, c: f64, s: f64, d: f64) -> Frame {
        Frame {
            x: lin2(c, self.x, s, self.y),
            y: lin2(-s, self.x, c, self.y),
            z: self.z,
            p: axpy(self.p, d, self.z),
        }
    }

    /// `self · Tx(a) · Rx(α)` given `ca = cos α`, `sa = sin α` (the two factors commute).
    #[inline(always)]
    pub fn trans_x_rot_x(&self, a: f64, ca: f64, sa: f64) -> Frame {
        Frame {
            x: self.x,
            y: lin2(ca, self.y, sa, self.z),
            z: lin2(-sa, self.y, ca, self.z),
            p: axpy(self.p, a, self.x),
        }
    }

    /// `self · Tx(a) · Rx(±π/2)` (`positive` for +π/2): [`Frame::trans_x_rot_x`] with
    /// `cos α = 0`, `sin α = ±1`, without the products by them.
    #[inline(always)]
    pub fn trans_x_quarter(&self, a: f64, positive: bool) -> Frame {
        let neg = |v: [f64; 3]| [-v[0], -v[1], -v[2]];
        let (y, z) = if positive {
            (self.z, neg(self.y))
        } else {
            (neg(self.z), self.y)
        };
        Frame {
            x: self.x,
            y,
            z,
            p: axpy(self.p, a, self.x),
        }
    }

    /// General composition `self · other`.
    #[inline(always)]
    pub fn compose(&self, o: &Frame) -> Frame {
        let rot = |v: [f64; 3]| {
            [
                self.x[0] * v[0] + self.y[0] * v[1] + self.z[0] * v[2],
                self.x[1] * v[0] + self.y[1] * v[1] + self.z[1] * v[2],
                self.x[2] * v[0] + self.y[2] * v[1] + self.z[2] * v[2],
            ]
        };
        let t = rot(o.p);
        Frame {
            x: rot(o.x),
            y: rot(o.y),
            z: rot(o.z),
            p: [self.p[0] + t[0], self.p[1] + t[1], self.p[2] + t[2]],
        }
    }

    /// The rotation as a nalgebra matrix.
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.x[0], self.y[0], self.z[0], self.x[1], self.y[1], self.z[1], self.x[2], self.y[2],
            self.z[2],
        )
    }

    /// The translation as a nalgebra vector.
    pub fn translation(&self) -> Vector3<f64> {
        Vector3::new(self.p[0], self.p[1], self.p[2])
    }

    /// The 4×4 homogeneous matrix.
    pub fn to_matrix4(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.rotation_matrix());
        m.fixed_view_mut::<3, 1>(0, 3)
            .copy_from(&self.translation());
        m
    }

    /// Row-major 4×4 rows, as printed by `swarmik fk --json`.
    pub fn to_rows(&self) -> [[f64; 4]; 4] {
        [
            [self.x[0], self.y[0], self.z[0], self.p[0]],
            [self.x[1], self.y[1], self.z[1], self.p[1]],
            [self.x[2], self.y[2], self.z[2], self.p[2]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }

    /// Builds a frame from a rotation matrix and translation (no orthonormality check).
    pub fn from_parts(r: &Matrix3<f64>, p: &Vector3<f64>) -> Frame {
        Frame {
            x: [r[(0, 0)], r[(1, 0)], r[(2, 0)]],
            y: [r[(0, 1)], r[(1, 1)], r[(2, 1)]],
            z: [r[(0, 2)], r[(1, 2)], r[(2, 2)]],
            p: [p[0], p[1], p[2]],
        }
    }

    /// Builds a frame from row-major 4×4 rows (the bottom row is ignored).
    pub fn from_rows(m: &[[f64; 4]; 4]) -> Frame {
        Frame {
            x: [m[0][0], m[1][0], m[2][0]],
            y: [m[0][1], m[1][1], m[2][1]],
            z: [m[0][2], m[1][2], m[2][2]],
            p: [m[0][3], m[1][3], m[2][3]],
        }
    }

    /// Builds a frame from a translation and roll–pitch–yaw angles (URDF convention,
    /// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Frame {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Frame::from_parts(r.matrix(), &Vector3::from(xyz))
    }

    /// Converts to a nalgebra isometry (re-orthonormalising through a quaternion).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = Rotation3::from_matrix(&self.rotation_matrix());
        Isometry3::from_parts(
            Translation3::from(self.translation()),
            UnitQuaternion::from_rotation_matrix(&rot),
        )
    }

    /// Converts from a nalgebra isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Frame {
        Frame::from_parts(
            iso.rotation.to_rotation_matrix().matrix(),
            &iso.translation.vector,
        )
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Frame {
        let r = self.rotation_matrix().transpose();
        let p = -(r * self.translation());
        Frame::from_parts(&r, &p)
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.x
            .iter()
            .chain(&self.y)
            .chain(&self.z)
            .chain(&self.p)
            .all(|v| v.is_finite())
    }

    /// Largest deviation of `RᵀR` from the identity.
    pub fn orthonormality_error(&self) -> f64 {
        let r = self.rotation_matrix();
        (r.transpose() * r - Matrix3::identity()).abs().max()
    }
}

impl Default for Frame {
    fn default() -> Self {
        Frame::IDENTITY
    }
}
