//! Ideal constraints on the tool (section 2.3.3): a rigid, frictionless contact whose constraint
//! wrenches span a space of basis `Z` (`k` wrenches, rows `(m, f)`), so that the tool's twist
//! obeys `Z T = 0`. With `A = Z J` (`k × dof`), the motions that respect the contact are those
//! with `A q̇ = 0`, and eq. (2.25)'s minimum of the kinetic co-energy gives the dynamically
//! consistent projector `P = 1 − M⁻¹ Aᵀ (A M⁻¹ Aᵀ)⁻¹ A`. The constrained forward dynamics are the
//! KKT system `M q̈ + h = τ + Aᵀ λ`, `A q̈ + Z J̇ q̇ = 0`.
//!
//! One item at a time, in f64: the batched API gathers `M`, `h` and `J` from any backend and
//! solves these here.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// Why an item's constraint could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConstraintError {
    #[error("the mass matrix is not positive definite")]
    Mass,
    #[error(
        "A M⁻¹ Aᵀ (A = Z J) is singular there (eigenvalues from {smallest:e} to {largest:e}): Z's wrenches are dependent, or the arm cannot move against one of them in that configuration (a singularity); give independent wrenches the tool can push on"
    )]
    Degenerate { smallest: f64, largest: f64 },
}

/// The smallest eigenvalue of `A M⁻¹ Aᵀ` taken, relative to its largest: below it the
/// constraint's directions are dependent to within the f64 rounding of `M⁻¹` and `J`.
pub const DEGENERATE: f64 = 1e-12;

/// `M⁻¹` applied by Cholesky, and `S = A M⁻¹ Aᵀ` factored: what the projector and the dynamics
/// share.
struct Factored {
    m: Cholesky<f64, Dyn>,
    /// `M⁻¹ Aᵀ`, `dof × k`.
    m_inv_at: DMatrix<f64>,
    s: Cholesky<f64, Dyn>,
}

fn factor(mass: &DMatrix<f64>, a: &DMatrix<f64>) -> Result<Factored, ConstraintError> {
    let m = Cholesky::new(mass.clone()).ok_or(ConstraintError::Mass)?;
    let m_inv_at = m.solve(&a.transpose());
    let s = a * &m_inv_at;
    let s = (&s + s.transpose()) * 0.5;
    let eig = s.clone().symmetric_eigenvalues();
    let (smallest, largest) = (eig.min(), eig.max());
    if !(smallest > DEGENERATE * largest) || largest <= 0.0 {
        return Err(ConstraintError::Degenerate { smallest, largest });
    }
    let s = Cholesky::new(s).ok_or(ConstraintError::Degenerate { smallest, largest })?;
    Ok(Factored { m, m_inv_at, s })
}

/// The projector on joint velocities `P = 1 − M⁻¹ Aᵀ (A M⁻¹ Aᵀ)⁻¹ A` (eq. 2.25 with `A = Z J`),
/// and its complement on joint forces, `1 − Pᵀ = Aᵀ (A M⁻¹ Aᵀ)⁻¹ A M⁻¹`.
///
/// - `P q̇` is the velocity nearest `q̇` in kinetic co-energy that respects the contact: `A P q̇ =
///   0`, and `P q̇ = q̇` when `A q̇ = 0`.
/// - `(1 − Pᵀ) τ` is the part of a joint force that the contact takes: it lies in the span of
///   `Aᵀ`, and does no work on any allowed motion. `Pᵀ τ` is the part that moves the arm.
///
/// ```
/// use nalgebra::DMatrix;
/// use screwbatch::dynamics::constraints::projector;
/// // Two unit masses, the constraint q̇₀ = q̇₁: the allowed motion is their common velocity.
/// let (m, a) = (DMatrix::identity(2, 2), DMatrix::from_row_slice(1, 2, &[1.0, -1.0]));
/// let (p, forces) = projector(&m, &a)?;
/// let v = &p * nalgebra::DVector::from_vec(vec![3.0, 1.0]);
/// assert!((v[0] - 2.0).abs() < 1e-15 && (v[1] - 2.0).abs() < 1e-15);
/// assert!((&p + forces.transpose() - DMatrix::identity(2, 2)).amax() < 1e-15);
/// # Ok::<(), screwbatch::dynamics::constraints::ConstraintError>(())
/// ```
pub fn projector(
    mass: &DMatrix<f64>,
    a: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), ConstraintError> {
    let f = factor(mass, a)?;
    let n = mass.nrows();
    // (A M⁻¹ Aᵀ)⁻¹ A, k × dof.
    let s_inv_a = f.s.solve(a);
    let p = DMatrix::identity(n, n) - &f.m_inv_at * &s_inv_a;
    let forces = DMatrix::identity(n, n) - p.transpose();
    Ok((p, forces))
}

/// The constrained forward dynamics: `(q̈, λ)` with `M q̈ + h = τ + Aᵀ λ` and `A q̈ + b = 0`,
/// where `h` is the bias `C(q, q̇) q̇ + g(q)` (RNEA at `q̈ = 0`) and `b = Z J̇ q̇` (the tool's
/// acceleration at `q̈ = 0`, against the contact). `λ` are the constraint wrenches' magnitudes:
/// the contact pushes the tool with `Zᵀ λ`.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use screwbatch::dynamics::constraints::constrained_accelerations;
/// // Two unit masses pushed by 1 and 0, tied by q̈₀ = q̈₁: both accelerate at ½, the tie pulls
/// // the first back with ½ and the second on with ½.
/// let (m, a) = (DMatrix::identity(2, 2), DMatrix::from_row_slice(1, 2, &[1.0, -1.0]));
/// let (h, tau, b) = (DVector::zeros(2), DVector::from_vec(vec![1.0, 0.0]), DVector::zeros(1));
/// let (qdd, lambda) = constrained_accelerations(&m, &h, &tau, &a, &b)?;
/// assert!((qdd[0] - 0.5).abs() < 1e-15 && (qdd[1] - 0.5).abs() < 1e-15 && (lambda[0] + 0.5).abs() < 1e-15);
/// # Ok::<(), screwbatch::dynamics::constraints::ConstraintError>(())
/// ```
pub fn constrained_accelerations(
    mass: &DMatrix<f64>,
    h: &DVector<f64>,
    tau: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Result<(DVector<f64>, DVector<f64>), ConstraintError> {
    let f = factor(mass, a)?;
    let free = f.m.solve(&(tau - h)); // the unconstrained q̈
    let lambda = f.s.solve(&(-(b + a * &free)));
    let qdd = free + &f.m_inv_at * &lambda;
    Ok((qdd, lambda))
}
