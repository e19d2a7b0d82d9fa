//! The workspace measures on the fast path: singular values of the f32 Jacobian by one-sided
//! Jacobi on its rows, the CPU twin of `shaders/common/linalg.wgsl` (the reference uses
//! nalgebra's SVD in f64).

use crate::kinematics::Measures;
use crate::kinematics::measures::from_singular_values;

/// The singular values of rows `first..first + m` of the 6×n row-major `rows`, largest first.
/// The rows are rotated in place.
pub fn row_singular_values(rows: &mut [f32], n: usize, first: usize, m: usize) -> Vec<f64> {
    for _ in 0..10 {
        let mut rotated = false;
        for p in first..first + m {
            for q in p + 1..first + m {
                let (mut alpha, mut beta, mut gamma) = (0.0f32, 0.0f32, 0.0f32);
                for k in 0..n {
                    let (x, y) = (rows[p * n + k], rows[q * n + k]);
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma.abs() <= 1e-6 * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                // The rotation that makes rows p and q orthogonal (Golub & Van Loan, 8.6.3).
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for k in 0..n {
                    let (x, y) = (rows[p * n + k], rows[q * n + k]);
                    rows[p * n + k] = c * x - s * y;
                    rows[q * n + k] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut sv: Vec<f64> = (first..first + m)
        .map(|p| (rows[p * n..(p + 1) * n].iter().map(|x| x * x).sum::<f32>()).sqrt() as f64)
        .collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    sv.truncate(m.min(n));
    sv
}

/// The measures of one configuration's world-aligned Jacobian, given column by column (each a
/// twist `(ω, v)`), as the fast path writes it.
pub fn measures(columns: &[f64], n: usize) -> Measures {
    let mut rows = vec![0.0f32; 6 * n];
    for k in 0..n {
        for a in 0..6 {
            rows[a * n + k] = columns[6 * k + a] as f32;
        }
    }
    let mut rot = rows.clone();
    let mut lin = rows.clone();
    let full = row_singular_values(&mut rows, n, 0, 6);
    let r = row_singular_values(&mut rot, n, 0, 3);
    let l = row_singular_values(&mut lin, n, 3, 3);
    from_singular_values(&full, &r, &l)
}
