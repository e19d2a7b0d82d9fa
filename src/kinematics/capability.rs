//! The capability map's data (Zacharias et al. 2007): per voxel, which tool orientations the arm
//! reaches. An orientation cell is the approach axis (the tool's z) in a HEALPix pixel, an
//! equal-area partition of the sphere (Górski et al. 2005, ring scheme), times the roll of the
//! tool's x about it in equal bins. Below the backends, as [`crate::kinematics::reach`] is, so
//! that every backend and the study that runs them share one definition of a cell.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::kinematics::reach::Grid;
use crate::lie::Pose;
use crate::model::{Chain, JointKind};

/// The HEALPix ring-scheme pixel of the direction with `z = cos θ` and azimuth `phi`, at
/// resolution `nside` (`12 nside²` pixels of equal area), as `ang2pix_ring` of the HEALPix
/// library (Górski et al. 2005, section 4).
///
/// ```
/// use screwbatch::kinematics::capability::{ang2pix_ring, pix2ang_ring};
/// // nside 1: four pixels around each pole and four on the equator.
/// assert_eq!(ang2pix_ring(1, 0.9, 0.1), 0);
/// assert_eq!(ang2pix_ring(1, 0.0, 0.0), 4);
/// assert_eq!(ang2pix_ring(1, -0.9, 0.1), 8);
/// let (z, phi) = pix2ang_ring(4, 100);
/// assert_eq!(ang2pix_ring(4, z, phi), 100);
/// ```
pub fn ang2pix_ring(nside: u32, z: f64, phi: f64) -> u32 {
    let n = i64::from(nside);
    let za = z.abs().min(1.0);
    // The azimuth in quarter turns, in [0, 4].
    let tt = phi.rem_euclid(TAU) / FRAC_PI_2;
    let pixel = if za <= 2.0 / 3.0 {
        // Equatorial belt: the indices of the ascending and descending edge lines.
        let t1 = n as f64 * (0.5 + tt);
        let t2 = n as f64 * z * 0.75;
        let jp = (t1 - t2).floor() as i64;
        let jm = (t1 + t2).floor() as i64;
        // The ring counted from z = 2/3, in 1..=2n+1.
        let ir = n + 1 + jp - jm;
        let kshift = 1 - (ir & 1);
        let ip = (jp + jm - n + kshift + 1).div_euclid(2).rem_euclid(4 * n);
        2 * n * (n - 1) + (ir - 1) * 4 * n + ip
    } else {
        // Polar caps: the ring counted from the nearer pole.
        let tp = tt - tt.floor();
        let tmp = n as f64 * (3.0 * (1.0 - za)).sqrt();
        let jp = (tp * tmp).floor() as i64;
        let jm = ((1.0 - tp) * tmp).floor() as i64;
        let ir = (jp + jm + 1).min(n);
        let ip = ((tt * ir as f64).floor() as i64).rem_euclid(4 * ir);
        if z > 0.0 { 2 * ir * (ir - 1) + ip } else { 12 * n * n - 2 * ir * (ir + 1) + ip }
    };
    pixel as u32
}

/// The centre `(z, phi)` of HEALPix ring-scheme pixel `pixel` at `nside`: the inverse of
/// [`ang2pix_ring`] at the centres (`pix2ang_ring`).
///
/// ```
/// use screwbatch::kinematics::capability::pix2ang_ring;
/// let (z, phi) = pix2ang_ring(1, 0);
/// assert!((z - 2.0 / 3.0).abs() < 1e-15 && (phi - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
/// ```
pub fn pix2ang_ring(nside: u32, pixel: u32) -> (f64, f64) {
    let n = i64::from(nside);
    let p = i64::from(pixel);
    let npix = 12 * n * n;
    let ncap = 2 * n * (n - 1);
    let fact2 = 4.0 / npix as f64;
    let isqrt = |x: i64| (x as f64).sqrt().floor() as i64;
    if p < ncap {
        let ring = (1 + isqrt(1 + 2 * p)) >> 1;
        let iphi = (p + 1) - 2 * ring * (ring - 1);
        (1.0 - (ring * ring) as f64 * fact2, (iphi as f64 - 0.5) * FRAC_PI_2 / ring as f64)
    } else if p < npix - ncap {
        let ip = p - ncap;
        let ring = ip / (4 * n) + n;
        let iphi = ip % (4 * n) + 1;
        let fodd = if (ring + n) & 1 == 1 { 1.0 } else { 0.5 };
        ((2 * n - ring) as f64 * 2.0 * n as f64 * fact2, (iphi as f64 - fodd) * PI / (2 * n) as f64)
    } else {
        let ip = npix - p;
        let ring = (1 + isqrt(2 * ip - 1)) >> 1;
        let iphi = 4 * ring + 1 - (ip - 2 * ring * (ring - 1));
        (-1.0 + (ring * ring) as f64 * fact2, (iphi as f64 - 0.5) * FRAC_PI_2 / ring as f64)
    }
}

/// The unit direction of a pixel's centre.
fn centre(nside: u32, pixel: u32) -> Vector3<f64> {
    let (z, phi) = pix2ang_ring(nside, pixel);
    let s = (1.0 - z * z).sqrt();
    Vector3::new(s * phi.cos(), s * phi.sin(), z)
}

/// The orientation cells: `12 nside²` approach directions (HEALPix pixels of the tool's z) times
/// `rolls` bins of the tool's x about it.
///
/// The roll is measured from the frame `(e_θ, e_φ, c)` of the pixel's centre direction `c` (the
/// unit vectors of increasing polar angle and azimuth at `c`), carried onto the tool's z by the
/// shortest rotation ([`Orientations::pixel_and_roll`]). HEALPix centres are never at a pole,
/// so that frame is defined in every pixel, and the roll is continuous within it.
///
/// ```
/// use screwbatch::kinematics::capability::Orientations;
/// let o = Orientations::parse("192x12")?;
/// assert_eq!((o.directions(), o.rolls(), o.cells(), o.words()), (192, 12, 2304, 72));
/// // The identity: z up (a north-cap pixel), x along e_θ of its centre or near it.
/// let cell = o.cell(&nalgebra::Matrix3::identity());
/// assert!(cell < 4 * 12);
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Orientations {
    nside: u32,
    rolls: u32,
    /// Per pixel: `e_θ` and `e_φ` at its centre.
    frames: Vec<[Vector3<f64>; 2]>,
    /// Per pixel: its centre direction.
    centres: Vec<Vector3<f64>>,
}

impl Orientations {
    /// The directions must be `12 nside²` (12, 48, 192, 768, 3072, ...).
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert_eq!((o.nside(), o.cells()), (2, 384));
    /// assert!(Orientations::new(50, 8).is_err()); // not 12 nside²
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn new(directions: u32, rolls: u32) -> Result<Self> {
        let nside = ((f64::from(directions) / 12.0).sqrt().round() as u32).max(1);
        if 12 * u64::from(nside) * u64::from(nside) != u64::from(directions) || nside > 64 {
            return Err(Error::parameter(
                "orientations",
                format!("{directions}x{rolls}"),
                "the directions are HEALPix pixels: 12 nside² of them (12, 48, 192, 768, 3072, ... up to 49152)",
            ));
        }
        if rolls == 0 || rolls > 360 {
            return Err(Error::parameter(
                "orientations",
                format!("{directions}x{rolls}"),
                "the rolls about the approach axis: 1 to 360 bins",
            ));
        }
        let frames = (0..directions)
            .map(|p| {
                let (z, phi) = pix2ang_ring(nside, p);
                let s = (1.0 - z * z).sqrt();
                [Vector3::new(z * phi.cos(), z * phi.sin(), -s), Vector3::new(-phi.sin(), phi.cos(), 0.0)]
            })
            .collect();
        let centres = (0..directions).map(|p| centre(nside, p)).collect();
        Ok(Self { nside, rolls, frames, centres })
    }

    /// `DIRSxROLLS`, as `--orientations` takes it: "192x12".
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// assert_eq!(Orientations::parse("48x8")?, Orientations::new(48, 8)?);
    /// assert!(Orientations::parse("48").is_err());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn parse(text: &str) -> Result<Self> {
        let bad =
            || Error::parameter("orientations", text, "DIRSxROLLS: directions times rolls, such as 192x12");
        let (d, r) = text.split_once(['x', 'X']).ok_or_else(bad)?;
        Self::new(d.trim().parse().map_err(|_| bad())?, r.trim().parse().map_err(|_| bad())?)
    }

    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert_eq!(o.nside(), 2); // 12 · 2² = 48 pixels
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn nside(&self) -> u32 {
        self.nside
    }

    /// The approach directions: `12 nside²`.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert_eq!(o.directions(), 48);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn directions(&self) -> u32 {
        12 * self.nside * self.nside
    }

    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert_eq!(o.rolls(), 8);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn rolls(&self) -> u32 {
        self.rolls
    }

    /// Orientation cells per voxel.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert_eq!(o.cells(), 48 * 8);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn cells(&self) -> u32 {
        self.directions() * self.rolls
    }

    /// 32-bit words of one voxel's bitset.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert_eq!(o.words(), 12); // 384 bits
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn words(&self) -> usize {
        self.cells().div_ceil(32) as usize
    }

    /// Per pixel, 9 numbers: `e_θ`, `e_φ` and the centre direction `c` (the GPU's table).
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// let f = o.frames();
    /// assert_eq!(f.len(), 48 * 9);
    /// let c = nalgebra::Vector3::new(f[6], f[7], f[8]); // pixel 0's centre
    /// assert!((c.norm() - 1.0).abs() < 1e-15 && c == o.centre(0));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn frames(&self) -> Vec<f64> {
        self.frames
            .iter()
            .zip(&self.centres)
            .flat_map(|([a, b], c)| [a, b, c].map(|v| [v.x, v.y, v.z]))
            .flatten()
            .collect()
    }

    /// The unit direction of a pixel's centre.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// // Every pixel's centre lies in that pixel.
    /// assert!((0..48).all(|p| o.direction(&o.centre(p)) == p));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn centre(&self, pixel: u32) -> Vector3<f64> {
        self.centres[pixel as usize]
    }

    /// The pixel of a direction (any length but zero).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert!(o.direction(&Vector3::z()) < 4); // a north-cap pixel
    /// assert_eq!(o.direction(&Vector3::new(0.0, 0.0, 5.0)), o.direction(&Vector3::z())); // any length
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn direction(&self, d: &Vector3<f64>) -> u32 {
        ang2pix_ring(self.nside, d.z / d.norm(), d.y.atan2(d.x))
    }

    /// The cell of a tool orientation `r` (columns: the tool's x, y, z in the base frame):
    /// `pixel(z) · rolls + roll bin of x`.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::lie::so3::exp;
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// let (pixel, _) = o.pixel_and_roll(&Matrix3::identity());
    /// assert_eq!(o.cell(&Matrix3::identity()) / 8, pixel); // pixel · rolls + roll bin
    /// // Half a turn about the tool's z moves the roll by 4 of 8 bins, and keeps the pixel.
    /// let turned = exp(&Vector3::new(0.0, 0.0, std::f64::consts::PI));
    /// assert_eq!((o.cell(&turned) % 8 + 8 - o.cell(&Matrix3::identity()) % 8) % 8, 4);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn cell(&self, r: &Matrix3<f64>) -> u32 {
        let (pixel, roll) = self.pixel_and_roll(r);
        pixel * self.rolls + self.roll_bin(roll)
    }

    /// The pixel of the tool's z, and the roll of its x: the angle from `e₁` towards `e₂`,
    /// where `(e₁, e₂, d)` is the frame `(e_θ, e_φ, c)` of the pixel's centre `c` carried onto
    /// the tool's z `d` by the shortest rotation. For `v ⊥ c` that rotation gives
    /// `v − (v·d)/(1 + c·d) (c + d)`, so a turn of the tool about its z by α adds exactly α to
    /// the roll.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::lie::so3::exp;
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// let r = exp(&Vector3::new(0.3, -0.5, 0.2));
    /// let (p0, roll0) = o.pixel_and_roll(&r);
    /// let (p1, roll1) = o.pixel_and_roll(&(r * exp(&Vector3::new(0.0, 0.0, 0.25)))); // turn 0.25 about the tool's z
    /// assert_eq!(p0, p1);
    /// assert!((roll1 - roll0 - 0.25).abs() < 1e-12); // exactly that much more roll
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn pixel_and_roll(&self, r: &Matrix3<f64>) -> (u32, f64) {
        let d = r.column(2).into_owned();
        let pixel = self.direction(&d);
        let d = d / d.norm();
        let c = self.centre(pixel);
        let [e_theta, e_phi] = &self.frames[pixel as usize];
        let x = r.column(0);
        // (x · (c + d)) = x · c, as x ⊥ d.
        let k = x.dot(&c) / (1.0 + c.dot(&d));
        let along = |e: &Vector3<f64>| x.dot(e) - k * e.dot(&d);
        (pixel, along(e_phi).atan2(along(e_theta)))
    }

    /// The bin of a roll angle (any real; taken modulo 2π).
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// // Bins of π/4 from −π: 0 is the start of bin 4, and angles wrap.
    /// assert_eq!((o.roll_bin(0.0), o.roll_bin(-3.0), o.roll_bin(0.1 + std::f64::consts::TAU)), (4, 0, 4));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn roll_bin(&self, roll: f64) -> u32 {
        let bin = ((roll + PI) / TAU * f64::from(self.rolls)).floor() as i64;
        bin.rem_euclid(i64::from(self.rolls)) as u32
    }

    /// The centre of a roll bin, radians in (−π, π).
    ///
    /// ```
    /// use screwbatch::kinematics::capability::Orientations;
    /// let o = Orientations::new(48, 8)?;
    /// assert!((o.roll_centre(4) - std::f64::consts::PI / 8.0).abs() < 1e-15);
    /// assert_eq!(o.roll_bin(o.roll_centre(7)), 7);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn roll_centre(&self, bin: u32) -> f64 {
        -PI + (f64::from(bin) + 0.5) * TAU / f64::from(self.rolls)
    }
}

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
/// ([`RollSweep`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    pub voxel: u32,
    pub pixel: u32,
    pub roll: u32,
    pub span: u32,
}

/// The last joint of many arms (a Panda's, a UR's, an iiwa's flange) turns the tool about the
/// tool's own z axis, through the tool's origin: its body screw is `B_n = (±ẑ, 0)`, so
/// `T(q) = T(q with θ_n = 0) · Rot_z(±θ_n)` (the body form of (2.3),
/// `T = M e^{[B_1] θ_1} ··· e^{[B_n] θ_n}` with `B_i = Ad_{M⁻¹} S_i`). Its
/// coordinate then moves neither the tip's voxel nor its approach pixel, only the roll, by
/// exactly `gain · Δq` ([`Orientations::pixel_and_roll`]). A sample then reaches the whole arc
/// of rolls its coordinate's range sweeps: every cell a sample of that coordinate would reach,
/// and only those.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollSweep {
    /// The coordinate that drives the last joint, and no other.
    pub coordinate: usize,
    /// dRoll/dq: the coupling's multiplier times ±1 (the screw's z).
    pub gain: f64,
    /// The coordinate's sampling limits.
    pub lower: f64,
    pub upper: f64,
}

impl RollSweep {
    /// The sweep of `chain`'s last joint, where it turns the tool about its own z (to 1e-9) and
    /// its coordinate drives no other joint; `None` otherwise.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::RollSweep;
    /// let panda = screwbatch::Chain::builtin("panda")?;
    /// let sweep = RollSweep::of(&panda)?.expect("the flange turns the hand about its z");
    /// assert_eq!((sweep.coordinate, sweep.gain), (6, 1.0));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn of(chain: &Chain) -> Result<Option<Self>> {
        let (Some(joint), Some(b), Some(coupling)) =
            (chain.chain_joints().last(), chain.body_screws().last(), chain.coupling().last())
        else {
            return Ok(None);
        };
        let c = coupling.coordinate;
        let sole = chain.coupling().iter().filter(|k| k.coordinate == c).count() == 1;
        let about_z = b.w.x.abs() < 1e-9 && b.w.y.abs() < 1e-9 && (b.w.z.abs() - 1.0).abs() < 1e-9;
        if joint.kind != JointKind::Revolute || !sole || !about_z || b.v.norm() > 1e-9 {
            return Ok(None);
        }
        let limits = chain.sampling_limits()?[c];
        let gain = coupling.multiplier * b.w.z.signum();
        Ok(Some(Self { coordinate: c, gain, lower: limits.lower, upper: limits.upper }))
    }

    /// The arc of rolls, relative to the sample's, that the coordinate sweeps from its value
    /// `q` across its range: `(min, max)` of `gain · (limit − q)`, and of 0 (the sample's own
    /// roll, where rounding put `q` a hair outside its limits).
    ///
    /// ```
    /// use screwbatch::kinematics::capability::RollSweep;
    /// let sweep = RollSweep::of(&screwbatch::Chain::builtin("panda")?)?.unwrap();
    /// let (lo, hi) = sweep.arc(0.0);
    /// assert!((lo - sweep.gain * sweep.lower).abs() < 1e-15 && (hi - sweep.gain * sweep.upper).abs() < 1e-15);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn arc(&self, q: f64) -> (f64, f64) {
        let (a, b) = (self.gain * (self.lower - q), self.gain * (self.upper - q));
        (a.min(b).min(0.0), a.max(b).max(0.0))
    }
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
    /// `roll + arc.1` ([`RollSweep::arc`], or `(0, 0)` for the sample's one cell).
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
