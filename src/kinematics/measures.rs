//! Dexterity measures of a Jacobian (section 2.2.2–2.2.3), from its singular values.
//!
//! Manipulability is Yoshikawa's `sqrt(det(J Jᵀ))`, i.e. the product of the `min(rows, n)`
//! singular values, so that it stays meaningful for chains of fewer joints than rows (a planar
//! 2R arm's translational rows give `l1 l2 |sin θ2|`). The full measure mixes units (the text's
//! warning in 2.2.3): the translational and rotational rows are reported apart too.

use nalgebra::DMatrix;
use serde::Serialize;

/// The measures of one configuration's Jacobian (rows `(ω, v)`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Measures {
    /// `sqrt(det(J Jᵀ))` over the whole Jacobian.
    pub manipulability: f64,
    /// The same for the translational rows `J_v`.
    pub manipulability_translation: f64,
    /// The same for the rotational rows `J_ω`.
    pub manipulability_rotation: f64,
    /// The smallest of the `min(6, n)` singular values of `J`.
    pub sigma_min: f64,
    /// `σ_min / σ_max` of `J`.
    pub inverse_condition: f64,
    /// The smallest of the `min(3, n)` singular values of `J_v`.
    pub sigma_min_translation: f64,
    /// `σ_min / σ_max` of `J_v`.
    pub inverse_condition_translation: f64,
}

impl Measures {
    /// Column names, in the order of [`Measures::to_array`].
    pub const NAMES: [&'static str; 7] = [
        "manipulability",
        "manipulability_translation",
        "manipulability_rotation",
        "sigma_min",
        "inverse_condition",
        "sigma_min_translation",
        "inverse_condition_translation",
    ];

    /// ```
    /// use screwbatch::kinematics::measures::{Measures, from_singular_values};
    /// let m = from_singular_values(&[2.0, 1.0], &[1.0], &[2.0]);
    /// assert_eq!(m.to_array()[..2], [2.0, 2.0]); // in the order of Measures::NAMES
    /// assert_eq!(Measures::NAMES[..2], ["manipulability", "manipulability_translation"]);
    /// ```
    pub fn to_array(&self) -> [f64; 7] {
        [
            self.manipulability,
            self.manipulability_translation,
            self.manipulability_rotation,
            self.sigma_min,
            self.inverse_condition,
            self.sigma_min_translation,
            self.inverse_condition_translation,
        ]
    }
}

/// The `min(rows, cols)` singular values, largest first, by nalgebra's SVD.
///
/// ```
/// use nalgebra::DMatrix;
/// use screwbatch::kinematics::measures::singular_values;
/// let j = DMatrix::from_row_slice(2, 3, &[3.0, 0.0, 0.0, 0.0, -4.0, 0.0]);
/// assert_eq!(singular_values(&j), [4.0, 3.0]); // min(rows, cols) of them, largest first
/// ```
pub fn singular_values(j: &DMatrix<f64>) -> Vec<f64> {
    // nalgebra's SVD gives min(rows, cols) of them; sorted here, not relying on its order.
    let mut s: Vec<f64> = j.clone().svd(false, false).singular_values.iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

fn product(s: &[f64]) -> f64 {
    s.iter().product()
}

fn inverse_condition(s: &[f64]) -> f64 {
    match (s.first(), s.last()) {
        (Some(&max), Some(&min)) if max > 0.0 => min / max,
        _ => 0.0,
    }
}

/// All measures of a 6×n Jacobian.
///
/// ```
/// use nalgebra::DMatrix;
/// use screwbatch::kinematics::measures;
/// // A planar 2R arm (links l1 = 1, l2 = 0.5, about z) at θ2 = 0.6: its translational rows have
/// // manipulability l1 l2 |sin θ2| (section 2.2.2).
/// let (l1, l2, t1, t2) = (1.0f64, 0.5, 0.3f64, 0.6f64);
/// let (s1, c1, s12, c12) = (t1.sin(), t1.cos(), (t1 + t2).sin(), (t1 + t2).cos());
/// #[rustfmt::skip]
/// let j = DMatrix::from_row_slice(6, 2, &[
///     0.0, 0.0, 0.0, 0.0, 1.0, 1.0, // ω: both about z
///     -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12, 0.0, 0.0, // v of the tip
/// ]);
/// let m = measures(&j);
/// assert!((m.manipulability_translation - l1 * l2 * t2.sin()).abs() < 1e-15);
/// // Both joints turn about z: the rotational rows have rank 1, so that measure is 0.
/// assert!(m.manipulability_rotation.abs() < 1e-15 && m.manipulability > 0.0);
/// ```
pub fn measures(j: &DMatrix<f64>) -> Measures {
    let full = singular_values(j);
    let rot = singular_values(&j.rows(0, 3).into_owned());
    let lin = singular_values(&j.rows(3, 3).into_owned());
    from_singular_values(&full, &rot, &lin)
}

/// The measures from the singular values, largest first, of `J`, of its rotational rows and of
/// its translational rows (`min(6, n)`, `min(3, n)`, `min(3, n)` of them).
///
/// ```
/// use screwbatch::kinematics::measures::from_singular_values;
/// let m = from_singular_values(&[3.0, 2.0, 0.5], &[3.0, 2.0], &[2.0, 0.5]);
/// assert_eq!((m.manipulability, m.sigma_min, m.inverse_condition), (3.0, 0.5, 0.5 / 3.0));
/// assert_eq!((m.manipulability_translation, m.inverse_condition_translation), (1.0, 0.25));
/// ```
pub fn from_singular_values(full: &[f64], rot: &[f64], lin: &[f64]) -> Measures {
    Measures {
        manipulability: product(full),
        manipulability_translation: product(lin),
        manipulability_rotation: product(rot),
        sigma_min: full.last().copied().unwrap_or(0.0),
        inverse_condition: inverse_condition(full),
        sigma_min_translation: lin.last().copied().unwrap_or(0.0),
        inverse_condition_translation: inverse_condition(lin),
    }
}
