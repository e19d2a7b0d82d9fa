//! The workspace study's data: the voxel grid around the arm, the sampling plan every backend
//! follows, and the reduction over the samples. Below the backends, so that the fused GPU and
//! fast-path kernels and the study that runs them (`studies::workspace`) share them without
//! importing each other.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::kinematics::{self, Frame, Measures};
use crate::lie::Pose;
use crate::model::{Chain, JointKind, Limits};
use crate::sampling::{self, Sampler};

/// A cubic grid centred on the base, wide enough for any reach of the chain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Grid {
    pub origin: [f64; 3],
    pub voxel: f64,
    pub dims: [usize; 3],
}

/// A bound on the tip's distance from the base: the path through every joint origin at zero,
/// plus every prismatic joint's travel.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::fk_space;
/// use screwbatch::kinematics::reach::reach_bound;
/// let ur5e = Chain::builtin("ur5e")?;
/// let bound = reach_bound(&ur5e)?;
/// assert!((bound - 1.201).abs() < 1e-3); // the path through the joint origins, and the tool
/// assert!(fk_space(&ur5e, &[0.3, -1.2, 1.4, -0.6, 1.1, 0.2]).p.norm() <= bound);
/// # Ok::<(), screwbatch::Error>(())
/// ```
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

/// The largest voxel edge, metres: a kilometre, past any arm's reach, and a grid whose corner
/// the f32 kernels hold.
pub const MAX_VOXEL: f64 = 1000.0;

impl Grid {
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::reach::{Grid, reach_bound};
    /// let ur5e = Chain::builtin("ur5e")?;
    /// let g = Grid::around(&ur5e, 0.1)?;
    /// let half = reach_bound(&ur5e)? + 0.1; // one voxel of margin
    /// assert_eq!((g.origin, g.dims), ([-half; 3], [27; 3])); // ceil(2 · 1.301 / 0.1)
    /// assert!(Grid::around(&ur5e, 0.0).is_err());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn around(chain: &Chain, voxel: f64) -> Result<Self> {
        if !(voxel > 0.0 && voxel <= MAX_VOXEL) {
            return Err(Error::parameter(
                "voxel",
                crate::error::short(voxel),
                format!("the voxel size must be a length in metres above 0, at most {MAX_VOXEL}"),
            ));
        }
        let half = reach_bound(chain)? + voxel;
        let side = (2.0 * half / voxel).ceil();
        if side > 1e5 {
            return Err(Error::parameter("voxel", voxel, format!("a grid of {side}³ voxels is too large")));
        }
        let n = side as usize;
        Ok(Self { origin: [-half; 3], voxel, dims: [n; 3] })
    }

    /// The grid, if `bytes_per_voxel` of it fit in the memory the process may still take
    /// ([`crate::memory::fits`]); else an error that names the voxel size, the option to change.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::reach::Grid;
    /// let panda = Chain::builtin("panda")?;
    /// assert!(Grid::around(&panda, 0.02)?.checked(36).is_ok()); // the default: tens of MiB
    /// let e = Grid::around(&panda, 1e-4)?.checked(36).unwrap_err(); // 0.1 mm: over 10¹³ voxels
    /// assert!(e.to_string().contains("use larger voxels"), "{e}");
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn checked(self, bytes_per_voxel: usize) -> Result<Self> {
        // In u128, checked: a grid read back (a merge's shards) may have any dimensions.
        let voxels = self.dims.iter().try_fold(1u128, |n, &d| n.checked_mul(d as u128));
        let bytes = voxels.and_then(|n| n.checked_mul(bytes_per_voxel as u128)).unwrap_or(u128::MAX);
        crate::memory::fits(bytes).map_err(|why| {
            let voxels = voxels.map_or(format!("{:?}", self.dims), |n| n.to_string());
            Error::parameter(
                "voxel",
                self.voxel,
                format!("the grid of {voxels} voxels needs {why}; use larger voxels"),
            )
        })?;
        Ok(self)
    }

    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    /// assert_eq!(g.len(), 24);
    /// ```
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    /// assert!(!g.is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The voxel of a point, if inside.
    ///
    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    /// assert_eq!(g.cell(&[0.7, 0.2, 1.9]), Some(1 + 2 * (0 + 3 * 3))); // ix + nx (iy + ny iz)
    /// assert_eq!(g.cell(&[-0.1, 0.2, 0.3]), None); // outside
    /// ```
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

    /// The voxel at integer coordinates `ix` (as a study's table writes them, in f64), if they
    /// are whole numbers inside the grid.
    ///
    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    /// assert_eq!(g.index_of(&[1.0, 0.0, 3.0]), Some(1 + 2 * (0 + 3 * 3)));
    /// assert_eq!((g.index_of(&[2.0, 0.0, 0.0]), g.index_of(&[0.5, 0.0, 0.0])), (None, None));
    /// ```
    pub fn index_of(&self, ix: &[f64; 3]) -> Option<usize> {
        let inside = ix.iter().zip(self.dims).all(|(&i, n)| i >= 0.0 && i.fract() == 0.0 && i < n as f64);
        inside.then(|| ix[0] as usize + self.dims[0] * (ix[1] as usize + self.dims[1] * ix[2] as usize))
    }

    /// The integer coordinates and the centre of a voxel.
    ///
    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    /// assert_eq!(g.centre(19), ([1, 0, 3], [0.75, 0.25, 1.75]));
    /// // Every voxel's centre lies in that voxel: the inverse of `cell`.
    /// assert!((0..g.len()).all(|i| g.cell(&g.centre(i).1) == Some(i)));
    /// ```
    pub fn centre(&self, index: usize) -> ([usize; 3], [f64; 3]) {
        let ix = [
            index % self.dims[0],
            (index / self.dims[0]) % self.dims[1],
            index / (self.dims[0] * self.dims[1]),
        ];
        (ix, std::array::from_fn(|a| self.origin[a] + (ix[a] as f64 + 0.5) * self.voxel))
    }

    /// Voxel `index` seen along the third axis onto the plane of axes `(a, b)`: its cell there,
    /// `ix_a + n_a ix_b` (the plots' row-major order, `a` fastest), and its layer along the
    /// third axis.
    ///
    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    /// // Voxel 19 is [1, 0, 3] (`centre`).
    /// assert_eq!(g.in_plane(19, (0, 1)), (1, 3)); // xy: 1 + 2 · 0, layer z = 3
    /// assert_eq!(g.in_plane(19, (0, 2)), (7, 0)); // xz: 1 + 2 · 3, layer y = 0
    /// assert_eq!(g.in_plane(19, (1, 2)), (9, 1)); // yz: 0 + 3 · 3, layer x = 1
    /// ```
    pub fn in_plane(&self, index: usize, (a, b): (usize, usize)) -> (usize, usize) {
        let (ix, _) = self.centre(index);
        (ix[a] + self.dims[a] * ix[b], ix[3 - a - b])
    }

    /// The layer along axis `c` that holds the coordinate `x`, `⌊(x − origin_c) / voxel⌋`, if
    /// inside.
    ///
    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [-1.0, -1.0, -0.5], voxel: 0.5, dims: [4, 4, 3] };
    /// assert_eq!(g.layer(2, 0.0), Some(1)); // the base's layer: z from 0 to 0.5
    /// assert_eq!(g.layer(0, 0.0), Some(2));
    /// assert_eq!(g.layer(0, 1.0), None); // x = 1 is the far face
    /// assert_eq!(g.layer(1, -1.2), None);
    /// ```
    pub fn layer(&self, c: usize, x: f64) -> Option<usize> {
        let k = ((x - self.origin[c]) / self.voxel).floor();
        (k >= 0.0 && k < self.dims[c] as f64).then_some(k as usize)
    }

    /// The distance of a point to the nearest voxel face.
    ///
    /// ```
    /// let g = screwbatch::kinematics::reach::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    /// assert!((g.face_distance(&[0.6, 0.25, 0.25]) - 0.1).abs() < 1e-15); // 0.1 from the face x = 0.5
    /// ```
    pub fn face_distance(&self, p: &[f64; 3]) -> f64 {
        (0..3)
            .map(|a| {
                let u = (p[a] - self.origin[a]) / self.voxel;
                (u - u.round()).abs() * self.voxel
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The fixed-point scale of the voxel sums: `2³¹ / hist_max`, rounded to f32 (as the GPU's
/// uniform holds it), so that a manipulability of up to twice the histogram's range is one
/// 32-bit add, and a voxel holds 2³² such adds.
///
/// ```
/// use screwbatch::kinematics::reach::sum_scale;
/// assert_eq!(sum_scale(0.25), 2f64.powi(33)); // 2³¹ / 0.25, exact in f32
/// ```
pub fn sum_scale(hist_max: f64) -> f64 {
    f64::from((2f64.powi(31) / hist_max) as f32)
}

/// One sample's share of a fixed-point sum, truncated as the GPU's `u32(min(w · scale, ·))`.
pub(crate) fn fixed(w: f64, scale: f64) -> u64 {
    (w * scale).clamp(0.0, 4_294_967_040.0) as u64
}

/// The reduction over all samples: per voxel, and overall.
#[derive(Clone, Debug)]
pub struct Reduction {
    pub counts: Vec<u64>,
    pub max_manipulability: Vec<f64>,
    /// Per voxel, the manipulability summed in fixed point, units of `1 / sum_scale`
    /// ([`sum_scale`]): integers add exactly in any order, so that shards of a study merge into
    /// the single run's sums, bit for bit, and the GPU's atomics sum the same way.
    pub sum_fixed: Vec<u64>,
    /// Fixed-point units per unit of manipulability.
    pub sum_scale: f64,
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
    /// Per voxel, the boundary refinement's samples in it (`studies::refine`): they make a
    /// voxel occupied and raise its maxima, and count nowhere else.
    pub refined: Vec<u32>,
}

impl Reduction {
    /// The bytes a reduction holds per voxel of its grid (its counts, sums and maxima).
    pub const BYTES_PER_VOXEL: usize = 4 * size_of::<u64>() + size_of::<u32>();

    /// An empty reduction on `grid`, its histogram of `bins` over `[0, hist_max)`.
    ///
    /// ```
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let r = Reduction::new(&g, 10, 0.2);
    /// assert_eq!((r.counts.len(), r.histogram.len(), r.occupied()), (8, 10, 0));
    /// ```
    pub fn new(grid: &Grid, bins: usize, hist_max: f64) -> Self {
        let n = grid.len();
        Self {
            counts: vec![0; n],
            max_manipulability: vec![0.0; n],
            sum_fixed: vec![0; n],
            sum_scale: sum_scale(hist_max),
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
            refined: vec![0; n],
        }
    }

    /// The histogram bin of a manipulability.
    ///
    /// ```
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let r = Reduction::new(&g, 10, 0.2); // bins of 0.02
    /// assert_eq!((r.bin(0.0), r.bin(0.05), r.bin(0.5)), (0, 2, 9)); // the last bin takes what lies above
    /// ```
    pub fn bin(&self, w: f64) -> usize {
        let bins = self.histogram.len();
        (((w / self.hist_max).max(0.0) * bins as f64) as usize).min(bins - 1)
    }

    pub(crate) fn add(&mut self, grid: &Grid, s: &Sample, sigma_threshold: f64) {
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
                self.sum_fixed[v] += fixed(m.manipulability, self.sum_scale);
                self.max_inverse_condition[v] = self.max_inverse_condition[v].max(m.inverse_condition);
            }
        }
    }

    /// The manipulability below which a fraction `f` of the uniform samples lie, from the
    /// histogram (linear within the bin).
    ///
    /// ```
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let mut r = Reduction::new(&g, 4, 0.4); // bins of 0.1
    /// r.histogram = vec![1, 1, 2, 0];
    /// assert!((r.percentile(0.5) - 0.2).abs() < 1e-15); // two of four samples lie below 0.2
    /// assert!((r.percentile(0.75) - 0.25).abs() < 1e-15); // halfway through the third bin
    /// ```
    pub fn percentile(&self, f: f64) -> f64 {
        let h = &self.histogram;
        let total: u64 = h.iter().sum();
        let width = self.hist_max / h.len() as f64;
        let target = f * total as f64;
        let mut below = 0.0;
        for (i, &c) in h.iter().enumerate() {
            if below + c as f64 >= target && c > 0 {
                return width * (i as f64 + (target - below) / c as f64);
            }
            below += c as f64;
        }
        self.hist_max
    }

    /// Adds another reduction of the same study on the same grid (another shard's samples):
    /// counts, fixed-point sums and the histogram add, maxima and the bounding box take the
    /// extremes. Integers and extremes do not depend on the order, so shards merge into the
    /// single run's reduction exactly. `occupied_at` is the caller's.
    ///
    /// ```
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let (mut a, mut b) = (Reduction::new(&g, 4, 0.4), Reduction::new(&g, 4, 0.4));
    /// (a.counts[3], a.max_manipulability[3], b.counts[3], b.max_manipulability[3]) = (2, 0.1, 5, 0.3);
    /// a.merge(&b)?;
    /// assert_eq!((a.counts[3], a.max_manipulability[3]), (7, 0.3)); // counts add, maxima take the max
    /// assert!(a.merge(&Reduction::new(&g, 8, 0.4)).is_err()); // another histogram
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn merge(&mut self, o: &Reduction) -> crate::error::Result<()> {
        if o.counts.len() != self.counts.len()
            || o.histogram.len() != self.histogram.len()
            || o.hist_max != self.hist_max
            || o.sum_scale != self.sum_scale
        {
            return Err(crate::error::Error::parameter(
                "shards",
                "reductions",
                "of another grid or histogram: a merge takes the shards of one study",
            ));
        }
        let add = |a: &mut [u64], b: &[u64]| a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
        let max = |a: &mut [f64], b: &[f64]| a.iter_mut().zip(b).for_each(|(a, b)| *a = a.max(*b));
        add(&mut self.counts, &o.counts);
        add(&mut self.sum_fixed, &o.sum_fixed);
        add(&mut self.histogram, &o.histogram);
        max(&mut self.max_manipulability, &o.max_manipulability);
        max(&mut self.max_inverse_condition, &o.max_inverse_condition);
        self.refined.iter_mut().zip(&o.refined).for_each(|(a, b)| *a += b);
        for k in 0..3 {
            self.bbox_min[k] = self.bbox_min[k].min(o.bbox_min[k]);
            self.bbox_max[k] = self.bbox_max[k].max(o.bbox_max[k]);
        }
        self.reach_min = self.reach_min.min(o.reach_min);
        self.reach_max = self.reach_max.max(o.reach_max);
        self.near_singular += o.near_singular;
        self.outside += o.outside;
        Ok(())
    }

    /// Voxels reached by a uniform or a refinement sample.
    ///
    /// ```
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let mut r = Reduction::new(&g, 4, 0.4);
    /// (r.counts[1], r.refined[5]) = (3, 1); // a uniform sample's voxel and a refinement's
    /// assert_eq!(r.occupied(), 2);
    /// ```
    pub fn occupied(&self) -> u64 {
        (0..self.counts.len()).filter(|&v| self.is_occupied(v)).count() as u64
    }

    /// Voxels reached by a uniform sample: the occupancy without refinement.
    ///
    /// ```
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let mut r = Reduction::new(&g, 4, 0.4);
    /// (r.counts[1], r.refined[5]) = (3, 1);
    /// assert_eq!((r.occupied(), r.occupied_uniformly()), (2, 1));
    /// ```
    pub fn occupied_uniformly(&self) -> u64 {
        self.counts.iter().filter(|&&c| c > 0).count() as u64
    }

    /// ```
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let mut r = Reduction::new(&g, 4, 0.4);
    /// r.refined[5] = 1;
    /// assert!(r.is_occupied(5) && !r.is_occupied(4));
    /// ```
    pub fn is_occupied(&self, v: usize) -> bool {
        self.counts[v] > 0 || self.refined.get(v).is_some_and(|&r| r > 0)
    }

    /// A refinement sample: its voxel's occupancy and maxima, nothing else. Returns its voxel
    /// (none outside the grid).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::Measures;
    /// use screwbatch::kinematics::reach::{Grid, Reduction};
    /// let g = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let mut r = Reduction::new(&g, 4, 0.4);
    /// let m = Measures { manipulability: 0.3, ..Default::default() };
    /// assert_eq!(r.add_refined(&g, &Pose::from_translation(Vector3::new(0.7, 0.2, 0.1)), &m), Some(1));
    /// assert_eq!((r.refined[1], r.counts[1], r.max_manipulability[1]), (1, 0, 0.3)); // occupancy and maxima only
    /// ```
    pub fn add_refined(&mut self, grid: &Grid, pose: &Pose, m: &Measures) -> Option<usize> {
        let v = grid.cell(&[pose.p.x, pose.p.y, pose.p.z])?;
        self.refined[v] = self.refined[v].saturating_add(1);
        self.max_manipulability[v] = self.max_manipulability[v].max(m.manipulability);
        self.max_inverse_condition[v] = self.max_inverse_condition[v].max(m.inverse_condition);
        Some(v)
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
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::reach::Plan;
    /// use screwbatch::sampling::Sampler;
    /// let plan = Plan::new(&Chain::builtin("panda")?, Sampler::Sobol, 0)?;
    /// assert_eq!((plan.directions.len(), plan.limits.len()), (7, 7)); // Sobol direction numbers per joint
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn new(chain: &Chain, sampler: Sampler, seed: u64) -> Result<Self> {
        let directions = match sampler {
            Sampler::Random => Vec::new(),
            Sampler::Sobol if chain.dof() > sampling::SOBOL_MAX_DIMS => {
                return Err(Error::parameter(
                    "sampler",
                    "sobol",
                    format!(
                        "its direction numbers are for {} joints; '{}' has {}: use the random sampler",
                        sampling::SOBOL_MAX_DIMS,
                        chain.name(),
                        chain.dof()
                    ),
                ));
            }
            Sampler::Sobol => sampling::sobol_directions(chain.dof()),
        };
        Ok(Self { sampler, directions, limits: chain.sampling_limits()?, seed: sampling::seed_word(seed) })
    }

    /// Configuration `index` as the device computes it: `lower + (upper − lower) u` in f32 from
    /// the f32 limits (`joint_value` in `shaders/workspace.wgsl`), so that every backend sees
    /// one configuration to the bit.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::reach::Plan;
    /// use screwbatch::sampling::Sampler;
    /// let panda = Chain::builtin("panda")?;
    /// let plan = Plan::new(&panda, Sampler::Random, 0)?;
    /// let (mut a, mut b) = (vec![0.0; 7], vec![0.0f32; 7]);
    /// plan.configuration(41, &mut a);
    /// plan.configuration_f32(41, &mut b);
    /// assert!(a.iter().zip(&b).all(|(x, y)| *x == f64::from(*y))); // the device's f32s, widened
    /// assert!(a.iter().zip(panda.bounds()).all(|(x, (lo, hi))| lo - 1e-6 <= *x && *x <= hi + 1e-6));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn configuration(&self, index: u32, q: &mut [f64]) {
        for (j, x) in q.iter_mut().enumerate().take(self.limits.len()) {
            *x = f64::from(self.joint_value(index, j));
        }
    }

    /// [`Self::configuration`] in f32, a pure function of `(seed, index)`.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::reach::Plan;
    /// use screwbatch::sampling::Sampler;
    /// let plan = Plan::new(&Chain::builtin("panda")?, Sampler::Sobol, 3)?;
    /// let (mut a, mut b) = ([0.0f32; 7], [0.0f32; 7]);
    /// plan.configuration_f32(41, &mut a);
    /// plan.configuration_f32(41, &mut b);
    /// assert_eq!(a, b);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn configuration_f32(&self, index: u32, q: &mut [f32]) {
        for (j, x) in q.iter_mut().enumerate().take(self.limits.len()) {
            *x = self.joint_value(index, j);
        }
    }

    /// Coordinate `j` of configuration `index`, in f32 as on the device.
    fn joint_value(&self, index: u32, j: usize) -> f32 {
        let u =
            sampling::unit(sampling::sample_bits(self.sampler, &self.directions, self.seed, index, j as u32));
        let (lo, hi) = (self.limits[j].lower as f32, self.limits[j].upper as f32);
        lo + (hi - lo) * u as f32
    }

    /// Sample `index` by the reference: q, then FK, the world-aligned Jacobian and its measures.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::fk_space;
    /// use screwbatch::kinematics::reach::Plan;
    /// use screwbatch::sampling::Sampler;
    /// let panda = Chain::builtin("panda")?;
    /// let s = Plan::new(&panda, Sampler::Random, 0)?.sample(&panda, 41);
    /// assert_eq!(s.pose, fk_space(&panda, &s.q));
    /// assert!(s.measures.manipulability > 0.0);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn sample(&self, chain: &Chain, index: u32) -> Sample {
        let mut q = vec![0.0; chain.dof()];
        self.configuration(index, &mut q);
        let pose = kinematics::fk_space(chain, &q);
        let measures = kinematics::measures(&kinematics::jacobian(chain, &q, Frame::WorldAligned));
        Sample { q, pose, measures }
    }
}
