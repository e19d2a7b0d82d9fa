//! SE(3): poses, their exponential and logarithm (section 1.7.2), and the Adjoint (1.30).

use std::ops::Mul;

use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3};

use super::twist::Twist;
use super::wrench::Wrench;
use super::{TAYLOR_THETA_SQ_F64, so3};

/// A pose `H_i^j = [[R, p], [0, 1]]`, mapping coordinates in frame i to frame j (1.11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub r: Matrix3<f64>,
    pub p: Vector3<f64>,
}

impl Pose {
    pub const fn new(r: Matrix3<f64>, p: Vector3<f64>) -> Self {
        Self { r, p }
    }

    /// ```
    /// assert_eq!(screwbatch::Pose::identity().to_matrix(), nalgebra::Matrix4::identity());
    /// ```
    pub fn identity() -> Self {
        Self::new(Matrix3::identity(), Vector3::zeros())
    }

    /// ```
    /// use nalgebra::Vector3;
    /// let h = screwbatch::Pose::from_translation(Vector3::new(1.0, 2.0, 3.0));
    /// assert_eq!(h.transform_point(&Vector3::zeros()), Vector3::new(1.0, 2.0, 3.0));
    /// ```
    pub fn from_translation(p: Vector3<f64>) -> Self {
        Self::new(Matrix3::identity(), p)
    }

    /// The pose of a URDF `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)`, fixed axes.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// // Yaw a quarter turn: the frame's x axis points along the parent's y.
    /// let h = screwbatch::Pose::from_xyz_rpy([0.0, 0.0, 0.1], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
    /// assert!((h.r * Vector3::x() - Vector3::y()).norm() < 1e-15 && h.p.z == 0.1);
    /// ```
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rot = |axis: Vector3<f64>, angle: f64| so3::exp(&(axis * angle));
        let r = rot(Vector3::z(), rpy[2]) * rot(Vector3::y(), rpy[1]) * rot(Vector3::x(), rpy[0]);
        Self::new(r, Vector3::from(xyz))
    }

    /// The 4x4 homogeneous matrix.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let m = screwbatch::Pose::from_translation(Vector3::new(1.0, 2.0, 3.0)).to_matrix();
    /// assert_eq!((m[(0, 3)], m[(2, 3)], m[(3, 3)], m[(3, 0)]), (1.0, 3.0, 1.0, 0.0));
    /// ```
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.p);
        m
    }

    /// The pose of a 4x4 homogeneous matrix; the bottom row is not read.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// let h = Pose::from_xyz_rpy([0.1, 0.2, 0.3], [0.4, -0.5, 0.6]);
    /// assert_eq!(Pose::from_matrix(&h.to_matrix()), h);
    /// ```
    pub fn from_matrix(m: &Matrix4<f64>) -> Self {
        Self::new(m.fixed_view::<3, 3>(0, 0).into(), m.fixed_view::<3, 1>(0, 3).into())
    }

    /// `H⁻¹ = [[Rᵀ, −Rᵀp], [0, 1]]`.
    ///
    /// ```
    /// use screwbatch::Pose;
    /// let h = Pose::from_xyz_rpy([0.1, 0.2, 0.3], [0.4, -0.5, 0.6]);
    /// assert!(((h * h.inverse()).to_matrix() - nalgebra::Matrix4::identity()).amax() < 1e-15);
    /// ```
    #[doc(alias = "TransInv")]
    pub fn inverse(&self) -> Self {
        let rt = self.r.transpose();
        Self::new(rt, -(rt * self.p))
    }

    /// The image of a point: `R x + p`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// let h = Pose::from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
    /// assert!((h.transform_point(&Vector3::x()) - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
    /// ```
    pub fn transform_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.r * x + self.p
    }

    /// `Ad_H = [[R, 0], [p̃ R, R]]` (1.30).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, Twist};
    /// let h = Pose::from_xyz_rpy([0.1, 0.2, 0.3], [0.4, -0.5, 0.6]);
    /// let t = Twist::new(Vector3::new(1.0, 0.0, 2.0), Vector3::new(0.0, 3.0, -1.0));
    /// assert!((h.adjoint() * t.to_vector() - h.act_twist(&t).to_vector()).amax() < 1e-15);
    /// // Ad_{H⁻¹} = (Ad_H)⁻¹.
    /// assert!((h.inverse().adjoint() * h.adjoint() - nalgebra::Matrix6::identity()).amax() < 1e-14);
    /// ```
    #[doc(alias = "Adjoint")]
    pub fn adjoint(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.r);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(so3::hat(&self.p) * self.r));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.r);
        m
    }

    /// A twist's change of coordinates `T^j = Ad_{H_i^j} T^i`, without forming the 6x6 matrix.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, Twist};
    /// // The rotation about the z axis of a frame at (1, 0, 0), in base coordinates: about the
    /// // line x = 1, so v = q × ω = (0, −1, 0).
    /// let h = Pose::from_translation(Vector3::new(1.0, 0.0, 0.0));
    /// let t = h.act_twist(&Twist::new(Vector3::z(), Vector3::zeros()));
    /// assert_eq!((t.w, t.v), (Vector3::z(), Vector3::new(0.0, -1.0, 0.0)));
    /// ```
    pub fn act_twist(&self, t: &Twist) -> Twist {
        let w = self.r * t.w;
        Twist::new(w, self.p.cross(&w) + self.r * t.v)
    }

    /// A wrench's change of coordinates from frame i to frame j, for `self = H_i^j`:
    /// `W^j = Ad_{H_j^i}ᵀ W^i`, i.e. `f^j = R f`, `m^j = R m + p × R f` (section 1.5).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, Wrench};
    /// // A force along y at the point (1, 0, 0) of the base: a moment of 1 about z there.
    /// let h = Pose::from_translation(Vector3::new(1.0, 0.0, 0.0)); // H_i^j, the point frame i in the base j
    /// let w = h.act_wrench(&Wrench::new(Vector3::zeros(), Vector3::y()));
    /// assert_eq!((w.m, w.f), (Vector3::z(), Vector3::y()));
    /// ```
    pub fn act_wrench(&self, w: &Wrench) -> Wrench {
        let f = self.r * w.f;
        Wrench::new(self.r * w.m + self.p.cross(&f), f)
    }

    /// The exponential of a twist (1.51): `R = exp(ω̃)`, `p = V v` with
    /// `V = 1 + B ω̃ + C ω̃²`; a pure translation gives `p = v` (1.46).
    ///
    /// The example of Modern Robotics' `MatrixExp6` (its `se3mat` is this twist's hat), with
    /// its published result:
    /// ```
    /// use nalgebra::{Matrix4, Vector3};
    /// use screwbatch::{Pose, Twist};
    /// let t = Twist::new(Vector3::new(1.5708, 0.0, 0.0), Vector3::new(0.0, 2.3562, 2.3562));
    /// let want = Matrix4::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 3.0, 0.0, 0.0, 0.0, 1.0);
    /// assert!((Pose::exp(&t).to_matrix() - want).abs().max() < 1e-4); // MR prints 4 decimals of π/2
    /// ```
    #[doc(alias = "MatrixExp6")]
    pub fn exp(t: &Twist) -> Self {
        let (a, b, c) = so3::exp_coefficients(t.w.norm_squared());
        let wxv = t.w.cross(&t.v);
        let w = so3::hat(&t.w);
        let r = Matrix3::identity() + w * a + w * w * b;
        Self::new(r, t.v + wxv * b + t.w.cross(&wxv) * c)
    }

    /// The logarithm: the twist `T` with `exp(T) = H` and `|ω| ∈ [0, π]`.
    ///
    /// `v = V⁻¹ p` with `V⁻¹ = 1 − ½ ω̃ + D ω̃²`, `D = (1 − (θ/2) cot(θ/2))/θ²`.
    ///
    /// The example of Modern Robotics' `MatrixLog6`, with its published result (ω = (1.5708, 0,
    /// 0), v = (0, 2.3562, 2.3562)):
    /// ```
    /// use nalgebra::Matrix4;
    /// use screwbatch::Pose;
    /// let h = Pose::from_matrix(&Matrix4::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 3.0, 0.0, 0.0, 0.0, 1.0));
    /// let t = h.log().to_vector();
    /// let want = [1.5708, 0.0, 0.0, 0.0, 2.3562, 2.3562];
    /// assert!(t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-4));
    /// ```
    #[doc(alias = "MatrixLog6")]
    pub fn log(&self) -> Twist {
        let w = so3::log(&self.r);
        let t2 = w.norm_squared();
        let d = if t2 < TAYLOR_THETA_SQ_F64 {
            1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
        } else {
            let half = 0.5 * t2.sqrt();
            (1.0 - half * half.cos() / half.sin()) / t2
        };
        let wxp = w.cross(&self.p);
        Twist::new(w, self.p - wxp * 0.5 + w.cross(&wxp) * d)
    }

    /// Whether every entry is finite.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// assert!(Pose::identity().is_finite());
    /// assert!(!Pose::from_translation(Vector3::new(0.0, f64::INFINITY, 0.0)).is_finite());
    /// ```
    pub fn is_finite(&self) -> bool {
        self.r.iter().chain(self.p.iter()).all(|x| x.is_finite())
    }
}

impl Mul for Pose {
    type Output = Pose;
    /// The chain rule `H_1^3 = H_2^3 H_1^2` (1.11).
    fn mul(self, o: Pose) -> Pose {
        Pose::new(self.r * o.r, self.r * o.p + self.p)
    }
}

impl Mul for &Pose {
    type Output = Pose;
    fn mul(self, o: &Pose) -> Pose {
        *self * *o
    }
}
