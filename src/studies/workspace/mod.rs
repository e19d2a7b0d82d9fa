//! The workspace study: sample configurations, map where the tip reaches and how dexterous the
//! arm is there, on a voxel grid around the reach.
//!
//! Both backends draw the same samples ([`crate::sampling`]) and fill the same [`Reduction`]:
//! the GPU in one fused kernel (`shaders/workspace.wgsl`) with atomics on the device, the CPU
//! with the f64 reference (FK, Jacobian, nalgebra's SVD) on every core.
//!
//! `options` says what to sample, `run` runs the study on a backend, `summary` reduces it
//! to what `summary.json` and the voxel table hold, and `merge` puts shards back together. The
//! grid, the sampling plan and the reduction are the kinematics' ([`crate::kinematics::reach`]).

mod merge;
mod options;
mod run;
mod summary;

pub use merge::{MergedSummary, ShardReduction, merge, merge_refinements, merge_shards};
pub use options::{
    DEFAULT_HIST_BINS, DEFAULT_SAMPLES, DEFAULT_SIGMA_THRESHOLD, DEFAULT_VOXEL, MAX_SAMPLES, MAX_SAVED_BYTES,
    Options, REFINE_BUDGET, SAMPLE_TAIL,
};
pub use run::{histogram_max, run, run_cpu, run_fast, sample_row};
#[cfg(feature = "gpu")]
pub use run::{run_gpu, run_gpus};
pub use summary::{BoundingBox, NearSingular, Percentiles, Run, Study, StudyMeasures, Summary, VolumeAt};

pub use crate::kinematics::reach::{Grid, Plan, Reduction, Sample, reach_bound};
use crate::studies::refine::Refinement;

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
    /// them (summed over the adapters of a split study); `None` on the CPU.
    pub kernel_s: Option<f64>,
    /// What the boundary refinement did, where it ran.
    pub refinement: Option<Refinement>,
}
