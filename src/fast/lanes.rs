//! One block of [`LANES`] configurations, structure of arrays: every scalar is an [`F`], an
//! array over the lanes whose operations loop over the lanes innermost, so that the compiler
//! vectorises them.

use std::ops::{Add, Div, Mul, Neg, Sub};

use super::{FastChain, Real};
use crate::kinematics::Frame;

/// Configurations per block: one AVX-512 register of f32, two of AVX2.
pub const LANES: usize = 16;

/// One f32 per lane.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub struct F(pub [f32; LANES]);

impl Default for F {
    #[inline(always)]
    fn default() -> F {
        F::ZERO
    }
}

/// `[f(0), …, f(N − 1)]`, always inlined. `std::array::from_fn` is only `#[inline]`: in the
/// largest SIMD functions (the rigid-body integrators) LLVM left its calls out of line, where
/// they ran in the baseline instruction set outside [`with_best_simd`], every value through
/// memory, at half the speed of the whole step. The closures given to it here and in the
/// integrators are `#[inline(always)]` too (the bodies ran 2.6x faster so); in the chain
/// dynamics and IK that made ABA and CRBA slower, so there LLVM decides.
#[inline(always)]
pub fn array<T: Copy + Default, const N: usize>(f: impl Fn(usize) -> T) -> [T; N] {
    let mut out = [T::default(); N];
    for (i, x) in out.iter_mut().enumerate() {
        *x = f(i);
    }
    out
}

impl F {
    pub const ZERO: F = F([0.0; LANES]);

    #[inline(always)]
    pub const fn splat(x: f32) -> F {
        F([x; LANES])
    }

    #[inline(always)]
    pub fn map(self, f: impl Fn(f32) -> f32) -> F {
        let mut out = self;
        for x in &mut out.0 {
            *x = f(*x);
        }
        out
    }
}

macro_rules! lane_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: F) -> F {
                let mut out = self;
                for l in 0..LANES {
                    out.0[l] = self.0[l] $op o.0[l];
                }
                out
            }
        }
        impl $trait<f32> for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: f32) -> F {
                self.map(|x| x $op o)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        self.map(|x| -x)
    }
}

impl F {
    /// Lane by lane, `if mask { a } else { b }`.
    #[inline(always)]
    pub fn select(mask: &[bool; LANES], a: F, b: F) -> F {
        let mut out = b;
        for l in 0..LANES {
            if mask[l] {
                out.0[l] = a.0[l];
            }
        }
        out
    }

    #[inline(always)]
    pub fn lt(self, o: F) -> [bool; LANES] {
        array(
            #[inline(always)]
            |l| self.0[l] < o.0[l],
        )
    }
}

/// A 3-vector over the lanes.
pub type V3 = [F; 3];

/// A 3x3 matrix over the lanes, by rows.
pub type M3 = [V3; 3];

#[inline(always)]
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline(always)]
pub fn add(a: &V3, b: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| a[i] + b[i],
    )
}

#[inline(always)]
pub fn sub(a: &V3, b: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| a[i] - b[i],
    )
}

#[inline(always)]
pub fn scale(a: &V3, s: F) -> V3 {
    array(
        #[inline(always)]
        |i| a[i] * s,
    )
}

#[inline(always)]
pub fn dot(a: &V3, b: &V3) -> F {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
pub fn mat_vec(m: &M3, x: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| dot(&m[i], x),
    )
}

#[inline(always)]
pub fn mat_t_vec(m: &M3, x: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| m[0][i] * x[0] + m[1][i] * x[1] + m[2][i] * x[2],
    )
}

#[inline(always)]
pub fn transpose(m: &M3) -> M3 {
    array(
        #[inline(always)]
        |i| {
            array(
                #[inline(always)]
                |k| m[k][i],
            )
        },
    )
}

#[inline(always)]
pub fn mat_mul(a: &M3, b: &M3) -> M3 {
    array(
        #[inline(always)]
        |i| mat_t_vec(b, &a[i]),
    )
}

/// `x̃`, eq. (1.1): `x̃ y = x × y`.
#[inline(always)]
pub fn skew(x: &V3) -> M3 {
    [[F::ZERO, -x[2], x[1]], [x[2], F::ZERO, -x[0]], [-x[1], x[0], F::ZERO]]
}

/// `p̃ X`: column k is `p × X[:, k]`.
#[inline(always)]
pub fn skew_mul(p: &V3, x: &M3) -> M3 {
    let cols: M3 = array(
        #[inline(always)]
        |k| cross(p, &[x[0][k], x[1][k], x[2][k]]),
    );
    transpose(&cols)
}

/// A pose over the lanes: `R` row-major, then `p`.
#[derive(Clone, Copy)]
pub struct Poses {
    pub r: [F; 9],
    pub p: V3,
}

impl Poses {
    /// The same constant pose (12 scalars, `R` row-major then `p`) in every lane.
    #[inline(always)]
    fn splat(m: &[f32; 12]) -> Poses {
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
    fn z(&self) -> V3 {
        [self.r[2], self.r[5], self.r[8]]
    }

    /// `Rᵀ x`.
    #[inline(always)]
    fn rotate_back(&self, x: &V3) -> V3 {
        array(
            #[inline(always)]
            |a| self.r[a] * x[0] + self.r[3 + a] * x[1] + self.r[6 + a] * x[2],
        )
    }

    /// `self · M` for a constant pose.
    #[inline(always)]
    fn then_constant(&mut self, m: &[f32; 12]) {
        let h = *self;
        for a in 0..3 {
            let row = [h.r[3 * a], h.r[3 * a + 1], h.r[3 * a + 2]];
            for b in 0..3 {
                self.r[3 * a + b] = row[0] * m[b] + row[1] * m[3 + b] + row[2] * m[6 + b];
            }
            self.p[a] = h.p[a] + row[0] * m[9] + row[1] * m[10] + row[2] * m[11];
        }
    }

    /// `self · Rot(z, θ)`, given `sin θ` and `cos θ`: only the first two columns change.
    #[inline(always)]
    fn then_turn(&mut self, s: F, c: F) {
        for a in 0..3 {
            let (x, y) = (self.r[3 * a], self.r[3 * a + 1]);
            self.r[3 * a] = x * c + y * s;
            self.r[3 * a + 1] = y * c - x * s;
        }
    }

    /// `self · Trans(z, d)`.
    #[inline(always)]
    fn then_slide(&mut self, d: F) {
        for a in 0..3 {
            self.p[a] = self.p[a] + self.r[3 * a + 2] * d;
        }
    }
}

/// Scratch for one block: the coordinates, the joint values of a coupled chain, and Jacobian
/// columns (one per coordinate) until the tip pose is known.
pub struct Block {
    theta: Vec<F>,
    joints: Vec<F>,
    columns: Vec<[F; 6]>,
}

impl Block {
    pub fn new(chain: &FastChain) -> Self {
        let joints = if chain.coupling.is_some() { chain.pitch.len() } else { 0 };
        Self {
            theta: vec![F::ZERO; chain.dof],
            joints: vec![F::ZERO; joints],
            columns: vec![[F::ZERO; 6]; chain.dof],
        }
    }
}

/// The joint values of the coordinates `q`: `θ_j = a_j q[c_j]` into `joints` for a coupled
/// chain ([`crate::model::Chain::joint_values`]), `q` itself otherwise.
#[inline(always)]
pub(super) fn joint_values<'a>(chain: &FastChain, q: &'a [F], joints: &'a mut [F]) -> &'a [F] {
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

// The sine and cosine of shaders/common/trig.wgsl: three-part Cody–Waite reduction to
// [−π/4, π/4], then fdlibm's kernels, the quadrant chosen without branches.
const PIO2_A: f32 = 1.5703125;
const PIO2_B: f32 = 4.837_513e-4;
const PIO2_C: f32 = 7.549_79e-8;
const S: [f32; 6] =
    [-1.666_666_7e-1, 8.333_333e-3, -1.984_127e-4, 2.755_731_4e-6, -2.505_076e-8, 1.589_691e-10];
const C: [f32; 6] =
    [4.166_666_8e-2, -1.388_888_9e-3, 2.480_158_7e-5, -2.755_731_4e-7, 2.087_572_3e-9, -1.135_964_8e-11];

#[inline(always)]
pub fn sincos(x: F) -> (F, F) {
    let (mut s, mut c) = (F::ZERO, F::ZERO);
    for i in 0..LANES {
        let x = x.0[i];
        // Round to nearest by the 1.5·2²³ trick, which vectorises on every x86 level.
        let k = (x * std::f32::consts::FRAC_2_PI + 12_582_912.0) - 12_582_912.0;
        let r = ((x - k * PIO2_A) - k * PIO2_B) - k * PIO2_C;
        let z = r * r;
        let ps = r + r * z * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))));
        let pc =
            1.0 - 0.5 * z + z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
        let quadrant = (k as i32) & 3;
        let (a, b) = if quadrant & 1 != 0 { (pc, ps) } else { (ps, pc) };
        s.0[i] = if quadrant & 2 != 0 { -a } else { a };
        c.0[i] = if (quadrant + 1) & 2 != 0 { -b } else { b };
    }
    (s, c)
}

/// Below this θ² the series of `exp` and `log` take over (prelude_f32.wgsl's `TAYLOR_THETA_SQ`).
pub const TAYLOR_THETA_SQ: f32 = 1e-2;

// Cephes' atanf: the argument reduced to [0, tan(π/8)] through π/4 and π/2, then its odd
// polynomial; within 4 ulp (the reductions round), tested.
const TAN_PI_8: f32 = 0.414_213_57;
const TAN_3PI_8: f32 = 2.414_213_6;
const ATAN_P: [f32; 4] = [8.053_744_5e-2, -1.387_768_6e-1, 1.997_771_1e-1, -3.333_295e-1];

/// `atan2(y, x)` for `y ≥ 0` (an angle in `[0, π]`), without branches.
#[inline(always)]
pub fn atan2_upper(y: F, x: F) -> F {
    let mut out = F::ZERO;
    for l in 0..LANES {
        let (y, x) = (y.0[l], x.0[l]);
        // a = atan(y / |x|) in [0, π/2] from t = y / |x| reduced to [0, tan(π/8)]: near π/2 by
        // −|x| / y, near π/4 by (y − |x|) / (y + |x|), so that no quotient overflows.
        let ax = x.abs();
        let (num, den, base) = if y > TAN_3PI_8 * ax {
            (-ax, y, std::f32::consts::FRAC_PI_2)
        } else if y > TAN_PI_8 * ax {
            (y - ax, y + ax, std::f32::consts::FRAC_PI_4)
        } else {
            (y, ax, 0.0)
        };
        // y = x = 0 gives 0, as atan2 does.
        let t = if den > 0.0 { num / den } else { 0.0 };
        let z = t * t;
        let a = base + (((ATAN_P[0] * z + ATAN_P[1]) * z + ATAN_P[2]) * z + ATAN_P[3]) * z * t + t;
        out.0[l] = if x < 0.0 { std::f32::consts::PI - a } else { a };
    }
    out
}

/// The rotation vector `θ ω̂` of rotations `r` (by rows), as `so3_log` in
/// `shaders/common/lie.wgsl` and [`crate::lie::so3::log`]: `θ / sin θ` times the skew part's
/// `sin θ ω̂`, with its series near 0; where `cos θ ≤ −0.9` the axis from the symmetric part
/// `(R + Rᵀ)/2 = cos θ 1 + (1 − cos θ) ω̂ω̂ᵀ` (its column of the largest diagonal), signed by the
/// skew part. Both are computed in every lane, and each lane keeps its own.
#[inline(always)]
pub fn so3_log(r: &M3) -> V3 {
    let axis_sin = [(r[2][1] - r[1][2]) * 0.5, (r[0][2] - r[2][0]) * 0.5, (r[1][0] - r[0][1]) * 0.5];
    let s = dot(&axis_sin, &axis_sin).map(f32::sqrt);
    let c = ((r[0][0] + r[1][1] + r[2][2] - 1.0) * 0.5).map(|x| x.clamp(-1.0, 1.0));
    let theta = atan2_upper(s, c);
    let t2 = theta * theta;
    let series = F::splat(1.0) + t2 * (1.0 / 6.0) + t2 * t2 * (7.0 / 360.0);
    let scale = F::select(&t2.lt(F::splat(TAYLOR_THETA_SQ)), series, theta / s);
    // Near π: column k of ω̂ω̂ᵀ = ((R + Rᵀ)/2 − c 1)/(1 − c) is ω̂ ω̂_k, ±ω̂ once normalised.
    let k = (F::splat(1.0) - c).map(|x| 1.0 / x);
    let outer: M3 = array(|i| {
        array(|j| {
            let sym = (r[i][j] + r[j][i]) * 0.5;
            if i == j { (sym - c) * k } else { sym * k }
        })
    });
    let (mut col, mut d) = ([outer[0][0], outer[1][0], outer[2][0]], outer[0][0]);
    for (m, row) in outer.iter().enumerate().skip(1) {
        let larger = d.lt(row[m]);
        col = array(|i| F::select(&larger, outer[i][m], col[i]));
        d = F::select(&larger, row[m], d);
    }
    let inv_norm = dot(&col, &col).map(|x| 1.0 / x.sqrt());
    let sign = dot(&col, &axis_sin).map(|x| if x < 0.0 { -1.0 } else { 1.0 });
    let near_pi: [bool; LANES] = array(|l| c.0[l] <= -0.9);
    array(|i| F::select(&near_pi, col[i] * inv_norm * sign * theta, axis_sin[i] * scale))
}

/// The factored product of exponentials over the block ([`crate::kinematics::ZFactors`]), with
/// `column(j, h)` called with `h = exp(S_1 θ_1) ··· exp(S_{j−1} θ_{j−1}) G_j`, just before joint
/// j's factor joins it.
#[inline(always)]
fn poe(chain: &FastChain, thetas: &[F], mut column: impl FnMut(usize, &Poses)) -> Poses {
    let mut h = Poses::splat(&chain.links[0]);
    for (j, (pitch, theta)) in chain.pitch.iter().zip(thetas).enumerate() {
        column(j, &h);
        match pitch {
            Some(pitch) => {
                let (s, c) = sincos(*theta);
                if *pitch != 0.0 {
                    h.then_slide(*theta * *pitch);
                }
                h.then_turn(s, c);
            }
            None => h.then_slide(*theta),
        }
        h.then_constant(&chain.links[j + 1]);
    }
    h
}

#[inline(always)]
fn gather<T: Real>(block: &mut Block, q: &[T], dof: usize, count: usize) {
    for (j, theta) in block.theta.iter_mut().enumerate() {
        for (l, t) in theta.0.iter_mut().enumerate() {
            *t = if l < count { q[l * dof + j].to_f32() } else { 0.0 };
        }
    }
}

/// The first `count` lanes' poses, 12 scalars each (`R` row-major, `p`), `stride` apart.
#[inline(always)]
pub(super) fn store_pose<T: Real>(h: &Poses, out: &mut [T], stride: usize, count: usize) {
    for l in 0..count {
        let o = &mut out[l * stride..l * stride + 12];
        for m in 0..9 {
            o[m] = T::from_f32(h.r[m].0[l]);
        }
        for a in 0..3 {
            o[9 + a] = T::from_f32(h.p[a].0[l]);
        }
    }
}

#[inline(always)]
pub(super) fn fk_block<T: Real>(chain: &FastChain, block: &mut Block, q: &[T], count: usize, out: &mut [T]) {
    let h = block_pose(chain, block, q, count);
    store_pose(&h, out, 12, count);
}

/// The tip poses of a block.
#[inline(always)]
fn block_pose<T: Real>(chain: &FastChain, block: &mut Block, q: &[T], count: usize) -> Poses {
    gather(block, q, chain.dof, count);
    poe(
        chain,
        joint_values(chain, &block.theta, &mut block.joints),
        #[inline(always)]
        |_, _| {},
    )
}

/// The tip poses of a block, and its Jacobian columns in `frame`, left in `block.columns`.
#[inline(always)]
fn block_jacobian<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    frame: Frame,
) -> Poses {
    gather(block, q, chain.dof, count);
    let mut columns = std::mem::take(&mut block.columns);
    let h = space_jacobian(chain, joint_values(chain, &block.theta, &mut block.joints), &mut columns);
    for col in columns.iter_mut() {
        change_frame(col, &h, frame);
    }
    block.columns = columns;
    h
}

#[inline(always)]
pub(super) fn jacobian_block<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    out: &mut [T],
    frame: Frame,
) {
    let h = block_jacobian(chain, block, q, count, frame);
    let stride = 12 + 6 * chain.dof;
    store_pose(&h, out, stride, count);
    for (j, col) in block.columns.iter().enumerate() {
        for l in 0..count {
            let o = &mut out[l * stride + 12 + 6 * j..l * stride + 18 + 6 * j];
            for e in 0..6 {
                o[e] = T::from_f32(col[e].0[l]);
            }
        }
    }
}

/// The first `count` lanes' poses as row-major 4x4 matrices `[[R, p], [0, 1]]`, 16 scalars each.
#[inline(always)]
fn store_matrix<T: Real>(h: &Poses, out: &mut [T], count: usize) {
    for l in 0..count {
        let o = &mut out[16 * l..16 * (l + 1)];
        for r in 0..3 {
            for c in 0..3 {
                o[4 * r + c] = T::from_f32(h.r[3 * r + c].0[l]);
            }
            o[4 * r + 3] = T::from_f32(h.p[r].0[l]);
        }
        o[12..].copy_from_slice(&[T::default(), T::default(), T::default(), T::from_f32(1.0)]);
    }
}

/// [`fk_block`] in the matrix layout.
#[inline(always)]
pub(super) fn fk_matrix_block<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    out: &mut [T],
) {
    let h = block_pose(chain, block, q, count);
    store_matrix(&h, out, count);
}

/// [`jacobian_block`] in the matrix layouts: poses as 4x4 matrices in `poses`, Jacobians as
/// row-major 6 × dof matrices (rows `(ω, v)`) in `jacobians`.
#[inline(always)]
pub(super) fn jacobian_matrix_block<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    poses: &mut [T],
    jacobians: &mut [T],
    frame: Frame,
) {
    let h = block_jacobian(chain, block, q, count, frame);
    store_matrix(&h, poses, count);
    let dof = chain.dof;
    for l in 0..count {
        let o = &mut jacobians[6 * dof * l..6 * dof * (l + 1)];
        for (c, col) in block.columns.iter().enumerate() {
            for r in 0..6 {
                o[r * dof + c] = T::from_f32(col[r].0[l]);
            }
        }
    }
}

/// The tip pose at the joint values `thetas`, and the space Jacobian's columns (2.7), one per
/// coordinate, in `columns`: `Ad_{prefix G_j} Z_j`, from the z axis and origin of
/// `h = prefix G_j`; a coordinate's column gathers `a_j` times those of the joints it drives.
#[inline(always)]
pub(super) fn space_jacobian(chain: &FastChain, thetas: &[F], columns: &mut [[F; 6]]) -> Poses {
    match &chain.coupling {
        None => poe(
            chain,
            thetas,
            #[inline(always)]
            |j, h| columns[j] = space_column(chain, j, h),
        ),
        Some(coupling) => {
            columns.fill([F::ZERO; 6]);
            poe(
                chain,
                thetas,
                #[inline(always)]
                |j, h| {
                    let (c, a) = coupling[j];
                    let col = space_column(chain, j, h);
                    columns[c] = array(|e| columns[c][e] + col[e] * a);
                },
            )
        }
    }
}

/// Joint j's space column from `h = prefix G_j`: `(ẑ, p × ẑ + pitch ẑ)`, or `(0, ẑ)`.
#[inline(always)]
fn space_column(chain: &FastChain, j: usize, h: &Poses) -> [F; 6] {
    let z = h.z();
    match chain.pitch[j] {
        Some(pitch) => {
            let v = cross(&h.p, &z);
            [z[0], z[1], z[2], v[0] + z[0] * pitch, v[1] + z[1] * pitch, v[2] + z[2] * pitch]
        }
        None => [F::ZERO, F::ZERO, F::ZERO, z[0], z[1], z[2]],
    }
}

/// A space column in `frame`, once the tip pose `h` is known.
#[inline(always)]
pub(super) fn change_frame(col: &mut [F; 6], h: &Poses, frame: Frame) {
    let w = [col[0], col[1], col[2]];
    let v = [col[3], col[4], col[5]];
    match frame {
        Frame::Space => {}
        Frame::Body => {
            // Ad_{H⁻¹}: ω ← Rᵀ ω, v ← Rᵀ (v − p × ω).
            let pxw = cross(&h.p, &w);
            let wb = h.rotate_back(&w);
            let vb = h.rotate_back(&[v[0] - pxw[0], v[1] - pxw[1], v[2] - pxw[2]]);
            *col = [wb[0], wb[1], wb[2], vb[0], vb[1], vb[2]];
        }
        Frame::WorldAligned => {
            // v ← v + ω × p.
            let wxp = cross(&w, &h.p);
            for a in 0..3 {
                col[3 + a] = v[a] + wxp[a];
            }
        }
    }
}

/// The tip pose and the world-aligned Jacobian of a block, the Jacobian by rows as the
/// workspace measures take it (`rows[a * dof + j]` = entry `a` of column `j`): the fused
/// study's first half, without a trip through memory in the output layout.
#[inline(always)]
pub(super) fn world_jacobian_rows(
    chain: &FastChain,
    block: &mut Block,
    q: &[f64],
    count: usize,
    rows: &mut [F],
) -> Poses {
    let h = block_jacobian(chain, block, q, count, Frame::WorldAligned);
    for (j, col) in block.columns.iter().enumerate() {
        for (a, x) in col.iter().enumerate() {
            rows[a * chain.dof + j] = *x;
        }
    }
    h
}

/// The instruction sets the fast path is compiled for, best first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Simd {
    Baseline,
    Avx2,
    Avx512,
}

impl Simd {
    pub fn name(self) -> &'static str {
        match self {
            Simd::Baseline => "baseline",
            Simd::Avx2 => "avx2",
            Simd::Avx512 => "avx512",
        }
    }

    /// The best this CPU has, capped by `SCREWBATCH_SIMD` (`avx512`, `avx2` or `baseline`: to
    /// compare at another vector width, e.g. lavapipe's 256 bits).
    pub fn chosen() -> Simd {
        static CHOSEN: std::sync::OnceLock<Simd> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            #[allow(unused_mut)]
            let mut best = Simd::Baseline;
            #[cfg(target_arch = "x86_64")]
            {
                if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                    best = Simd::Avx2;
                }
                if std::is_x86_feature_detected!("avx512f") {
                    best = Simd::Avx512;
                }
            }
            let cap = match std::env::var("SCREWBATCH_SIMD").as_deref() {
                Ok("baseline") => Simd::Baseline,
                Ok("avx2") => Simd::Avx2,
                _ => Simd::Avx512,
            };
            best.min(cap)
        })
    }
}

/// Runs `f` compiled for the instruction set of [`Simd::chosen`] (AVX-512, AVX2 with FMA, or
/// the baseline). `f` must be an `#[inline(always)]` closure over `#[inline(always)]` code, so
/// that all of it is inlined into, and compiled for, that instruction set.
#[inline(always)]
pub fn with_best_simd<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f")]
        fn avx512<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        #[target_feature(enable = "avx2,fma")]
        fn avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        match Simd::chosen() {
            // SAFETY: Simd::chosen found AVX-512F on this CPU.
            Simd::Avx512 => return unsafe { avx512(f) },
            // SAFETY: Simd::chosen found AVX2 and FMA on this CPU.
            Simd::Avx2 => return unsafe { avx2(f) },
            Simd::Baseline => {}
        }
    }
    f()
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Vector3};
    use proptest::prelude::*;

    use super::{F, LANES, M3, array, atan2_upper, so3_log};
    use crate::lie::so3;

    /// Units in the last place of `x` as an f32.
    fn ulp(x: f64) -> f64 {
        let x = (x as f32).abs();
        f64::from(f32::from_bits(x.to_bits() + 1) - x)
    }

    proptest! {
        /// Within 4 ulp of the f64 `atan2` of the same f32 arguments, over the whole upper
        /// half-plane: both axes, the origin, and magnitudes from 1e-30 to 1e30.
        #[test]
        fn atan2_upper_is_within_4_ulp(
            pairs in prop::collection::vec(
                (prop_oneof![Just(0.0f32), 1e-30f32..1e30, 0.0f32..2.0], prop_oneof![Just(0.0f32), -2.0f32..2.0, -1e30f32..1e30]),
                LANES,
            )
        ) {
            let y = F(array(|l| pairs[l].0));
            let x = F(array(|l| pairs[l].1));
            let a = atan2_upper(y, x);
            for (&(yl, xl), al) in pairs.iter().zip(a.0) {
                let exact = f64::from(yl).atan2(f64::from(xl));
                let err = (f64::from(al) - exact).abs();
                prop_assert!(err <= 4.0 * ulp(exact), "atan2({yl}, {xl}) = {al} against {exact}: {err:e}");
            }
        }

        /// The log of f32 rotations against the reference's log of the same entries: θ from 0 to
        /// π, near 0 (the series) and near π (the axis from the symmetric part), 2e-6 rad. Within
        /// 1e-5 of π, where ±ω are both logs and rounding picks one, either sign.
        #[test]
        fn so3_log_follows_the_reference(
            rotations in prop::collection::vec(
                (
                    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
                    prop_oneof![0.0..std::f64::consts::PI, 0.0..1e-3, Just(0.0), (0.0..1e-3).prop_map(|d| std::f64::consts::PI - d), Just(std::f64::consts::PI)],
                ),
                LANES,
            )
        ) {
            let mats: Vec<Matrix3<f64>> = rotations
                .iter()
                .map(|&((x, y, z), theta)| {
                    let axis = Vector3::new(x, y, z);
                    let axis = if axis.norm() > 1e-3 { axis.normalize() } else { Vector3::z() };
                    so3::exp(&(axis * theta)).map(|v| f64::from(v as f32))
                })
                .collect();
            let r: M3 = array(|i| array(|k| F(array(|l| mats[l][(i, k)] as f32))));
            let w = so3_log(&r);
            for (l, m) in mats.iter().enumerate() {
                let expected = so3::log(m);
                let got = Vector3::new(f64::from(w[0].0[l]), f64::from(w[1].0[l]), f64::from(w[2].0[l]));
                let err = if std::f64::consts::PI - expected.norm() < 1e-5 {
                    (got - expected).norm().min((got + expected).norm())
                } else {
                    (got - expected).norm()
                };
                prop_assert!(err <= 2e-6, "θ = {}: {got} against {expected}: {err:e}", expected.norm());
            }
        }
    }
}
