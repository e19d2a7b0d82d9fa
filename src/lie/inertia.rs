//! Spatial inertia (section 1.6): construction, change of frame, co-energy and momentum.

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3};

use super::se3::Pose;
use super::so3;
use super::twist::Twist;
use super::wrench::Wrench;

/// Why an inertia was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InertiaError {
    #[error("mass {0} is not positive and finite")]
    Mass(f64),
    #[error("the centre of mass or the rotational inertia is not finite")]
    NonFinite,
    #[error("rotational inertia is not symmetric")]
    NotSymmetric,
    #[error("rotational inertia is not positive definite (principal moments {0:?})")]
    NotPositiveDefinite([f64; 3]),
    #[error(
        "principal moments {0:?} break the triangle inequality (each must be ≤ the sum of the other two)"
    )]
    Triangle([f64; 3]),
    #[error("mass is zero but the rotational inertia is not")]
    MasslessWithInertia,
}

impl InertiaError {
    /// A negative or non-finite mass, or a non-finite number: no algorithm can use it. The
    /// others are non-physical but usable as given, as Pinocchio uses them.
    ///
    /// ```
    /// use screwbatch::lie::inertia::InertiaError;
    /// assert!(InertiaError::Mass(-1.0).is_fatal());
    /// assert!(!InertiaError::Triangle([1.0, 0.1, 0.1]).is_fatal()); // usable, as Pinocchio uses it
    /// ```
    pub fn is_fatal(&self) -> bool {
        matches!(self, InertiaError::Mass(_) | InertiaError::NonFinite | InertiaError::NotSymmetric)
    }
}

/// The spatial inertia of a rigid body in some frame: mass `m`, centre of mass `c` and rotational
/// inertia `J_c` about the centre of mass, both in that frame's coordinates.
///
/// Its 6x6 matrix in `(ω, v)` order is `[[J_o, m c̃], [m c̃ᵀ, m 1]]`, `J_o = J_c + m c̃ᵀ c̃`
/// (`CONVENTIONS.md`). A massless body is allowed only as [`SpatialInertia::zero`], as URDF links
/// without an `<inertial>` are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia_com: Matrix3<f64>,
}

impl SpatialInertia {
    /// Checks that `m > 0` and that `J_c` is a physical inertia: symmetric, positive definite,
    /// with principal moments obeying the triangle inequality.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::SpatialInertia;
    /// let rod = SpatialInertia::new(2.0, Vector3::new(0.0, 0.0, 0.5), Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.01)));
    /// assert!(rod.is_ok());
    /// // Moments (1, 0.1, 0.1) break the triangle inequality: 1 > 0.1 + 0.1.
    /// assert!(SpatialInertia::new(1.0, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(1.0, 0.1, 0.1))).is_err());
    /// ```
    pub fn new(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Result<Self, InertiaError> {
        let body = Self::from_parts(mass, com, inertia_com);
        body.check().map(|()| body)
    }

    /// A body as given, physical or not (URDF files hold both); [`SpatialInertia::check`] says
    /// which.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::SpatialInertia;
    /// let odd = SpatialInertia::from_parts(1.0, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(1.0, 0.1, 0.1)));
    /// assert!(odd.check().is_err() && odd.mass == 1.0); // kept as given
    /// ```
    pub fn from_parts(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        Self { mass, com, inertia_com }
    }

    /// The body of mass `m > 0` whose mass distribution has second moments `m a`, `m b`, `m c`
    /// (`a, b, c > 0`, in m²) along the columns of the rotation `r`, centred at `com`: principal
    /// moments `J_c = m r diag(b + c, a + c, a + b) rᵀ`, which obey the triangle inequality, so
    /// the body is physical for any such `a, b, c`. How the samplers and tests draw inertias.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::SpatialInertia;
    /// // A uniform box of sides 0.1, 0.2, 0.3 m: second moments s²/12 per unit mass.
    /// let [a, b, c] = [0.1f64, 0.2, 0.3].map(|s| s * s / 12.0);
    /// let body = SpatialInertia::from_second_moments(1.5, Vector3::zeros(), [a, b, c], &Matrix3::identity())?;
    /// assert!((body.inertia_com[(0, 0)] - 1.5 * (0.04 + 0.09) / 12.0).abs() < 1e-15); // m (h² + d²) / 12
    /// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
    /// ```
    pub fn from_second_moments(
        mass: f64,
        com: Vector3<f64>,
        [a, b, c]: [f64; 3],
        r: &Matrix3<f64>,
    ) -> Result<Self, InertiaError> {
        let principal = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * mass;
        Self::new(mass, com, r * principal * r.transpose())
    }

    /// `Ok` for a physical body (or no mass at all), else what is wrong with it.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::SpatialInertia;
    /// use screwbatch::lie::inertia::InertiaError;
    /// let j = Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.1));
    /// assert_eq!(SpatialInertia::from_parts(1.0, Vector3::zeros(), j).check(), Ok(()));
    /// assert_eq!(SpatialInertia::from_parts(-1.0, Vector3::zeros(), j).check(), Err(InertiaError::Mass(-1.0)));
    /// assert_eq!(SpatialInertia::zero().check(), Ok(())); // no mass at all is fine
    /// ```
    pub fn check(&self) -> Result<(), InertiaError> {
        let Self { mass, com, inertia_com } = *self;
        if !(mass.is_finite()
            && com.iter().all(|x| x.is_finite())
            && inertia_com.iter().all(|x| x.is_finite()))
        {
            return Err(if mass.is_finite() { InertiaError::NonFinite } else { InertiaError::Mass(mass) });
        }
        if mass == 0.0 && inertia_com.iter().all(|&x| x == 0.0) {
            return Ok(());
        }
        if !(mass > 0.0) {
            return Err(if mass == 0.0 {
                InertiaError::MasslessWithInertia
            } else {
                InertiaError::Mass(mass)
            });
        }
        let scale = inertia_com.abs().max().max(f64::MIN_POSITIVE);
        if (inertia_com - inertia_com.transpose()).abs().max() > 1e-9 * scale {
            return Err(InertiaError::NotSymmetric);
        }
        let eig = SymmetricEigen::new(inertia_com).eigenvalues;
        let moments = [eig[0], eig[1], eig[2]];
        if moments.iter().any(|&l| l <= 0.0) {
            return Err(InertiaError::NotPositiveDefinite(moments));
        }
        let sum: f64 = moments.iter().sum();
        // λ_i ≤ λ_j + λ_k  ⇔  2 λ_i ≤ Σλ, with a relative slack for rounding in published data.
        if moments.iter().any(|&l| 2.0 * l > sum * (1.0 + 1e-9)) {
            return Err(InertiaError::Triangle(moments));
        }
        Ok(())
    }

    /// No mass at all.
    ///
    /// ```
    /// assert_eq!(screwbatch::SpatialInertia::zero().matrix(), nalgebra::Matrix6::zeros());
    /// ```
    pub fn zero() -> Self {
        Self { mass: 0.0, com: Vector3::zeros(), inertia_com: Matrix3::zeros() }
    }

    /// `J_o = J_c + m c̃ᵀ c̃`, the rotational inertia about the frame's origin.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::SpatialInertia;
    /// // A point mass of 2 at (0, 0, 0.5): 2 · 0.5² = 0.5 about x and y, nothing about z.
    /// let b = SpatialInertia::from_parts(2.0, Vector3::new(0.0, 0.0, 0.5), Matrix3::zeros());
    /// assert_eq!(b.inertia_origin(), Matrix3::from_diagonal(&Vector3::new(0.5, 0.5, 0.0)));
    /// ```
    pub fn inertia_origin(&self) -> Matrix3<f64> {
        let c = so3::hat(&self.com);
        self.inertia_com + c.transpose() * c * self.mass
    }

    /// The 6x6 matrix `[[J_o, m c̃], [m c̃ᵀ, m 1]]`.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::SpatialInertia;
    /// let b = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::identity() * 0.01)?;
    /// let m = b.matrix();
    /// assert_eq!(m, m.transpose()); // symmetric
    /// assert_eq!((m[(3, 3)], m[(1, 5)]), (2.0, -0.2)); // m 1, and m c̃: row y, column f_z is −m c_x
    /// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
    /// ```
    pub fn matrix(&self) -> Matrix6<f64> {
        let c = so3::hat(&self.com) * self.mass;
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.inertia_origin());
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&c);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&c.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * self.mass));
        m
    }

    /// The same body's inertia in frame k, for `h = H_i^k` and `self` in frame i.
    /// Equal to `Ad_{H_k^i}ᵀ I^i Ad_{H_k^i}` (section 1.6.2).
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::{Pose, SpatialInertia};
    /// let b = SpatialInertia::new(2.0, Vector3::new(0.1, 0.2, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
    /// let h = Pose::from_xyz_rpy([0.3, -0.1, 0.2], [0.5, 0.1, -0.7]); // H_i^k
    /// let a = h.inverse().adjoint(); // Ad_{H_k^i}
    /// assert!((b.transformed(&h).matrix() - a.transpose() * b.matrix() * a).amax() < 1e-14);
    /// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
    /// ```
    pub fn transformed(&self, h: &Pose) -> Self {
        Self {
            mass: self.mass,
            com: h.transform_point(&self.com),
            inertia_com: h.r * self.inertia_com * h.r.transpose(),
        }
    }

    /// Two bodies rigidly joined, both given in the same frame.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::SpatialInertia;
    /// let j = Matrix3::identity() * 0.01;
    /// let (a, b) = (SpatialInertia::new(1.0, Vector3::x(), j)?, SpatialInertia::new(3.0, -Vector3::x(), j)?);
    /// let ab = a.combined(&b);
    /// assert_eq!((ab.mass, ab.com), (4.0, Vector3::new(-0.5, 0.0, 0.0)));
    /// assert!((ab.matrix() - (a.matrix() + b.matrix())).amax() < 1e-15); // inertias add in one frame
    /// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
    /// ```
    pub fn combined(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            // Massless bodies may still have rotational inertia (a rotor): it adds as it is.
            return Self { mass, com: Vector3::zeros(), inertia_com: self.inertia_com + other.inertia_com };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        // Parallel axis: each J_c moved to the common centre of mass.
        let shifted = |b: &Self| {
            let d = so3::hat(&(b.com - com));
            b.inertia_com + d.transpose() * d * b.mass
        };
        Self { mass, com, inertia_com: shifted(self) + shifted(other) }
    }

    /// The momentum `N = I T`, a wrench-like co-vector `(N_ω, N_v)`.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::{SpatialInertia, Twist};
    /// // A mass of 2 at the origin moving at 3 m/s along x: linear momentum (6, 0, 0).
    /// let b = SpatialInertia::new(2.0, Vector3::zeros(), Matrix3::identity() * 0.1)?;
    /// let n = b.momentum(&Twist::new(Vector3::zeros(), Vector3::new(3.0, 0.0, 0.0)));
    /// assert_eq!((n.m, n.f), (Vector3::zeros(), Vector3::new(6.0, 0.0, 0.0)));
    /// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
    /// ```
    pub fn momentum(&self, t: &Twist) -> Wrench {
        Wrench::from_vector(&(self.matrix() * t.to_vector()))
    }

    /// The kinetic co-energy `½ Tᵀ I T` (1.35).
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::{SpatialInertia, Twist};
    /// // ½ m v² + ½ ωᵀ J ω: 2 kg at 3 m/s, and 1 rad/s about z with J_zz = 0.1.
    /// let b = SpatialInertia::new(2.0, Vector3::zeros(), Matrix3::identity() * 0.1)?;
    /// let e = b.co_energy(&Twist::new(Vector3::z(), Vector3::new(3.0, 0.0, 0.0)));
    /// assert!((e - (9.0 + 0.05)).abs() < 1e-15);
    /// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
    /// ```
    pub fn co_energy(&self, t: &Twist) -> f64 {
        0.5 * self.momentum(t).power(t)
    }
}
