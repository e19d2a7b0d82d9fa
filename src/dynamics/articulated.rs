//! Articulated inertia (section 2.3.1): a body `I^2` hung from a body `I^1` by a joint of
//! twists `Z` (one column per joint freedom), all in the same frame.

use nalgebra::{DMatrix, Matrix6};

/// The projector `P^2 = 1 − I^2 Z (Zᵀ I^2 Z)⁻¹ Zᵀ` (2.17): it takes a wrench on body 2 to the
/// wrench that body 1 feels through the joint (2.22–2.23), and `P^2 P^2 = P^2` (2.18).
/// `None` when `Zᵀ I^2 Z` is singular (a massless body on the joint).
///
/// ```
/// use nalgebra::{DMatrix, Matrix3, Vector3};
/// use screwbatch::SpatialInertia;
/// use screwbatch::dynamics::projector;
/// let i2 = SpatialInertia::new(2.0, Vector3::new(0.3, 0.0, 0.1), Matrix3::identity() * 0.02)?.matrix();
/// let z = DMatrix::from_column_slice(6, 1, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]); // a revolute joint about z
/// let p = projector(&i2, &z).unwrap();
/// assert!((p * p - p).amax() < 1e-12); // a projector (2.18)
/// // A wrench along the joint's freedom, I² Z, is not felt through the free joint.
/// assert!((p * (i2 * z.fixed_view::<6, 1>(0, 0))).amax() < 1e-14);
/// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
/// ```
pub fn projector(i2: &Matrix6<f64>, z: &DMatrix<f64>) -> Option<Matrix6<f64>> {
    assert_eq!(z.nrows(), 6, "joint twists are 6-vectors");
    let iz = i2 * z;
    let d = (z.transpose() * &iz).try_inverse()?;
    let p = DMatrix::identity(6, 6) - iz * d * z.transpose();
    Some(Matrix6::from_iterator(p.iter().copied()))
}

/// The articulated inertia `I_a^1 = I^1 + I^2 − I^2 Z (Zᵀ I^2 Z)⁻¹ Zᵀ I^2` (2.16), which is
/// `I^1 + P^2 I^2` (2.19): the inertia that body 1 shows when the joint is free.
///
/// ```
/// use nalgebra::{DMatrix, Matrix3, Vector3};
/// use screwbatch::SpatialInertia;
/// use screwbatch::dynamics::articulated_inertia;
/// // A body on a prismatic joint along x: body 1 feels none of its mass along x.
/// let i1 = SpatialInertia::new(1.0, Vector3::zeros(), Matrix3::identity() * 0.01)?.matrix();
/// let i2 = SpatialInertia::new(2.0, Vector3::zeros(), Matrix3::identity() * 0.02)?.matrix();
/// let z = DMatrix::from_column_slice(6, 1, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
/// let ia = articulated_inertia(&i1, &i2, &z).unwrap();
/// assert!((ia[(3, 3)] - 1.0).abs() < 1e-15 && (ia[(4, 4)] - 3.0).abs() < 1e-15); // along x 1, along y 1 + 2
/// # Ok::<(), screwbatch::lie::inertia::InertiaError>(())
/// ```
pub fn articulated_inertia(i1: &Matrix6<f64>, i2: &Matrix6<f64>, z: &DMatrix<f64>) -> Option<Matrix6<f64>> {
    Some(i1 + projector(i2, z)? * i2)
}
