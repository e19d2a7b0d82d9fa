//! Twists: elements of se(3) in `(ω, v)` coordinates (section 1.4).

use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Matrix4, Matrix6, Vector3, Vector6};

use super::so3;

/// A twist `T = (ω, v)`, angular part first (`CONVENTIONS.md`).
///
/// As a velocity, `v` is the velocity of the point at the origin of the frame in which the twist
/// is expressed. As a joint axis (a unit twist), a revolute joint is `(ω̂, q × ω̂)` and a
/// prismatic one `(0, v̂)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Twist {
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
}

impl Twist {
    pub const fn new(w: Vector3<f64>, v: Vector3<f64>) -> Self {
        Self { w, v }
    }

    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// The unit twist of a revolute joint with axis `axis` through `point`: `(ω̂, q × ω̂)`.
    pub fn revolute(axis: &Vector3<f64>, point: &Vector3<f64>) -> Self {
        let w = axis.normalize();
        Self::new(w, point.cross(&w))
    }

    /// The unit twist of a prismatic joint along `direction`: `(0, v̂)`.
    pub fn prismatic(direction: &Vector3<f64>) -> Self {
        Self::new(Vector3::zeros(), direction.normalize())
    }

    /// From a 6-vector `(ω, v)`.
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Self::new(x.fixed_rows::<3>(0).into(), x.fixed_rows::<3>(3).into())
    }

    /// The 6-vector `(ω, v)`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }

    /// The matrix form `T̃ = [[ω̃, v], [0, 0]]` (eq. 1.21, whose bottom-right entry is 0).
    #[doc(alias = "VecTose3")]
    pub fn hat(&self) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&so3::hat(&self.w));
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.v);
        m
    }

    /// The twist of a matrix in se(3), inverse of [`Twist::hat`].
    #[doc(alias = "se3ToVec")]
    pub fn vee(m: &Matrix4<f64>) -> Self {
        Self::new(so3::vee(&m.fixed_view::<3, 3>(0, 0).into()), m.fixed_view::<3, 1>(0, 3).into())
    }

    /// `ad_T = [[ω̃, 0], [ṽ, ω̃]]` (1.31).
    pub fn ad(&self) -> Matrix6<f64> {
        let w = so3::hat(&self.w);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&so3::hat(&self.v));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        m
    }

    /// The Lie bracket `[T1, T2] = ad_{T1} T2 = (ω1 × ω2, v1 × ω2 + ω1 × v2)` (1.31).
    pub fn bracket(&self, other: &Twist) -> Twist {
        Twist::new(self.w.cross(&other.w), self.v.cross(&other.w) + self.w.cross(&other.v))
    }

    pub fn is_finite(&self) -> bool {
        self.w.iter().chain(self.v.iter()).all(|x| x.is_finite())
    }
}

impl Add for Twist {
    type Output = Twist;
    fn add(self, o: Twist) -> Twist {
        Twist::new(self.w + o.w, self.v + o.v)
    }
}

impl Sub for Twist {
    type Output = Twist;
    fn sub(self, o: Twist) -> Twist {
        Twist::new(self.w - o.w, self.v - o.v)
    }
}

impl Neg for Twist {
    type Output = Twist;
    fn neg(self) -> Twist {
        Twist::new(-self.w, -self.v)
    }
}

impl Mul<f64> for Twist {
    type Output = Twist;
    fn mul(self, s: f64) -> Twist {
        Twist::new(self.w * s, self.v * s)
    }
}
