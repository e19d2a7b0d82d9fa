//! Resolution of redundancy (sections 2.2.3 and 2.3.2): for a wide Jacobian (`n > 6`), which
//! joint velocity gives a task twist, and the joint motions that leave the tool still.

use nalgebra::DMatrix;

/// The minimum-norm inverse `J⁺ = Jᵀ (J Jᵀ + λ² 1)⁻¹`; `λ = 0` is the exact one of
/// `CONVENTIONS.md` (the text's eq. 2.8 prints the left inverse, for tall matrices), `λ > 0`
/// the damped least-squares inverse that stays bounded near singularities. `None` if `J Jᵀ`
/// is singular and `λ = 0`.
pub fn min_norm_inverse(j: &DMatrix<f64>, damping: f64) -> Option<DMatrix<f64>> {
    let rows = j.nrows();
    let g = j * j.transpose() + DMatrix::identity(rows, rows) * (damping * damping);
    Some(j.transpose() * g.cholesky()?.inverse())
}

/// The inertia-weighted inverse `J# = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹` (2.24): of all joint velocities
/// that give the task twist, the one of least kinetic energy `½ q̇ᵀ M q̇`. `M` from CRBA.
pub fn weighted_inverse(j: &DMatrix<f64>, m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let m_inv = m.clone().cholesky()?.inverse();
    let g = j * &m_inv * j.transpose();
    Some(&m_inv * j.transpose() * g.cholesky()?.inverse())
}

/// The null-space projector `1 − J# J` of a generalised inverse `J#` (either of the above):
/// joint motions `(1 − J# J) z` move no part of the task.
pub fn null_space_projector(j: &DMatrix<f64>, inverse: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::identity(j.ncols(), j.ncols()) - inverse * j
}
