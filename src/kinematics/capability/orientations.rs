//! The orientation cells: the approach axis (the tool's z) in a HEALPix pixel, times the roll of
//! the tool's x about it in equal bins.

use std::f64::consts::{PI, TAU};

use nalgebra::{Matrix3, Vector3};

use super::healpix::{ang2pix_ring, centre, pix2ang_ring};
use crate::error::{Error, Result};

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
