//! SO(3) and so(3): the skew matrix, Rodrigues' formula and its inverse.

use nalgebra::{Matrix3, Vector3};

use super::TAYLOR_THETA_SQ_F64;

/// The skew matrix `x̃` of eq. (1.1), with `x̃ y = x × y`.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::lie::so3::hat;
/// let (x, y) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-1.0, 0.5, 2.0));
/// assert_eq!(hat(&x) * y, x.cross(&y));
/// assert_eq!(hat(&x).transpose(), -hat(&x)); // skew
/// ```
#[doc(alias = "VecToso3")]
pub fn hat(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// The vector of a skew matrix, inverse of [`hat`]. Only the skew part of `m` is read.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::lie::so3::{hat, vee};
/// let x = Vector3::new(0.3, -0.2, 0.1);
/// assert_eq!(vee(&hat(&x)), x);
/// ```
#[doc(alias = "so3ToVec")]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(0.5 * (m[(2, 1)] - m[(1, 2)]), 0.5 * (m[(0, 2)] - m[(2, 0)]), 0.5 * (m[(1, 0)] - m[(0, 1)]))
}

/// Whether `r` is a rotation to within `tol`: `RᵀR = 1` entry by entry, and `det R = 1`.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::lie::so3::{exp, is_rotation};
/// assert!(is_rotation(&exp(&Vector3::new(0.4, -1.0, 2.0)), 1e-12));
/// assert!(!is_rotation(&(Matrix3::identity() * 1.01), 1e-6)); // scaled
/// assert!(!is_rotation(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)), 1e-6)); // a reflection
/// ```
pub fn is_rotation(r: &Matrix3<f64>, tol: f64) -> bool {
    (r.transpose() * r - Matrix3::identity()).amax() <= tol && (r.determinant() - 1.0).abs() <= tol
}

/// The coefficients `A = sin θ / θ`, `B = (1 − cos θ)/θ²` and `C = (θ − sin θ)/θ³` of the
/// exponentials (1.44) and (1.51), for `θ² = theta_sq`.
///
/// `B` is computed as `2 sin²(θ/2)/θ²`, which has no cancellation. Below
/// [`TAYLOR_THETA_SQ_F64`] all three use their Taylor series.
///
/// ```
/// use screwbatch::lie::so3::exp_coefficients;
/// let t = 0.5f64;
/// let (a, b, c) = exp_coefficients(t * t);
/// assert!((a - t.sin() / t).abs() < 1e-15 && (b - (1.0 - t.cos()) / (t * t)).abs() < 1e-15);
/// assert!((c - (t - t.sin()) / t.powi(3)).abs() < 1e-14);
/// assert_eq!(exp_coefficients(0.0), (1.0, 0.5, 1.0 / 6.0)); // the limits at θ = 0
/// ```
pub fn exp_coefficients(theta_sq: f64) -> (f64, f64, f64) {
    if theta_sq < TAYLOR_THETA_SQ_F64 {
        let t2 = theta_sq;
        (
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        // One sincos of θ/2 gives all three: sin θ = 2 sin(θ/2) cos(θ/2), 1 − cos θ = 2 sin²(θ/2).
        let theta = theta_sq.sqrt();
        let (sh, ch) = (0.5 * theta).sin_cos();
        let s = 2.0 * sh * ch;
        let b = sh / theta;
        (s / theta, 2.0 * b * b, (theta - s) / (theta_sq * theta))
    }
}

/// Rodrigues' formula (1.44): `R = 1 + A ω̃ + B ω̃²` for the rotation vector `ω = θ ω̂`.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::lie::so3::exp;
/// // A quarter turn about z takes x to y.
/// let r = exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
/// assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
/// ```
#[doc(alias = "MatrixExp3")]
pub fn exp(omega: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b, _) = exp_coefficients(omega.norm_squared());
    let w = hat(omega);
    Matrix3::identity() + w * a + w * w * b
}

/// The rotation vector `ω = θ ω̂` of `R`, with `θ ∈ [0, π]`; inverse of [`exp`].
///
/// Near θ = π the axis comes from the symmetric part `(R + Rᵀ)/2 = cos θ 1 + (1 − cos θ) ω̂ω̂ᵀ`,
/// read from its largest diagonal term, and only its sign from the skew part. This keeps the
/// axis accurate where `sin θ` vanishes.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::lie::so3::{exp, log};
/// for w in [Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-9)] {
///     assert!((log(&exp(&w)) - w).norm() < 1e-8); // and near π, where sin θ vanishes
/// }
/// ```
#[doc(alias = "MatrixLog3")]
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let axis_sin = vee(r); // sin θ · ω̂
    let s = axis_sin.norm();
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let theta = s.atan2(c);
    if c > -0.9 {
        // θ / sin θ, with its series near 0.
        let t2 = theta * theta;
        let scale = if t2 < TAYLOR_THETA_SQ_F64 { 1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0 } else { theta / s };
        return axis_sin * scale;
    }
    let sym = (r + r.transpose()) * 0.5;
    let outer = (sym - Matrix3::identity() * c) / (1.0 - c); // ω̂ ω̂ᵀ
    // Column k of ω̂ω̂ᵀ is ω̂ ω̂_k: divided by |ω̂_k| = sqrt(o_kk) it is ±ω̂.
    let k = (0..3).max_by(|&i, &j| outer[(i, i)].total_cmp(&outer[(j, j)])).unwrap_or(0);
    let mut axis: Vector3<f64> = (outer.column(k) / outer[(k, k)].max(0.0).sqrt()).normalize();
    if axis.dot(&axis_sin) < 0.0 {
        axis = -axis;
    }
    axis * theta
}
