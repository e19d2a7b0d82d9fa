//! The linear spatial damper of section 3.3.3: a wrench proportional to a body's twist (eq. 3.22),
//! the network's one element that dissipates.

use nalgebra::Matrix6;

use super::twist::Twist;
use super::wrench::Wrench;

/// Why a damper's dissipation tensor was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DamperError {
    #[error("the dissipation tensor R is not finite")]
    NonFinite,
    #[error("the dissipation tensor R is not symmetric (largest |R − Rᵀ| is {0:e})")]
    NotSymmetric(f64),
    #[error("the dissipation tensor R is not positive semi-definite (smallest eigenvalue {0:e})")]
    Indefinite(f64),
}

/// A damper on a body: `W = R T` is the wrench that the body puts into it (3.22), with `R` the
/// 6x6 dissipation tensor in the body's frame, `(ω, v)` by `(m, f)`; it dissipates `Tᵀ R T ≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damper {
    pub r: Matrix6<f64>,
}

impl Damper {
    /// A damper of tensor `r`: finite, symmetric (to 1e-9 of its largest entry) and positive
    /// semi-definite, so that it never gives energy back.
    ///
    /// ```
    /// use nalgebra::Matrix6;
    /// assert!(screwbatch::lie::Damper::new(Matrix6::identity()).is_ok());
    /// let err = screwbatch::lie::Damper::new(-Matrix6::identity()).unwrap_err();
    /// assert!(err.to_string().contains("not positive semi-definite"));
    /// ```
    pub fn new(r: Matrix6<f64>) -> Result<Self, DamperError> {
        if !r.iter().all(|x| x.is_finite()) {
            return Err(DamperError::NonFinite);
        }
        let asymmetry = (r - r.transpose()).amax();
        if asymmetry > 1e-9 * r.amax() {
            return Err(DamperError::NotSymmetric(asymmetry));
        }
        let smallest = r.symmetric_eigenvalues().min();
        if smallest < -1e-12 * r.amax() {
            return Err(DamperError::Indefinite(smallest));
        }
        Ok(Self { r })
    }

    /// `R = diag(c_rot 1, c_trans 1)`.
    ///
    /// ```
    /// let d = screwbatch::lie::Damper::isotropic(0.5, 4.0);
    /// assert_eq!((d.r[(2, 2)], d.r[(3, 3)], d.r[(0, 3)]), (0.5, 4.0, 0.0));
    /// ```
    pub fn isotropic(c_rot: f64, c_trans: f64) -> Self {
        let mut r = Matrix6::zeros();
        for k in 0..3 {
            r[(k, k)] = c_rot;
            r[(k + 3, k + 3)] = c_trans;
        }
        Self { r }
    }

    /// The wrench the damper applies to the body at body twist `t`: `−R T` (the body puts `R T`
    /// into it, 3.22).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let w = screwbatch::lie::Damper::isotropic(0.5, 4.0).wrench(&screwbatch::Twist::new(Vector3::z(), Vector3::x()));
    /// assert_eq!((w.m, w.f), (Vector3::z() * -0.5, Vector3::x() * -4.0));
    /// ```
    pub fn wrench(&self, t: &Twist) -> Wrench {
        -Wrench::from_vector(&(self.r * t.to_vector()))
    }

    /// The damper acting alone on a body of inertia `inertia` for `h` seconds, by the implicit
    /// midpoint `(I + ½h R) T₁ = (I − ½h R) T₀`: the body's new twist, and the energy taken,
    /// exactly `h T̄ᵀ R T̄ ≥ 0` (`T̄` the mean of `T₀` and `T₁`), its kinetic energy's fall.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::{SpatialInertia, Twist, lie::Damper};
    /// let body = SpatialInertia::new(2.0, Vector3::zeros(), Matrix3::identity() * 0.1)?;
    /// let t0 = Twist::new(Vector3::z(), Vector3::x());
    /// let (t1, taken) = Damper::isotropic(0.5, 4.0).midpoint(&body, &t0, 0.01);
    /// assert!((body.co_energy(&t0) - body.co_energy(&t1) - taken).abs() < 1e-15 && taken > 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn midpoint(&self, inertia: &super::SpatialInertia, t0: &Twist, h: f64) -> (Twist, f64) {
        let (i, r, v0) = (inertia.matrix(), self.r, t0.to_vector());
        let v1 = (i + r * (0.5 * h)).lu().solve(&((i - r * (0.5 * h)) * v0)).unwrap_or(v0);
        let mean = (v0 + v1) * 0.5;
        (Twist::from_vector(&v1), h * mean.dot(&(r * mean)))
    }

    /// The power it dissipates at twist `t`: `Tᵀ R T`, minus the power of its wrench on the body.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let (d, t) = (screwbatch::lie::Damper::isotropic(0.5, 4.0), screwbatch::Twist::new(Vector3::z(), Vector3::x()));
    /// assert_eq!(d.dissipation(&t), 4.5);
    /// assert_eq!(d.wrench(&t).power(&t), -4.5);
    /// ```
    pub fn dissipation(&self, t: &Twist) -> f64 {
        let x = t.to_vector();
        x.dot(&(self.r * x))
    }
}
