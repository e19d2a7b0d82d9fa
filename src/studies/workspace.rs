//! The workspace study: sample configurations, map where the tip reaches and how dexterous the
//! arm is there, on a voxel grid around the reach.
//!
//! Both backends draw the same samples ([`super::sampling`]) and fill the same [`Reduction`]:
//! the GPU in one fused kernel (`shaders/workspace.wgsl`) with atomics on the device, the CPU
//! with the f64 reference (FK, Jacobian, nalgebra's SVD) on every core.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::sampling::{self, Sampler};
use crate::error::{Error, Result};
use crate::kinematics::{self, Frame, Measures};
use crate::lie::Pose;
use crate::model::{Chain, JointKind, Limits};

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
}

impl Options {
    pub fn new(samples: u64) -> Self {
        Self {
            samples,
            voxel: 0.02,
            seed: 0,
            sampler: Sampler::Random,
            save_samples: false,
            sigma_threshold: DEFAULT_SIGMA_THRESHOLD,
            hist_bins: 256,
        }
    }
}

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

/// A cubic grid centred on the base, wide enough for any reach of the chain.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Grid {
    pub origin: [f64; 3],
    pub voxel: f64,
    pub dims: [usize; 3],
}

/// A bound on the tip's distance from the base: the path through every joint origin at zero,
/// plus every prismatic joint's travel.
pub fn reach_bound(chain: &Chain) -> Result<f64> {
    let mut points: Vec<nalgebra::Vector3<f64>> = chain.link_homes().iter().map(|h| h.p).collect();
    points.push(chain.home().p);
    let mut r = points[0].norm();
    for w in points.windows(2) {
        r += (w[1] - w[0]).norm();
    }
    for (k, (j, l)) in chain.joints().iter().zip(chain.sampling_limits()?).enumerate() {
        if j.kind == JointKind::Prismatic {
            // A coordinate moves every joint it drives, each by |a| times its travel.
            let scale: f64 =
                chain.coupling().iter().filter(|c| c.coordinate == k).map(|c| c.multiplier.abs()).sum();
            r += scale * l.lower.abs().max(l.upper.abs());
        }
    }
    Ok(r)
}

impl Grid {
    pub fn around(chain: &Chain, voxel: f64) -> Result<Self> {
        if !(voxel.is_finite() && voxel > 0.0) {
            return Err(Error::Unsupported(format!(
                "--voxel {voxel}: the voxel size must be a positive length in metres"
            )));
        }
        let half = reach_bound(chain)? + voxel;
        let side = (2.0 * half / voxel).ceil();
        if side > 1e5 {
            return Err(Error::Unsupported(format!(
                "--voxel {voxel}: a grid of {side}³ voxels is too large"
            )));
        }
        let n = side as usize;
        Ok(Self { origin: [-half; 3], voxel, dims: [n; 3] })
    }

    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The voxel of a point, if inside.
    pub fn cell(&self, p: &[f64; 3]) -> Option<usize> {
        let mut idx = [0usize; 3];
        for a in 0..3 {
            let c = ((p[a] - self.origin[a]) / self.voxel).floor();
            if !(c >= 0.0 && c < self.dims[a] as f64) {
                return None;
            }
            idx[a] = c as usize;
        }
        Some(idx[0] + self.dims[0] * (idx[1] + self.dims[1] * idx[2]))
    }

    /// The integer coordinates and the centre of a voxel.
    pub fn centre(&self, index: usize) -> ([usize; 3], [f64; 3]) {
        let ix = [
            index % self.dims[0],
            (index / self.dims[0]) % self.dims[1],
            index / (self.dims[0] * self.dims[1]),
        ];
        (ix, std::array::from_fn(|a| self.origin[a] + (ix[a] as f64 + 0.5) * self.voxel))
    }

    /// The distance of a point to the nearest voxel face.
    pub fn face_distance(&self, p: &[f64; 3]) -> f64 {
        (0..3)
            .map(|a| {
                let u = (p[a] - self.origin[a]) / self.voxel;
                (u - u.round()).abs() * self.voxel
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The reduction over all samples: per voxel, and overall.
#[derive(Clone, Debug)]
pub struct Reduction {
    pub counts: Vec<u64>,
    pub max_manipulability: Vec<f64>,
    pub sum_manipulability: Vec<f64>,
    pub max_inverse_condition: Vec<f64>,
    /// Manipulability histogram over `[0, hist_max)`; the last bin takes what lies above.
    pub histogram: Vec<u64>,
    pub hist_max: f64,
    pub bbox_min: [f64; 3],
    pub bbox_max: [f64; 3],
    pub reach_min: f64,
    pub reach_max: f64,
    pub near_singular: u64,
    pub outside: u64,
    /// (samples so far, occupied voxels) at N/4, N/2 and N.
    pub occupied_at: Vec<(u64, u64)>,
}

impl Reduction {
    fn new(grid: &Grid, bins: usize, hist_max: f64) -> Self {
        let n = grid.len();
        Self {
            counts: vec![0; n],
            max_manipulability: vec![0.0; n],
            sum_manipulability: vec![0.0; n],
            max_inverse_condition: vec![0.0; n],
            histogram: vec![0; bins],
            hist_max,
            bbox_min: [f64::INFINITY; 3],
            bbox_max: [f64::NEG_INFINITY; 3],
            reach_min: f64::INFINITY,
            reach_max: 0.0,
            near_singular: 0,
            outside: 0,
            occupied_at: Vec::new(),
        }
    }

    /// The histogram bin of a manipulability.
    pub fn bin(&self, w: f64) -> usize {
        let bins = self.histogram.len();
        (((w / self.hist_max).max(0.0) * bins as f64) as usize).min(bins - 1)
    }

    fn add(&mut self, grid: &Grid, s: &Sample, sigma_threshold: f64) {
        let p = [s.pose.p.x, s.pose.p.y, s.pose.p.z];
        for a in 0..3 {
            self.bbox_min[a] = self.bbox_min[a].min(p[a]);
            self.bbox_max[a] = self.bbox_max[a].max(p[a]);
        }
        let reach = s.pose.p.norm();
        self.reach_min = self.reach_min.min(reach);
        self.reach_max = self.reach_max.max(reach);
        let m = &s.measures;
        if m.sigma_min < sigma_threshold {
            self.near_singular += 1;
        }
        let bin = self.bin(m.manipulability);
        self.histogram[bin] += 1;
        match grid.cell(&p) {
            None => self.outside += 1,
            Some(v) => {
                self.counts[v] += 1;
                self.max_manipulability[v] = self.max_manipulability[v].max(m.manipulability);
                self.sum_manipulability[v] += m.manipulability;
                self.max_inverse_condition[v] = self.max_inverse_condition[v].max(m.inverse_condition);
            }
        }
    }

    pub fn occupied(&self) -> u64 {
        self.counts.iter().filter(|&&c| c > 0).count() as u64
    }
}

/// One sample by the f64 reference: its configuration, tip pose and measures.
#[derive(Clone, Debug)]
pub struct Sample {
    pub q: Vec<f64>,
    pub pose: Pose,
    pub measures: Measures,
}

/// The sampling plan that both backends follow.
#[derive(Clone, Debug)]
pub struct Plan {
    pub sampler: Sampler,
    pub directions: Vec<[u32; 32]>,
    pub limits: Vec<Limits>,
    pub seed: u32,
}

impl Plan {
    pub fn new(chain: &Chain, sampler: Sampler, seed: u64) -> Result<Self> {
        let directions = match sampler {
            Sampler::Random => Vec::new(),
            Sampler::Sobol if chain.dof() > sampling::SOBOL_MAX_DIMS => {
                return Err(Error::Unsupported(format!(
                    "--sampler sobol has direction numbers for {} joints; '{}' has {}: use --sampler random",
                    sampling::SOBOL_MAX_DIMS,
                    chain.name(),
                    chain.dof()
                )));
            }
            Sampler::Sobol => sampling::sobol_directions(chain.dof()),
        };
        Ok(Self { sampler, directions, limits: chain.sampling_limits()?, seed: sampling::seed_word(seed) })
    }

    /// Configuration `index`, rounded to f32 as on the device, so that every backend sees one
    /// configuration.
    pub fn configuration(&self, index: u32, q: &mut [f64]) {
        sampling::configuration_with(self.sampler, &self.directions, &self.limits, self.seed, index, q);
        for x in q.iter_mut() {
            *x = *x as f32 as f64;
        }
    }

    /// Sample `index` by the reference: q, then FK, the world-aligned Jacobian and its measures.
    pub fn sample(&self, chain: &Chain, index: u32) -> Sample {
        let mut q = vec![0.0; chain.dof()];
        self.configuration(index, &mut q);
        let pose = kinematics::fk_space(chain, &q);
        let measures = kinematics::measures(&kinematics::jacobian(chain, &q, Frame::WorldAligned));
        Sample { q, pose, measures }
    }
}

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
        return Err(Error::Unsupported(format!(
            "--save-samples with --samples {} would hold {} GiB of samples; save at most {} GiB (fewer samples), or run without it",
            options.samples,
            saved >> 30,
            MAX_SAVED_BYTES >> 30
        )));
    }
    if options.samples == 0 {
        return Err(Error::Unsupported("--samples 0: a study needs at least one sample".into()));
    }
    if options.samples > MAX_SAMPLES {
        return Err(Error::Unsupported(format!(
            "--samples {}: at most {MAX_SAMPLES} per study",
            options.samples
        )));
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
) -> Result<Workspace> {
    check(options, chain.dof())?;
    let start = Instant::now();
    let grid = Grid::around(chain, options.voxel)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let mut red = Reduction::new(&grid, options.hist_bins, histogram_max(chain, &plan, options.samples));
    let mut saved = options.save_samples.then(Vec::new);
    // Chunks of samples, none across a checkpoint: (start, end, whether end is a checkpoint).
    let mut chunks = Vec::new();
    let mut done = 0u64;
    for stop in checkpoints(options.samples) {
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
    Ok(Workspace {
        grid,
        reduction: red,
        samples: saved,
        backend: backend.into(),
        adapter,
        wall_s: start.elapsed().as_secs_f64(),
        kernel_s: None,
    })
}

/// The study on the CPU, by the f64 reference on every core. `progress` hears the samples done.
pub fn run_cpu(chain: &Chain, options: &Options, progress: impl FnMut(u64)) -> Result<Workspace> {
    let adapter = format!("cpu (f64 reference, {} threads)", rayon::current_num_threads());
    on_cpu(chain, options, progress, "cpu-ref", adapter, |plan, start, end| {
        (start..end).into_par_iter().map(|i| plan.sample(chain, i as u32)).collect()
    })
}

/// The study on the fast CPU path: the same samples; FK, the world-aligned Jacobian and the
/// measures (by one-sided Jacobi) fused in f32 SIMD across configurations, on every core.
pub fn run_fast(chain: &Chain, options: &Options, progress: impl FnMut(u64)) -> Result<Workspace> {
    let fc = crate::fast::FastChain::new(chain);
    let dof = chain.dof();
    let adapter = crate::fast::describe();
    on_cpu(chain, options, progress, "cpu", adapter, |plan, start, end| {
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
    })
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
        samples: options.samples,
        hist_bins: options.hist_bins,
        hist_max: histogram_max(chain, &plan, options.samples),
        sigma_threshold: options.sigma_threshold,
        save_samples: options.save_samples,
        checkpoints: checkpoints(options.samples),
    };
    let reduced = crate::gpu::workspace::reduce(ctx, &gpu_chain, &request, progress)?;
    Ok(Workspace {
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

/// What `summary.json` holds.
#[derive(Serialize)]
pub struct Summary {
    pub robot: String,
    pub tip: String,
    pub dof: usize,
    pub samples: u64,
    pub sampler: Sampler,
    pub seed: u64,
    pub voxel_m: f64,
    pub occupied_voxels: u64,
    pub reachable_volume_m3: f64,
    /// The volume estimate at N/4, N/2 and N samples.
    pub volume_convergence: Vec<VolumeAt>,
    pub bounding_box: BoundingBox,
    pub reach_min_m: f64,
    pub reach_max_m: f64,
    pub manipulability: Percentiles,
    pub near_singular: NearSingular,
    pub samples_outside_grid: u64,
    pub backend: String,
    pub adapter: String,
    pub wall_s: f64,
    pub throughput_per_s: f64,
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
}

#[derive(Serialize)]
pub struct NearSingular {
    /// Near-singular means σ_min(J) below this (J world-aligned, rows (ω, v)).
    pub sigma_min_below: f64,
    pub fraction: f64,
}

impl Workspace {
    /// The manipulability below which a fraction `f` of the samples lie, from the histogram
    /// (linear within the bin).
    pub fn percentile(&self, f: f64) -> f64 {
        let h = &self.reduction.histogram;
        let total: u64 = h.iter().sum();
        let width = self.reduction.hist_max / h.len() as f64;
        let target = f * total as f64;
        let mut below = 0.0;
        for (i, &c) in h.iter().enumerate() {
            if below + c as f64 >= target && c > 0 {
                return width * (i as f64 + (target - below) / c as f64);
            }
            below += c as f64;
        }
        self.reduction.hist_max
    }

    pub fn summary(&self, chain: &Chain, options: &Options) -> Summary {
        let r = &self.reduction;
        let volume = |occupied: u64| occupied as f64 * self.grid.voxel.powi(3);
        let occupied = r.occupied();
        let max = r.max_manipulability.iter().copied().fold(0.0, f64::max);
        Summary {
            robot: chain.name().into(),
            tip: chain.tip_link().into(),
            dof: chain.dof(),
            samples: options.samples,
            sampler: options.sampler,
            seed: options.seed,
            voxel_m: self.grid.voxel,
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
                p1: self.percentile(0.01),
                p5: self.percentile(0.05),
                p25: self.percentile(0.25),
                p50: self.percentile(0.5),
                p75: self.percentile(0.75),
                p95: self.percentile(0.95),
                p99: self.percentile(0.99),
                max,
                bin_width: r.hist_max / r.histogram.len() as f64,
            },
            near_singular: NearSingular {
                sigma_min_below: options.sigma_threshold,
                fraction: r.near_singular as f64 / options.samples as f64,
            },
            samples_outside_grid: r.outside,
            backend: self.backend.clone(),
            adapter: self.adapter.clone(),
            wall_s: self.wall_s,
            throughput_per_s: options.samples as f64 / self.wall_s.max(1e-9),
        }
    }

    /// Column names of [`Workspace::voxel_table`].
    pub const VOXEL_COLUMNS: [&'static str; 10] = [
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
    ];

    /// One row per occupied voxel: integer coordinates, centre (m), count, max and mean
    /// manipulability, max inverse condition number.
    pub fn voxel_table(&self) -> Vec<f64> {
        let r = &self.reduction;
        let mut rows = Vec::new();
        for (v, &count) in r.counts.iter().enumerate().filter(|(_, c)| **c > 0) {
            let (ix, c) = self.grid.centre(v);
            rows.extend([ix[0] as f64, ix[1] as f64, ix[2] as f64, c[0], c[1], c[2], count as f64]);
            rows.extend([
                r.max_manipulability[v],
                r.sum_manipulability[v] / count as f64,
                r.max_inverse_condition[v],
            ]);
        }
        rows
    }
}
