//! Base placement on the fast path: the twin of `shaders/placement.wgsl`, in f32 and operation
//! for operation. Each task's pose in the candidate's frame, `B⁻¹ T` (`R = Bᵀ R_T`,
//! `p = Bᵀ (p_T − p_B)`, summed x first), is looked up by the capability kernel's own key
//! ([`Cells::key`]), so that a driver that rounds each f32 operation as written finds the same
//! cells, and the same tallies to the bit. The f64 definition is
//! [`crate::kinematics::capability::placement::tally`].

use super::capability::Cells;
use crate::kinematics::capability::CapabilityMap;
use crate::kinematics::capability::placement::Tally;
use crate::lie::Pose;

/// A map's lookup tables, as the kernel binds them: per grid voxel its slot, per slot its bits
/// and its reached cells.
pub(crate) struct Lookup<'a> {
    cells: Cells,
    slot: &'a [u32],
    bits: &'a [u32],
    words: usize,
    rolls: u32,
    reached: Vec<u32>,
}

/// A pose as 12 f32s, `R` row-major then `p`.
pub(crate) fn flat(h: &Pose) -> [f32; 12] {
    crate::layout::pose_to_flat(h).map(|x| x as f32)
}

impl<'a> Lookup<'a> {
    pub(crate) fn new(map: &'a CapabilityMap) -> Self {
        let (slot, bits) = map.slots();
        let words = map.orientations.words();
        Self {
            cells: Cells::new(&map.grid, &map.orientations, None),
            slot,
            bits,
            words,
            rolls: map.orientations.rolls(),
            reached: bits.chunks(words.max(1)).map(|w| w.iter().map(|x| x.count_ones()).sum()).collect(),
        }
    }

    /// The per-slot reached cells, as the kernel's table holds them.
    #[cfg_attr(not(feature = "gpu"), allow(dead_code))]
    pub(crate) fn reached_cells(&self) -> &[u32] {
        &self.reached
    }

    /// The tally of `tasks` (12 f32s each) from the base `b`.
    pub(crate) fn tally(&self, b: &[f32; 12], tasks: &[f32]) -> Tally {
        let mut t = Tally::default();
        for task in tasks.chunks_exact(12) {
            let h = relative(b, task);
            let key = self.cells.key(&h, &[]);
            let slot = match self.slot.get(key.voxel as usize) {
                Some(&s) if s != u32::MAX => s as usize,
                _ => {
                    t.add(false, 0);
                    continue;
                }
            };
            let cell = key.pixel * self.rolls + key.roll;
            let word = self.bits[slot * self.words + (cell / 32) as usize];
            t.add(word >> (cell % 32) & 1 == 1, self.reached[slot]);
        }
        t
    }
}

/// `B⁻¹ T` of two flat poses: `R = Bᵀ R_T`, `p = Bᵀ (p_T − p_B)`, each entry summed over the
/// rows of `B` in order (the kernel's `relative`).
fn relative(b: &[f32; 12], t: &[f32]) -> [f32; 12] {
    let mut h = [0.0f32; 12];
    let d = [t[9] - b[9], t[10] - b[10], t[11] - b[11]];
    for i in 0..3 {
        for j in 0..3 {
            h[3 * i + j] = b[i] * t[j] + b[3 + i] * t[3 + j] + b[6 + i] * t[6 + j];
        }
        h[9 + i] = b[i] * d[0] + b[3 + i] * d[1] + b[6 + i] * d[2];
    }
    h
}
