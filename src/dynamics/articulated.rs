//! Articulated inertia (section 2.3.1): a body `I^2` hung from a body `I^1` by a joint of
//! twists `Z` (one column per joint freedom), all in the same frame.

use nalgebra::{DMatrix, Matrix6};

/// The projector `P^2 = 1 − I^2 Z (Zᵀ I^2 Z)⁻¹ Zᵀ` (2.17): it takes a wrench on body 2 to the
/// wrench that body 1 feels through the joint (2.22–2.23), and `P^2 P^2 = P^2` (2.18).
/// `None` when `Zᵀ I^2 Z` is singular (a massless body on the joint).
pub fn projector(i2: &Matrix6<f64>, z: &DMatrix<f64>) -> Option<Matrix6<f64>> {
    assert_eq!(z.nrows(), 6, "joint twists are 6-vectors");
    let iz = i2 * z;
    let d = (z.transpose() * &iz).try_inverse()?;
    let p = DMatrix::identity(6, 6) - iz * d * z.transpose();
    Some(Matrix6::from_iterator(p.iter().copied()))
}

/// The articulated inertia `I_a^1 = I^1 + I^2 − I^2 Z (Zᵀ I^2 Z)⁻¹ Zᵀ I^2` (2.16), which is
/// `I^1 + P^2 I^2` (2.19): the inertia that body 1 shows when the joint is free.
pub fn articulated_inertia(i1: &Matrix6<f64>, i2: &Matrix6<f64>, z: &DMatrix<f64>) -> Option<Matrix6<f64>> {
    Some(i1 + projector(i2, z)? * i2)
}
