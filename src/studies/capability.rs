//! The capability-map study: sample configurations uniformly within the limits, and record per
//! voxel which orientation cells of the tool ([`Orientations`]) the samples reached; the
//! reachability index D of a voxel is the fraction of its cells reached (Zacharias et al.
//! 2007). D is read at N/4, N/2 and N samples, and the study goes on doubling the samples until
//! D changes by less than a tolerance from one checkpoint to the next, or the budget is spent.
//!
//! The samples are those of the workspace study ([`Plan`]: a pure function of the seed and the
//! sample's index), so a map can be split into index ranges and merged.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::kinematics::capability::{CapabilityMap, Key, Orientations, RollSweep};
use crate::kinematics::reach::{Grid, Plan};
use crate::model::Chain;
use crate::sampling::Sampler;
use crate::studies::shards::{MergedFrom, Part};
use crate::studies::workspace::{MAX_SAMPLES, Run, Study};
pub use crate::studies::{Shard, ShardRange};

/// The default voxel edge of a map, metres: 5 cm, as in the capability-map literature.
pub const DEFAULT_VOXEL: f64 = 0.05;

/// The default orientation cells: 192 approach directions (HEALPix nside 4) × 12 rolls.
pub const DEFAULT_ORIENTATIONS: &str = "192x12";

/// The default tolerance: the mean |ΔD| over the voxels when the samples double.
pub const DEFAULT_TOLERANCE: f64 = 0.01;

/// The default samples of the first pass.
pub const DEFAULT_SAMPLES: u64 = 100_000_000;

/// The most samples by default: this many times those of the first pass (four doublings).
pub const DEFAULT_BUDGET: u64 = 16;

/// What to sample.
#[derive(Clone, Debug)]
pub struct Options {
    /// The samples of the first pass; D is read at a quarter, half and all of them.
    pub samples: u64,
    /// The most samples: the study doubles past `samples` until D converges, up to this.
    pub max_samples: u64,
    /// Converged when the mean |ΔD| over the reached voxels, from one checkpoint to the next
    /// (the samples doubled), is below this.
    pub tolerance: f64,
    pub voxel: f64,
    pub orientations: Orientations,
    pub seed: u64,
    pub sampler: Sampler,
    /// Sweep the last joint's roll exactly where it turns the tool about its own z
    /// ([`RollSweep`]): each sample then reaches the arc of rolls that joint's range covers.
    pub sweep: bool,
    /// Run only this shard's range of the `samples`, without doubling: shards of one study,
    /// merged ([`CapabilityMap::merge`]), are the study's map.
    pub shard: Option<Shard>,
}

impl Options {
    /// `samples` in 5 cm voxels and 192 × 12 cells, doubling up to 16 times as many.
    ///
    /// ```
    /// let o = screwbatch::studies::capability::Options::new(1 << 20);
    /// assert_eq!((o.voxel, o.orientations.cells(), o.max_samples), (0.05, 2304, 1 << 24));
    /// ```
    pub fn new(samples: u64) -> Self {
        Self {
            samples,
            max_samples: samples.saturating_mul(DEFAULT_BUDGET).min(MAX_SAMPLES),
            tolerance: DEFAULT_TOLERANCE,
            voxel: DEFAULT_VOXEL,
            orientations: Orientations::parse(DEFAULT_ORIENTATIONS).expect("a valid default"),
            seed: 0,
            sampler: Sampler::Random,
            sweep: true,
            shard: None,
        }
    }

    /// The roll sweep this study takes on `chain`, if any.
    pub fn sweep(&self, chain: &Chain) -> Result<Option<RollSweep>> {
        if self.sweep { RollSweep::of(chain) } else { Ok(None) }
    }

    fn check(&self) -> Result<()> {
        if self.samples < 4 || self.samples > MAX_SAMPLES {
            return Err(Error::parameter(
                "samples",
                self.samples,
                format!("a map needs 4 to {MAX_SAMPLES} samples (D is read at N/4, N/2 and N)"),
            ));
        }
        if self.max_samples < self.samples || self.max_samples > MAX_SAMPLES {
            return Err(Error::parameter(
                "max_samples",
                self.max_samples,
                format!("at least the {} samples of the first pass, at most {MAX_SAMPLES}", self.samples),
            ));
        }
        if let Some(shard) = self.shard {
            let (first, end) = shard.range(self.samples);
            if end - first < 4 {
                return Err(Error::parameter(
                    "shard",
                    format!("{}/{}", shard.index, shard.count),
                    format!(
                        "its range of the {} samples holds {} of them; a map needs 4",
                        self.samples,
                        end - first
                    ),
                ));
            }
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::parameter(
                "tolerance",
                self.tolerance,
                "a change of D in (0, 1), such as 0.01",
            ));
        }
        Ok(())
    }
}

/// The map the command line and Python make without options: [`DEFAULT_SAMPLES`], the rest
/// [`Options::new`]'s.
///
/// ```
/// let o = screwbatch::studies::capability::Options::default();
/// assert_eq!((o.samples, o.seed, o.tolerance, o.voxel), (100_000_000, 0, 0.01, 0.05));
/// ```
impl Default for Options {
    fn default() -> Self {
        Self::new(DEFAULT_SAMPLES)
    }
}

/// D read after `samples`: over the voxels reached then.
#[derive(Clone, Debug, Serialize)]
pub struct Checkpoint {
    pub samples: u64,
    pub voxels: u64,
    pub mean_index: f64,
    /// The mean and the largest |D − D at the previous checkpoint| over the voxels reached now
    /// (D was 0 where nothing had reached); NaN at the first.
    pub mean_change: f64,
    pub max_change: f64,
}

/// The result of a study.
#[derive(Debug)]
pub struct Capability {
    pub map: CapabilityMap,
    pub checkpoints: Vec<Checkpoint>,
    /// Whether the last checkpoint changed D by less than the tolerance.
    pub converged: bool,
    /// "cpu" (the fast path) or "cpu-ref".
    pub backend: String,
    pub adapter: String,
    pub wall_s: f64,
}

impl Capability {
    /// All the samples the study took.
    pub fn samples(&self) -> u64 {
        self.checkpoints.last().map_or(0, |c| c.samples)
    }
}

/// The map on the CPU by the f64 reference's forward kinematics, on every core.
pub fn run_cpu(
    chain: &Chain,
    options: &Options,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Capability> {
    let adapter = format!("cpu (f64 reference, {} threads)", rayon::current_num_threads());
    let grid = Grid::around(chain, options.voxel)?.checked(CapabilityMap::BYTES_PER_VOXEL)?;
    let o = &options.orientations;
    let sweep = options.sweep(chain)?;
    let c = sweep.map_or(0, |s| s.coordinate);
    let keys = |plan: &Plan, start: u64, end: u64| {
        (start..end)
            .into_par_iter()
            .map_init(
                || vec![0.0; chain.dof()],
                |q, i| {
                    plan.configuration(i as u32, q);
                    CapabilityMap::key(
                        &grid,
                        o,
                        &crate::kinematics::fk_space(chain, q),
                        arc(&sweep, q.get(c).copied().unwrap_or(0.0)),
                    )
                },
            )
            .collect()
    };
    sweep_samples(chain, options, grid, CHUNK_REFERENCE, "cpu-ref", adapter, keys, progress)
}

/// The map on the fast CPU path: the device's f32 configurations, f32 forward kinematics in SIMD
/// across configurations, then each tip's key by the f32 twin of the kernel's
/// (`src/fast/capability.rs`), so that it is the GPU's map to the bit where the driver
/// rounds as written.
pub fn run_fast(
    chain: &Chain,
    options: &Options,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Capability> {
    let fc = crate::fast::FastChain::checked(chain)?;
    let dof = chain.dof().max(1);
    let grid = Grid::around(chain, options.voxel)?.checked(CapabilityMap::BYTES_PER_VOXEL)?;
    let cells = crate::fast::capability::Cells::new(&grid, &options.orientations, options.sweep(chain)?);
    let keys = |plan: &Plan, start: u64, end: u64| {
        let count = (end - start) as usize;
        let mut q = vec![0.0f32; count * dof];
        q.par_chunks_exact_mut(dof)
            .enumerate()
            .for_each(|(k, row)| plan.configuration_f32(start as u32 + k as u32, row));
        let poses = crate::fast::fk(&fc, &q);
        poses.par_chunks_exact(12).zip(q.par_chunks_exact(dof)).map(|(x, qi)| cells.key(x, qi)).collect()
    };
    sweep_samples(chain, options, grid, CHUNK, "cpu", crate::fast::describe(), keys, progress)
}

/// The study on the backend `name` names, by the studies' one policy ([`runner`]).
///
/// [`runner`]: crate::studies::runner
pub fn run<C>(
    chain: &Chain,
    options: &Options,
    name: Option<crate::batch::BackendName>,
    precision: Option<crate::layout::Precision>,
    context: C,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<(Capability, Option<String>)>
where
    C: FnOnce() -> Result<crate::batch::GpuHandle>,
{
    use crate::studies::Runner;
    let (runner, note) = crate::studies::runner("capability", name, precision, context)?;
    let map = match runner {
        Runner::Reference => run_cpu(chain, options, progress)?,
        Runner::Fast => run_fast(chain, options, progress)?,
        #[cfg(feature = "gpu")]
        Runner::Gpu(ctx) => run_gpu(&ctx, chain, options, progress)?,
    };
    Ok((map, note))
}

/// The arc of rolls a sample reaches: the sweep's, or its own roll alone.
fn arc(sweep: &Option<RollSweep>, q: f64) -> (f64, f64) {
    sweep.map_or((0.0, 0.0), |s| s.arc(q))
}

/// Samples in chunks of this many: big enough to fill every core, small enough to pipeline and to
/// hear of progress every few hundredths of a second on a few cores (the reference's f64
/// forward kinematics in chunks a quarter the size).
const CHUNK: u64 = 1 << 18;
const CHUNK_REFERENCE: u64 = 1 << 16;

/// What takes a study's samples, on one backend.
trait Mapper {
    /// Adds samples `from..to`; an error from `progress` stops there.
    fn advance(&mut self, from: u64, to: u64, progress: &mut dyn FnMut(u64) -> Result<()>) -> Result<()>;
    /// The map so far.
    fn map(&mut self) -> Result<&CapabilityMap>;
    fn into_map(self) -> Result<CapabilityMap>;
}

/// The CPU's: `keys` gives the keys of samples `start..end`, which this thread adds to the map
/// in index order while the pool evaluates the next chunk.
struct OnCpu<'a, K> {
    plan: &'a Plan,
    map: CapabilityMap,
    keys: K,
    chunk: u64,
}

impl<K: Fn(&Plan, u64, u64) -> Vec<Key> + Sync> Mapper for OnCpu<'_, K> {
    fn advance(&mut self, from: u64, to: u64, progress: &mut dyn FnMut(u64) -> Result<()>) -> Result<()> {
        let (plan, keys, map, chunk) = (self.plan, &self.keys, &mut self.map, self.chunk);
        let mut pending = Some(keys(plan, from, (from + chunk).min(to)));
        let mut done = from;
        while done < to {
            let end = (done + chunk).min(to);
            let batch = pending.take().unwrap_or_default();
            let next = (end < to).then(|| (end, (end + chunk).min(to)));
            ((), pending) = rayon::join(
                || batch.iter().for_each(|&k| map.add(k)),
                || next.map(|(a, b)| keys(plan, a, b)),
            );
            done = end;
            progress(done)?;
        }
        Ok(())
    }

    fn map(&mut self) -> Result<&CapabilityMap> {
        Ok(&self.map)
    }

    fn into_map(self) -> Result<CapabilityMap> {
        Ok(self.map)
    }
}

#[cfg(feature = "gpu")]
impl Mapper for (crate::gpu::capability::GpuMap<'_>, Option<CapabilityMap>) {
    fn advance(&mut self, from: u64, to: u64, progress: &mut dyn FnMut(u64) -> Result<()>) -> Result<()> {
        self.1 = None;
        self.0.advance(from, to, progress)
    }

    fn map(&mut self) -> Result<&CapabilityMap> {
        if self.1.is_none() {
            self.1 = Some(self.0.read()?);
        }
        Ok(self.1.as_ref().expect("just read"))
    }

    fn into_map(mut self) -> Result<CapabilityMap> {
        self.map()?;
        Ok(self.1.take().expect("just read"))
    }
}

/// Several adapters' maps of one study (`--adapters all`): each range of samples in equal parts,
/// one per adapter, at once; the map read is their OR ([`CapabilityMap::merge`]), which does not
/// depend on which adapter took which samples.
#[cfg(feature = "gpu")]
struct Split<'a> {
    maps: Vec<crate::gpu::capability::GpuMap<'a>>,
    merged: Option<CapabilityMap>,
}

#[cfg(feature = "gpu")]
impl Mapper for Split<'_> {
    fn advance(&mut self, from: u64, to: u64, progress: &mut dyn FnMut(u64) -> Result<()>) -> Result<()> {
        self.merged = None;
        let parts = self.maps.len() as u64;
        let jobs: Vec<_> = self
            .maps
            .iter_mut()
            .enumerate()
            .map(|(a, map)| {
                // The (a + 1)-th of `parts` shards of the range.
                let (lo, hi) = Shard { index: a as u32 + 1, count: parts as u32 }.range(to - from);
                let (lo, hi) = (from + lo, from + hi);
                move |tally: &crate::studies::Tally| {
                    let mut last = lo;
                    map.advance(lo, hi, &mut |at| {
                        let samples = at - last;
                        last = at;
                        tally.add(samples)
                    })
                }
            })
            .collect();
        crate::studies::on_threads(jobs, from, progress).map(drop)
    }

    fn map(&mut self) -> Result<&CapabilityMap> {
        if self.merged.is_none() {
            let mut merged = self.maps[0].read()?;
            for map in &self.maps[1..] {
                merged.merge(&map.read()?)?;
            }
            self.merged = Some(merged);
        }
        Ok(self.merged.as_ref().expect("just read"))
    }

    fn into_map(mut self) -> Result<CapabilityMap> {
        self.map()?;
        Ok(self.merged.take().expect("just read"))
    }
}

/// The CPU studies: [`OnCpu`] over `keys`, in chunks of `chunk` samples.
#[allow(clippy::too_many_arguments)]
fn sweep_samples(
    chain: &Chain,
    options: &Options,
    grid: Grid,
    chunk: u64,
    backend: &str,
    adapter: String,
    keys: impl Fn(&Plan, u64, u64) -> Vec<Key> + Sync,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Capability> {
    options.check()?;
    let start = Instant::now();
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let map = CapabilityMap::new(grid, options.orientations.clone());
    converge(options, OnCpu { plan: &plan, map, keys, chunk }, backend, adapter, start, progress)
}

/// The study's rounds: D read at N/4, N/2 and N, then the samples doubled until its mean change
/// is below the tolerance or the next doubling would pass `max_samples`.
fn converge(
    options: &Options,
    mut mapper: impl Mapper,
    backend: &str,
    adapter: String,
    start: Instant,
    mut progress: impl FnMut(u64) -> Result<()>,
) -> Result<Capability> {
    let mut checkpoints: Vec<Checkpoint> = Vec::new();
    let mut before: Vec<u32> = Vec::new();
    // A shard takes its range of the first pass alone; a study starts at 0 and may double.
    let (first, n) = options.shard.map_or((0, options.samples), |s| s.range(options.samples));
    let len = n - first;
    let (mut done, mut stop) = (first, first + len / 4);
    let converged = loop {
        mapper.advance(done, stop, &mut progress)?;
        done = stop;
        let c = checkpoint(mapper.map()?, done - first, &mut before);
        let change = c.mean_change;
        checkpoints.push(c);
        if done >= n && change < options.tolerance {
            break true;
        }
        let next = if done < first + len / 2 {
            first + len / 2
        } else if done < n {
            n
        } else {
            done.saturating_mul(2)
        };
        if next > options.max_samples || (options.shard.is_some() && done >= n) {
            break false;
        }
        stop = next;
    };
    Ok(Capability {
        map: mapper.into_map()?,
        checkpoints,
        converged,
        backend: backend.into(),
        adapter,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The map on the GPU: the fused kernel (f32 forward kinematics, the key, the bits OR-ed on the
/// device into a table sparse over the reached voxels), read back at each checkpoint.
#[cfg(feature = "gpu")]
pub fn run_gpu(
    ctx: &crate::gpu::GpuContext,
    chain: &Chain,
    options: &Options,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Capability> {
    options.check()?;
    let start = Instant::now();
    let grid = Grid::around(chain, options.voxel)?.checked(CapabilityMap::BYTES_PER_VOXEL)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let gpu_chain = crate::gpu::GpuChain::new(ctx, chain, crate::gpu::Precision::F32)?;
    let map = crate::gpu::capability::GpuMap::new(
        ctx,
        &gpu_chain,
        &grid,
        &plan,
        &options.orientations,
        options.sweep(chain)?,
    )?;
    converge(options, (map, None), "gpu", ctx.adapter().name.clone(), start, progress)
}

/// The map on several GPUs at once (`--adapters all`): every range of samples the study takes
/// (its checkpoints, its doublings) in equal parts, one per adapter, their maps OR-ed at each
/// checkpoint. OR does not depend on the order, so where the adapters place every sample alike
/// this is the one-adapter map, bit for bit. The parts are equal, so the slowest adapter sets
/// the pace.
#[cfg(feature = "gpu")]
pub fn run_gpus(
    contexts: &[crate::gpu::GpuContext],
    chain: &Chain,
    options: &Options,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Capability> {
    options.check()?;
    if contexts.is_empty() {
        return Err(Error::NoAdapter { detail: " to split the map over".into() });
    }
    let start = Instant::now();
    let grid = Grid::around(chain, options.voxel)?.checked(CapabilityMap::BYTES_PER_VOXEL)?;
    let plan = Plan::new(chain, options.sampler, options.seed)?;
    let sweep = options.sweep(chain)?;
    let chains = contexts
        .iter()
        .map(|ctx| crate::gpu::GpuChain::new(ctx, chain, crate::gpu::Precision::F32))
        .collect::<Result<Vec<_>>>()?;
    let maps = contexts
        .iter()
        .zip(&chains)
        .map(|(ctx, c)| {
            crate::gpu::capability::GpuMap::new(ctx, c, &grid, &plan, &options.orientations, sweep)
        })
        .collect::<Result<Vec<_>>>()?;
    let names: Vec<String> =
        contexts.iter().map(|c| format!("{} ({})", c.adapter().name, c.adapter().backend)).collect();
    converge(options, Split { maps, merged: None }, "gpu", names.join(" + "), start, progress)
}

/// D over the voxels reached after `samples`, and its change since the cells counted in `before`
/// (per voxel of the grid, updated).
fn checkpoint(map: &CapabilityMap, samples: u64, before: &mut Vec<u32>) -> Checkpoint {
    let cells = f64::from(map.orientations.cells());
    let first = before.is_empty();
    before.resize(map.grid.len(), 0);
    let (mut sum, mut sum_change, mut max_change) = (0.0, 0.0, 0.0f64);
    let voxels = map.voxels();
    for &v in &voxels {
        let now = map.cells_reached(v);
        let change = f64::from(now - before[v as usize]) / cells;
        sum += f64::from(now) / cells;
        sum_change += change;
        max_change = max_change.max(change);
        before[v as usize] = now;
    }
    let count = voxels.len().max(1) as f64;
    Checkpoint {
        samples,
        voxels: voxels.len() as u64,
        mean_index: sum / count,
        mean_change: if first { f64::NAN } else { sum_change / count },
        max_change: if first { f64::NAN } else { max_change },
    }
}

/// The query of a map: for each pose, whether its orientation cell was reached (0 or 1) and D
/// of its voxel (0 off the map), by the map's own definition of a cell.
pub fn query(map: &CapabilityMap, poses: &[crate::lie::Pose]) -> Vec<[f64; 2]> {
    let cells = f64::from(map.orientations.cells());
    poses
        .par_iter()
        .map(|pose| match map.lookup(pose) {
            None => [0.0, 0.0],
            Some((reached, reached_cells)) => {
                [f64::from(u8::from(reached)), f64::from(reached_cells) / cells]
            }
        })
        .collect()
}

/// What `summary.json` holds.
#[derive(Serialize)]
pub struct Summary {
    #[serde(flatten)]
    pub study: Study,
    pub grid: Grid,
    pub orientations: OrientationCells,
    #[serde(flatten)]
    pub measures: MapMeasures,
    /// D at N/4, N/2, N and each doubling after.
    pub convergence: Vec<Checkpoint>,
    pub converged: bool,
    /// The shard's range of the samples `[first, end)`, where the study was one shard of many.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardRange>,
    pub tolerance: f64,
    pub max_samples: u64,
    pub samples_outside_grid: u64,
    #[serde(flatten)]
    pub run: Run,
}

/// What a map says as a whole: the reached voxels and their volume, D's mean and largest, the
/// mean direction coverage (each over the reached voxels).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MapMeasures {
    pub reached_voxels: u64,
    pub reachable_volume_m3: f64,
    pub mean_index: f64,
    pub max_index: f64,
    pub mean_direction_coverage: f64,
}

impl MapMeasures {
    pub fn of(m: &CapabilityMap) -> Self {
        let voxels = m.voxels();
        let count = voxels.len().max(1) as f64;
        Self {
            reached_voxels: voxels.len() as u64,
            reachable_volume_m3: voxels.len() as f64 * m.grid.voxel.powi(3),
            mean_index: voxels.iter().map(|&v| m.index(v)).sum::<f64>() / count,
            max_index: voxels.iter().map(|&v| m.index(v)).fold(0.0, f64::max),
            mean_direction_coverage: voxels.iter().map(|&v| m.direction_coverage(v)).sum::<f64>() / count,
        }
    }
}

/// How the orientation cells are defined, for a reader of the files.
#[derive(Serialize)]
pub struct OrientationCells {
    pub directions: u32,
    pub rolls: u32,
    pub cells: u32,
    pub healpix_nside: u32,
    pub words_per_voxel: usize,
    pub definition: &'static str,
}

impl OrientationCells {
    pub fn of(o: &Orientations) -> Self {
        Self {
            directions: o.directions(),
            rolls: o.rolls(),
            cells: o.cells(),
            healpix_nside: o.nside(),
            words_per_voxel: o.words(),
            definition: CELL_DEFINITION,
        }
    }
}

/// The definition every summary carries.
pub const CELL_DEFINITION: &str = "cell = pixel * rolls + roll: pixel is the HEALPix ring-scheme pixel \
     (nside) of the tool's z axis in the base frame; roll is the angle of the tool's x, projected on the \
     plane normal to the pixel's centre direction c, from e_theta towards e_phi at c, binned in rolls \
     equal bins from -pi; bit (cell % 32) of word (cell / 32) of a voxel's bitset";

impl Capability {
    pub fn summary(&self, chain: &Chain, options: &Options) -> Summary {
        let m = &self.map;
        let samples = self.samples();
        Summary {
            study: Study::new(chain, samples, options.sampler, options.seed, m.grid.voxel),
            grid: m.grid,
            orientations: OrientationCells::of(&m.orientations),
            measures: MapMeasures::of(m),
            convergence: self.checkpoints.clone(),
            converged: self.converged,
            shard: options.shard.map(|s| ShardRange::of(s, options.samples)),
            tolerance: options.tolerance,
            max_samples: options.max_samples,
            samples_outside_grid: m.outside,
            run: Run::new(&self.backend, &self.adapter, samples, self.wall_s),
        }
    }
}

/// What a merge takes of a capability map's shard beside its [`Part`]'s: its map, and what its
/// summary says was asked of the study (which a shard, run without doubling, never used): the
/// tolerance and the budget.
#[derive(Clone, Debug)]
pub struct ShardMap {
    pub map: CapabilityMap,
    pub tolerance: f64,
    pub max_samples: u64,
}

/// What `summary.json` holds for merged shards: the study's, with the map's measures read again
/// from the merged map, no convergence (no shard doubled its samples), no shard and no time of
/// its own (`backend` "merged"), and the shards it was merged from.
#[derive(Serialize)]
pub struct MergedSummary {
    #[serde(flatten)]
    pub study: Study,
    pub grid: Grid,
    pub orientations: OrientationCells,
    #[serde(flatten)]
    pub measures: MapMeasures,
    /// The first shard's: what was asked of the study.
    pub tolerance: f64,
    pub max_samples: u64,
    pub samples_outside_grid: u64,
    pub backend: String,
    pub adapter: String,
    /// In the order of the shards' indices.
    pub merged_from: Vec<MergedFrom>,
}

/// The shards of one map (`--shard K/N`), merged as `screwbatch merge` merges them: checked
/// first ([`crate::studies::shards::check`]: one study, the same orientation cells, every shard
/// once), then their counts add and their bitsets are OR-ed ([`CapabilityMap::merge`]), so that
/// the shards merge into the single run's map exactly; the measures are read again from it.
pub fn merge(parts: Vec<Part<ShardMap>>) -> Result<(CapabilityMap, MergedSummary)> {
    let parts = crate::studies::shards::check(parts, |s| {
        let o = &s.map.orientations;
        vec![("orientations", format!("{}x{}", o.directions(), o.rolls()))]
    })?;
    let merged_from: Vec<MergedFrom> = parts.iter().map(Part::merged_from).collect();
    let mut parts = parts.into_iter();
    let first = parts.next().expect("shards::check refuses none");
    let (study, samples) = (first.study, first.range.of_samples);
    let (tolerance, max_samples) = (first.data.tolerance, first.data.max_samples);
    let mut map = first.data.map;
    for p in parts {
        map.merge(&p.data.map).map_err(|e| Error::Shape { input: p.name, message: e.to_string() })?;
    }
    let summary = MergedSummary {
        study: study.study(samples),
        grid: map.grid,
        orientations: OrientationCells::of(&map.orientations),
        measures: MapMeasures::of(&map),
        tolerance,
        max_samples,
        samples_outside_grid: map.outside,
        backend: "merged".into(),
        adapter: format!("{} shards", merged_from.len()),
        merged_from,
    };
    Ok((map, summary))
}
