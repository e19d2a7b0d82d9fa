//! Poses over the lanes, and the scratch of one block.

use super::{F, LANES, V3, array};
use crate::fast::FastChain;

/// A pose over the lanes: `R` row-major, then `p`.
#[derive(Clone, Copy)]
pub struct Poses {
    pub r: [F; 9],
    pub p: V3,
}

impl Poses {
    /// The same constant pose (12 scalars, `R` row-major then `p`) in every lane.
    #[inline(always)]
    pub(in crate::fast) fn splat(m: &[f32; 12]) -> Poses {
        Poses {
            r: array(
                #[inline(always)]
                |i| F::splat(m[i]),
            ),
            p: array(
                #[inline(always)]
                |a| F::splat(m[9 + a]),
            ),
        }
    }

    /// The z axis, `R ẑ`.
    #[inline(always)]
    pub(in crate::fast) fn z(&self) -> V3 {
        [self.r[2], self.r[5], self.r[8]]
    }

    /// `Rᵀ x`.
    #[inline(always)]
    pub(in crate::fast) fn rotate_back(&self, x: &V3) -> V3 {
        array(
            #[inline(always)]
            |a| self.r[a] * x[0] + self.r[3 + a] * x[1] + self.r[6 + a] * x[2],
        )
    }

    /// `self · M` for a constant pose, each sum from its last term, as `pose_mul` in
    /// `shaders/common/lie.wgsl` (so that the two round alike, operation for operation). `FUSED`
    /// rounds each product into its sum (FMA) instead: the user-facing kernels, which need not
    /// be the shader's twin.
    #[inline(always)]
    pub(in crate::fast) fn then_constant<const FUSED: bool>(&mut self, m: &[f32; 12]) {
        let h = *self;
        for a in 0..3 {
            let row = [h.r[3 * a], h.r[3 * a + 1], h.r[3 * a + 2]];
            for b in 0..3 {
                self.r[3 * a + b] = if FUSED {
                    row[0].mul_add(F::splat(m[b]), row[1].mul_add(F::splat(m[3 + b]), row[2] * m[6 + b]))
                } else {
                    (row[2] * m[6 + b] + row[1] * m[3 + b]) + row[0] * m[b]
                };
            }
            self.p[a] = if FUSED {
                row[0].mul_add(
                    F::splat(m[9]),
                    row[1].mul_add(F::splat(m[10]), row[2].mul_add(F::splat(m[11]), h.p[a])),
                )
            } else {
                ((row[2] * m[11] + row[1] * m[10]) + row[0] * m[9]) + h.p[a]
            };
        }
    }

    /// `self · Rot(z, θ)`, given `sin θ` and `cos θ`: only the first two columns change.
    #[inline(always)]
    pub(in crate::fast) fn then_turn<const FUSED: bool>(&mut self, s: F, c: F) {
        for a in 0..3 {
            let (x, y) = (self.r[3 * a], self.r[3 * a + 1]);
            if FUSED {
                self.r[3 * a] = x.mul_add(c, y * s);
                self.r[3 * a + 1] = y.mul_add(c, -(x * s));
            } else {
                self.r[3 * a] = x * c + y * s;
                self.r[3 * a + 1] = y * c - x * s;
            }
        }
    }

    /// `self · Trans(z, d)`.
    #[inline(always)]
    pub(in crate::fast) fn then_slide<const FUSED: bool>(&mut self, d: F) {
        for a in 0..3 {
            self.p[a] = if FUSED {
                self.r[3 * a + 2].mul_add(d, self.p[a])
            } else {
                self.p[a] + self.r[3 * a + 2] * d
            };
        }
    }
}

/// Scratch for one block: the coordinates, the joint values of a coupled chain, and Jacobian
/// columns (one per coordinate) until the tip pose is known.
pub struct Block {
    pub(super) theta: Vec<F>,
    pub(super) joints: Vec<F>,
    pub(super) columns: Vec<[F; 6]>,
    /// A block's output rows in the output layout (a Jacobian's, or the 4x4 poses'), before
    /// they are copied out in order.
    pub(super) staging: Vec<f32>,
    /// The Jacobian's 6 dof rows, in the row-major matrix order.
    pub(super) rows: Vec<F>,
    /// Whether the staged outputs go out by non-temporal stores, past the caches: for outputs
    /// larger than the last-level cache ([`Block::for_output`]), where a plain store first reads
    /// the line it writes.
    pub(super) stream: bool,
}

impl Block {
    pub fn new(chain: &FastChain) -> Self {
        let joints = if chain.coupling.is_some() { chain.pitch.len() } else { 0 };
        Self {
            theta: vec![F::ZERO; chain.dof],
            joints: vec![F::ZERO; joints],
            columns: vec![[F::ZERO; 6]; chain.dof],
            staging: vec![0.0; LANES * (12 + 6 * chain.dof).max(16)],
            rows: vec![F::ZERO; 6 * chain.dof],
            stream: false,
        }
    }

    /// A block for a call that writes `bytes` of output in all: streaming above
    /// [`STREAM_ABOVE`].
    pub fn for_output(chain: &FastChain, bytes: usize) -> Self {
        Self { stream: bytes > STREAM_ABOVE, ..Self::new(chain) }
    }

    /// After a task's last block: the fence that orders its streaming stores before the
    /// output is read elsewhere.
    #[inline]
    pub fn finish(&self) {
        #[cfg(target_arch = "x86_64")]
        if self.stream {
            // SAFETY: SSE is in the x86-64 baseline.
            unsafe { std::arch::x86_64::_mm_sfence() };
        }
    }
}

/// Outputs above this many bytes go out by streaming stores: 32 MiB, the last-level cache of
/// the machines measured (BENCHMARKS.md: the log's entry on the fast path's rows by 4x4
/// transposes), below which the output would still be in cache for its reader.
pub const STREAM_ABOVE: usize = 32 << 20;

/// The joint values of the coordinates `q`: `θ_j = a_j q[c_j]` into `joints` for a coupled
/// chain ([`crate::model::Chain::joint_values`]), `q` itself otherwise.
#[inline(always)]
pub(in crate::fast) fn joint_values<'a>(chain: &FastChain, q: &'a [F], joints: &'a mut [F]) -> &'a [F] {
    match &chain.coupling {
        None => q,
        Some(coupling) => {
            for (t, &(c, a)) in joints.iter_mut().zip(coupling) {
                *t = q[c] * a;
            }
            joints
        }
    }
}
