//! Inverse kinematics on the GPU (`shaders/ik.wgsl`): one invocation per (target, seed), the
//! seeds those of [`crate::kinematics::ik::seeds`], the best per target chosen here. For the best
//! per target, a target's seeds stop once one of them has converged, as on the fast path.

use std::sync::Arc;

use rayon::prelude::*;

use super::Precision;
use super::buffers::{Constants, Launch};
use super::context::GpuContext;
use super::kernels::GpuChain;
use super::resident::ResidentKernel;
use super::shaders::ShaderFile;
use crate::error::Result;
use crate::kinematics::ik::{IkSolution, check_targets, first_converged, seed_word};
use crate::layout::pose_to_flat;
use crate::lie::Pose;

/// Tolerances and iterations of a GPU solve.
#[derive(Clone, Copy, Debug)]
pub struct GpuIkOptions {
    pub position_tolerance: f64,
    pub orientation_tolerance: f64,
    pub max_iterations: u32,
}

impl GpuIkOptions {
    /// What the precision can reach: f32 5e-6 m and 5e-5 rad (half the redundancy issue's
    /// 1e-5 m and 1e-4 rad), f64 1e-10.
    pub fn for_precision(precision: Precision) -> Self {
        match precision {
            Precision::F32 => {
                Self { position_tolerance: 5e-6, orientation_tolerance: 5e-5, max_iterations: 100 }
            }
            Precision::F64 => {
                Self { position_tolerance: 1e-10, orientation_tolerance: 1e-10, max_iterations: 100 }
            }
        }
    }
}

/// Every (target, seed) pair's solution, target by target: `targets.len() × count`.
pub fn solve_all(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
) -> Result<Vec<IkSolution>> {
    solve_pairs(ctx, chain, targets, count, seed, options, false)
}

/// The pairs of [`solve_all`]; with `stop_at_first`, a target's seeds within one workgroup stop
/// once one of them has converged, at as many iterations as it took (the others keep the error
/// they had then).
fn solve_pairs(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
    stop_at_first: bool,
) -> Result<Vec<IkSolution>> {
    let n = chain.chain().dof();
    let (input, constants) = prepare(ctx, chain, targets, count, options)?;
    let out = ctx.run(&launch(chain, &constants, &input, count, seed, options, stop_at_first))?;
    let (lower, upper): (Vec<f64>, Vec<f64>) = chain.chain().bounds().into_iter().unzip();
    // The limits went to the device rounded to its precision: clamp to the f64 ones.
    let clamp = |x: &[f64]| -> Vec<f64> {
        x.iter().zip(lower.iter().zip(&upper)).map(|(v, (l, u))| v.clamp(*l, *u)).collect()
    };
    Ok(out
        .par_chunks_exact(n + 4)
        .map(|x| IkSolution {
            q: clamp(&x[..n]),
            converged: x[n] > 0.5,
            iterations: x[n + 1] as usize,
            position_error: x[n + 2],
            orientation_error: x[n + 3],
        })
        .collect())
}

/// The kernel's input and constants. Input: per (target, seed) pair, target by target, the
/// target pose; the kernel draws each seed itself, as [`crate::kinematics::ik::seeds`] does, from
/// the pair's index and the seed (`Params::seed`). Constants: the chain's, then the tolerances
/// and per joint the limits kept and those the seeds are drawn in, uploaded once per chain and
/// tolerances ([`GpuChain::extended`]). Refuses a target that is not finite.
fn prepare(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    options: &GpuIkOptions,
) -> Result<(Vec<f64>, Arc<Constants>)> {
    let c = chain.chain();
    check_targets(targets)?;
    let (tol_p, tol_r) = (options.position_tolerance, options.orientation_tolerance);
    let constants = chain.extended(ctx, ("ik constants", [tol_p.to_bits(), tol_r.to_bits()]), || {
        let mut own = vec![tol_p, tol_r];
        for ((lower, upper), sampled) in c.bounds().into_iter().zip(c.sampling_limits()?) {
            own.extend([lower, upper, sampled.lower, sampled.upper]);
        }
        Ok(own)
    })?;
    let mut input = Vec::with_capacity(targets.len() * count * 12);
    for target in targets {
        let flat = pose_to_flat(target);
        for _ in 0..count {
            input.extend_from_slice(&flat);
        }
    }
    Ok((input, constants))
}

fn launch<'a>(
    chain: &GpuChain,
    constants: &'a Constants,
    input: &'a [f64],
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
    stop_at_first: bool,
) -> Launch<'a> {
    let n = chain.chain().dof();
    Launch {
        file: ShaderFile::Ik,
        entry: "ik",
        precision: chain.precision(),
        chain: Some(constants),
        dof: n as u32,
        iterations: options.max_iterations,
        seed: seed_word(seed),
        input,
        in_stride: 12,
        out_stride: n + 4,
        vec4_rows: false,
        group: if stop_at_first { count } else { 0 },
    }
}

/// The pairs of [`solve_batch`] kept on the device, for timing the kernel alone
/// ([`ResidentKernel`]): the seeds stop at the first convergence, as there.
pub fn resident(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
) -> Result<ResidentKernel> {
    let count = count.max(1);
    let (input, constants) = prepare(ctx, chain, targets, count, options)?;
    ResidentKernel::new(ctx, &launch(chain, &constants, &input, count, seed, options, true))
}

/// The best solution per target: seeds stop once one has converged, and of those that converged
/// in the fewest iterations the one with the smallest error wins ([`first_converged`]), whatever
/// the order in which the device ran them.
pub fn solve_batch(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
) -> Result<Vec<IkSolution>> {
    let count = count.max(1);
    let all = solve_pairs(ctx, chain, targets, count, seed, options, true)?;
    Ok(all.par_chunks(count).map(|runs| first_converged(runs).clone()).collect())
}
