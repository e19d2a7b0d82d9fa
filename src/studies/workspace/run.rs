//! The study on each backend: the CPU reference, the fast path and the GPU.

use std::time::Instant;

use rayon::prelude::*;

use super::options::check;
use super::{Options, Workspace};
use crate::batch::{BackendName, GpuHandle};
use crate::error::Result;
use crate::kinematics::reach::{Grid, Plan, Reduction, Sample};
use crate::layout::Precision;
use crate::model::Chain;
use crate::studies::refine::{self, Evaluator};

/// The manipulability scale of the histogram: 1.25 × the largest of a 2048-sample pilot.
pub fn histogram_max(chain: &Chain, plan: &Plan, samples: u64) -> f64 {
    let pilot = samples.min(2048) as u32;
    let w = (0..pilot)
        .into_par_iter()
        .map(|i| plan.sample(chain, i).measures.manipulability)
        .reduce(|| 0.0, f64::max);
    if w > 0.0 { 1.25 * w } else { 1.0 }
}

/// Samples per chunk of the CPU studies, between two calls of their `progress`: a few hundredths
/// of a second on a few cores (the reference's measures cost several times the fast path's).
const CHUNK_REFERENCE: u64 = 1 << 14;
const CHUNK_FAST: u64 = 1 << 16;

/// The chunked loop of the CPU studies: `evaluate` gives the samples of indices `start..end`, in
/// chunks of `chunk`, which are reduced in order; the occupied volume is read at N/4, N/2 and N.
#[allow(clippy::too_many_arguments)]
fn on_cpu(
    chain: &Chain,
    options: &Options,
    chunk: u64,
    mut progress: impl FnMut(u64) -> Result<()>,
    backend: &str,
    adapter: String,
    evaluate: impl Fn(&Plan, u64, u64) -> Vec<Sample> + Sync,
    evaluator: Evaluator,
) -> Result<Workspace> {
    check(options, chain.dof())?;
    let start = Instant::now();
    let grid = Grid::around(chain, options.voxel)?.checked(Reduction::BYTES_PER_VOXEL)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let mut red = Reduction::new(&grid, options.hist_bins, histogram_max(chain, &plan, options.samples));
    let mut saved = options.save_samples.then(Vec::new);
    // Chunks of samples, none across a checkpoint: (start, end, whether end is a checkpoint).
    let mut chunks = Vec::new();
    let mut done = options.range().0;
    for stop in options.checkpoints() {
        while done < stop {
            let end = (done + chunk).min(stop);
            chunks.push((done, end, end == stop));
            done = end;
        }
    }
    // The reduction is serial: this thread reduces one chunk while the pool evaluates the next.
    let mut pending = chunks.first().map(|&(start, end, _)| evaluate(&plan, start, end));
    for (k, &(_, end, checkpoint)) in chunks.iter().enumerate() {
        let samples = pending.take().unwrap_or_default();
        let next = chunks.get(k + 1).map(|&(start, end, _)| (start, end));
        ((), pending) = rayon::join(
            || {
                for s in &samples {
                    red.add(&grid, s, options.sigma_threshold);
                    if let Some(out) = saved.as_mut() {
                        out.extend(sample_row(s));
                    }
                }
            },
            || next.map(|(start, end)| evaluate(&plan, start, end)),
        );
        progress(end)?;
        if checkpoint {
            red.occupied_at.push((end, red.occupied()));
        }
    }
    let (first, end) = options.range();
    let refinement = options
        .refinement()
        .map(|r| refine::refine(&grid, &plan, &mut red, first..end, &r, &evaluator, &mut progress))
        .transpose()?;
    Ok(Workspace {
        refinement,
        grid,
        reduction: red,
        samples: saved,
        backend: backend.into(),
        adapter,
        wall_s: start.elapsed().as_secs_f64(),
        kernel_s: None,
    })
}

/// The study on the backend `name` names, by the studies' one policy ([`runner`]): f64 on the
/// CPU is the reference (`cpu-ref`); the GPU's fused kernel is f32 only, so f64 there is
/// refused; without a name, the GPU where `context` opens one, else the fast CPU path, with a
/// note that says why.
///
/// [`runner`]: crate::studies::runner
///
/// ```
/// use screwbatch::batch::BackendName;
/// use screwbatch::layout::Precision;
/// use screwbatch::studies::workspace::{self, Options};
/// let chain = screwbatch::Chain::builtin("ur5e")?;
/// let options = Options {
///     samples: 4096,
///     voxel: 0.1,
///     seed: 0,
///     sampler: screwbatch::sampling::Sampler::Random,
///     save_samples: false,
///     sigma_threshold: workspace::DEFAULT_SIGMA_THRESHOLD,
///     hist_bins: 256,
///     refine: None,
///     shard: None,
/// };
/// let no_gpu = || Err(screwbatch::Error::NoAdapter { detail: " here".into() });
/// let (ws, note) = workspace::run(&chain, &options, Some(BackendName::Cpu), Some(Precision::F64), no_gpu, |_| Ok(()))?;
/// assert_eq!((ws.backend.as_str(), note), ("cpu-ref", None)); // f64 on the CPU: the reference
/// let (ws, note) = workspace::run(&chain, &options, None, None, no_gpu, |_| Ok(()))?;
/// assert_eq!(ws.backend, "cpu");
/// assert!(note.unwrap().contains("no GPU adapter found here"));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn run<C>(
    chain: &Chain,
    options: &Options,
    name: Option<BackendName>,
    precision: Option<Precision>,
    context: C,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<(Workspace, Option<String>)>
where
    C: FnOnce() -> Result<GpuHandle>,
{
    use crate::studies::Runner;
    let (runner, note) = crate::studies::runner("workspace", name, precision, context)?;
    let ws = match runner {
        Runner::Reference => run_cpu(chain, options, progress)?,
        Runner::Fast => run_fast(chain, options, progress)?,
        #[cfg(feature = "gpu")]
        Runner::Gpu(ctx) => run_gpu(&ctx, chain, options, progress)?,
    };
    Ok((ws, note))
}

/// The study on the CPU, by the f64 reference on every core. `progress` hears the samples done,
/// at least every tenth of a second or so; an error from it stops the study, which returns it.
pub fn run_cpu(
    chain: &Chain,
    options: &Options,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Workspace> {
    let adapter = format!("cpu (f64 reference, {} threads)", rayon::current_num_threads());
    on_cpu(
        chain,
        options,
        CHUNK_REFERENCE,
        progress,
        "cpu-ref",
        adapter,
        |plan, start, end| (start..end).into_par_iter().map(|i| plan.sample(chain, i as u32)).collect(),
        Evaluator::Reference(chain),
    )
}

/// The study on the fast CPU path: the same samples; FK, the world-aligned Jacobian and the
/// measures (by one-sided Jacobi) fused in f32 SIMD across configurations, on every core.
pub fn run_fast(
    chain: &Chain,
    options: &Options,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Workspace> {
    let fc = crate::fast::FastChain::checked(chain)?;
    let dof = chain.dof();
    let adapter = crate::fast::describe();
    let samples = |plan: &Plan, start: u64, end: u64| {
        let count = (end - start) as usize;
        let mut q = vec![0.0; count * dof];
        q.par_chunks_exact_mut(dof.max(1))
            .enumerate()
            .for_each(|(k, row)| plan.configuration(start as u32 + k as u32, row));
        let tips = crate::fast::measures::tip_and_measures(&fc, &q);
        q.par_chunks_exact(dof.max(1))
            .zip(tips)
            .map(|(qi, (pose, measures))| Sample { q: qi.to_vec(), pose, measures })
            .collect()
    };
    on_cpu(
        chain,
        options,
        CHUNK_FAST,
        progress,
        "cpu",
        adapter,
        samples,
        Evaluator::Fast(chain, crate::fast::FastChain::new(chain)),
    )
}

/// The study on the GPU: the fused kernel, reductions on the device.
#[cfg(feature = "gpu")]
pub fn run_gpu(
    ctx: &crate::gpu::GpuContext,
    chain: &Chain,
    options: &Options,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Workspace> {
    check(options, chain.dof())?;
    let start = Instant::now();
    let grid = Grid::around(chain, options.voxel)?.checked(crate::gpu::workspace::HOST_BYTES_PER_VOXEL)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let gpu_chain = crate::gpu::GpuChain::new(ctx, chain, crate::gpu::Precision::F32)?;
    let (first, end) = options.range();
    let checkpoints = match options.shard {
        // One reading at the shard's end (the other two read the same).
        Some(_) => [end; 3],
        None => super::options::checkpoints(options.samples),
    };
    let hist_max = histogram_max(chain, &plan, options.samples);
    let request = gpu_request(options, &grid, &plan, hist_max, first..end, checkpoints);
    let mut progress = progress;
    let mut reduced = crate::gpu::workspace::reduce(ctx, &gpu_chain, &request, &mut progress)?;
    reduced.reduction.occupied_at.truncate(options.checkpoints().len());
    let adapter = ctx.adapter().name.clone();
    refined_on_cpu(chain, options, grid, plan, reduced, adapter, start, progress)
}

/// What the fused kernel takes for the samples `range` of a study, the occupancy read at
/// `checkpoints`.
#[cfg(feature = "gpu")]
fn gpu_request<'a>(
    options: &Options,
    grid: &'a Grid,
    plan: &'a Plan,
    hist_max: f64,
    range: std::ops::Range<u64>,
    checkpoints: [u64; 3],
) -> crate::gpu::workspace::Request<'a> {
    crate::gpu::workspace::Request {
        grid,
        plan,
        first: range.start,
        samples: range.end - range.start,
        hist_bins: options.hist_bins,
        hist_max,
        sigma_threshold: options.sigma_threshold,
        save_samples: options.save_samples,
        checkpoints,
    }
}

/// The GPU study's end: the refinement rounds on the fast CPU path (f32, as the kernel is: they
/// are a few boundary voxels' worth of samples, where the uniform study is millions).
#[cfg(feature = "gpu")]
#[allow(clippy::too_many_arguments)]
fn refined_on_cpu(
    chain: &Chain,
    options: &Options,
    grid: Grid,
    plan: Plan,
    mut reduced: crate::gpu::workspace::Reduced,
    adapter: String,
    start: Instant,
    mut progress: impl FnMut(u64) -> Result<()>,
) -> Result<Workspace> {
    let refinement = options
        .refinement()
        .map(|r| {
            let evaluator = Evaluator::Fast(chain, crate::fast::FastChain::new(chain));
            let (first, end) = options.range();
            refine::refine(&grid, &plan, &mut reduced.reduction, first..end, &r, &evaluator, &mut progress)
        })
        .transpose()?;
    Ok(Workspace {
        refinement,
        grid,
        reduction: reduced.reduction,
        samples: reduced.samples,
        backend: "gpu".into(),
        adapter,
        wall_s: start.elapsed().as_secs_f64(),
        kernel_s: reduced.kernel_s,
    })
}

/// The study on the GPU, split over several adapters at once (`--adapters all`): each range
/// between checkpoints (N/4, N/2, N; a shard's range) in equal parts, one per adapter. Their
/// reductions merge exactly (counts, fixed-point sums and the histogram add, maxima take the
/// extremes), the occupancy is read at each checkpoint, and the refinement follows on the fast
/// CPU path as for one adapter. Where the adapters place every sample alike, this is the
/// one-adapter study, bit for bit. The parts are equal, so the slowest adapter sets the pace.
#[cfg(feature = "gpu")]
pub fn run_gpus(
    contexts: &[crate::gpu::GpuContext],
    chain: &Chain,
    options: &Options,
    mut progress: impl FnMut(u64) -> Result<()>,
) -> Result<Workspace> {
    check(options, chain.dof())?;
    if contexts.is_empty() {
        return Err(crate::error::Error::NoAdapter { detail: " to split the study over".into() });
    }
    let start = Instant::now();
    // Each adapter's part, and their merge.
    let per_voxel = contexts.len() * crate::gpu::workspace::HOST_BYTES_PER_VOXEL + Reduction::BYTES_PER_VOXEL;
    let grid = Grid::around(chain, options.voxel)?.checked(per_voxel)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let hist_max = histogram_max(chain, &plan, options.samples);
    let (first, stops) = (options.range().0, options.checkpoints());
    let parts = contexts.len() as u64;
    // Adapter `a`'s part of the range `lo..stop`: the (a + 1)-th of `parts` shards of it.
    let part = |lo: u64, stop: u64, a: u64| {
        let (from, to) = crate::studies::Shard { index: a as u32 + 1, count: parts as u32 }.range(stop - lo);
        (lo + from, lo + to)
    };
    let (grid_ref, plan_ref, stops_ref) = (&grid, &plan, &stops);
    let jobs: Vec<_> = contexts
        .iter()
        .enumerate()
        .map(|(a, ctx)| {
            move |tally: &crate::studies::Tally| -> Result<Vec<crate::gpu::workspace::Reduced>> {
                let gpu_chain = crate::gpu::GpuChain::new(ctx, chain, crate::gpu::Precision::F32)?;
                let mut lo = first;
                let mut out = Vec::new();
                for &stop in stops_ref {
                    let (from, to) = part(lo, stop, a as u64);
                    lo = stop;
                    if from == to {
                        let reduction = Reduction::new(grid_ref, options.hist_bins, hist_max);
                        let samples = options.save_samples.then(Vec::new);
                        out.push(crate::gpu::workspace::Reduced { reduction, samples, kernel_s: None });
                        continue;
                    }
                    let request = gpu_request(options, grid_ref, plan_ref, hist_max, from..to, [to; 3]);
                    let mut last = from;
                    out.push(crate::gpu::workspace::reduce(ctx, &gpu_chain, &request, |at| {
                        let samples = at - last;
                        last = at;
                        tally.add(samples)
                    })?);
                }
                Ok(out)
            }
        })
        .collect();
    let mut runs = crate::studies::on_threads(jobs, first, &mut progress)?;
    // Checkpoint by checkpoint, each adapter's part in index order.
    let mut merged = crate::gpu::workspace::Reduced {
        reduction: Reduction::new(&grid, options.hist_bins, hist_max),
        samples: options.save_samples.then(Vec::new),
        kernel_s: None,
    };
    for (k, &stop) in stops.iter().enumerate() {
        for run in runs.iter_mut() {
            let part = &mut run[k];
            merged.reduction.merge(&part.reduction)?;
            if let (Some(all), Some(own)) = (merged.samples.as_mut(), part.samples.take()) {
                all.extend(own);
            }
            if let Some(s) = part.kernel_s {
                merged.kernel_s = Some(merged.kernel_s.unwrap_or(0.0) + s);
            }
        }
        merged.reduction.occupied_at.push((stop, merged.reduction.occupied()));
    }
    let names: Vec<String> =
        contexts.iter().map(|c| format!("{} ({})", c.adapter().name, c.adapter().backend)).collect();
    refined_on_cpu(chain, options, grid, plan, merged, names.join(" + "), start, progress)
}

/// One saved sample: q, then [`SAMPLE_TAIL`](super::SAMPLE_TAIL); the quaternion `(w, x, y, z)` with `w ≥ 0`.
pub fn sample_row(s: &Sample) -> Vec<f64> {
    let rotation = nalgebra::Rotation3::from_matrix_unchecked(s.pose.r);
    let mut quat = nalgebra::UnitQuaternion::from_rotation_matrix(&rotation).into_inner();
    if quat.w < 0.0 {
        quat = -quat;
    }
    let mut row = s.q.clone();
    row.extend([s.pose.p.x, s.pose.p.y, s.pose.p.z, quat.w, quat.i, quat.j, quat.k]);
    row.extend(s.measures.to_array());
    row
}
