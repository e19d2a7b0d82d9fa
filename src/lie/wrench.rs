//! Wrenches: co-vectors of twists, in `(m, f)` coordinates (section 1.5).

use std::ops::{Add, Mul, Neg};

use nalgebra::{Vector3, Vector6};

use super::twist::Twist;

/// A wrench `W = (m, f)`, moment first (`CONVENTIONS.md`). Momenta `N = I T` are wrenches too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wrench {
    pub m: Vector3<f64>,
    pub f: Vector3<f64>,
}

impl Wrench {
    pub const fn new(m: Vector3<f64>, f: Vector3<f64>) -> Self {
        Self { m, f }
    }

    /// ```
    /// assert_eq!(screwbatch::Wrench::zero().to_vector(), nalgebra::Vector6::zeros());
    /// ```
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// ```
    /// use nalgebra::{Vector3, Vector6};
    /// let w = screwbatch::Wrench::from_vector(&Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
    /// assert_eq!((w.m, w.f), (Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 5.0, 6.0))); // (m, f)
    /// ```
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Self::new(x.fixed_rows::<3>(0).into(), x.fixed_rows::<3>(3).into())
    }

    /// The 6-vector `(m, f)`.
    ///
    /// ```
    /// use nalgebra::{Vector3, Vector6};
    /// let w = screwbatch::Wrench::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 5.0, 6.0));
    /// assert_eq!(w.to_vector(), Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
    /// ```
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.m.x, self.m.y, self.m.z, self.f.x, self.f.y, self.f.z)
    }

    /// The power `W·T = m·ω + f·v`, the same in every frame: a wrench is a co-vector on
    /// twists, so the pairing lives here and twists need not know wrenches.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, Twist, Wrench};
    /// let (t, w) = (Twist::new(Vector3::new(0.0, 0.0, 2.0), Vector3::x()), Wrench::new(Vector3::z(), Vector3::new(3.0, 0.0, 0.0)));
    /// assert_eq!(w.power(&t), 2.0 + 3.0); // m·ω + f·v
    /// // The same in another frame: twists by Ad_H, wrenches by Ad_{H⁻¹}ᵀ.
    /// let h = Pose::exp(&Twist::new(Vector3::new(0.3, -0.2, 0.5), Vector3::new(1.0, 2.0, -1.0)));
    /// assert!((h.act_wrench(&w).power(&h.act_twist(&t)) - 5.0).abs() < 1e-12);
    /// ```
    pub fn power(&self, twist: &Twist) -> f64 {
        self.m.dot(&twist.w) + self.f.dot(&twist.v)
    }
}

impl Add for Wrench {
    type Output = Wrench;
    fn add(self, o: Wrench) -> Wrench {
        Wrench::new(self.m + o.m, self.f + o.f)
    }
}

impl Neg for Wrench {
    type Output = Wrench;
    fn neg(self) -> Wrench {
        Wrench::new(-self.m, -self.f)
    }
}

impl Mul<f64> for Wrench {
    type Output = Wrench;
    fn mul(self, s: f64) -> Wrench {
        Wrench::new(self.m * s, self.f * s)
    }
}
