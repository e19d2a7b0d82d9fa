//! A spatial spring's energy and wrench on the fast path: [`crate::lie::Spring`] in f32,
//! [`LANES`] relative poses per block, every core.
//!
//! Eq. (3.15) and the energy in the form that `shaders/springs.wgsl` computes too, with
//! `A = G_o R`, `C = G_c R`, `q = Rᵀ p`, `s = 2 as(C)` (as a vector) and `K_t` applied to `p`
//! and `q` (the identities `2 as(G x̃) = K x` for a co-stiffness `G` of `K`, and `2 as(M x̃) =
//! (tr M 1 − Mᵀ) x`, turn the text's 3x3 products into these):
//!
//! - `V = ¼ (pᵀ K_t p + qᵀ K_t q) + ½ tr K_o − tr A + s·q`
//! - `m = −2 as(A) + ½ q × K_t q + Cᵀ q − tr(C) q`
//! - `f = −½ (Rᵀ K_t p + K_t q) − s`

use rayon::prelude::*;

use super::lanes::{
    F, LANES, M3, V3, add, array, cross, dot, mat_mul, mat_t_vec, mat_vec, scale, sub, with_best_simd,
};
use crate::layout::Real;
use crate::lie::Spring;

/// Poses per rayon task.
const TASK: usize = 64 * LANES;

/// The spring's constants in f32, splatted over the lanes.
struct Constants {
    g_o: M3,
    g_c: M3,
    k_t: M3,
    half_trace_k_o: F,
}

impl Constants {
    fn new(s: &Spring) -> Self {
        let m3 = |m: &nalgebra::Matrix3<f64>| -> M3 {
            array(
                #[inline(always)]
                |i| {
                    array(
                        #[inline(always)]
                        |k| F::splat(m[(i, k)] as f32),
                    )
                },
            )
        };
        Constants {
            g_o: m3(&Spring::co_stiffness(&s.k_o)),
            g_c: m3(&Spring::co_stiffness(&s.k_c)),
            k_t: m3(&s.k_t),
            half_trace_k_o: F::splat((0.5 * s.k_o.trace()) as f32),
        }
    }
}

/// `2 as(m)` as a vector: `(m₂₁ − m₁₂, m₀₂ − m₂₀, m₁₀ − m₀₁)`.
#[inline(always)]
fn twice_skew_part(m: &M3) -> V3 {
    [m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]]
}

#[inline(always)]
fn trace(m: &M3) -> F {
    m[0][0] + m[1][1] + m[2][2]
}

/// `V`, `m` and `f` of one block of relative poses.
#[inline(always)]
fn block(c: &Constants, r: &M3, p: &V3) -> (F, V3, V3) {
    let (a, cm) = (mat_mul(&c.g_o, r), mat_mul(&c.g_c, r));
    let q = mat_t_vec(r, p);
    let (kp, kq) = (mat_vec(&c.k_t, p), mat_vec(&c.k_t, &q));
    let s = twice_skew_part(&cm);
    let quarter = F::splat(0.25);
    let half = F::splat(0.5);
    let energy = quarter * (dot(p, &kp) + dot(&q, &kq)) + c.half_trace_k_o - trace(&a) + dot(&s, &q);
    let m = add(
        &sub(&scale(&cross(&q, &kq), half), &twice_skew_part(&a)),
        &sub(&mat_t_vec(&cm, &q), &scale(&q, trace(&cm))),
    );
    let f = sub(&scale(&add(&mat_t_vec(r, &kp), &kq), -half), &s);
    (energy, m, f)
}

/// Each pose's energy into `energy` and wrench `(m, f)` into `wrench` (6 per pose), from `poses`,
/// row-major 4x4s: as [`Spring::energy`] and [`Spring::wrench`], in f32.
pub fn evaluate<T: Real>(spring: &Spring, poses: &[T], energy: &mut [T], wrench: &mut [T]) {
    let c = Constants::new(spring);
    poses
        .par_chunks(16 * TASK)
        .zip(energy.par_chunks_mut(TASK))
        .zip(wrench.par_chunks_mut(6 * TASK))
        .for_each(|((poses, energy), wrench)| {
            with_best_simd(|| {
                for ((poses, energy), wrench) in
                    poses.chunks(16 * LANES).zip(energy.chunks_mut(LANES)).zip(wrench.chunks_mut(6 * LANES))
                {
                    let count = energy.len();
                    let at = |l: usize, k: usize| if l < count { poses[16 * l + k].to_f32() } else { 0.0 };
                    let lanes = |k: usize| F(array(|l| at(l, k)));
                    let r: M3 = array(|i| array(|k| lanes(4 * i + k)));
                    let p: V3 = array(|i| lanes(4 * i + 3));
                    let (v, m, f) = block(&c, &r, &p);
                    for l in 0..count {
                        energy[l] = T::from_f32(v.0[l]);
                        for k in 0..3 {
                            wrench[6 * l + k] = T::from_f32(m[k].0[l]);
                            wrench[6 * l + 3 + k] = T::from_f32(f[k].0[l]);
                        }
                    }
                }
            })
        });
}
