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

    /// ```
    /// assert_eq!(screwbatch::Twist::zero().to_vector(), nalgebra::Vector6::zeros());
    /// ```
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// The unit twist of a revolute joint with axis `axis` through `point`: `(ω̂, q × ω̂)`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// // About z through (1, 0, 0): v = q × ω = (0, −1, 0), the velocity of the origin.
    /// let t = Twist::revolute(&Vector3::new(0.0, 0.0, 2.0), &Vector3::new(1.0, 0.0, 0.0));
    /// assert_eq!((t.w, t.v), (Vector3::z(), Vector3::new(0.0, -1.0, 0.0)));
    /// ```
    pub fn revolute(axis: &Vector3<f64>, point: &Vector3<f64>) -> Self {
        let w = axis.normalize();
        Self::new(w, point.cross(&w))
    }

    /// The unit twist of a prismatic joint along `direction`: `(0, v̂)`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let t = screwbatch::Twist::prismatic(&Vector3::new(0.0, 3.0, 4.0));
    /// assert_eq!((t.w, t.v), (Vector3::zeros(), Vector3::new(0.0, 0.6, 0.8)));
    /// ```
    pub fn prismatic(direction: &Vector3<f64>) -> Self {
        Self::new(Vector3::zeros(), direction.normalize())
    }

    /// From a 6-vector `(ω, v)`.
    ///
    /// ```
    /// use nalgebra::{Vector3, Vector6};
    /// let t = screwbatch::Twist::from_vector(&Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
    /// assert_eq!((t.w, t.v), (Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 5.0, 6.0))); // (ω, v)
    /// ```
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Self::new(x.fixed_rows::<3>(0).into(), x.fixed_rows::<3>(3).into())
    }

    /// The 6-vector `(ω, v)`.
    ///
    /// ```
    /// use nalgebra::{Vector3, Vector6};
    /// let t = screwbatch::Twist::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 5.0, 6.0));
    /// assert_eq!(t.to_vector(), Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
    /// ```
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }

    /// The matrix form `T̃ = [[ω̃, v], [0, 0]]` (eq. 1.21, whose bottom-right entry is 0).
    ///
    /// ```
    /// use nalgebra::{Vector3, Vector4};
    /// let t = screwbatch::Twist::new(Vector3::z(), Vector3::new(0.0, -1.0, 0.0));
    /// // The velocity of the point (1, 0, 0) (homogeneous): zero, it is on the axis.
    /// assert_eq!(t.hat() * Vector4::new(1.0, 0.0, 0.0, 1.0), Vector4::zeros());
    /// ```
    #[doc(alias = "VecTose3")]
    pub fn hat(&self) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&so3::hat(&self.w));
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.v);
        m
    }

    /// The twist of a matrix in se(3), inverse of [`Twist::hat`].
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// let t = Twist::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(1.0, -1.0, 0.5));
    /// assert_eq!(Twist::vee(&t.hat()), t);
    /// ```
    #[doc(alias = "se3ToVec")]
    pub fn vee(m: &Matrix4<f64>) -> Self {
        Self::new(so3::vee(&m.fixed_view::<3, 3>(0, 0).into()), m.fixed_view::<3, 1>(0, 3).into())
    }

    /// `ad_T = [[ω̃, 0], [ṽ, ω̃]]` (1.31).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// let (a, b) = (Twist::new(Vector3::x(), Vector3::y()), Twist::new(Vector3::z(), Vector3::new(0.5, 0.0, 1.0)));
    /// assert_eq!(a.ad() * b.to_vector(), a.bracket(&b).to_vector());
    /// ```
    pub fn ad(&self) -> Matrix6<f64> {
        let w = so3::hat(&self.w);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&so3::hat(&self.v));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        m
    }

    /// The Lie bracket `[T1, T2] = ad_{T1} T2 = (ω1 × ω2, v1 × ω2 + ω1 × v2)` (1.31).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// // Two rotations about x and y through the origin: their bracket is the rotation about z.
    /// let (x, y) = (Twist::new(Vector3::x(), Vector3::zeros()), Twist::new(Vector3::y(), Vector3::zeros()));
    /// assert_eq!(x.bracket(&y), Twist::new(Vector3::z(), Vector3::zeros()));
    /// assert_eq!(y.bracket(&x), Twist::new(-Vector3::z(), Vector3::zeros())); // antisymmetric
    /// ```
    pub fn bracket(&self, other: &Twist) -> Twist {
        Twist::new(self.w.cross(&other.w), self.v.cross(&other.w) + self.w.cross(&other.v))
    }

    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// assert!(Twist::zero().is_finite());
    /// assert!(!Twist::new(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros()).is_finite());
    /// ```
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
