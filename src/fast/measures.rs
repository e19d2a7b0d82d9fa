//! The workspace measures on the fast path: singular values of the f32 Jacobian by one-sided
//! Jacobi on its rows, the CPU twin of `shaders/common/linalg.wgsl` (the reference uses
//! nalgebra's SVD in f64), [`LANES`] configurations at once in the widest SIMD at hand.

use rayon::prelude::*;

use super::lanes::{Block, F, array, store_pose, with_best_simd, world_jacobian_rows};
use super::{FastChain, TASK};
use crate::kinematics::Measures;
use crate::kinematics::measures::from_singular_values;
use crate::layout::pose_from_flat;
use crate::lie::Pose;

/// Configurations per lane group in [`measures_lanes`].
pub use super::lanes::LANES;

/// One sweep over all 15 pairs of the 6 rows, as `FULL_SWEEP` in `linalg.wgsl`: five rounds of
/// three disjoint pairs (round-robin order), so that neighbouring pairs do not depend on each
/// other and their divisions and square roots overlap.
#[rustfmt::skip]
const FULL_SWEEP: [(usize, usize); 15] = [
    (0, 1), (2, 3), (4, 5),
    (0, 2), (1, 4), (3, 5),
    (0, 3), (1, 5), (2, 4),
    (0, 4), (1, 3), (2, 5),
    (0, 5), (1, 2), (3, 4),
];

/// One sweep within rows 0–2 and within rows 3–5 (the rotational and translational blocks,
/// solved side by side), as `BLOCK_SWEEP` in `linalg.wgsl`.
const BLOCK_SWEEP: [(usize, usize); 6] = [(0, 1), (3, 4), (0, 2), (3, 5), (1, 2), (4, 5)];

/// The measures of one configuration's world-aligned Jacobian, given column by column (each a
/// twist `(ω, v)`), as the fast path writes it.
pub fn measures(columns: &[f64], n: usize) -> Measures {
    measures_lanes(&[columns], n).remove(0)
}

/// One-sided Jacobi (Hestenes) on the rows of [`LANES`] 6×n matrices at once (`rows[r * n + k]`),
/// over the row pairs of `sweep`, until no pair rotates (at most 10 sweeps): the CPU twin of
/// `orthogonalise_rows` in `linalg.wgsl`. Afterwards the rows' norms are the singular values.
/// A lane whose pair is already orthogonal gets `c = 1, s = 0`, which leaves its rows exactly
/// as they are, so each lane's result does not depend on its neighbours, and a block that has
/// converged is not changed by the other's further sweeps.
#[inline(always)]
fn orthogonalise_rows(rows: &mut [F], n: usize, sweep: &[(usize, usize)]) {
    for _ in 0..10 {
        let mut rotated = false;
        for &(p, q) in sweep {
            // The lane loops are written out: through `F`'s operators, and with the sums used
            // directly below, LLVM's SLP vectoriser scrambled the three sums across registers.
            let mut sums = [F::ZERO; 3];
            for k in 0..n {
                let (x, y) = (&rows[p * n + k].0, &rows[q * n + k].0);
                for l in 0..LANES {
                    sums[0].0[l] += x[l] * x[l];
                    sums[1].0[l] += y[l] * y[l];
                    sums[2].0[l] += x[l] * y[l];
                }
            }
            let [alpha, beta, gamma] = std::hint::black_box(sums);
            let rotate = ((alpha * beta).map(f32::sqrt) * 1e-6).lt(gamma.map(f32::abs));
            if !rotate.contains(&true) {
                continue;
            }
            rotated = true;
            // The rotation that makes rows p and q orthogonal (Golub & Van Loan, 8.6.3); in the
            // lanes that do not rotate (γ may be 0 there) it is replaced below.
            let zeta = (beta - alpha) / (gamma * 2.0);
            let sign = zeta.map(|z| if z >= 0.0 { 1.0 } else { -1.0 });
            let t = sign / (zeta.map(f32::abs) + (zeta * zeta + 1.0).map(f32::sqrt));
            let c = (t * t + 1.0).map(|x| 1.0 / x.sqrt());
            let s = F::select(&rotate, c * t, F::ZERO);
            let c = F::select(&rotate, c, F::splat(1.0));
            for k in 0..n {
                let (x, y) = (rows[p * n + k].0, rows[q * n + k].0);
                for l in 0..LANES {
                    rows[p * n + k].0[l] = c.0[l] * x[l] - s.0[l] * y[l];
                    rows[q * n + k].0[l] = s.0[l] * x[l] + c.0[l] * y[l];
                }
            }
        }
        if !rotated {
            break;
        }
    }
}

/// The norms of the 6 rows, lane by lane.
#[inline(always)]
fn row_norms(rows: &[F], n: usize) -> [F; 6] {
    array(
        #[inline(always)]
        |r| {
            let mut sum = F::ZERO;
            for x in &rows[r * n..(r + 1) * n] {
                sum = sum + *x * *x;
            }
            sum.map(f32::sqrt)
        },
    )
}

/// [`measures`] of up to [`LANES`] configurations' Jacobians at once (each `6 n` values, column
/// by column); a short group is padded with its first.
pub fn measures_lanes(columns: &[&[f64]], n: usize) -> Vec<Measures> {
    assert!(!columns.is_empty() && columns.len() <= LANES);
    let mut rows = vec![F::ZERO; 6 * n];
    for l in 0..LANES {
        let c = columns.get(l).unwrap_or(&columns[0]);
        for k in 0..n {
            for a in 0..6 {
                rows[a * n + k].0[l] = c[6 * k + a] as f32;
            }
        }
    }
    let mut copy = vec![F::ZERO; 6 * n];
    let (full, blocks) = with_best_simd(
        #[inline(always)]
        || singular_values(&mut rows, &mut copy, n),
    );
    lane_measures(&full, &blocks, n, columns.len())
}

/// The tip pose and the measures of each configuration of `q` (rows of `dof`), in the order of
/// `q`: forward kinematics, the world-aligned Jacobian and its singular values fused per block of
/// [`LANES`], on every core. The fast path's twin of the workspace kernel's per-sample work.
pub fn tip_and_measures(chain: &FastChain, q: &[f64]) -> Vec<(Pose, Measures)> {
    let n = chain.dof();
    let dof = n.max(1);
    q.par_chunks(TASK * dof)
        .flat_map_iter(|task| {
            let mut block = Block::new(chain);
            let (mut rows, mut copy) = (vec![F::ZERO; 6 * n], vec![F::ZERO; 6 * n]);
            let mut out = Vec::with_capacity(task.len() / dof);
            for qb in task.chunks(LANES * dof) {
                let count = qb.len() / dof;
                let (h, full, blocks) = with_best_simd(
                    #[inline(always)]
                    || {
                        let h = world_jacobian_rows(chain, &mut block, qb, count, &mut rows);
                        let (full, blocks) = singular_values(&mut rows, &mut copy, n);
                        (h, full, blocks)
                    },
                );
                let mut poses = [0.0f64; 12 * LANES];
                store_pose(&h, &mut poses, 12, count);
                let measures = lane_measures(&full, &blocks, n, count);
                out.extend(poses.chunks_exact(12).map(pose_from_flat).zip(measures));
            }
            out
        })
        .collect()
}

/// The row norms after orthogonalising all 6 rows (`J`'s singular values) and after
/// orthogonalising the two 3-row blocks of a copy in `blocks` (`J_ω`'s and `J_v`'s). Both are
/// rotated in place.
#[inline(always)]
fn singular_values(rows: &mut [F], blocks: &mut [F], n: usize) -> ([F; 6], [F; 6]) {
    blocks.copy_from_slice(rows);
    orthogonalise_rows(rows, n, &FULL_SWEEP);
    orthogonalise_rows(blocks, n, &BLOCK_SWEEP);
    (row_norms(rows, n), row_norms(blocks, n))
}

/// The measures of the first `count` lanes, from [`singular_values`].
fn lane_measures(full: &[F; 6], blocks: &[F; 6], n: usize, count: usize) -> Vec<Measures> {
    // Each lane's singular values, largest first, `min(rows, n)` of them.
    let largest_first = |rows: &[F], l: usize| {
        let mut x = [0.0f64; 6];
        for (x, row) in x.iter_mut().zip(rows) {
            *x = f64::from(row.0[l]);
        }
        let x = &mut x[..rows.len()];
        x.sort_unstable_by(|a, b| b.total_cmp(a));
        let mut out = [0.0f64; 6];
        out[..x.len()].copy_from_slice(x);
        (out, rows.len().min(n))
    };
    (0..count)
        .map(|l| {
            let (f, nf) = largest_first(full, l);
            let (r, nr) = largest_first(&blocks[..3], l);
            let (s, ns) = largest_first(&blocks[3..], l);
            from_singular_values(&f[..nf], &r[..nr], &s[..ns])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{BLOCK_SWEEP, FULL_SWEEP};

    /// The pairs of `name`'s table in `linalg.wgsl`.
    fn wgsl_sweep(name: &str) -> Vec<(usize, usize)> {
        let source = include_str!("../../shaders/common/linalg.wgsl");
        let table = source.split(&format!("const {name} = ")).nth(1).unwrap().split(");\n").next().unwrap();
        table
            .split("vec2(")
            .skip(1)
            .map(|pair| {
                let mut it = pair.split(|c: char| !c.is_ascii_digit()).filter(|s| !s.is_empty());
                (it.next().unwrap().parse().unwrap(), it.next().unwrap().parse().unwrap())
            })
            .collect()
    }

    #[test]
    fn the_twins_sweep_in_the_same_order() {
        assert_eq!(wgsl_sweep("FULL_SWEEP"), FULL_SWEEP);
        assert_eq!(wgsl_sweep("BLOCK_SWEEP"), BLOCK_SWEEP);
    }

    #[test]
    fn a_sweep_visits_each_pair_once_in_rounds_of_disjoint_pairs() {
        let check = |sweep: &[(usize, usize)], per_round: usize, pairs: Vec<(usize, usize)>| {
            let mut seen: Vec<_> = sweep.to_vec();
            seen.sort();
            assert_eq!(seen, pairs);
            for round in sweep.chunks(per_round) {
                let mut rows: Vec<usize> = round.iter().flat_map(|&(p, q)| [p, q]).collect();
                rows.sort();
                rows.dedup();
                assert_eq!(rows.len(), 2 * per_round, "{round:?} share a row");
            }
        };
        let pairs = |rows: std::ops::Range<usize>, block: usize| -> Vec<(usize, usize)> {
            let mut v = Vec::new();
            for p in rows.clone() {
                for q in p + 1..rows.end {
                    if p / block == q / block {
                        v.push((p, q));
                    }
                }
            }
            v
        };
        check(&FULL_SWEEP, 3, pairs(0..6, 6));
        check(&BLOCK_SWEEP, 2, pairs(0..6, 3));
    }
}
