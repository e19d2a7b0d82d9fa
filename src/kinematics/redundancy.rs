//! Resolution of redundancy (sections 2.2.3 and 2.3.2): for a wide Jacobian (`n > 6`), which
//! joint velocity gives a task twist, and the joint motions that leave the tool still.

use nalgebra::DMatrix;

/// The minimum-norm inverse `J⁺ = Jᵀ (J Jᵀ + λ 1)⁻¹`; `λ = 0` is the exact one of
/// `CONVENTIONS.md` (the text's eq. 2.8 prints the left inverse, for tall matrices), `λ > 0`
/// the damped least-squares inverse that stays bounded near singularities. `None` if `J Jᵀ`
/// is singular and `λ = 0`.
///
/// The damping `λ` is added to `J Jᵀ` as it is (m² and rad², Levenberg–Marquardt's form and
/// Pinocchio's `damp`), here and in the inverse kinematics' step
/// ([`crate::kinematics::ik::dls_step`]): one convention. Some texts write `λ²` for the same
/// term; their `λ = 0.1` is our `0.01`.
///
/// ```
/// use nalgebra::DMatrix;
/// use screwbatch::kinematics::redundancy::min_norm_inverse;
/// let j = DMatrix::from_row_slice(1, 2, &[3.0, 4.0]); // |J|² = 25
/// let exact = min_norm_inverse(&j, 0.0).unwrap();
/// assert!((exact[(0, 0)] - 3.0 / 25.0).abs() < 1e-15 && (exact[(1, 0)] - 4.0 / 25.0).abs() < 1e-15);
/// let damped = min_norm_inverse(&j, 25.0).unwrap(); // Jᵀ / (25 + λ): half the exact inverse
/// assert!((damped[(0, 0)] - 3.0 / 50.0).abs() < 1e-15);
/// ```
pub fn min_norm_inverse(j: &DMatrix<f64>, damping: f64) -> Option<DMatrix<f64>> {
    Some(j.transpose() * damped_gram(j, damping).cholesky()?.inverse())
}

/// `J Jᵀ + λ 1`, the damped Gram matrix of the minimum-norm inverse and of the damped
/// least-squares step.
pub(crate) fn damped_gram(j: &DMatrix<f64>, damping: f64) -> DMatrix<f64> {
    let rows = j.nrows();
    j * j.transpose() + DMatrix::identity(rows, rows) * damping
}

/// The inertia-weighted inverse `J# = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹` (2.24): of all joint velocities
/// that give the task twist, the one of least kinetic energy `½ q̇ᵀ M q̇`. `M` from CRBA.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use screwbatch::kinematics::redundancy::{min_norm_inverse, weighted_inverse};
/// // One task row, two joints: J = (1, 1). With M = diag(1, 3) the cheaper joint moves more.
/// let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let m = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 3.0]));
/// let w = weighted_inverse(&j, &m).unwrap();
/// assert!((w[(0, 0)] - 0.75).abs() < 1e-15 && (w[(1, 0)] - 0.25).abs() < 1e-15);
/// // With M = 1 it is the minimum-norm inverse.
/// let unweighted = weighted_inverse(&j, &DMatrix::identity(2, 2)).unwrap();
/// assert!((unweighted - min_norm_inverse(&j, 0.0).unwrap()).amax() < 1e-15);
/// ```
pub fn weighted_inverse(j: &DMatrix<f64>, m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let m_inv = m.clone().cholesky()?.inverse();
    let g = j * &m_inv * j.transpose();
    Some(&m_inv * j.transpose() * g.cholesky()?.inverse())
}

/// The null-space projector `1 − J# J` of a generalised inverse `J#` (either of the above):
/// joint motions `(1 − J# J) z` move no part of the task.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use screwbatch::kinematics::redundancy::{min_norm_inverse, null_space_projector};
/// let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let n = null_space_projector(&j, &min_norm_inverse(&j, 0.0).unwrap());
/// // Moving the two joints against each other leaves the task still: (1, −1) passes, (1, 1) does not.
/// assert!((&n * DVector::from_vec(vec![1.0, -1.0]) - DVector::from_vec(vec![1.0, -1.0])).amax() < 1e-15);
/// assert!((&n * DVector::from_vec(vec![1.0, 1.0])).amax() < 1e-15);
/// ```
pub fn null_space_projector(j: &DMatrix<f64>, inverse: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::identity(j.ncols(), j.ncols()) - inverse * j
}

/// Which generalised inverse resolves a task twist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Resolution {
    /// `J⁺ = Jᵀ (J Jᵀ + λ 1)⁻¹`, damped by `λ` (m², rad²: [`min_norm_inverse`]).
    MinimumNorm { damping: f64 },
    /// `J# = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹` (2.24), `M` by CRBA.
    InertiaWeighted,
}

/// For each configuration (`dof` values) and its task twist (6, world-aligned `(ω, v)`): the
/// joint velocity `J# T` and the null-space projector `1 − J# J` (row-major `dof × dof`), with the
/// world-aligned Jacobian, on every core. A configuration where the inverse does not exist is an
/// error that names its row.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::{Frame, jacobian};
/// use screwbatch::kinematics::redundancy::{Resolution, resolve_batch};
/// let panda = Chain::builtin("panda")?;
/// let q = [0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5];
/// let twist = [0.0, 0.0, 0.1, 0.05, 0.0, 0.0]; // (ω, v), world-aligned
/// let (qd, projectors) = resolve_batch(&panda, &q, &twist, Resolution::InertiaWeighted)?;
/// let j = jacobian(&panda, &q, Frame::WorldAligned);
/// let achieved = &j * nalgebra::DVector::from_column_slice(&qd);
/// assert!(achieved.iter().zip(twist).all(|(a, b)| (a - b).abs() < 1e-12)); // J q̇ = T
/// assert_eq!(projectors.len(), 49);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn resolve_batch(
    chain: &crate::model::Chain,
    q: &[f64],
    twists: &[f64],
    resolution: Resolution,
) -> crate::Result<(Vec<f64>, Vec<f64>)> {
    use rayon::prelude::*;
    let n = chain.dof();
    if !q.len().is_multiple_of(n) || twists.len() != 6 * (q.len() / n) {
        return Err(crate::Error::Shape {
            input: "task twists".into(),
            message: format!(
                "{} configurations need {} twist values, not {}",
                q.len() / n,
                6 * (q.len() / n),
                twists.len()
            ),
        });
    }
    let model = crate::dynamics::Model::new(chain);
    let rows: Vec<crate::Result<(Vec<f64>, Vec<f64>)>> = q
        .par_chunks_exact(n)
        .zip(twists.par_chunks_exact(6))
        .enumerate()
        .map(|(row, (qi, t))| {
            chain.check_configuration(qi, "configurations", row, false)?;
            let j = super::jacobian(chain, qi, super::Frame::WorldAligned);
            let inverse = match resolution {
                Resolution::MinimumNorm { damping } => min_norm_inverse(&j, damping),
                Resolution::InertiaWeighted => weighted_inverse(&j, &crate::dynamics::crba(&model, qi)),
            }
            .ok_or_else(|| crate::Error::Singular { input: "configurations".into(), row })?;
            let qd = &inverse * nalgebra::DVector::from_column_slice(t);
            let projector = null_space_projector(&j, &inverse);
            Ok((qd.as_slice().to_vec(), projector.transpose().as_slice().to_vec()))
        })
        .collect();
    let (mut qd, mut projectors) = (Vec::new(), Vec::new());
    for r in rows {
        let (a, b) = r?;
        qd.extend(a);
        projectors.extend(b);
    }
    Ok((qd, projectors))
}
