//! The workspace measures on the fast path: singular values of the f32 Jacobian by one-sided
//! Jacobi on its rows, the CPU twin of `shaders/common/linalg.wgsl` (the reference uses
//! nalgebra's SVD in f64).

use crate::kinematics::Measures;
use crate::kinematics::measures::from_singular_values;

/// The measures of one configuration's world-aligned Jacobian, given column by column (each a
/// twist `(ω, v)`), as the fast path writes it.
pub fn measures(columns: &[f64], n: usize) -> Measures {
    measures_lanes(&[columns], n).remove(0)
}

/// Configurations per lane group in [`measures_lanes`].
pub const LANES: usize = 8;

type Lanes = [f32; LANES];

/// The singular values of rows `first..first + m` of [`LANES`] 6×n matrices at once, lane by lane
/// (`rows[r * n + k][lane]`), by one-sided Jacobi: the CPU twin of
/// `shaders/common/linalg.wgsl`. The rows are rotated in place. Sweeps continue while any lane
/// rotates; a lane whose rows are already orthogonal is left exactly as it is, so each lane's
/// result does not depend on its neighbours.
fn row_singular_values_lanes(rows: &mut [Lanes], n: usize, first: usize, m: usize) -> Vec<Lanes> {
    for _ in 0..10 {
        let mut rotated = false;
        for p in first..first + m {
            for q in p + 1..first + m {
                let (mut alpha, mut beta, mut gamma) = ([0.0f32; LANES], [0.0f32; LANES], [0.0f32; LANES]);
                for k in 0..n {
                    let (x, y) = (rows[p * n + k], rows[q * n + k]);
                    for l in 0..LANES {
                        alpha[l] += x[l] * x[l];
                        beta[l] += y[l] * y[l];
                        gamma[l] += x[l] * y[l];
                    }
                }
                let (mut c, mut s) = ([1.0f32; LANES], [0.0f32; LANES]);
                for l in 0..LANES {
                    if gamma[l].abs() > 1e-6 * (alpha[l] * beta[l]).sqrt() {
                        rotated = true;
                        let zeta = (beta[l] - alpha[l]) / (2.0 * gamma[l]);
                        let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                        c[l] = 1.0 / (1.0 + t * t).sqrt();
                        s[l] = c[l] * t;
                    }
                }
                for k in 0..n {
                    let (x, y) = (rows[p * n + k], rows[q * n + k]);
                    for l in 0..LANES {
                        rows[p * n + k][l] = c[l] * x[l] - s[l] * y[l];
                        rows[q * n + k][l] = s[l] * x[l] + c[l] * y[l];
                    }
                }
            }
        }
        if !rotated {
            break;
        }
    }
    (first..first + m)
        .map(|p| {
            let mut norm = [0.0f32; LANES];
            for k in 0..n {
                for l in 0..LANES {
                    norm[l] += rows[p * n + k][l] * rows[p * n + k][l];
                }
            }
            norm.map(f32::sqrt)
        })
        .collect()
}

/// [`measures`] of up to [`LANES`] configurations' Jacobians at once (each `6 n` values, column
/// by column); a short group is padded with its first.
pub fn measures_lanes(columns: &[&[f64]], n: usize) -> Vec<Measures> {
    assert!(!columns.is_empty() && columns.len() <= LANES);
    let mut rows = vec![[0.0f32; LANES]; 6 * n];
    for l in 0..LANES {
        let c = columns.get(l).unwrap_or(&columns[0]);
        for k in 0..n {
            for a in 0..6 {
                rows[a * n + k][l] = c[6 * k + a] as f32;
            }
        }
    }
    let (mut rot, mut lin) = (rows.clone(), rows.clone());
    let full = row_singular_values_lanes(&mut rows, n, 0, 6);
    let r = row_singular_values_lanes(&mut rot, n, 0, 3);
    let s = row_singular_values_lanes(&mut lin, n, 3, 3);
    let lane = |v: &[Lanes], l: usize, m: usize| -> Vec<f64> {
        let mut x: Vec<f64> = v.iter().map(|a| a[l] as f64).collect();
        x.sort_by(|a, b| b.total_cmp(a));
        x.truncate(m.min(n));
        x
    };
    (0..columns.len())
        .map(|l| from_singular_values(&lane(&full, l, 6), &lane(&r, l, 3), &lane(&s, l, 3)))
        .collect()
}
