//! The sparse capability map: per reached voxel, the bitset of its orientation cells and its
//! samples, and the key by which a sample lands in it.

use std::f64::consts::{PI, TAU};

use super::Orientations;
use crate::error::{Error, Result};
use crate::kinematics::reach::Grid;
use crate::lie::Pose;

/// A capability map: per reached voxel, the bitset of its orientation cells and its samples.
/// Stored sparsely over the reached voxels, in the order they were first reached; `slot` maps a
/// grid voxel to its place.
#[derive(Clone, Debug)]
pub struct CapabilityMap {
    pub grid: Grid,
    pub orientations: Orientations,
    /// Per grid voxel: its slot, or `u32::MAX` where nothing reached it.
    slot: Vec<u32>,
    /// Per slot: the grid voxel.
    voxels: Vec<u32>,
    /// Per slot: `words` bits, cell `c` at bit `c % 32` of word `c / 32`.
    bits: Vec<u32>,
    /// Per slot: the samples that landed in it.
    counts: Vec<u64>,
    /// Samples whose tip left the grid (none should).
    pub outside: u64,
}

/// Sets `len` bits of a bitset from bit `start` on.
fn set_bits(words: &mut [u32], start: u32, len: u32) {
    let (mut bit, end) = (start, start + len);
    while bit < end {
        let (w, offset) = ((bit / 32) as usize, bit % 32);
        let n = (end - bit).min(32 - offset);
        words[w] |= (u32::MAX >> (32 - n)) << offset;
        bit += n;
    }
}

/// Marks a sample outside the grid in [`Key::voxel`].
pub const OUTSIDE: u32 = u32::MAX;

/// Where a sample lands: its voxel, its approach pixel, and the `span` roll bins it reaches
/// from `roll` on (modulo the rolls): one, or the arc that the last joint sweeps
/// ([`RollSweep`](super::RollSweep)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    pub voxel: u32,
    pub pixel: u32,
    pub roll: u32,
    pub span: u32,
}

impl CapabilityMap {
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!((map.len(), map.voxels(), map.count(1), map.cells_reached(1)), (2, vec![0, 1], 2, 2));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    /// The bytes a map and its study hold per voxel of the grid, reached or not (a voxel's slot,
    /// and its cells at the last checkpoint); the bitsets grow with the voxels reached alone.
    pub const BYTES_PER_VOXEL: usize = 2 * size_of::<u32>();

    pub fn new(grid: Grid, orientations: Orientations) -> Self {
        let slot = vec![u32::MAX; grid.len()];
        Self {
            grid,
            orientations,
            slot,
            voxels: Vec::new(),
            bits: Vec::new(),
            counts: Vec::new(),
            outside: 0,
        }
    }

    /// The key of a sample whose tip is at `pose`: the rolls from `roll + arc.0` to
    /// `roll + arc.1` ([`RollSweep::arc`](super::RollSweep::arc), or `(0, 0)` for the sample's
    /// one cell).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// let key = CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, std::f64::consts::PI)); // half a turn of roll
    /// assert_eq!((key.voxel, key.span), (1, 5)); // the bins from its roll to half a turn on
    /// assert_eq!(CapabilityMap::key(&grid, &o, &at(5.0, 0.0), (0.0, 0.0)).span, 0); // outside the grid
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn key(grid: &Grid, o: &Orientations, pose: &Pose, arc: (f64, f64)) -> Key {
        let Some(voxel) = grid.cell(&[pose.p.x, pose.p.y, pose.p.z]) else {
            return Key { voxel: OUTSIDE, pixel: 0, roll: 0, span: 0 };
        };
        let (pixel, roll) = o.pixel_and_roll(&pose.r);
        let (lo, hi) = (roll + arc.0, roll + arc.1);
        // Bins unwrapped, so that an arc of any length spans the bins between its ends.
        let rolls = f64::from(o.rolls());
        let (first, last) = (((lo + PI) / TAU * rolls).floor(), ((hi + PI) / TAU * rolls).floor());
        let span = ((last - first) as i64 + 1).clamp(1, i64::from(o.rolls())) as u32;
        let roll = (first as i64).rem_euclid(i64::from(o.rolls())) as u32;
        Key { voxel: voxel as u32, pixel, roll, span }
    }

    /// Adds one sample by its key.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// let k = CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0));
    /// map.add(k);
    /// assert_eq!((map.count(1), map.cells_reached(1)), (3, 2)); // the same cell again: one more sample
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn add(&mut self, key: Key) {
        if key.voxel == OUTSIDE {
            self.outside += 1;
            return;
        }
        let s = self.slot_of(key.voxel);
        self.counts[s] += 1;
        let rolls = self.orientations.rolls();
        let words = &mut self.bits[s * self.orientations.words()..];
        // The arc's cells are one run of bits, or two where it wraps past the last roll.
        let base = key.pixel * rolls;
        let head = key.span.min(rolls - key.roll);
        set_bits(words, base + key.roll, head);
        set_bits(words, base, key.span - head);
    }

    fn slot_of(&mut self, voxel: u32) -> usize {
        let s = &mut self.slot[voxel as usize];
        if *s == u32::MAX {
            *s = self.voxels.len() as u32;
            self.voxels.push(voxel);
            self.counts.push(0);
            self.bits.extend(std::iter::repeat_n(0, self.orientations.words()));
        }
        *s as usize
    }

    /// Merges another map of the same grid and cells: counts add, bitsets are OR-ed.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// let mut other = CapabilityMap::new(grid, o.clone());
    /// other.add(CapabilityMap::key(&grid, &o, &at(0.7, 1.5), (0.0, 0.0)));
    /// map.merge(&other)?;
    /// assert_eq!((map.count(1), map.cells_reached(1)), (3, 3)); // counts add, bitsets are OR-ed
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn merge(&mut self, other: &CapabilityMap) -> Result<()> {
        if other.grid.dims != self.grid.dims
            || other.grid.origin != self.grid.origin
            || other.grid.voxel != self.grid.voxel
            || other.orientations != self.orientations
        {
            return Err(Error::parameter(
                "map",
                "other",
                "maps merge only on the same grid and the same orientation cells",
            ));
        }
        let words = self.orientations.words();
        for (k, &v) in other.voxels.iter().enumerate() {
            let s = self.slot_of(v);
            self.counts[s] += other.counts[k];
            for w in 0..words {
                self.bits[s * words + w] |= other.bits[k * words + w];
            }
        }
        self.outside += other.outside;
        Ok(())
    }

    /// The reached voxels, in grid order.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!(map.voxels(), [0, 1]); // in grid order, not the order reached
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn voxels(&self) -> Vec<u32> {
        let mut v = self.voxels.clone();
        v.sort_unstable();
        v
    }

    /// Reached voxels.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!(map.len(), 2);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn len(&self) -> usize {
        self.voxels.len()
    }

    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert!(!map.is_empty() && CapabilityMap::new(grid, o).is_empty());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        self.voxels.is_empty()
    }

    /// The bitset of a grid voxel (all zero where nothing reached it).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!(map.bitset(1).iter().map(|w| w.count_ones()).sum::<u32>(), 2);
    /// assert!(map.bitset(7).iter().all(|&w| w == 0)); // nothing reached voxel 7
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn bitset(&self, voxel: u32) -> &[u32] {
        let words = self.orientations.words();
        match self.slot.get(voxel as usize) {
            Some(&s) if s != u32::MAX => &self.bits[s as usize * words..(s as usize + 1) * words],
            _ => &[],
        }
    }

    /// The samples in a grid voxel.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!((map.count(0), map.count(1), map.count(7)), (1, 2, 0));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn count(&self, voxel: u32) -> u64 {
        match self.slot.get(voxel as usize) {
            Some(&s) if s != u32::MAX => self.counts[s as usize],
            _ => 0,
        }
    }

    /// Whether orientation cell `cell` of `voxel` was reached.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// let cell = o.cell(&at(0.7, 0.0).r);
    /// assert!(map.reached(1, cell) && !map.reached(7, cell));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn reached(&self, voxel: u32, cell: u32) -> bool {
        self.bitset(voxel).get((cell / 32) as usize).is_some_and(|w| w >> (cell % 32) & 1 == 1)
    }

    /// Where `pose` (the tool in the base frame) lands: whether its orientation cell was
    /// reached, and its voxel's reached cells; `None` off the grid. The query that `reach` and
    /// base placement make.
    ///
    /// ```
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = Pose::from_translation([0.7, 0.2, 0.2].into());
    /// map.add(CapabilityMap::key(&grid, &o, &at, (0.0, 0.0)));
    /// assert_eq!(map.lookup(&at), Some((true, 1)));
    /// assert_eq!(map.lookup(&Pose::from_translation([0.2, 0.2, 0.2].into())), Some((false, 0)));
    /// assert_eq!(map.lookup(&Pose::from_translation([5.0, 0.2, 0.2].into())), None);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn lookup(&self, pose: &Pose) -> Option<(bool, u32)> {
        let v = self.grid.cell(&[pose.p.x, pose.p.y, pose.p.z])? as u32;
        Some((self.reached(v, self.orientations.cell(&pose.r)), self.cells_reached(v)))
    }

    /// The grid's slots (`u32::MAX` where no sample landed) and the slots' bitsets, as the
    /// backends' lookup tables take them.
    pub(crate) fn slots(&self) -> (&[u32], &[u32]) {
        (&self.slot, &self.bits)
    }

    /// The orientation cells reached in a voxel.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!(map.cells_reached(1), 2);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn cells_reached(&self, voxel: u32) -> u32 {
        self.bitset(voxel).iter().map(|w| w.count_ones()).sum()
    }

    /// The reachability index D of a voxel: the fraction of its orientation cells reached.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!(map.index(1), 2.0 / 384.0); // D: 2 of 48 × 8 cells
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn index(&self, voxel: u32) -> f64 {
        f64::from(self.cells_reached(voxel)) / f64::from(self.orientations.cells())
    }

    /// The fraction of approach directions reached in a voxel, at any roll.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!(map.direction_coverage(1), 1.0 / 48.0); // one approach direction, at two rolls
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn direction_coverage(&self, voxel: u32) -> f64 {
        let (rolls, dirs) = (self.orientations.rolls(), self.orientations.directions());
        let mut seen = vec![false; dirs as usize];
        for (k, &word) in self.bitset(voxel).iter().enumerate() {
            let mut w = word;
            while w != 0 {
                seen[((k as u32 * 32 + w.trailing_zeros()) / rolls) as usize] = true;
                w &= w - 1;
            }
        }
        seen.iter().filter(|&&s| s).count() as f64 / f64::from(dirs)
    }

    /// Column names of [`CapabilityMap::table`].
    pub const COLUMNS: [&'static str; 10] =
        ["voxel", "ix", "iy", "iz", "x", "y", "z", "index", "direction_coverage", "count"];

    /// One row per reached voxel, in grid order: its grid index, integer coordinates, centre (m),
    /// D, the fraction of approach directions reached, and its samples. Row k's bitset is row k
    /// of [`CapabilityMap::bitsets`].
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// let t = map.table();
    /// assert_eq!(t.len(), 2 * CapabilityMap::COLUMNS.len());
    /// // Row 2: voxel 1, at ix = (1, 0, 0), its centre half a voxel in from that corner.
    /// assert_eq!(&t[10..17], &[1.0, 1.0, 0.0, 0.0, 0.75, 0.25, 0.25]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn table(&self) -> Vec<f64> {
        let m = self;
        let mut rows = Vec::new();
        for v in m.voxels() {
            let (ix, c) = m.grid.centre(v as usize);
            rows.extend([f64::from(v), ix[0] as f64, ix[1] as f64, ix[2] as f64, c[0], c[1], c[2]]);
            rows.extend([m.index(v), m.direction_coverage(v), m.count(v) as f64]);
        }
        rows
    }

    /// The bitsets of the reached voxels, in grid order: `words` u32 per voxel.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// assert_eq!(map.bitsets().len(), 2 * o.words());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn bitsets(&self) -> Vec<u32> {
        self.voxels().iter().flat_map(|&v| self.bitset(v).iter().copied()).collect()
    }

    /// Builds a map from its parts, as [`CapabilityMap::voxels`] and [`CapabilityMap::bitset`]
    /// give them (a map read back from its files).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Pose;
    /// use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
    /// use screwbatch::kinematics::reach::Grid;
    /// let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
    /// let o = Orientations::new(48, 8)?;
    /// let mut map = CapabilityMap::new(grid, o.clone());
    /// let at = |x: f64, rz: f64| Pose::new(screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, rz)), Vector3::new(x, 0.2, 0.2));
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 0.0), (0.0, 0.0))); // voxel 1
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.7, 3.0), (0.0, 0.0))); // voxel 1, another roll
    /// map.add(CapabilityMap::key(&grid, &o, &at(0.2, 0.0), (0.0, 0.0))); // voxel 0
    /// let counts: Vec<u64> = map.voxels().iter().map(|&v| map.count(v)).collect();
    /// let back = CapabilityMap::from_parts(grid, o.clone(), &map.voxels(), &map.bitsets(), &counts)?;
    /// assert_eq!((back.table(), back.bitsets()), (map.table(), map.bitsets()));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn from_parts(
        grid: Grid,
        orientations: Orientations,
        voxels: &[u32],
        bits: &[u32],
        counts: &[u64],
    ) -> Result<Self> {
        let words = orientations.words();
        let bad = |message: String| Error::parameter("map", "files", message);
        if bits.len() != voxels.len() * words || counts.len() != voxels.len() {
            return Err(bad(format!(
                "{} voxels need {} bitset words and {} counts, got {} and {}",
                voxels.len(),
                voxels.len() * words,
                voxels.len(),
                bits.len(),
                counts.len()
            )));
        }
        let mut map = Self::new(grid, orientations);
        for (k, &v) in voxels.iter().enumerate() {
            if v as usize >= map.grid.len() || map.slot[v as usize] != u32::MAX {
                return Err(bad(format!("voxel {v} is off the grid or listed twice")));
            }
            let s = map.slot_of(v);
            map.counts[s] = counts[k];
            map.bits[s * words..(s + 1) * words].copy_from_slice(&bits[k * words..(k + 1) * words]);
        }
        Ok(map)
    }
}
