//! Inverse kinematics on the GPU (`shaders/ik.wgsl`): one invocation per (target, seed), the
//! seeds those of [`crate::kinematics::ik::seeds`], the best per target chosen here. For the best
//! per target, a target's seeds stop once one of them has converged, as on the fast path.

use std::sync::Arc;

use rayon::prelude::*;

use super::Precision;
use bytemuck::{Pod, Zeroable};

use super::buffers::{Constants, DeviceValues, HostStruct, Launch, read_rows};
use super::context::GpuContext;
use super::kernels::GpuChain;
use super::resident::ResidentBatch;
use super::shaders::ShaderFile;
use crate::error::Result;
use crate::kinematics::ik::{IkSolution, check_seed_pairs, check_targets, first_converged, seed_word};
use crate::layout::pose_to_flat;
use crate::lie::Pose;
use crate::model::Chain;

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
    let (input, constants) = prepare(ctx, chain, targets, count, options)?;
    if count == 0 {
        return Ok(Vec::new());
    }
    let out = ctx.run(&launch(chain, &constants, &input, count, seed, options, false))?;
    let (n, clamp) = (chain.chain().dof(), Clamp::of(chain.chain()));
    Ok(out.par_chunks_exact(n + 4).map(|x| pair(x, clamp.q(&x[..n]))).collect())
}

/// A pair's solution from its row of the kernel's output (q, converged, iterations, the two
/// errors), with `q` given: the row's clamped, or none while a winner is chosen.
fn pair(x: &[f64], q: Vec<f64>) -> IkSolution {
    let n = x.len() - 4;
    IkSolution {
        q,
        converged: x[n] > 0.5,
        iterations: x[n + 1] as usize,
        position_error: x[n + 2],
        orientation_error: x[n + 3],
    }
}

/// The limits went to the device rounded to its precision: its q is clamped to the f64 ones.
struct Clamp(Vec<(f64, f64)>);

impl Clamp {
    fn of(chain: &Chain) -> Self {
        Self(chain.bounds())
    }

    fn q(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.0).map(|(v, (l, u))| v.clamp(*l, *u)).collect()
    }
}

/// `IkTolerances` of shaders/ik.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct IkTolerances {
    /// m
    pub position: f64,
    /// rad
    pub orientation: f64,
    pub pad0: f64,
    pub pad1: f64,
}

/// `IkLimits` of shaders/ik.wgsl: a coordinate's limits, and the interval its seeds are drawn in.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct IkLimits {
    pub lower: f64,
    pub upper: f64,
    pub sample_lower: f64,
    pub sample_upper: f64,
}

/// `KernelConstants` of shaders/ik.wgsl: the chain's constants (`chain_host`), the tolerances and
/// per coordinate its limits.
pub(crate) fn ik_constants(
    chain_host: &HostStruct,
    chain: &Chain,
    options: &GpuIkOptions,
) -> Result<HostStruct> {
    let tolerances = IkTolerances {
        position: options.position_tolerance,
        orientation: options.orientation_tolerance,
        pad0: 0.0,
        pad1: 0.0,
    };
    let limits: Vec<IkLimits> = chain
        .bounds()
        .into_iter()
        .zip(chain.sampling_limits()?)
        .map(|((lower, upper), s)| IkLimits { lower, upper, sample_lower: s.lower, sample_upper: s.upper })
        .collect();
    let mut host = HostStruct::default();
    host.push("chain", &chain_host.data).push("tolerances", &[tolerances]).push("limits", &limits);
    Ok(host)
}

/// The kernel's input and constants. Input: per target its pose, which its pairs (its seeds, one
/// after another) read (`Launch::per_row`); the kernel draws each seed itself, as
/// [`crate::kinematics::ik::seeds`] does, from the pair's index and the seed (`Params::seed`).
/// Constants: [`ik_constants`], uploaded once per chain and tolerances
/// ([`GpuChain::extended`]). Refuses a target that is not finite, and more (target, seed)
/// pairs than [`crate::kinematics::ik::MAX_SEED_PAIRS`].
fn prepare(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    options: &GpuIkOptions,
) -> Result<(Vec<f64>, Arc<Constants>)> {
    let c = chain.chain();
    check_targets(targets)?;
    check_seed_pairs(targets.len() as u64, count)?;
    let (tol_p, tol_r) = (options.position_tolerance, options.orientation_tolerance);
    let key = ("ik constants", [tol_p.to_bits(), tol_r.to_bits()]);
    let constants = chain.extended(ctx, key, |host| ik_constants(host, c, options))?;
    let input = targets.iter().flat_map(pose_to_flat).collect();
    Ok((input, constants))
}

/// The kernel over every (target, seed) pair; with `stop_at_first`, a target's seeds within one
/// workgroup stop once one of them has converged, at as many iterations as it took (the others
/// keep the error they had then).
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
        constants: Some(constants),
        dof: n as u32,
        iterations: options.max_iterations,
        seed: seed_word(seed),
        input: input.into(),
        in_stride: 12,
        out_stride: n + 4,
        vec4_rows: false,
        group: if stop_at_first { count } else { 0 },
        per_row: count,
    }
}

/// The pairs of [`solve_batch`] kept on the device, for timing the kernel alone
/// ([`ResidentBatch`]): the seeds stop at the first convergence, as there.
pub fn resident(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
) -> Result<ResidentBatch> {
    let count = count.max(1);
    let (input, constants) = prepare(ctx, chain, targets, count, options)?;
    ResidentBatch::new(ctx, &launch(chain, &constants, &input, count, seed, options, true))
}

/// The best solution per target: seeds stop once one has converged, and of those that converged
/// in the fewest iterations the one with the smallest error wins ([`first_converged`]), whatever
/// the order in which the device ran them. Each chunk's rows are chosen from as they are read
/// back: the pairs' rows never make a batch of their own, and only the winners' q a `Vec`.
pub fn solve_batch(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
) -> Result<Vec<IkSolution>> {
    solve_batch_from(ctx, chain, targets, 0, count, seed, options)
}

/// [`solve_batch`] of targets that are a block of a larger batch, from its target `first` on:
/// each target takes the seeds of its index in the batch, as
/// [`crate::kinematics::ik::solve_batch_from`].
pub fn solve_batch_from(
    ctx: &GpuContext,
    chain: &GpuChain,
    targets: &[Pose],
    first: usize,
    count: usize,
    seed: u64,
    options: &GpuIkOptions,
) -> Result<Vec<IkSolution>> {
    let count = count.max(1);
    check_seed_pairs((first + targets.len()) as u64, count)?;
    let (input, constants) = prepare(ctx, chain, targets, count, options)?;
    let (n, clamp) = (chain.chain().dof(), Clamp::of(chain.chain()));
    let run = count * (n + 4);
    let choose = |runs: &[f64]| {
        let pairs: Vec<IkSolution> = runs.chunks_exact(n + 4).map(|x| pair(x, Vec::new())).collect();
        let best = first_converged(&pairs);
        let k = pairs.iter().position(|p| std::ptr::eq(p, best)).expect("the best is one of the pairs");
        IkSolution { q: clamp.q(&runs[k * (n + 4)..][..n]), ..best.clone() }
    };
    // Chunks hold whole targets (`Launch::group`); what a chunk leaves of a target waits for
    // the next one all the same.
    let (mut best, mut rows) = (Vec::with_capacity(targets.len()), Vec::new());
    ctx.run_with_from(&launch(chain, &constants, &input, count, seed, options, true), first * count, |r| {
        match r.values {
            DeviceValues::F32(v) => read_rows(v, r.stride, n + 4, &mut rows),
            DeviceValues::F64(v) => read_rows(v, r.stride, n + 4, &mut rows),
        }
        let whole = rows.len() - rows.len() % run;
        best.par_extend(rows[..whole].par_chunks_exact(run).map(choose));
        rows.drain(..whole);
    })?;
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::super::buffers::layout_tests::{assert_matches, host_members};
    use super::super::kernels::chain_constants;
    use super::super::shaders::{ShaderFile, Shape};
    use super::*;

    #[test]
    fn ik_constants_match_ik_wgsl() {
        let panda = Chain::builtin("panda").unwrap();
        let options = GpuIkOptions::for_precision(Precision::F32);
        let host = ik_constants(&chain_constants(&panda), &panda, &options).unwrap();
        let shape = Shape { dof: 7, ..Shape::default() };
        let file = ShaderFile::Ik;
        let tolerances = host_members!(IkTolerances; position, orientation, pad0, pad1);
        assert_matches(file, &shape, "IkTolerances", &tolerances, std::mem::size_of::<IkTolerances>());
        let limits = host_members!(IkLimits; lower, upper, sample_lower, sample_upper);
        assert_matches(file, &shape, "IkLimits", &limits, std::mem::size_of::<IkLimits>());
        assert_matches(file, &shape, "KernelConstants", &host.members, 8 * host.data.len());
    }
}
