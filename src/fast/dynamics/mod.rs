//! The chain dynamics on the fast path, f32 across [`LANES`] configurations: inverse dynamics by
//! the recursive Newton–Euler algorithm, the mass matrix by the composite-rigid-body algorithm,
//! forward dynamics by the articulated-body algorithm.
//!
//! The formulas are those of [`crate::dynamics`], in the frames of the chain's modified
//! Denavit–Hartenberg steps (`kinematics::steps`, whose constants the GPU's kernels share): each
//! link's joint twist is the constant `Z_j = (turn ẑ, slide ẑ)`, and a vector goes between
//! neighbours by two plane turns. Spatial inertias are kept as their three 3x3 blocks
//! (`Spatial`).
//!
//! This file holds the model and the driver that runs a batch's blocks over the cores; `spatial`
//! the spatial algebra over the lanes, `algorithms` RNEA, CRBA and ABA.

mod algorithms;
pub(in crate::fast) mod spatial;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::lanes::{F, LANES, Simd, V3, gather_rows, with_simd_up_to};
use crate::dynamics::{Algorithm, Batch};
use crate::error::Result;
use crate::kinematics::steps::Steps;
use crate::layout::Real;
use crate::model::Chain;
use algorithms::{aba, crba, rnea};
use spatial::{Link, Rigid, Spatial};

/// Configurations per rayon task.
const TASK: usize = 16 * LANES;

/// A chain's dynamic constants in f32.
pub struct FastModel {
    chain: Chain,
    links: Vec<Link>,
    gravity: [f32; 3],
}

impl FastModel {
    /// The chain's joints as its coordinates ([`Chain::joint_chain`]); a chain whose mimic joints
    /// are coupled runs through [`crate::dynamics::batch::run_coupled`].
    pub fn new(chain: &Chain, gravity: &Vector3<f64>) -> Self {
        let chain = &*chain.joint_chain();
        let steps = Steps::new(chain, gravity);
        let links = steps
            .links
            .iter()
            .map(|l| Link {
                p: l.p.map(|x| x as f32),
                beta: l.beta.map(|x| x as f32),
                offset: l.offset as f32,
                turn: l.turn as f32,
                slide: l.slide as f32,
                body: Rigid { m: l.mass as f32, mc: l.mc.map(|x| x as f32), j: l.j.map(|x| x as f32) },
            })
            .collect();
        Self { chain: chain.clone(), links, gravity: steps.gravity.map(|x| x as f32) }
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }
}

/// The batch on the fast path: `n × algo.out_len(dof)` values, row-major, as
/// [`crate::dynamics::run_cpu`] gives them (and with its checks of the inputs), read and written
/// in the batch's scalar type (f32 or f64; the arithmetic is f32).
pub fn run<T: Real>(model: &FastModel, algo: Algorithm, batch: &Batch<T>) -> Result<Vec<T>> {
    // run_into checks the batch (a ragged one before it reads `out`'s length).
    let n = batch.q.len() / model.links.len().max(1);
    // Zeroed, not poisoned: the allocator's zero pages cost no pass of their own, where a NaN
    // poison cost CRBA's 49 values per row a second pass over memory. The tests poison the
    // buffers they give `run_into` instead (tests/fast.rs).
    let mut out = T::zeros(n * algo.out_len(model.links.len()));
    run_into(model, algo, batch, &mut out)?;
    Ok(out)
}

/// [`run`] into `out`, which holds `n × algo.out_len(dof)` values: a caller that keeps its
/// buffer (the bench's kernel-only time) allocates nothing per call.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::dynamics::{Algorithm, Batch};
/// use screwbatch::fast::dynamics::{FastModel, run_into};
/// let panda = screwbatch::Chain::builtin("panda")?;
/// let model = FastModel::new(&panda, &Vector3::new(0.0, 0.0, -9.81));
/// let q = [0.0f32, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
/// let mut m = [0.0f32; 49];
/// run_into(&model, Algorithm::Crba, &Batch { q: &q, qd: &[], qdd_or_tau: &[] }, &mut m)?;
/// assert!((0..7).all(|i| m[8 * i] > 0.0 && (0..7).all(|j| m[7 * i + j] == m[7 * j + i])));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn run_into<T: Real>(model: &FastModel, algo: Algorithm, batch: &Batch<T>, out: &mut [T]) -> Result<()> {
    let n = batch.check(&model.chain, algo)?;
    let dof = model.links.len();
    let out_len = algo.out_len(dof);
    if out.len() != n * out_len {
        return Err(crate::error::Error::Shape {
            input: "out".into(),
            message: format!("{} values for {n} rows of {out_len}", out.len()),
        });
    }
    let (q, qd, x) = (batch.q, batch.qd, batch.qdd_or_tau);
    // One instantiation of the block loop per algorithm (with a match inside it LLVM compiled
    // the three into one body, and RNEA ran at 60% of its speed). CRBA compiled for AVX-512
    // ran at half its AVX2 speed on an AMD EPYC with AVX-512 (BENCHMARKS.md: the log's entry on
    // CRBA on AVX-512 at AVX2's width): it takes AVX2.
    let ok = match algo {
        Algorithm::Rnea => blocks(
            model,
            [q, qd, x],
            out,
            out_len,
            Simd::Avx512,
            #[inline(always)]
            |s, _| {
                rnea(model, s);
                true
            },
        ),
        // CRBA reads q alone; its q̇ and x are not checked, and not read.
        Algorithm::Crba => blocks(
            model,
            [q, &[], &[]],
            out,
            out_len,
            Simd::Avx2,
            #[inline(always)]
            |s, _| {
                crba(model, s);
                true
            },
        ),
        Algorithm::Aba => blocks(
            model,
            [q, qd, x],
            out,
            out_len,
            Simd::Avx512,
            #[inline(always)]
            |s, count| aba(model, s, count),
        ),
    };
    if !ok {
        return Err(crate::dynamics::batch::massless(&model.chain));
    }
    Ok(())
}

/// The blocks of a batch over the cores, each gathered into the lanes, run through `kernel`
/// compiled for the best instruction set up to `cap`, and stored; `false` if `kernel` said so of
/// any block (ABA's joint without inertia).
#[inline(always)]
fn blocks<T: Real>(
    model: &FastModel,
    [q, qd, x]: [&[T]; 3],
    out: &mut [T],
    out_len: usize,
    cap: Simd,
    kernel: impl Fn(&mut Scratch, usize) -> bool + Sync,
) -> bool {
    let dof = model.links.len();
    fn rows<T>(d: &[T], dof: usize, at: usize, count: usize) -> &[T] {
        if d.is_empty() { d } else { &d[at * dof..(at + count) * dof] }
    }
    let massless = std::sync::atomic::AtomicBool::new(false);
    out.par_chunks_mut(TASK * out_len.max(1)).enumerate().for_each(|(task, out)| {
        let mut scratch = Scratch::new(dof);
        for (b, out) in out.chunks_mut(LANES * out_len.max(1)).enumerate() {
            let at = task * TASK + b * LANES;
            let count = out.len() / out_len.max(1);
            let ok = with_simd_up_to(
                cap,
                #[inline(always)]
                || {
                    scratch.gather(
                        rows(q, dof, at, count),
                        rows(qd, dof, at, count),
                        rows(x, dof, at, count),
                        count,
                    );
                    let ok = kernel(&mut scratch, count);
                    for l in 0..count {
                        for (o, v) in out[l * out_len..(l + 1) * out_len].iter_mut().zip(&scratch.out) {
                            *o = T::from_f32(v.0[l]);
                        }
                    }
                    ok
                },
            );
            if !ok {
                massless.store(true, std::sync::atomic::Ordering::Relaxed);
            }
        }
    });
    !massless.into_inner()
}

/// Per block: the inputs over the lanes, and what the passes keep per link.
struct Scratch {
    q: Vec<F>,
    qd: Vec<F>,
    x: Vec<F>,
    /// Per link: `sin`, `cos` of its turn, and its origin in its parent's frame.
    placement: Vec<(F, F, V3)>,
    /// Per link: its body twist (ABA), and its velocity-product acceleration `ad_T Z q̇`.
    twist: Vec<(V3, V3)>,
    bias_acceleration: Vec<(V3, V3)>,
    /// Per link: its wrench (RNEA), or its bias wrench (ABA).
    wrench: Vec<(V3, V3)>,
    /// Per link: the composite inertia (CRBA), the articulated inertia (ABA).
    composite: Vec<Rigid<F>>,
    inertia: Vec<Spatial>,
    /// ABA: `U = I^A Z`, `D = Zᵀ U`, `u = τ − Zᵀ p^A`.
    u: Vec<(V3, V3)>,
    d: Vec<F>,
    /// τ (RNEA), M row-major (CRBA), q̈ (ABA).
    out: Vec<F>,
}

impl Scratch {
    fn new(dof: usize) -> Self {
        let zero3 = [F::ZERO; 3];
        let zero33 = [zero3; 3];
        Self {
            q: vec![F::ZERO; dof],
            qd: vec![F::ZERO; dof],
            x: vec![F::ZERO; dof],
            placement: vec![(F::ZERO, F::ZERO, zero3); dof],
            twist: vec![(zero3, zero3); dof],
            bias_acceleration: vec![(zero3, zero3); dof],
            wrench: vec![(zero3, zero3); dof],
            composite: vec![Rigid { m: F::ZERO, mc: zero3, j: [F::ZERO; 6] }; dof],
            inertia: vec![Spatial { a: zero33, b: zero33, c: zero33 }; dof],
            u: vec![(zero3, zero3); dof],
            d: vec![F::ZERO; dof],
            out: vec![F::ZERO; dof * dof],
        }
    }

    /// Lanes past `count` get zeros (a valid state: their outputs are not written).
    #[inline(always)]
    fn gather<T: Real>(&mut self, q: &[T], qd: &[T], x: &[T], count: usize) {
        let dof = self.q.len();
        for (dst, src) in [(&mut self.q, q), (&mut self.qd, qd), (&mut self.x, x)] {
            gather_rows(src, dof, count, dst);
        }
    }
}
