//! HEALPix, the sphere's equal-area pixelisation (Górski et al. 2005, ring scheme): a direction's
//! pixel and a pixel's centre.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::Vector3;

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
pub(super) fn centre(nside: u32, pixel: u32) -> Vector3<f64> {
    let (z, phi) = pix2ang_ring(nside, pixel);
    let s = (1.0 - z * z).sqrt();
    Vector3::new(s * phi.cos(), s * phi.sin(), z)
}
