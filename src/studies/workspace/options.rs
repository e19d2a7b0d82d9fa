//! What a workspace study samples, and the checks on it.

use crate::error::{Error, Result};
use crate::kinematics::Measures;
use crate::sampling::Sampler;
use crate::studies::Shard;
use crate::studies::refine::{self, Refine};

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
    /// ([`crate::studies::Shard`]). A refined shard refines the boundary of its own uniform
    /// samples, within its share of `max_samples` ([`Options::refinement`]).
    pub shard: Option<Shard>,
}

impl Options {
    /// `samples` uniform samples in 2 cm voxels, refined by default ([`Options::default_refine`]).
    pub fn new(samples: u64) -> Self {
        Self {
            samples,
            voxel: DEFAULT_VOXEL,
            seed: 0,
            sampler: Sampler::Random,
            save_samples: false,
            sigma_threshold: DEFAULT_SIGMA_THRESHOLD,
            hist_bins: DEFAULT_HIST_BINS,
            refine: Some(Self::default_refine(samples)),
            shard: None,
        }
    }

    /// The sample indices this run takes: `[0, samples)`, or its shard's range.
    pub fn range(&self) -> (u64, u64) {
        self.shard.map_or((0, self.samples), |s| s.range(self.samples))
    }

    /// The refinement this run makes: `refine`, or for a shard its share of the budget (the
    /// shard's range of `max_samples`, so that the shards' budgets add up to the study's).
    ///
    /// ```
    /// use screwbatch::studies::Shard;
    /// use screwbatch::studies::workspace::Options;
    /// let study = Options::new(1000); // refined within 2000 samples in all
    /// let shard = |index| Options { shard: Some(Shard { index, count: 3 }), ..study.clone() };
    /// let budgets: Vec<u64> = (1..=3).map(|k| shard(k).refinement().unwrap().max_samples).collect();
    /// assert_eq!(budgets, [666, 667, 667]);
    /// assert_eq!(study.refinement().unwrap().max_samples, 2000);
    /// ```
    pub fn refinement(&self) -> Option<Refine> {
        let r = self.refine?;
        Some(match self.shard {
            Some(s) => {
                let (first, end) = s.range(r.max_samples);
                Refine { max_samples: end - first, ..r }
            }
            None => r,
        })
    }

    /// Where the occupied volume is read: N/4, N/2 and N, or a shard's end.
    pub(super) fn checkpoints(&self) -> Vec<u64> {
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

/// The study the command line and Python run without options: [`DEFAULT_SAMPLES`] samples,
/// [`Options::new`]'s in all else.
///
/// ```
/// let o = screwbatch::studies::workspace::Options::default();
/// assert_eq!((o.samples, o.voxel, o.seed, o.hist_bins), (1_000_000, 0.02, 0, 256));
/// assert_eq!(o.refine.map(|r| (r.tolerance, r.max_samples)), Some((0.005, 2_000_000)));
/// ```
impl Default for Options {
    fn default() -> Self {
        Self::new(DEFAULT_SAMPLES)
    }
}

/// The default uniform samples of a study.
pub const DEFAULT_SAMPLES: u64 = 1_000_000;

/// The default voxel edge, metres: 2 cm.
pub const DEFAULT_VOXEL: f64 = 0.02;

/// The default bins of the manipulability histogram.
pub const DEFAULT_HIST_BINS: usize = 256;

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

/// `--save-samples` keeps every sample in memory until it is written: at most this many bytes.
pub const MAX_SAVED_BYTES: u64 = 8 << 30;

pub(super) fn check(options: &Options, dof: usize) -> Result<()> {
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
    if options.save_samples {
        crate::memory::fits(saved.into()).map_err(|why| {
            let message = format!(
                "{} samples to save need {why}; save fewer samples, or run without it",
                options.samples
            );
            Error::parameter("save_samples", true, message)
        })?;
    }
    if options.samples == 0 {
        return Err(Error::parameter("samples", 0, "a study needs at least one sample"));
    }
    if options.samples > MAX_SAMPLES {
        return Err(Error::parameter("samples", options.samples, format!("at most {MAX_SAMPLES} per study")));
    }
    if !(options.sigma_threshold.is_finite() && options.sigma_threshold >= 0.0) {
        return Err(Error::parameter(
            "sigma_threshold",
            options.sigma_threshold,
            "the smallest singular value of the Jacobian below which a sample is near-singular: a finite number ≥ 0, such as 0.01",
        ));
    }
    if options.hist_bins == 0 {
        return Err(Error::parameter("hist_bins", 0, "the manipulability histogram needs at least one bin"));
    }
    if let Some(s) = options.shard
        && (s.index == 0 || s.index > s.count)
    {
        return Err(Error::parameter(
            "shard",
            format!("{}/{}", s.index, s.count),
            "K/N: the K-th (1 to N) of N equal ranges of the samples",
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

/// Sample counts at which the occupied volume is read: N/4, N/2, N.
pub(super) fn checkpoints(n: u64) -> [u64; 3] {
    [n / 4, n / 2, n]
}
