//! The fast CPU path: batched f32 forward kinematics and Jacobians, laid out for SIMD across
//! configurations (structure of arrays within blocks of [`LANES`]), vectorised by the compiler
//! for the best instruction set found at run time (AVX-512, AVX2+FMA, or the baseline), and
//! spread over the cores with rayon.
//!
//! It computes the formulas of [`crate::kinematics`] specialised to unit joint screws: for a
//! revolute `S = (ω̂, v)`, `exp(S θ) = (1 + sin θ K + (1 − cos θ) K², θ v + (1 − cos θ) K v +
//! (θ − sin θ) K² v)` with `K = ω̂~` (eq. 1.51 with |ω| = 1); for a prismatic one, `(1, θ v)`.
//! Its sine and cosine are those of `shaders/common/trig.wgsl`. It is checked against the f64
//! reference with the GPU's f32 tolerances. Outputs use the GPU's flat layouts
//! ([`crate::gpu::kernels`]): a pose is 12 scalars (`R` row-major, `p`), a Jacobian follows its
//! pose column by column.

mod lanes;
pub mod measures;

use rayon::prelude::*;

use crate::kinematics::Frame;
use crate::model::{Chain, JointKind};
use lanes::{Block, LANES};

/// Configurations per rayon task.
const TASK: usize = 64 * LANES;

/// A chain's constants in f32, for the fast path.
pub struct FastChain {
    dof: usize,
    joints: Vec<JointConstants>,
    home: [f32; 12],
}

#[derive(Clone, Copy)]
struct JointConstants {
    revolute: bool,
    w: [f32; 3],
    v: [f32; 3],
    /// K = ω̂~ and K², row-major.
    k: [f32; 9],
    k2: [f32; 9],
    kv: [f32; 3],
    k2v: [f32; 3],
}

impl FastChain {
    pub fn new(chain: &Chain) -> Self {
        let joints = chain
            .joints()
            .iter()
            .zip(chain.space_screws())
            .map(|(joint, s)| {
                let k = crate::lie::so3::hat(&s.w);
                let k2 = k * k;
                let row_major =
                    |m: &nalgebra::Matrix3<f64>| std::array::from_fn(|i| m[(i / 3, i % 3)] as f32);
                let f3 = |x: nalgebra::Vector3<f64>| [x.x as f32, x.y as f32, x.z as f32];
                JointConstants {
                    revolute: joint.kind == JointKind::Revolute,
                    w: f3(s.w),
                    v: f3(s.v),
                    k: row_major(&k),
                    k2: row_major(&k2),
                    kv: f3(k * s.v),
                    k2v: f3(k2 * s.v),
                }
            })
            .collect();
        let home = crate::gpu::kernels::pose_to_flat(chain.home()).map(|x| x as f32);
        Self { dof: chain.dof(), joints, home }
    }

    pub fn dof(&self) -> usize {
        self.dof
    }
}

/// Tip poses, 12 scalars per configuration; `q` holds `dof` values per configuration.
pub fn fk(chain: &FastChain, q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; q.len() / chain.dof.max(1) * 12];
    fk_into(chain, q, &mut out);
    out
}

/// [`fk`] into a caller's buffer of `12 n` scalars, so that a loop can reuse it.
pub fn fk_into(chain: &FastChain, q: &[f64], out: &mut [f64]) {
    run(chain, q, out, 12, |b, q, count, out| lanes::dispatch_fk(chain, b, q, count, out))
}

/// Tip poses and Jacobians in `frame`: `12 + 6 dof` scalars per configuration.
pub fn jacobian(chain: &FastChain, q: &[f64], frame: Frame) -> Vec<f64> {
    let mut out = vec![0.0; q.len() / chain.dof.max(1) * (12 + 6 * chain.dof)];
    jacobian_into(chain, q, frame, &mut out);
    out
}

/// [`jacobian`] into a caller's buffer of `(12 + 6 dof) n` scalars.
pub fn jacobian_into(chain: &FastChain, q: &[f64], frame: Frame, out: &mut [f64]) {
    let stride = 12 + 6 * chain.dof;
    run(chain, q, out, stride, |b, q, count, out| lanes::dispatch_jacobian(chain, b, q, count, out, frame))
}

fn run(
    chain: &FastChain,
    q: &[f64],
    out: &mut [f64],
    out_stride: usize,
    block: impl Fn(&mut Block, &[f64], usize, &mut [f64]) + Sync,
) {
    let dof = chain.dof.max(1);
    assert_eq!(out.len(), q.len() / dof * out_stride, "output buffer size");
    q.par_chunks(TASK * dof).zip(out.par_chunks_mut(TASK * out_stride)).for_each(|(q, out)| {
        let mut scratch = Block::new(chain.dof);
        for (qb, ob) in q.chunks(LANES * dof).zip(out.chunks_mut(LANES * out_stride)) {
            block(&mut scratch, qb, qb.len() / dof, ob);
        }
    });
}
