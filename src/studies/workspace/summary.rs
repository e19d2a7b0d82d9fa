//! What `summary.json` and the voxel table of a study hold.

use serde::Serialize;

use super::{Options, Workspace};
use crate::kinematics::reach::{Grid, Reduction};
use crate::model::Chain;
use crate::sampling::Sampler;
use crate::studies::ShardRange;
use crate::studies::refine::Refinement;

/// What every study's summary opens with: the arm, the samples and the voxel.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
}
