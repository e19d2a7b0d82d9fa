//! The workspace study: sample configurations, map where the tip reaches and how dexterous the
//! arm is there, on a voxel grid around the reach.
//!
//! Both backends draw the same samples ([`crate::sampling`]) and fill the same [`Reduction`]:
//! the GPU in one fused kernel (`shaders/workspace.wgsl`) with atomics on the device, the CPU
//! with the f64 reference (FK, Jacobian, nalgebra's SVD) on every core.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::batch::{BackendName, GpuHandle};
use crate::error::{Error, Result};
use crate::kinematics::Measures;
pub use crate::kinematics::reach::{Grid, Plan, Reduction, Sample, reach_bound};
use crate::layout::Precision;
use crate::model::Chain;
use crate::sampling::Sampler;
use crate::studies::refine::{self, Evaluator, Refine, Refinement};
use crate::studies::{Shard, ShardRange};

/// What to sample and how to reduce it.
#[derive(Clone, Debug)]
pub struct Options {
    pub samples: u64,
    /// Voxel edge, metres.
    pub voxel: f64,
    pub seed: u64,
    pub sampler: Sampler,
    /// Keep every sample (q, tip position, quaternion, measures).
    pub save_samples: bool,
    /// A sample is near-singular when the smallest singular value of its Jacobian is below this.
    pub sigma_threshold: f64,
    pub hist_bins: usize,
    /// After the `samples` uniform ones, refine the boundary ([`crate::studies::refine`]);
    /// `None` is the uniform study alone.
    pub refine: Option<Refine>,
    /// Run only this range of the `samples` indices, for `screwbatch merge` to join
    /// ([`crate::studies::Shard`]); a uniform study only (`refine: None`).
    pub shard: Option<Shard>,
}

impl Options {
    /// `samples` uniform samples in 2 cm voxels, refined by default ([`Options::default_refine`]).
    pub fn new(samples: u64) -> Self {
        Self {
            samples,
            voxel: 0.02,
            seed: 0,
            sampler: Sampler::Random,
            save_samples: false,
            sigma_threshold: DEFAULT_SIGMA_THRESHOLD,
            hist_bins: 256,
            refine: Some(Self::default_refine(samples)),
            shard: None,
        }
    }

    /// The sample indices this run takes: `[0, samples)`, or its shard's range.
    pub fn range(&self) -> (u64, u64) {
        self.shard.map_or((0, self.samples), |s| s.range(self.samples))
    }

    /// Where the occupied volume is read: N/4, N/2 and N, or a shard's end.
    fn checkpoints(&self) -> Vec<u64> {
        match self.shard {
            Some(_) => vec![self.range().1],
            None => checkpoints(self.samples).to_vec(),
        }
    }

    /// Refinement to [`refine::DEFAULT_TOLERANCE`] within [`REFINE_BUDGET`] times the uniform
    /// samples in all.
    pub fn default_refine(samples: u64) -> Refine {
        Refine {
            tolerance: refine::DEFAULT_TOLERANCE,
            max_samples: samples.saturating_mul(REFINE_BUDGET).min(MAX_SAMPLES),
        }
    }
}

/// The default budget of a refined study: this many times its uniform samples, in all.
pub const REFINE_BUDGET: u64 = 2;

/// The default near-singular threshold on σ_min(J).
pub const DEFAULT_SIGMA_THRESHOLD: f64 = 1e-2;

/// The most samples one study takes: sample indices are 32-bit on the device.
pub const MAX_SAMPLES: u64 = u32::MAX as u64;

/// Columns of each saved sample after its `dof` joint values.
pub const SAMPLE_TAIL: [&str; 14] = {
    // The tip position and orientation, then the measures under their own names.
    let mut tail = ["x", "y", "z", "qw", "qx", "qy", "qz", "", "", "", "", "", "", ""];
    let mut k = 0;
    while k < Measures::NAMES.len() {
        tail[7 + k] = Measures::NAMES[k];
        k += 1;
    }
    tail
};

/// The result of a study.
#[derive(Debug)]
pub struct Workspace {
    pub grid: Grid,
    pub reduction: Reduction,
    /// With `save_samples`: `dof + 14` values per sample (see [`SAMPLE_TAIL`]).
    pub samples: Option<Vec<f64>>,
    /// "gpu", "cpu" (the fast path) or "cpu-ref".
    pub backend: String,
    /// The GPU adapter, or the CPU's threads.
    pub adapter: String,
    pub wall_s: f64,
    /// The GPU's own time in the study's kernels, by timestamp queries where the adapter has
    /// them; `None` on the CPU.
    pub kernel_s: Option<f64>,
    /// What the boundary refinement did, where it ran.
    pub refinement: Option<Refinement>,
}

/// Sample counts at which the occupied volume is read: N/4, N/2, N.
fn checkpoints(n: u64) -> [u64; 3] {
    [n / 4, n / 2, n]
}

/// The manipulability scale of the histogram: 1.25 × the largest of a 2048-sample pilot.
pub fn histogram_max(chain: &Chain, plan: &Plan, samples: u64) -> f64 {
    let pilot = samples.min(2048) as u32;
    let w = (0..pilot)
        .into_par_iter()
        .map(|i| plan.sample(chain, i).measures.manipulability)
        .reduce(|| 0.0, f64::max);
    if w > 0.0 { 1.25 * w } else { 1.0 }
}

/// `--save-samples` keeps every sample in memory until it is written: at most this many bytes.
pub const MAX_SAVED_BYTES: u64 = 8 << 30;

fn check(options: &Options, dof: usize) -> Result<()> {
    let saved = options.samples.saturating_mul((dof + SAMPLE_TAIL.len()) as u64 * 8);
    if options.save_samples && saved > MAX_SAVED_BYTES {
        return Err(Error::parameter(
            "save_samples",
            true,
            format!(
                "{} samples would hold {} GiB; save at most {} GiB (fewer samples), or run without it",
                options.samples,
                saved >> 30,
                MAX_SAVED_BYTES >> 30
            ),
        ));
    }
    if options.samples == 0 {
        return Err(Error::parameter("samples", 0, "a study needs at least one sample"));
    }
    if options.samples > MAX_SAMPLES {
        return Err(Error::parameter("samples", options.samples, format!("at most {MAX_SAMPLES} per study")));
    }
    if options.shard.is_some() && options.refine.is_some() {
        return Err(Error::parameter(
            "shard",
            "with refinement",
            "a shard runs a uniform study (no refinement): refined shards do not merge yet",
        ));
    }
    if let Some(r) = &options.refine {
        if !(r.tolerance > 0.0 && r.tolerance < 1.0) {
            return Err(Error::parameter(
                "tolerance",
                r.tolerance,
                "a fraction of the volume in (0, 1), such as 0.005",
            ));
        }
        if r.max_samples < options.samples || r.max_samples > MAX_SAMPLES {
            return Err(Error::parameter(
                "max_samples",
                r.max_samples,
                format!(
                    "the study's whole budget: at least its {} uniform samples, at most {MAX_SAMPLES}",
                    options.samples
                ),
            ));
        }
    }
    Ok(())
}

/// The chunked loop of the CPU studies: `evaluate` gives the samples of indices `start..end`,
/// which are reduced in order; the occupied volume is read at N/4, N/2 and N.
fn on_cpu(
    chain: &Chain,
    options: &Options,
    mut progress: impl FnMut(u64),
    backend: &str,
    adapter: String,
    evaluate: impl Fn(&Plan, u64, u64) -> Vec<Sample> + Sync,
    evaluator: Evaluator,
) -> Result<Workspace> {
    check(options, chain.dof())?;
    let start = Instant::now();
    let grid = Grid::around(chain, options.voxel)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let mut red = Reduction::new(&grid, options.hist_bins, histogram_max(chain, &plan, options.samples));
    let mut saved = options.save_samples.then(Vec::new);
    // Chunks of samples, none across a checkpoint: (start, end, whether end is a checkpoint).
    let mut chunks = Vec::new();
    let mut done = options.range().0;
    for stop in options.checkpoints() {
        while done < stop {
            let end = (done + 65_536).min(stop);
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
        progress(end);
        if checkpoint {
            red.occupied_at.push((end, red.occupied()));
        }
    }
    let refinement = options
        .refine
        .as_ref()
        .map(|r| refine::refine(&grid, &plan, &mut red, options.samples, r, &evaluator, &mut progress));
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
/// let (ws, note) = workspace::run(&chain, &options, Some(BackendName::Cpu), Some(Precision::F64), no_gpu, |_| {})?;
/// assert_eq!((ws.backend.as_str(), note), ("cpu-ref", None)); // f64 on the CPU: the reference
/// let (ws, note) = workspace::run(&chain, &options, None, None, no_gpu, |_| {})?;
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
    progress: impl FnMut(u64),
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

/// The study on the CPU, by the f64 reference on every core. `progress` hears the samples done.
pub fn run_cpu(chain: &Chain, options: &Options, progress: impl FnMut(u64)) -> Result<Workspace> {
    let adapter = format!("cpu (f64 reference, {} threads)", rayon::current_num_threads());
    on_cpu(
        chain,
        options,
        progress,
        "cpu-ref",
        adapter,
        |plan, start, end| (start..end).into_par_iter().map(|i| plan.sample(chain, i as u32)).collect(),
        Evaluator::Reference(chain),
    )
}

/// The study on the fast CPU path: the same samples; FK, the world-aligned Jacobian and the
/// measures (by one-sided Jacobi) fused in f32 SIMD across configurations, on every core.
pub fn run_fast(chain: &Chain, options: &Options, progress: impl FnMut(u64)) -> Result<Workspace> {
    let fc = crate::fast::FastChain::new(chain);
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
    progress: impl FnMut(u64),
) -> Result<Workspace> {
    check(options, chain.dof())?;
    let start = Instant::now();
    let grid = Grid::around(chain, options.voxel)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let gpu_chain = crate::gpu::GpuChain::new(ctx, chain, crate::gpu::Precision::F32)?;
    let request = crate::gpu::workspace::Request {
        grid: &grid,
        plan: &plan,
        first: options.range().0,
        samples: options.range().1 - options.range().0,
        hist_bins: options.hist_bins,
        hist_max: histogram_max(chain, &plan, options.samples),
        sigma_threshold: options.sigma_threshold,
        save_samples: options.save_samples,
        checkpoints: match options.shard {
            // One reading at the shard's end (the other two read the same).
            Some(_) => [options.range().1; 3],
            None => checkpoints(options.samples),
        },
    };
    let mut progress = progress;
    let mut reduced = crate::gpu::workspace::reduce(ctx, &gpu_chain, &request, &mut progress)?;
    reduced.reduction.occupied_at.truncate(options.checkpoints().len());
    // The refinement rounds run on the fast CPU path (f32, as the kernel is): they are a few
    // boundary voxels' worth of samples, where the uniform study is millions.
    let refinement = options.refine.as_ref().map(|r| {
        let evaluator = Evaluator::Fast(chain, crate::fast::FastChain::new(chain));
        refine::refine(&grid, &plan, &mut reduced.reduction, options.samples, r, &evaluator, &mut progress)
    });
    Ok(Workspace {
        refinement,
        grid,
        reduction: reduced.reduction,
        samples: reduced.samples,
        backend: "gpu".into(),
        adapter: ctx.adapter().name.clone(),
        wall_s: start.elapsed().as_secs_f64(),
        kernel_s: reduced.kernel_s,
    })
}

/// One saved sample: q, then [`SAMPLE_TAIL`]; the quaternion `(w, x, y, z)` with `w ≥ 0`.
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

/// What every study's summary opens with: the arm, the samples and the voxel.
#[derive(Serialize)]
pub struct Study {
    pub robot: String,
    pub tip: String,
    pub dof: usize,
    pub samples: u64,
    pub sampler: Sampler,
    pub seed: u64,
    pub voxel_m: f64,
}

impl Study {
    pub fn new(chain: &Chain, samples: u64, sampler: Sampler, seed: u64, voxel: f64) -> Self {
        Self {
            robot: chain.name().into(),
            tip: chain.tip_link().into(),
            dof: chain.dof(),
            samples,
            sampler,
            seed,
            voxel_m: voxel,
        }
    }
}

/// What `summary.json` holds.
#[derive(Serialize)]
pub struct Summary {
    #[serde(flatten)]
    pub study: Study,
    /// The voxel grid: `voxels.npy`'s `ix, iy, iz` index it.
    pub grid: Grid,
    /// Where the run is one shard of the study (`--shard K/N`): its range of sample indices.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardRange>,
    #[serde(flatten)]
    pub measures: StudyMeasures,
    /// The boundary refinement: the uniform-only volume, the rounds (samples and volume after
    /// each), whether it converged; absent for a uniform study (`--no-refine`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Refinement>,
    #[serde(flatten)]
    pub run: Run,
}

/// What a study measured, read from its reduction alone (so that `screwbatch merge` computes it
/// again from merged shards).
#[derive(Serialize)]
pub struct StudyMeasures {
    pub occupied_voxels: u64,
    /// The estimate: the uniform samples' occupancy, and the refinement's where it ran.
    pub reachable_volume_m3: f64,
    /// The uniform samples' volume estimate at N/4, N/2 and N (a shard: at its end; merged
    /// shards: after each shard, in order).
    pub volume_convergence: Vec<VolumeAt>,
    pub bounding_box: BoundingBox,
    pub reach_min_m: f64,
    pub reach_max_m: f64,
    pub manipulability: Percentiles,
    pub near_singular: NearSingular,
    pub samples_outside_grid: u64,
}

impl StudyMeasures {
    /// The measures of `reduction` over `samples` uniform samples on `grid`.
    pub fn of(grid: &Grid, r: &Reduction, samples: u64, sigma_threshold: f64) -> Self {
        let volume = |occupied: u64| occupied as f64 * grid.voxel.powi(3);
        let occupied = r.occupied();
        let max = r.max_manipulability.iter().copied().fold(0.0, f64::max);
        Self {
            occupied_voxels: occupied,
            reachable_volume_m3: volume(occupied),
            volume_convergence: r
                .occupied_at
                .iter()
                .map(|&(samples, occ)| VolumeAt { samples, reachable_volume_m3: volume(occ) })
                .collect(),
            bounding_box: BoundingBox { min: r.bbox_min, max: r.bbox_max },
            reach_min_m: r.reach_min,
            reach_max_m: r.reach_max,
            manipulability: Percentiles {
                p1: r.percentile(0.01),
                p5: r.percentile(0.05),
                p25: r.percentile(0.25),
                p50: r.percentile(0.5),
                p75: r.percentile(0.75),
                p95: r.percentile(0.95),
                p99: r.percentile(0.99),
                max,
                bin_width: r.hist_max / r.histogram.len() as f64,
                histogram_max: r.hist_max,
            },
            near_singular: NearSingular {
                sigma_min_below: sigma_threshold,
                fraction: r.near_singular as f64 / samples as f64,
                count: r.near_singular,
            },
            samples_outside_grid: r.outside,
        }
    }
}

/// What every study's summary closes with: where it ran and how fast.
#[derive(Serialize)]
pub struct Run {
    pub backend: String,
    pub adapter: String,
    pub wall_s: f64,
    pub throughput_per_s: f64,
}

impl Run {
    pub fn new(backend: &str, adapter: &str, samples: u64, wall_s: f64) -> Self {
        let throughput_per_s = samples as f64 / wall_s.max(1e-9);
        Self { backend: backend.into(), adapter: adapter.into(), wall_s, throughput_per_s }
    }
}

#[derive(Serialize)]
pub struct VolumeAt {
    pub samples: u64,
    pub reachable_volume_m3: f64,
}

#[derive(Serialize)]
pub struct BoundingBox {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// Manipulability percentiles, read from the histogram (to within one bin, `bin_width`).
#[derive(Serialize)]
pub struct Percentiles {
    pub p1: f64,
    pub p5: f64,
    pub p25: f64,
    pub p50: f64,
    pub p75: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
    pub bin_width: f64,
    /// The histogram's range, `[0, histogram_max)` in `histogram.npy`'s bins (the last takes
    /// what lies above).
    pub histogram_max: f64,
}

#[derive(Serialize)]
pub struct NearSingular {
    /// Near-singular means σ_min(J) below this (J world-aligned, rows (ω, v)).
    pub sigma_min_below: f64,
    pub fraction: f64,
    pub count: u64,
}

impl Workspace {
    pub fn summary(&self, chain: &Chain, options: &Options) -> Summary {
        let (first, end) = options.range();
        Summary {
            study: Study::new(chain, options.samples, options.sampler, options.seed, self.grid.voxel),
            grid: self.grid,
            shard: options.shard.map(|s| ShardRange::of(s, options.samples)),
            measures: StudyMeasures::of(&self.grid, &self.reduction, end - first, options.sigma_threshold),
            refinement: self.refinement.clone(),
            run: Run::new(&self.backend, &self.adapter, end - first, self.wall_s),
        }
    }

    /// Column names of [`Workspace::voxel_table`].
    pub const VOXEL_COLUMNS: [&'static str; 11] = [
        "ix",
        "iy",
        "iz",
        "x",
        "y",
        "z",
        "count",
        "max_manipulability",
        "mean_manipulability",
        "max_inverse_condition",
        "refinement_count",
    ];

    /// One row per occupied voxel: integer coordinates, centre (m), the uniform samples' count,
    /// max manipulability, the uniform samples' mean manipulability (NaN in a voxel that only
    /// refinement reached: no uniform sample to average), max inverse condition number, and the
    /// refinement's samples in it.
    pub fn voxel_table(&self) -> Vec<f64> {
        let r = &self.reduction;
        let mut rows = Vec::new();
        for v in (0..r.counts.len()).filter(|&v| r.is_occupied(v)) {
            let (ix, c) = self.grid.centre(v);
            let count = r.counts[v];
            let mean = if count > 0 { r.sum_fixed[v] as f64 / r.sum_scale / count as f64 } else { f64::NAN };
            rows.extend([ix[0] as f64, ix[1] as f64, ix[2] as f64, c[0], c[1], c[2], count as f64]);
            rows.extend([r.max_manipulability[v], mean, r.max_inverse_condition[v], f64::from(r.refined[v])]);
        }
        rows
    }

    /// The study that `count` shards merged into ([`merge_shards`]): no samples, no time of its
    /// own, `backend` "merged".
    pub fn merged(grid: Grid, reduction: Reduction, count: usize) -> Self {
        Workspace {
            grid,
            reduction,
            samples: None,
            backend: "merged".into(),
            adapter: format!("{count} shards"),
            wall_s: 0.0,
            kernel_s: None,
            refinement: None,
        }
    }

    /// The reduction that a study's voxel table ([`Workspace::voxel_table`]), its fixed-point sums
    /// (one per row) and its histogram describe: what a merge reads back from a study's files or
    /// arrays. The voxels are placed by their integer coordinates. The extremes that the table
    /// does not hold (bounding box, reach, the near-singular and outside counts) are the
    /// caller's to set; `what` names the table in errors.
    pub fn reduction_from_table(
        grid: &Grid,
        table: &[f64],
        sums: &[u64],
        histogram: Vec<u64>,
        histogram_max: f64,
        what: &str,
    ) -> Result<Reduction> {
        let bad = |message: String| Error::Shape { input: what.into(), message };
        let cols = Self::VOXEL_COLUMNS.len();
        if !table.len().is_multiple_of(cols) || table.len() / cols != sums.len() {
            return Err(bad(format!(
                "{} values and {} sums: expected rows of {cols} ({}) and one sum per row",
                table.len(),
                sums.len(),
                Self::VOXEL_COLUMNS.join(", ")
            )));
        }
        let mut r = Reduction::new(grid, histogram.len(), histogram_max);
        r.histogram = histogram;
        let [nx, ny, nz] = grid.dims;
        for (row, &sum) in table.chunks_exact(cols).zip(sums) {
            let ix = [row[0], row[1], row[2]];
            let inside =
                ix.iter().zip([nx, ny, nz]).all(|(&i, n)| i >= 0.0 && i.fract() == 0.0 && i < n as f64);
            if !inside {
                return Err(bad(format!("a voxel at {ix:?}, outside the grid of {:?} voxels", grid.dims)));
            }
            let v = ix[0] as usize + nx * (ix[1] as usize + ny * ix[2] as usize);
            (r.counts[v], r.max_manipulability[v], r.sum_fixed[v]) = (row[6] as u64, row[7], sum);
            (r.max_inverse_condition[v], r.refined[v]) = (row[9], row[10] as u32);
        }
        Ok(r)
    }
}

/// The shards of one uniform study (`shard`, `refine: None`) merged into the single run, bit for
/// bit: counts, fixed-point sums and the histogram add, maxima and the bounding box take the
/// extremes. Every shard `1..=count` must be there once; they are merged in their order, and the
/// occupied voxels read after each (`occupied_at`, for the volume's convergence). Whether the
/// shards are of the same study (robot, samples, seed, grid) is the caller's to check.
pub fn merge_shards(mut shards: Vec<(ShardRange, Reduction)>) -> Result<Reduction> {
    let bad = |message: String| Error::Shape { input: "shards".into(), message };
    shards.sort_by_key(|s| s.0.index);
    let count =
        shards.first().ok_or_else(|| bad("none given: a merge takes every shard of a study".into()))?.0.count;
    for w in shards.windows(2) {
        if w[0].0.index == w[1].0.index {
            return Err(bad(format!("shard {} is given twice", w[0].0.index)));
        }
    }
    if let Some(s) = shards.iter().find(|s| s.0.count != count) {
        return Err(bad(format!("shard {} of {}, beside shards of {count}", s.0.index, s.0.count)));
    }
    if shards.len() as u32 != count {
        let missing: Vec<u32> = (1..=count).filter(|k| shards.iter().all(|s| s.0.index != *k)).collect();
        return Err(bad(format!(
            "shards {missing:?} of {count} are missing: a merge takes every shard of the study"
        )));
    }
    let mut shards = shards.into_iter();
    let (first, mut merged) = shards.next().expect("one at least");
    merged.occupied_at = vec![(first.end, merged.occupied())];
    for (range, r) in shards {
        merged.merge(&r)?;
        merged.occupied_at.push((range.end, merged.occupied()));
    }
    Ok(merged)
}
