//! The capability map's keys on the fast path: the twin of the `capability` kernel in
//! `shaders/workspace.wgsl`, in f32 and operation for operation, from the same f32 constants
//! (the grid, the pixel frames and the roll sweep as the device's uniform and tables hold them).
//!
//! With the configurations of [`Plan::configuration_f32`] and the tip poses of [`super::fk`]
//! (whose products sum in the kernel's order, `pose_mul` in `shaders/common/lie.wgsl`), a
//! driver that rounds each f32 operation as written, without contracting `a·b + c` into one
//! rounding (lavapipe and GL's llvmpipe do so), builds the same map to the bit. A driver that
//! contracts (most GPUs' compilers may, as SPIR-V allows) differs where a tip lies within f32
//! rounding of a voxel face or a cell edge. [`crate::kinematics::capability::CapabilityMap::key`]
//! is the f64 definition that both follow.
//!
//! [`Plan::configuration_f32`]: crate::kinematics::reach::Plan::configuration_f32

use super::lanes::atan2_one;
use crate::kinematics::capability::{Key, OUTSIDE, Orientations, RollSweep};
use crate::kinematics::reach::Grid;

/// `TAU` of the kernel.
const TAU: f32 = std::f64::consts::TAU as f32;

/// The constants of the kernel's key, in f32.
pub struct Cells {
    origin: [f32; 3],
    voxel: f32,
    dims: [u32; 3],
    nside: u32,
    rolls: u32,
    /// Per pixel `e_θ`, `e_φ`, the centre: [`Orientations::frames`] in f32.
    frames: Vec<f32>,
    /// The sweep's coordinate, gain, lower and upper limits.
    sweep: Option<(usize, f32, f32, f32)>,
}

impl Cells {
    pub fn new(grid: &Grid, orientations: &Orientations, sweep: Option<RollSweep>) -> Self {
        Self {
            origin: grid.origin.map(|x| x as f32),
            voxel: grid.voxel as f32,
            dims: grid.dims.map(|d| d as u32),
            nside: orientations.nside(),
            rolls: orientations.rolls(),
            frames: orientations.frames().iter().map(|&x| x as f32).collect(),
            sweep: sweep.map(|s| (s.coordinate, s.gain as f32, s.lower as f32, s.upper as f32)),
        }
    }

    /// The key of the tip pose `pose` (12 scalars: `R` row-major, `p`) reached at coordinates
    /// `q` (read only for the roll sweep's).
    pub fn key(&self, pose: &[f32], q: &[f32]) -> Key {
        let outside = Key { voxel: OUTSIDE, pixel: 0, roll: 0, span: 0 };
        let cell: [f32; 3] = std::array::from_fn(|a| ((pose[9 + a] - self.origin[a]) / self.voxel).floor());
        // NaN (an f32 overflow) is off the grid, as the kernel's `all(cell >= 0 && cell < dims)`.
        if (0..3).any(|a| !(cell[a] >= 0.0 && cell[a] < self.dims[a] as f32)) {
            return outside;
        }
        let c = cell.map(|x| x as u32);
        let voxel = c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2]);

        let zt = [pose[2], pose[5], pose[8]];
        let norm = dot3(&zt, &zt).sqrt();
        let pixel = ang2pix_ring(self.nside, zt[2] / norm, atan2_one(zt[1], zt[0]));
        let d = zt.map(|x| x / norm);
        let x = [pose[0], pose[3], pose[6]];
        let frame = |k: usize| {
            let at = 9 * pixel as usize + 3 * k;
            [self.frames[at], self.frames[at + 1], self.frames[at + 2]]
        };
        let (e_theta, e_phi, centre) = (frame(0), frame(1), frame(2));
        let k = dot3(&x, &centre) / (1.0 + dot3(&centre, &d));
        let roll =
            atan2_one(dot3(&x, &e_phi) - k * dot3(&e_phi, &d), dot3(&x, &e_theta) - k * dot3(&e_theta, &d));
        let (mut lo, mut hi) = (roll, roll);
        if let Some((coordinate, gain, lower, upper)) = self.sweep {
            let qc = q[coordinate];
            let (a, b) = (gain * (lower - qc), gain * (upper - qc));
            lo = roll + a.min(b).min(0.0);
            hi = roll + a.max(b).max(0.0);
        }
        let rolls = self.rolls as i32;
        let first = ((lo + 0.5 * TAU) / TAU * rolls as f32).floor();
        let last = ((hi + 0.5 * TAU) / TAU * rolls as f32).floor();
        let span = ((last - first) as i32 + 1).clamp(1, rolls) as u32;
        let roll = modulo(first as i32, rolls) as u32;
        Key { voxel, pixel, roll, span }
    }
}

/// `a · b`, summed x first (`dot3` of the kernel).
fn dot3(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The kernel's `modulo`.
fn modulo(a: i32, m: i32) -> i32 {
    ((a % m) + m) % m
}

/// [`crate::kinematics::capability::ang2pix_ring`] in f32, as the kernel's.
fn ang2pix_ring(nside: u32, z: f32, phi: f32) -> u32 {
    let n = nside as i32;
    let za = z.abs().min(1.0);
    let mut p = phi % TAU;
    if p < 0.0 {
        p += TAU;
    }
    let tt = p / (0.25 * TAU);
    if za <= (2.0f64 / 3.0) as f32 {
        let t1 = n as f32 * (0.5 + tt);
        let t2 = n as f32 * z * 0.75;
        let jp = (t1 - t2).floor() as i32;
        let jm = (t1 + t2).floor() as i32;
        let ir = n + 1 + jp - jm;
        let kshift = 1 - (ir & 1);
        let ip = modulo((jp + jm - n + kshift + 1) >> 1, 4 * n);
        return (2 * n * (n - 1) + (ir - 1) * 4 * n + ip) as u32;
    }
    let tp = tt - tt.floor();
    let tmp = n as f32 * (3.0 * (1.0 - za)).sqrt();
    let jp = (tp * tmp).floor() as i32;
    let jm = ((1.0 - tp) * tmp).floor() as i32;
    let ir = (jp + jm + 1).min(n);
    let ip = modulo((tt * ir as f32).floor() as i32, 4 * ir);
    if z > 0.0 { (2 * ir * (ir - 1) + ip) as u32 } else { (12 * n * n - 2 * ir * (ir + 1) + ip) as u32 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::capability::{CapabilityMap, pix2ang_ring};

    /// The identity at (0.7, 0.2, 0.2), a flat pose: voxel 1, and the f64 definition's cell.
    #[test]
    fn a_key_is_the_f64_definitions_cell() {
        let grid = Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 2, 2] };
        let o = Orientations::new(48, 8).unwrap();
        let cells = Cells::new(&grid, &o, None);
        let pose = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.7, 0.2, 0.2];
        let reference =
            CapabilityMap::key(&grid, &o, &crate::layout::pose_from_flat(&pose.map(f64::from)), (0.0, 0.0));
        assert_eq!(cells.key(&pose, &[]), reference);
        assert_eq!(reference.voxel, 1);
    }

    /// The f32 twin gives the f64 definition's pixel at every pixel's centre (far from its
    /// edges), at the poles and on the equator.
    #[test]
    fn ang2pix_ring_is_the_f64_definition_at_the_centres() {
        for nside in [1u32, 2, 4, 8] {
            for pixel in 0..12 * nside * nside {
                let (z, phi) = pix2ang_ring(nside, pixel);
                assert_eq!(ang2pix_ring(nside, z as f32, phi as f32), pixel, "nside {nside}, pixel {pixel}");
            }
            for (z, phi) in [(1.0f32, 0.0f32), (-1.0, 0.0), (0.0, 0.0), (0.0, -3.0), (0.5, 3.1)] {
                let reference =
                    crate::kinematics::capability::ang2pix_ring(nside, f64::from(z), f64::from(phi));
                assert_eq!(ang2pix_ring(nside, z, phi), reference, "nside {nside}, ({z}, {phi})");
            }
        }
    }
}
