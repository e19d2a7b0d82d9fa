//! The fast CPU path: batched f32 kernels laid out for SIMD across configurations (structure of
//! arrays within blocks of [`LANES`]), vectorised by the compiler for the best instruction set
//! found at run time (AVX-512, AVX2+FMA, or the baseline: [`Simd`]), and spread over the cores
//! with rayon. Forward kinematics and Jacobians here; the workspace measures, chain dynamics,
//! rigid bodies and inverse kinematics in the submodules.
//!
//! It computes the product of exponentials in the factored form of
//! [`crate::kinematics::ZFactors`]: each joint a turn about (or a slide along) its own z axis
//! between constant poses, and each space Jacobian column the z axis and origin of the running
//! product. Its sine and cosine are those of `shaders/common/trig.wgsl`. It is checked against the f64
//! reference with the GPU's f32 tolerances. Callers reach its kinematics through
//! [`crate::batch::Robot`] on [`crate::batch::Backend::Fast`], in the typed batches' layouts
//! (a row-major 4x4 per pose, a row-major `6 × dof` per Jacobian). Inside the crate the kernels
//! also write the GPU's flat rows, which the studies and the kernel-only timings read: a pose as
//! 12 scalars (`R` row-major, `p`), a Jacobian after its pose, column by column.

pub mod bodies;
pub(crate) mod capability;
pub mod dynamics;
pub mod ik;
mod lanes;
pub mod measures;
pub(crate) mod placement;
pub mod springs;
pub(crate) mod tree;

use rayon::prelude::*;

use crate::kinematics::{Frame, ZFactors};
pub use crate::layout::Real;
use crate::model::Chain;
use lanes::{Block, LANES, with_best_simd};
pub use lanes::{STREAM_ABOVE, Simd};

/// Configurations per rayon task.
const TASK: usize = 64 * LANES;

/// A chain's constants in f32, for the fast path: the factors of [`ZFactors`].
pub struct FastChain {
    /// The coordinates per configuration ([`Chain::dof`]).
    dof: usize,
    /// Per joint on the chain, `(c_j, a_j)` of `θ_j = a_j q[c_j]`, for a coupled chain.
    coupling: Option<Vec<(usize, lanes::F)>>,
    /// `A_1 … A_{n+1}`, 12 scalars each (`R` row-major, `p`).
    links: Vec<[f32; 12]>,
    /// Per joint: `Some(pitch)` for a revolute joint, `None` for a prismatic one.
    pitch: Vec<Option<f32>>,
}

impl FastChain {
    /// The kernels take the chain's coordinates ([`Chain::dof`] per configuration) and give a
    /// Jacobian column per coordinate, mimic joints coupled as [`Chain::coupling`] says.
    pub fn new(chain: &Chain) -> Self {
        let factors = ZFactors::new(chain);
        let links = factors.links.iter().map(|a| crate::layout::pose_to_flat(a).map(|x| x as f32)).collect();
        let pitch = factors.pitch.iter().map(|h| h.map(|h| h as f32)).collect();
        let coupling = chain.is_coupled().then(|| {
            chain.coupling().iter().map(|c| (c.coordinate, lanes::F::splat(c.multiplier as f32))).collect()
        });
        Self { dof: chain.dof(), coupling, links, pitch }
    }

    /// [`FastChain::new`], once the chain's kinematic constants are known to be finite in f32
    /// ([`Chain::check_precision`]): the library's fast kernels take their constants from here.
    pub fn checked(chain: &Chain) -> crate::Result<Self> {
        chain.check_precision(crate::layout::Precision::F32, false)?;
        Ok(Self::new(chain))
    }

    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The joints on the chain: [`FastChain::dof`] where nothing is coupled.
    pub(crate) fn joint_count(&self) -> usize {
        self.pitch.len()
    }
}

/// The fast path as the bench and the command line name it: "cpu (f32 avx512, 2 threads)".
pub fn describe() -> String {
    format!("cpu (f32 {}, {} threads)", Simd::chosen().name(), rayon::current_num_threads())
}

/// Tip poses, 12 scalars per configuration; `q` holds `dof` values per configuration.
pub(crate) fn fk<T: Real>(chain: &FastChain, q: &[T]) -> Vec<T> {
    let mut out = T::zeros(q.len() / chain.dof.max(1) * 12);
    fk_into(chain, q, &mut out);
    out
}

/// [`fk`] into a caller's buffer of `12 n` scalars, so that a loop can reuse it.
pub(crate) fn fk_into<T: Real>(chain: &FastChain, q: &[T], out: &mut [T]) {
    run(chain, q, out, 12, |b, q, count, out| {
        with_best_simd(
            #[inline(always)]
            || lanes::fk_block(chain, b, q, count, out),
        )
    })
}

/// Tip poses and Jacobians in `frame`: `12 + 6 dof` scalars per configuration.
#[cfg(test)]
pub(crate) fn jacobian<T: Real>(chain: &FastChain, q: &[T], frame: Frame) -> Vec<T> {
    let mut out = T::zeros(q.len() / chain.dof.max(1) * (12 + 6 * chain.dof));
    jacobian_into(chain, q, frame, &mut out);
    out
}

/// The flat pose-and-Jacobian rows (`12 + 6 dof` scalars per configuration) into a caller's
/// buffer of `(12 + 6 dof) n` scalars.
pub(crate) fn jacobian_into<T: Real>(chain: &FastChain, q: &[T], frame: Frame, out: &mut [T]) {
    let stride = 12 + 6 * chain.dof;
    run(chain, q, out, stride, |b, q, count, out| {
        with_best_simd(
            #[inline(always)]
            || lanes::jacobian_block(chain, b, q, count, out, frame),
        )
    })
}

/// [`fk_into`] in the layout of [`crate::batch::Poses`]: a row-major 4x4 matrix (16 scalars)
/// per configuration.
pub(crate) fn fk_matrices_into<T: Real>(chain: &FastChain, q: &[T], out: &mut [T]) {
    run(chain, q, out, 16, |b, q, count, out| {
        with_best_simd(
            #[inline(always)]
            || lanes::fk_matrix_block(chain, b, q, count, out),
        )
    })
}

/// [`jacobian_into`] in the layouts of [`crate::batch::Poses`] and [`crate::batch::Jacobians`]:
/// per configuration a row-major 4x4 matrix into `poses` and a row-major `6 × dof` Jacobian
/// (rows `(ω, v)`) into `jacobians`.
pub(crate) fn jacobian_matrices_into<T: Real>(
    chain: &FastChain,
    q: &[T],
    frame: Frame,
    poses: &mut [T],
    jacobians: &mut [T],
) {
    let dof = chain.dof.max(1);
    let n = q.len() / dof;
    assert!(poses.len() == 16 * n && jacobians.len() == 6 * chain.dof * n, "output buffer sizes");
    let jac = 6 * chain.dof;
    q.par_chunks(TASK * dof)
        .zip(poses.par_chunks_mut(TASK * 16))
        .zip(jacobians.par_chunks_mut((TASK * jac).max(1)))
        .for_each(|((q, poses), jacobians)| {
            let mut b = Block::for_output(chain, n * (16 + jac) * std::mem::size_of::<T>());
            for ((qb, pb), jb) in
                q.chunks(LANES * dof).zip(poses.chunks_mut(LANES * 16)).zip(jacobians.chunks_mut(LANES * jac))
            {
                with_best_simd(
                    #[inline(always)]
                    || lanes::jacobian_matrix_block(chain, &mut b, qb, qb.len() / dof, pb, jb, frame),
                )
            }
            b.finish();
        });
}

fn run<T: Real>(
    chain: &FastChain,
    q: &[T],
    out: &mut [T],
    out_stride: usize,
    block: impl Fn(&mut Block, &[T], usize, &mut [T]) + Sync,
) {
    let dof = chain.dof.max(1);
    assert_eq!(out.len(), q.len() / dof * out_stride, "output buffer size");
    let out_all = std::mem::size_of_val(out);
    q.par_chunks(TASK * dof).zip(out.par_chunks_mut(TASK * out_stride)).for_each(|(q, out)| {
        let mut scratch = Block::for_output(chain, out_all);
        for (qb, ob) in q.chunks(LANES * dof).zip(out.chunks_mut(LANES * out_stride)) {
            block(&mut scratch, qb, qb.len() / dof, ob);
        }
        scratch.finish();
    });
}

#[cfg(test)]
mod tests {
    use super::{
        FastChain, STREAM_ABOVE, fk, fk_into, fk_matrices_into, jacobian, jacobian_into,
        jacobian_matrices_into,
    };
    use crate::kinematics::Frame;
    use crate::model::{self, Chain};
    use crate::testing::{Rng, batch, helical_chain, random_chain};

    /// The matrix layouts (the batched API's `Poses` and `Jacobians`) hold the flat layout's
    /// values to the bit, rearranged: a 4x4 `[[R, p], [0, 1]]` per pose, a row-major 6 × dof per
    /// Jacobian. The buffers are poisoned with NaN first, so that an entry left unwritten fails;
    /// the flat FK is the flat Jacobian's pose, to the bit.
    fn check_matrix_layouts(chain: &Chain, q: &[f64]) {
        let fc = FastChain::new(chain);
        let (dof, n) = (fc.dof(), q.len() / fc.dof());
        let flat_fk = fk(&fc, q);
        let mut fk_poses = vec![f64::NAN; 16 * n];
        fk_matrices_into(&fc, q, &mut fk_poses);
        for frame in Frame::ALL {
            let flat = jacobian(&fc, q, frame);
            assert_eq!(flat.len(), n * (12 + 6 * dof));
            let mut poses = vec![f64::NAN; 16 * n];
            let mut jacobians = vec![f64::NAN; 6 * dof * n];
            jacobian_matrices_into(&fc, q, frame, &mut poses, &mut jacobians);
            for i in 0..n {
                let x = &flat[i * (12 + 6 * dof)..(i + 1) * (12 + 6 * dof)];
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&flat_fk[12 * i..12 * (i + 1)]),
                    bits(&x[..12]),
                    "flat fk {i} of {n}, {frame:?}"
                );
                let want = [
                    x[0], x[1], x[2], x[9], x[3], x[4], x[5], x[10], x[6], x[7], x[8], x[11], 0.0, 0.0, 0.0,
                    1.0,
                ];
                assert_eq!(&poses[16 * i..16 * (i + 1)], &want, "pose {i} of {n}, {frame:?}");
                assert_eq!(&fk_poses[16 * i..16 * (i + 1)], &want, "fk pose {i} of {n}");
                for r in 0..6 {
                    for c in 0..dof {
                        let got = jacobians[6 * dof * i + r * dof + c];
                        assert_eq!(
                            got.to_bits(),
                            x[12 + 6 * c + r].to_bits(),
                            "J[{r}][{c}] of item {i}, {frame:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn matrix_layouts_are_the_flat_layouts_rearranged() {
        let mut rng = Rng::fresh("fast_layouts");
        for name in model::builtin::NAMES {
            let chain = model::load(name, None).unwrap();
            for n in [0, 1, 15, 16, 17, 1023, 1025] {
                check_matrix_layouts(&chain, &batch(&mut rng, &chain, n));
            }
        }
        let chains = [1, 2, 3, 6, 9, 17, 32].map(|n| random_chain(&mut rng, n));
        let helical = [3, 7].map(|n| helical_chain(&mut rng, n));
        for chain in chains.iter().chain(&helical) {
            let size = 33 + rng.below(200);
            check_matrix_layouts(chain, &batch(&mut rng, chain, size));
        }
    }

    /// Outputs beyond the last-level cache go out by streaming stores ([`STREAM_ABOVE`]): the
    /// same bits as the same configurations in batches small enough to be written plainly, in
    /// f64 and f32, in every layout that streams (the flat ones among them), into buffers
    /// poisoned first and starting off a 16-byte boundary (so that the streamed middle has
    /// unaligned ends).
    #[test]
    fn streamed_outputs_equal_the_cached_ones() {
        let chain = model::load("panda", None).unwrap();
        let (fc, dof) = (FastChain::new(&chain), chain.dof());
        // 5e5 matrices of 16 f64 (64 MB), Jacobian rows of 54 f32 (108 MB): both above the bound.
        let n = 500_003;
        assert!(n * 16 * 8 > STREAM_ABOVE && n * 54 * 4 > STREAM_ABOVE);
        let q = batch(&mut Rng::fresh("fast_streamed"), &chain, n);
        let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
        let small = 10_000;

        let mut big = vec![f64::NAN; 16 * n + 1];
        fk_matrices_into(&fc, &q, &mut big[1..]);
        let mut want = vec![f64::NAN; 16 * n];
        for (qc, wc) in q.chunks(small * dof).zip(want.chunks_mut(small * 16)) {
            fk_matrices_into(&fc, qc, wc);
        }
        assert!(big[1..].iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "fk matrices");

        let (mut poses, mut jac) = (vec![f64::NAN; 16 * n], vec![f64::NAN; 6 * dof * n + 1]);
        jacobian_matrices_into(&fc, &q, Frame::Body, &mut poses, &mut jac[1..]);
        let (mut want_poses, mut want_jac) = (vec![f64::NAN; 16 * n], vec![f64::NAN; 6 * dof * n]);
        for ((qc, pc), jc) in q
            .chunks(small * dof)
            .zip(want_poses.chunks_mut(small * 16))
            .zip(want_jac.chunks_mut(small * 6 * dof))
        {
            jacobian_matrices_into(&fc, qc, Frame::Body, pc, jc);
        }
        assert!(poses.iter().zip(&want_poses).all(|(a, b)| a.to_bits() == b.to_bits()), "jacobian poses");
        assert!(jac[1..].iter().zip(&want_jac).all(|(a, b)| a.to_bits() == b.to_bits()), "jacobian matrices");

        let stride = 12 + 6 * dof;
        let mut flat = vec![f32::NAN; stride * n + 3];
        jacobian_into(&fc, &q32, Frame::WorldAligned, &mut flat[3..]);
        let mut want = vec![f32::NAN; stride * n];
        for (qc, wc) in q32.chunks(small * dof).zip(want.chunks_mut(small * stride)) {
            jacobian_into(&fc, qc, Frame::WorldAligned, wc);
        }
        assert!(flat[3..].iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "flat f32 jacobians");

        // Flat f64 poses, 12 per configuration: 48 MB, above the bound too.
        assert!(n * 12 * 8 > STREAM_ABOVE);
        let mut flat = vec![f64::NAN; 12 * n + 1];
        fk_into(&fc, &q, &mut flat[1..]);
        let mut want = vec![f64::NAN; 12 * n];
        for (qc, wc) in q.chunks(small * dof).zip(want.chunks_mut(small * 12)) {
            fk_into(&fc, qc, wc);
        }
        assert!(flat[1..].iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "flat f64 poses");
    }
}
