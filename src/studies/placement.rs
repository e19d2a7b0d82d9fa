//! Base placement as a study: the candidate bases (a grid in the plane, or poses given), each
//! scored by the tasks its capability map reaches ([`placement::tally`]), on the backend the
//! studies' one policy picks ([`super::runner`]), then ranked, best first.
//!
//! [`placement::tally`]: crate::kinematics::capability::placement::tally

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::kinematics::capability::CapabilityMap;
use crate::kinematics::capability::placement::{self, CandidateGrid, MAX_CANDIDATES, Tally};
use crate::lie::Pose;

/// Where the candidate bases come from.
#[derive(Clone, Debug)]
pub enum Candidates {
    /// A grid in the world's xy plane, at every yaw of the grid.
    Grid(CandidateGrid),
    /// Bases given as poses in the world.
    Poses(Vec<Pose>),
}

impl Candidates {
    pub fn len(&self) -> usize {
        match self {
            Candidates::Grid(g) => g.len(),
            Candidates::Poses(p) => p.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn base(&self, k: usize) -> Pose {
        match self {
            Candidates::Grid(g) => g.base(k),
            Candidates::Poses(p) => p[k],
        }
    }

    /// The candidate scored `j`-th: a grid's yaw by yaw, each position row by row, so that
    /// consecutive candidates send each task to neighbouring voxels of the map (whose tables
    /// are read at random otherwise, out of the caches); poses in their order.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::placement::CandidateGrid;
    /// use screwbatch::studies::placement::Candidates;
    /// let c = Candidates::Grid(CandidateGrid::new([0.0, 1.0, 0.0, 0.0], 0.5, 2, 0.0)?); // 3 positions, 2 yaws
    /// assert_eq!((0..6).map(|j| c.scored(j)).collect::<Vec<_>>(), [0, 2, 4, 1, 3, 5]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn scored(&self, j: usize) -> usize {
        match self {
            Candidates::Grid(g) => {
                let yaws = g.yaws as usize;
                let positions = g.len() / yaws;
                (j % positions) * yaws + j / positions
            }
            Candidates::Poses(_) => j,
        }
    }
}

/// The bytes a placement holds per candidate: its tally, its row of scores, and its pose as
/// written (a 4x4 of f64).
pub const BYTES_PER_CANDIDATE: usize = size_of::<Tally>() + 7 * 8 + 16 * 8;

/// The most lookups (candidates × tasks) one placement makes: a thousand times the issue's
/// hundred million, hours on a CPU.
pub const MAX_LOOKUPS: u128 = 100_000_000_000;

/// The candidates scored, in their order, and where.
#[derive(Debug)]
pub struct Placement {
    pub tallies: Vec<Tally>,
    pub tasks: usize,
    /// The map's orientation cells per voxel.
    pub cells: u32,
    /// "gpu", "cpu" (the fast path) or "cpu-ref".
    pub backend: String,
    pub adapter: String,
    pub wall_s: f64,
    /// Per candidate, the mean over the tasks of a workspace study's manipulability at their
    /// voxels ([`Placement::add_manipulability`]), where one was given.
    pub manipulability: Option<Vec<f64>>,
}

/// A workspace study's manipulability on its grid: per grid voxel, the largest manipulability of
/// the samples in it (0 where none landed).
#[derive(Clone, Debug)]
pub struct ManipulabilityMap {
    pub grid: crate::kinematics::reach::Grid,
    pub values: Vec<f64>,
}

impl ManipulabilityMap {
    /// The map of a workspace study's voxel table (`Workspace::VOXEL_COLUMNS`, one row per
    /// occupied voxel) on its grid; `name` names the table in an error.
    pub fn from_table(grid: crate::kinematics::reach::Grid, table: &[f64], name: &str) -> Result<Self> {
        let columns = super::workspace::Workspace::VOXEL_COLUMNS;
        let bad = |message: String| Error::Shape { input: name.into(), message };
        if !table.len().is_multiple_of(columns.len()) {
            return Err(bad(format!("{} values, not rows of {}", table.len(), columns.len())));
        }
        let at = columns.iter().position(|c| *c == "max_manipulability").expect("a column of the table");
        let mut values = vec![0.0; grid.len()];
        for (k, row) in table.chunks_exact(columns.len()).enumerate() {
            let Some(v) = grid.index_of(&[row[0], row[1], row[2]]) else {
                return Err(bad(format!(
                    "row {k}: voxel ({}, {}, {}) is off the study's grid",
                    row[0], row[1], row[2]
                )));
            };
            values[v] = if row[at].is_finite() { row[at] } else { 0.0 };
        }
        Ok(Self { grid, values })
    }

    /// The manipulability at the tool's position `p` in the base frame (0 off the grid).
    pub fn at(&self, p: &nalgebra::Vector3<f64>) -> f64 {
        self.grid.cell(&[p.x, p.y, p.z]).map_or(0.0, |v| self.values[v])
    }
}

impl Placement {
    /// Adds the mean manipulability column: per candidate, the mean over `tasks` of `map` at
    /// each task's position seen from the candidate, in f64 on every core (whatever backend
    /// scored the cells: a position's lookup is a small part of a cell's).
    pub fn add_manipulability(&mut self, map: &ManipulabilityMap, candidates: &Candidates, tasks: &[Pose]) {
        let m = tasks.len() as f64;
        let mean = (0..candidates.len())
            .into_par_iter()
            .map(|k| {
                let inverse = candidates.base(k).inverse();
                tasks.iter().map(|t| map.at(&inverse.transform_point(&t.p))).sum::<f64>() / m
            })
            .collect();
        self.manipulability = Some(mean);
    }

    /// The columns of [`Self::table`]: [`placement::COLUMNS`], then `mean_manipulability` where
    /// a workspace study was given.
    pub fn columns(&self) -> Vec<&'static str> {
        let mut c = placement::COLUMNS.to_vec();
        if self.manipulability.is_some() {
            c.push("mean_manipulability");
        }
        c
    }

    /// Candidate `k`'s scores after its base: the fraction of the tasks reached, the mean and
    /// the least D ([`Tally::scores`]).
    pub fn scores(&self, k: usize) -> [f64; 3] {
        self.tallies[k].scores(self.tasks, self.cells)
    }

    /// The table of [`Self::columns`], one row per candidate.
    pub fn table(&self, candidates: &Candidates) -> Vec<f64> {
        (0..self.tallies.len())
            .flat_map(|k| {
                let b = candidates.base(k);
                let [r, mean, least] = self.scores(k);
                let extra = self.manipulability.as_ref().map(|m| m[k]);
                [b.p.x, b.p.y, placement::yaw_of(&b), r, mean, least].into_iter().chain(extra)
            })
            .collect()
    }

    /// The `count` best candidates, best first ([`Tally::rank`]; the earlier of equals first).
    pub fn best(&self, count: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.tallies.len()).collect();
        order.sort_by(|&a, &b| self.tallies[b].rank().cmp(&self.tallies[a].rank()).then(a.cmp(&b)));
        order.truncate(count);
        order
    }
}

/// One candidate in the summary.
#[derive(Clone, Debug, Serialize)]
pub struct Ranked {
    pub candidate: usize,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw: f64,
    pub reachable: f64,
    pub mean_index: f64,
    pub min_index: f64,
    pub tasks_reached: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_manipulability: Option<f64>,
}

impl Placement {
    /// The `count` best candidates as the summary lists them.
    pub fn ranked(&self, candidates: &Candidates, count: usize) -> Vec<Ranked> {
        self.best(count)
            .into_iter()
            .map(|k| {
                let b = candidates.base(k);
                let [reachable, mean_index, min_index] = self.scores(k);
                Ranked {
                    candidate: k,
                    x: b.p.x,
                    y: b.p.y,
                    z: b.p.z,
                    yaw: placement::yaw_of(&b),
                    reachable,
                    mean_index,
                    min_index,
                    tasks_reached: self.tallies[k].reached,
                    mean_manipulability: self.manipulability.as_ref().map(|m| m[k]),
                }
            })
            .collect()
    }
}

/// Candidates per block between calls of `progress`: about ten million lookups.
fn block(tasks: usize) -> usize {
    (10_000_000 / tasks.max(1)).max(1)
}

/// Whether the placement's blocks are paced by the time they take: on the GPU.
fn gpu_paced(runner: &super::Runner) -> bool {
    #[cfg(feature = "gpu")]
    if matches!(runner, super::Runner::Gpu(_)) {
        return true;
    }
    let _ = runner;
    false
}

/// Refuses an empty or oversized placement, naming what is wrong.
fn check(candidates: &Candidates, tasks: &[Pose]) -> Result<()> {
    if candidates.is_empty() {
        return Err(Error::parameter("candidates", 0, "no candidate bases to score"));
    }
    if candidates.len() > MAX_CANDIDATES {
        return Err(Error::parameter(
            "candidates",
            candidates.len(),
            format!("at most {MAX_CANDIDATES} candidates in one placement"),
        ));
    }
    if tasks.is_empty() {
        return Err(Error::parameter("tasks", 0, "no task poses to reach"));
    }
    crate::memory::fits(candidates.len() as u128 * BYTES_PER_CANDIDATE as u128).map_err(|why| {
        Error::parameter("candidates", candidates.len(), format!("the candidates' scores need {why}"))
    })?;
    if candidates.len() as u128 * tasks.len() as u128 > MAX_LOOKUPS {
        return Err(Error::parameter(
            "tasks",
            tasks.len(),
            format!(
                "{} candidates × {} tasks is past the {MAX_LOOKUPS} lookups of one placement: split the candidates",
                candidates.len(),
                tasks.len()
            ),
        ));
    }
    Ok(())
}

/// Scores every candidate on the backend `name` names, by the studies' one policy
/// ([`super::runner`]): the f64 reference, the fast path's f32 twin of the kernel, or the GPU's
/// kernel. `progress` hears the candidates done, between blocks of about ten million lookups;
/// an error from it stops the placement. The tasks are rigid poses in the world (the caller
/// checks them, naming its input).
///
/// ```
/// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
/// use screwbatch::kinematics::capability::placement::{CandidateGrid, base};
/// use screwbatch::kinematics::reach::Grid;
/// use screwbatch::studies::placement::{Candidates, run};
/// let grid = Grid { origin: [-1.0; 3], voxel: 0.5, dims: [4, 4, 4] };
/// let o = Orientations::new(12, 1)?;
/// let mut map = CapabilityMap::new(grid, o.clone());
/// let tool = screwbatch::Pose::from_translation([0.3, 0.2, 0.1].into()); // in the base frame
/// map.add(CapabilityMap::key(&grid, &o, &tool, (0.0, 0.0)));
/// let tasks = [base(1.0, 0.0, 0.0, 0.0) * tool]; // reached from a base at x = 1
/// let candidates = Candidates::Grid(CandidateGrid::new([0.0, 2.0, 0.0, 0.0], 1.0, 1, 0.0)?);
/// let cpu = Some(screwbatch::batch::BackendName::Reference);
/// let (p, _) = run(&map, &candidates, &tasks, cpu, None, || unreachable!(), |_| Ok(()))?;
/// assert_eq!(p.best(1), vec![1]); // the base at x = 1
/// assert_eq!(p.scores(1)[0], 1.0);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn run<C>(
    map: &CapabilityMap,
    candidates: &Candidates,
    tasks: &[Pose],
    name: Option<crate::batch::BackendName>,
    precision: Option<crate::layout::Precision>,
    context: C,
    mut progress: impl FnMut(u64) -> Result<()>,
) -> Result<(Placement, Option<String>)>
where
    C: FnOnce() -> Result<crate::batch::GpuHandle>,
{
    use super::Runner;
    check(candidates, tasks)?;
    let start = Instant::now();
    let (runner, note) = super::runner("placement", name, precision, context)?;
    let n = candidates.len();
    let mut step = block(tasks.len());
    let mut tallies = vec![Tally::default(); n];
    let (backend, adapter) = match runner {
        Runner::Reference => {
            ("cpu-ref", format!("cpu (f64 reference, {} threads)", rayon::current_num_threads()))
        }
        Runner::Fast => ("cpu", crate::fast::describe()),
        #[cfg(feature = "gpu")]
        Runner::Gpu(ref ctx) => ("gpu", ctx.adapter().name.clone()),
    };
    #[cfg(feature = "gpu")]
    let gpu = match &runner {
        Runner::Gpu(ctx) => Some(crate::gpu::placement::GpuPlacement::new(ctx, map, tasks)?),
        _ => None,
    };
    let fast = crate::fast::placement::Lookup::new(map);
    let flat_tasks: Vec<f32> = tasks.iter().flat_map(crate::fast::placement::flat).collect();
    let mut done = 0;
    while done < n {
        let end = (done + step).min(n);
        let began = Instant::now();
        let order: Vec<usize> = (done..end).map(|j| candidates.scored(j)).collect();
        let bases: Vec<Pose> = order.iter().map(|&k| candidates.base(k)).collect();
        let got: Vec<Tally> = match runner {
            Runner::Reference => bases.par_iter().map(|b| placement::tally(map, b, tasks)).collect(),
            Runner::Fast => {
                bases.par_iter().map(|b| fast.tally(&crate::fast::placement::flat(b), &flat_tasks)).collect()
            }
            #[cfg(feature = "gpu")]
            Runner::Gpu(_) => gpu.as_ref().expect("opened above").tallies(&bases)?,
        };
        for (&k, t) in order.iter().zip(got) {
            tallies[k] = t;
        }
        // A GPU's blocks grow to about a tenth of a second each (a real one does the CPU's
        // block in a millisecond), up to a million candidates; the CPU's stay as they are.
        if gpu_paced(&runner) {
            let scale = (0.1 / began.elapsed().as_secs_f64().max(1e-6)).min(8.0);
            step = ((step as f64 * scale) as usize).clamp(1, 1 << 20);
        }
        done = end;
        progress(done as u64)?;
    }
    let placement = Placement {
        tallies,
        tasks: tasks.len(),
        cells: map.orientations.cells(),
        backend: backend.into(),
        adapter,
        wall_s: start.elapsed().as_secs_f64(),
        manipulability: None,
    };
    Ok((placement, note))
}

/// The candidate grid as the summary says it.
#[derive(Clone, Debug, Serialize)]
pub struct GridSummary {
    pub area: [f64; 4],
    pub step: f64,
    pub yaws: u32,
    pub z: f64,
    /// Positions along x and y.
    pub dims: [usize; 2],
}

/// What a placement's `summary.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// "placement": what the folder is.
    pub kind: &'static str,
    pub robot: String,
    pub tip: String,
    pub tasks: usize,
    pub candidates: usize,
    /// The grid the candidates came from; absent for candidates given as poses.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub candidate_grid: Option<GridSummary>,
    pub columns: Vec<&'static str>,
    /// The best candidates, best first.
    pub best: Vec<Ranked>,
    pub backend: String,
    pub adapter: String,
    pub wall_s: f64,
    pub lookups_per_s: f64,
    /// IK's verdict on the best candidates, where they were verified.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verified: Option<VerificationSummary>,
}

impl Placement {
    /// The summary of a placement of `candidates` by the map of `robot`'s `tip`, listing the
    /// `best` best.
    pub fn summary(&self, candidates: &Candidates, robot: &str, tip: &str, best: usize) -> Summary {
        let candidate_grid = match candidates {
            Candidates::Grid(g) => {
                let (nx, ny) = g.dims();
                Some(GridSummary { area: g.area, step: g.step, yaws: g.yaws, z: g.z, dims: [nx, ny] })
            }
            Candidates::Poses(_) => None,
        };
        Summary {
            kind: "placement",
            robot: robot.into(),
            tip: tip.into(),
            tasks: self.tasks,
            candidates: self.tallies.len(),
            candidate_grid,
            columns: self.columns(),
            best: self.ranked(candidates, best),
            backend: self.backend.clone(),
            adapter: self.adapter.clone(),
            wall_s: self.wall_s,
            lookups_per_s: (self.tallies.len() * self.tasks) as f64 / self.wall_s.max(1e-9),
            verified: None,
        }
    }

    /// The best reachable fraction over the yaws at each position of a candidate grid, `nx × ny`
    /// with x fastest (the heat map's cells); `None` for candidates given as poses.
    pub fn best_over_yaw(&self, candidates: &Candidates) -> Option<Vec<f64>> {
        let Candidates::Grid(g) = candidates else { return None };
        let (nx, ny) = g.dims();
        let yaws = g.yaws as usize;
        Some(
            (0..nx * ny)
                .map(|k| (0..yaws).map(|y| self.scores(k * yaws + y)[0]).fold(0.0, f64::max))
                .collect(),
        )
    }
}

/// How close IK must come to a task for it to count as solved: metres and radians. A
/// millimetre and a hundredth of a radian by default: a cell of the map is centimetres and
/// tenths of a radian wide.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TaskTolerance {
    pub position_m: f64,
    pub orientation_rad: f64,
}

impl TaskTolerance {
    /// ```
    /// use screwbatch::studies::placement::TaskTolerance;
    /// assert!(TaskTolerance::new(1e-3, 0.01).is_ok());
    /// assert!(TaskTolerance::new(0.0, 0.01).unwrap_err().to_string().contains("tolerance = 0"));
    /// ```
    pub fn new(position_m: f64, orientation_rad: f64) -> Result<Self> {
        for (what, t) in [("position", position_m), ("orientation", orientation_rad)] {
            if !(t > 0.0 && t.is_finite()) {
                return Err(Error::parameter(
                    "tolerance",
                    crate::error::short(t),
                    format!("the {what} tolerance is a finite number above 0"),
                ));
            }
        }
        Ok(Self { position_m, orientation_rad })
    }
}

impl Default for TaskTolerance {
    fn default() -> Self {
        Self { position_m: 1e-3, orientation_rad: 1e-2 }
    }
}

/// IK's verdict on some candidates: per candidate and task, whether the map's cell was reached
/// and whether IK (the f64 reference, many seeds) came within the tolerance, and IK's best
/// joint solution.
#[derive(Clone, Debug)]
pub struct Verification {
    pub candidates: Vec<usize>,
    pub tasks: usize,
    pub dof: usize,
    /// `(K, M)`: the map's verdict, by the f64 lookup.
    pub map: Vec<bool>,
    /// `(K, M)`: IK's.
    pub solved: Vec<bool>,
    /// `(K, M, dof)`: IK's best solution of each task from each candidate, solved or not.
    pub q: Vec<f64>,
    /// `(K, M)`: its position and orientation errors.
    pub position_error: Vec<f64>,
    pub orientation_error: Vec<f64>,
    pub tolerance: TaskTolerance,
    pub seeds: usize,
}

/// One verified candidate in the summary.
#[derive(Clone, Debug, Serialize)]
pub struct VerifiedCandidate {
    pub candidate: usize,
    /// The fraction of the tasks the map says are reached, and the fraction IK solved.
    pub map_reachable: f64,
    pub ik_reachable: f64,
}

/// The verification as the summary says it: each candidate's two scores, and how the map and
/// IK agree over every (candidate, task).
#[derive(Clone, Debug, Serialize)]
pub struct VerificationSummary {
    pub ik: String,
    pub tolerance: TaskTolerance,
    pub candidates: Vec<VerifiedCandidate>,
    /// Tasks both call reached, the map alone, IK alone, neither.
    pub both: usize,
    pub map_only: usize,
    pub ik_only: usize,
    pub neither: usize,
    /// The largest |map − IK| of a candidate's reachable fraction.
    pub largest_difference: f64,
}

impl Verification {
    /// `(K, M)`: 1 where IK came within the tolerance of the task, else 0 (`ik_solved.npy`).
    pub fn solved_flags(&self) -> Vec<f64> {
        self.solved.iter().map(|&s| f64::from(u8::from(s))).collect()
    }

    pub fn summary(&self) -> VerificationSummary {
        let m = self.tasks;
        let mut counts = [0usize; 4];
        for (&a, &b) in self.map.iter().zip(&self.solved) {
            counts[usize::from(!a) * 2 + usize::from(!b)] += 1;
        }
        let fraction = |v: &[bool]| v.iter().filter(|&&x| x).count() as f64 / m as f64;
        let candidates: Vec<VerifiedCandidate> = self
            .candidates
            .iter()
            .enumerate()
            .map(|(k, &c)| VerifiedCandidate {
                candidate: c,
                map_reachable: fraction(&self.map[k * m..(k + 1) * m]),
                ik_reachable: fraction(&self.solved[k * m..(k + 1) * m]),
            })
            .collect();
        let largest_difference =
            candidates.iter().map(|c| (c.map_reachable - c.ik_reachable).abs()).fold(0.0, f64::max);
        VerificationSummary {
            ik: format!("f64 reference, {} seeds per task", self.seeds),
            tolerance: self.tolerance,
            candidates,
            both: counts[0],
            map_only: counts[1],
            ik_only: counts[2],
            neither: counts[3],
            largest_difference,
        }
    }
}

/// The robot a map was made of, where it is built in: its summary's `robot`, cut at its `tip`;
/// else an error that asks for the robot (a URDF's map names the file's robot, not the file).
pub fn map_robot(robot: &str, tip: &str) -> Result<crate::Chain> {
    if !crate::model::builtin::NAMES.contains(&robot) {
        return Err(Error::Usage(format!(
            "the map's robot '{robot}' is not built in: give the robot to verify with (its URDF file, and the tip {tip})"
        )));
    }
    crate::model::load(robot, Some(tip))
}

/// Checks that a workspace study (its summary's `robot` and `tip`, named by `study`) is of the
/// map's robot and tip: another's manipulability would score the candidates silently wrong.
pub fn check_study(study: (&str, &str), map: (&str, &str), name: &str) -> Result<()> {
    if study != map {
        return Err(Error::parameter(
            "workspace",
            name,
            format!(
                "a study of {} to {}, and the map is of {} to {}: give a study of the map's robot",
                study.0, study.1, map.0, map.1
            ),
        ));
    }
    Ok(())
}

/// The robot to verify a map of `robot`'s `tip` with: `given`, else the built-in the map names
/// ([`map_robot`]); either way checked to be the map's ([`check_robot`]).
pub fn verifier(given: Option<crate::Chain>, robot: &str, tip: &str) -> Result<crate::Chain> {
    let chain = match given {
        Some(c) => c,
        None => map_robot(robot, tip)?,
    };
    check_robot(&chain, robot, tip)?;
    Ok(chain)
}

/// Checks that `chain` is the robot a map was made of (its summary's `robot` and `tip`).
pub fn check_robot(chain: &crate::Chain, robot: &str, tip: &str) -> Result<()> {
    if chain.name() != robot || chain.tip_link() != tip {
        return Err(Error::parameter(
            "robot",
            format!("{} to {}", chain.name(), chain.tip_link()),
            format!("the map is of {robot} to {tip}: verify with the robot and tip it was made of"),
        ));
    }
    Ok(())
}

/// Verifies `chosen` candidates by IK: every task, as seen from each, solved by the f64
/// reference from `request.seeds` seeds; solved where IK's best comes within `tolerance`. The
/// map's verdict on the same tasks is the f64 lookup's. `progress` hears the targets done.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::batch::IkRequest;
/// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
/// use screwbatch::kinematics::reach::Grid;
/// use screwbatch::studies::placement::{Candidates, TaskTolerance, verify};
/// let chain = Chain::builtin("ur5e")?;
/// let grid = Grid::around(&chain, 0.2)?;
/// let o = Orientations::new(12, 1)?;
/// let mut map = CapabilityMap::new(grid, o.clone());
/// let tip = screwbatch::kinematics::fk_space(&chain, &[0.3, -1.2, 1.4, -0.6, 1.1, 0.2]);
/// map.add(CapabilityMap::key(&grid, &o, &tip, (0.0, 0.0)));
/// let candidates = Candidates::Poses(vec![screwbatch::Pose::identity()]);
/// let request = IkRequest { seeds: 8, ..IkRequest::default() };
/// let v = verify(&chain, &map, &candidates, &[0], &[tip], &request, TaskTolerance::default(), |_| Ok(()))?;
/// assert_eq!((v.map, v.solved), (vec![true], vec![true]));
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn verify(
    chain: &crate::Chain,
    map: &CapabilityMap,
    candidates: &Candidates,
    chosen: &[usize],
    tasks: &[Pose],
    request: &crate::batch::IkRequest,
    tolerance: TaskTolerance,
    progress: impl FnMut(u64) -> Result<()>,
) -> Result<Verification> {
    TaskTolerance::new(tolerance.position_m, tolerance.orientation_rad)?;
    if let Some(&k) = chosen.iter().find(|&&k| k >= candidates.len()) {
        return Err(Error::parameter("verify", k, format!("there are {} candidates", candidates.len())));
    }
    let solves = chosen.len() as u128 * tasks.len() as u128;
    // Per solve: its target, its solution and its errors, in f64, and its verdicts.
    crate::memory::fits(solves * (16 + chain.dof() as u128 + 2) * 8 + 2 * solves).map_err(|why| {
        Error::parameter("verify", chosen.len(), format!("{solves} IK solves of the tasks need {why}"))
    })?;
    let robot = crate::batch::Robot::new(chain, &crate::batch::Backend::Reference)?;
    let targets: Vec<Pose> = chosen
        .iter()
        .flat_map(|&k| {
            let inverse = candidates.base(k).inverse();
            tasks.iter().map(move |t| inverse * *t)
        })
        .collect();
    let seen = targets.iter().map(|h| map.lookup(h).is_some_and(|(reached, _)| reached)).collect();
    let solutions = robot.ik_with_progress(&crate::batch::Poses::from_poses(&targets), request, progress)?;
    let solved = solutions
        .position_error
        .iter()
        .zip(&solutions.orientation_error)
        .map(|(&p, &o)| p <= tolerance.position_m && o <= tolerance.orientation_rad)
        .collect();
    Ok(Verification {
        candidates: chosen.to_vec(),
        tasks: tasks.len(),
        dof: chain.dof(),
        map: seen,
        solved,
        q: solutions.q.as_slice().to_vec(),
        position_error: solutions.position_error,
        orientation_error: solutions.orientation_error,
        tolerance,
        seeds: request.seeds,
    })
}
