//! Base placement: where to put the robot so that its capability map reaches a set of tasks.
//! A task is a tool pose `T` in the world; from a candidate base `B` (a pose in the world) it
//! lands in the map at `B⁻¹ T`, the tool's pose in the base frame, and it counts as reached
//! where that pose's orientation cell is ([`CapabilityMap::lookup`], as `reach` reads a pose).
//! Each candidate is scored by its tasks' [`Tally`]: how many are reached, and the
//! reachability index D of their voxels (the fraction of the voxel's cells reached).
//!
//! The tally is whole numbers (tasks and cells), so that backends that find the same cells give
//! the same scores to the bit; the f64 definition here is the reference that the fast path's and
//! the GPU's f32 twins follow.

use nalgebra::{Matrix3, Vector3};

use super::CapabilityMap;
use crate::error::{Error, Result};
use crate::lie::Pose;

/// The columns of a placement's score table, one row per candidate: the base's `x, y` and yaw
/// (about the world's z), the fraction of the tasks reached, and the mean and the least D over
/// the tasks (0 for a task off the map).
pub const COLUMNS: [&str; 6] = ["x", "y", "yaw", "reachable", "mean_index", "min_index"];

/// What a candidate base makes of the tasks: how many land in a reached orientation cell, the
/// sum over the tasks of their voxels' reached cells, and the fewest (0 off the map).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tally {
    pub reached: u32,
    pub cells: u64,
    pub fewest: u32,
}

impl Default for Tally {
    fn default() -> Self {
        Self { reached: 0, cells: 0, fewest: u32::MAX }
    }
}

impl Tally {
    /// One more task: whether its cell was reached, and its voxel's reached cells.
    pub fn add(&mut self, reached: bool, cells: u32) {
        self.reached += u32::from(reached);
        self.cells += u64::from(cells);
        self.fewest = self.fewest.min(cells);
    }

    /// The scores of [`COLUMNS`] after the base's: the fraction of `tasks` reached, and the mean
    /// and the least D, for a map of `cells` orientation cells per voxel.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::placement::Tally;
    /// let mut t = Tally::default();
    /// t.add(true, 96); // reached, in a voxel with half of its 192 cells
    /// t.add(false, 0); // off the map
    /// assert_eq!(t.scores(2, 192), [0.5, 0.25, 0.0]);
    /// ```
    pub fn scores(&self, tasks: usize, cells: u32) -> [f64; 3] {
        let (m, c) = (tasks as f64, f64::from(cells));
        let fewest = if tasks == 0 { 0 } else { self.fewest };
        [f64::from(self.reached) / m, self.cells as f64 / (m * c), f64::from(fewest) / c]
    }

    /// The order of candidates, best first: more tasks reached, then a larger mean D, then a
    /// larger least D.
    pub fn rank(&self) -> (u32, u64, u32) {
        (self.reached, self.cells, self.fewest)
    }
}

/// A base at `(x, y, z)` turned by `yaw` about the world's z.
///
/// ```
/// use screwbatch::kinematics::capability::placement::{base, yaw_of};
/// let b = base(1.0, 2.0, 0.5, 0.3);
/// assert_eq!(b.p.as_slice(), &[1.0, 2.0, 0.5]);
/// assert!((yaw_of(&b) - 0.3).abs() < 1e-15);
/// ```
pub fn base(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    let (s, c) = yaw.sin_cos();
    Pose::new(Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0), Vector3::new(x, y, z))
}

/// The yaw of a base: the angle of its x axis about the world's z, from the world's x.
pub fn yaw_of(base: &Pose) -> f64 {
    base.r[(1, 0)].atan2(base.r[(0, 0)])
}

/// Candidate bases on a grid in the world's xy plane: `x` from `area[0]` to `area[1]` and `y`
/// from `area[2]` to `area[3]` every `step` (both ends included where the step divides the
/// side), `yaws` turns about z from 0, all at height `z`. Candidate `k` is at column
/// `k / yaws % nx`, row `k / (yaws · nx)`, yaw `k % yaws`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CandidateGrid {
    pub area: [f64; 4],
    pub step: f64,
    pub yaws: u32,
    pub z: f64,
}

/// The most candidates a placement scores: a grid of 10⁸ bases is hours of lookups.
pub const MAX_CANDIDATES: usize = 100_000_000;

impl CandidateGrid {
    /// ```
    /// use screwbatch::kinematics::capability::placement::CandidateGrid;
    /// let g = CandidateGrid::new([0.0, 1.0, -0.5, 0.5], 0.25, 4, 0.0)?;
    /// assert_eq!((g.dims(), g.len()), ((5, 5), 100));
    /// let b = g.base(4 * 5 + 4 * 2 + 1); // row 1, column 2, the second yaw
    /// assert_eq!((b.p.x, b.p.y), (0.5, -0.25));
    /// assert!(CandidateGrid::new([1.0, 0.0, 0.0, 1.0], 0.1, 4, 0.0).is_err()); // x0 > x1
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn new(area: [f64; 4], step: f64, yaws: u32, z: f64) -> Result<Self> {
        let text = format!("{} {} {} {}", area[0], area[1], area[2], area[3]);
        if !area.iter().all(|x| x.is_finite()) || area[0] > area[1] || area[2] > area[3] {
            return Err(Error::parameter("area", text, "give finite x0 ≤ x1 and y0 ≤ y1, metres"));
        }
        if !(step > 0.0 && step.is_finite()) {
            return Err(Error::parameter(
                "step",
                crate::error::short(step),
                "the grid's step is a length above 0",
            ));
        }
        if yaws == 0 {
            return Err(Error::parameter("yaws", 0, "at least one yaw per position"));
        }
        if !z.is_finite() {
            return Err(Error::parameter(
                "z",
                crate::error::short(z),
                "the bases' height is a finite length",
            ));
        }
        let g = Self { area, step, yaws, z };
        let (nx, ny) = g.dims_unchecked();
        if nx * ny * f64::from(yaws) > MAX_CANDIDATES as f64 {
            return Err(Error::parameter(
                "step",
                crate::error::short(step),
                format!(
                    "{nx} × {ny} positions × {yaws} yaws is past the {MAX_CANDIDATES} candidates a placement scores"
                ),
            ));
        }
        Ok(g)
    }

    /// The grid of every base from which a map could reach any of `tasks`: the tasks' box in x
    /// and y widened on each side by the map's horizontal reach (the farthest side of its grid
    /// from the base) less half a step, every `step` (the map's voxel where `None`), at `yaws`
    /// turns and height `z`.
    ///
    /// ```
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::placement::CandidateGrid;
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [-1.0; 3], voxel: 0.5, dims: [4, 4, 4] }; // ±1 m
    /// let tasks = [Pose::from_translation([2.0, 0.0, 0.3].into()), Pose::from_translation([2.5, 1.0, 0.3].into())];
    /// let g = CandidateGrid::around(&tasks, &grid, None, 8, 0.0)?;
    /// assert_eq!((g.area, g.step, g.dims()), ([1.25, 3.25, -0.75, 1.75], 0.5, (5, 6)));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn around(
        tasks: &[Pose],
        map: &crate::kinematics::reach::Grid,
        step: Option<f64>,
        yaws: u32,
        z: f64,
    ) -> Result<Self> {
        if tasks.is_empty() {
            return Err(Error::parameter("tasks", 0, "no task poses to place the base for"));
        }
        let far = |a: usize| map.origin[a].abs().max((map.origin[a] + map.dims[a] as f64 * map.voxel).abs());
        let reach = far(0).max(far(1));
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for t in tasks {
            for a in 0..2 {
                lo[a] = lo[a].min(t.p[a]);
                hi[a] = hi[a].max(t.p[a]);
            }
        }
        // Half a step in from the reach, so that with the map's voxel as the step the extreme
        // task lies mid-voxel from the farthest bases, not on the map's voxel faces (where f32
        // and f64 may round it either way).
        let step = step.unwrap_or(map.voxel);
        let r = (reach - 0.5 * step).max(0.0);
        Self::new([lo[0] - r, hi[0] + r, lo[1] - r, hi[1] + r], step, yaws, z)
    }

    /// The candidates' grid as the front ends take it: `area` where given (every `step`, the
    /// map's voxel by default), else [`Self::around`] the tasks.
    pub fn over(
        area: Option<[f64; 4]>,
        tasks: &[Pose],
        map: &crate::kinematics::reach::Grid,
        step: Option<f64>,
        yaws: u32,
        z: f64,
    ) -> Result<Self> {
        match area {
            Some(a) => Self::new(a, step.unwrap_or(map.voxel), yaws, z),
            None => Self::around(tasks, map, step, yaws, z),
        }
    }

    fn dims_unchecked(&self) -> (f64, f64) {
        // A hair of slack so that a step that divides the side keeps its far end.
        let side = |a: f64, b: f64| ((b - a) / self.step * (1.0 + 1e-12)).floor() + 1.0;
        (side(self.area[0], self.area[1]), side(self.area[2], self.area[3]))
    }

    /// Positions along x and along y.
    pub fn dims(&self) -> (usize, usize) {
        let (nx, ny) = self.dims_unchecked();
        (nx as usize, ny as usize)
    }

    pub fn len(&self) -> usize {
        let (nx, ny) = self.dims();
        nx * ny * self.yaws as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Candidate `k`.
    pub fn base(&self, k: usize) -> Pose {
        let (nx, _) = self.dims();
        let yaws = self.yaws as usize;
        let (yaw, column, row) = (k % yaws, k / yaws % nx, k / (yaws * nx));
        base(
            self.area[0] + column as f64 * self.step,
            self.area[2] + row as f64 * self.step,
            self.z,
            std::f64::consts::TAU * yaw as f64 / self.yaws as f64,
        )
    }

    pub fn bases(&self) -> Vec<Pose> {
        (0..self.len()).map(|k| self.base(k)).collect()
    }
}

/// The tally of the tasks from one base, by the f64 definition: each task at `B⁻¹ T` looked up
/// in the map.
///
/// ```
/// use screwbatch::Pose;
/// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
/// use screwbatch::kinematics::capability::placement::{base, tally};
/// use screwbatch::kinematics::reach::Grid;
/// let grid = Grid { origin: [-1.0; 3], voxel: 0.5, dims: [4, 4, 4] };
/// let mut map = CapabilityMap::new(grid, Orientations::new(12, 1)?);
/// let reached = Pose::from_translation([0.3, 0.2, 0.1].into()); // in the base frame
/// map.add(CapabilityMap::key(&grid, &map.orientations.clone(), &reached, (0.0, 0.0)));
/// let b = base(2.0, 0.0, 0.0, 0.0);
/// let task = b * reached; // in the world
/// assert_eq!(tally(&map, &b, &[task]).scores(1, 12), [1.0, 1.0 / 12.0, 1.0 / 12.0]);
/// assert_eq!(tally(&map, &Pose::identity(), &[task]).reached, 0); // 2 m away: off the map
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn tally(map: &CapabilityMap, base: &Pose, tasks: &[Pose]) -> Tally {
    let inverse = base.inverse();
    let mut t = Tally::default();
    for task in tasks {
        let (reached, cells) = map.lookup(&(inverse * *task)).unwrap_or((false, 0));
        t.add(reached, cells);
    }
    t
}
