//! One block of [`LANES`] configurations, structure of arrays: every quantity is an array over
//! the lanes, and every loop runs over the lanes innermost, so that the compiler vectorises it.

use super::{FastChain, JointConstants};
use crate::kinematics::Frame;

/// Configurations per block: one AVX-512 register of f32, two of AVX2.
pub const LANES: usize = 16;

type L = [f32; LANES];

/// A pose over the lanes: `R` row-major, then `p`.
#[derive(Clone, Copy)]
struct Poses {
    r: [L; 9],
    p: [L; 3],
}

/// Scratch for one block: joint values, and Jacobian columns until the tip pose is known.
pub struct Block {
    theta: Vec<L>,
    columns: Vec<[L; 6]>,
}

impl Block {
    pub fn new(dof: usize) -> Self {
        Self { theta: vec![[0.0; LANES]; dof], columns: vec![[[0.0; LANES]; 6]; dof] }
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
fn sincos(x: &L) -> (L, L) {
    let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
    for i in 0..LANES {
        // Round to nearest by the 1.5·2²³ trick, which vectorises on every x86 level.
        let k = (x[i] * std::f32::consts::FRAC_2_PI + 12_582_912.0) - 12_582_912.0;
        let r = ((x[i] - k * PIO2_A) - k * PIO2_B) - k * PIO2_C;
        let z = r * r;
        let ps = r + r * z * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))));
        let pc =
            1.0 - 0.5 * z + z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
        let quadrant = (k as i32) & 3;
        let (a, b) = if quadrant & 1 != 0 { (pc, ps) } else { (ps, pc) };
        s[i] = if quadrant & 2 != 0 { -a } else { a };
        c[i] = if (quadrant + 1) & 2 != 0 { -b } else { b };
    }
    (s, c)
}

/// `exp(S θ)` over the lanes for a unit screw (see the module docs of `fast`).
#[inline(always)]
fn joint_exp(j: &JointConstants, theta: &L) -> Poses {
    let mut e = Poses { r: [[0.0; LANES]; 9], p: [[0.0; LANES]; 3] };
    if !j.revolute {
        for a in 0..3 {
            e.r[4 * a] = [1.0; LANES];
            for l in 0..LANES {
                e.p[a][l] = theta[l] * j.v[a];
            }
        }
        return e;
    }
    let (s, c) = sincos(theta);
    for m in 0..9 {
        let id = if m % 4 == 0 { 1.0 } else { 0.0 };
        for l in 0..LANES {
            e.r[m][l] = id + s[l] * j.k[m] + (1.0 - c[l]) * j.k2[m];
        }
    }
    for a in 0..3 {
        for l in 0..LANES {
            e.p[a][l] = theta[l] * j.v[a] + (1.0 - c[l]) * j.kv[a] + (theta[l] - s[l]) * j.k2v[a];
        }
    }
    e
}

/// `h ← h · e`, lane by lane.
#[inline(always)]
fn compose(h: &mut Poses, e: &Poses) {
    let mut r = [[0.0; LANES]; 9];
    let mut p = h.p;
    for a in 0..3 {
        for b in 0..3 {
            for k in 0..3 {
                for l in 0..LANES {
                    r[3 * a + b][l] += h.r[3 * a + k][l] * e.r[3 * k + b][l];
                }
            }
        }
        for k in 0..3 {
            for l in 0..LANES {
                p[a][l] += h.r[3 * a + k][l] * e.p[k][l];
            }
        }
    }
    h.r = r;
    h.p = p;
}

/// `h ← h · M` for a constant pose.
#[inline(always)]
fn compose_constant(h: &mut Poses, m: &[f32; 12]) {
    let mut e = Poses { r: [[0.0; LANES]; 9], p: [[0.0; LANES]; 3] };
    for i in 0..9 {
        e.r[i] = [m[i]; LANES];
    }
    for a in 0..3 {
        e.p[a] = [m[9 + a]; LANES];
    }
    compose(h, &e);
}

fn identity() -> Poses {
    let mut h = Poses { r: [[0.0; LANES]; 9], p: [[0.0; LANES]; 3] };
    for a in 0..3 {
        h.r[4 * a] = [1.0; LANES];
    }
    h
}

#[inline(always)]
fn gather(block: &mut Block, q: &[f64], dof: usize, count: usize) {
    for (j, theta) in block.theta.iter_mut().enumerate() {
        for (l, t) in theta.iter_mut().enumerate() {
            *t = if l < count { q[l * dof + j] as f32 } else { 0.0 };
        }
    }
}

#[inline(always)]
fn store_pose(h: &Poses, out: &mut [f64], stride: usize, count: usize) {
    for l in 0..count {
        let o = &mut out[l * stride..l * stride + 12];
        for m in 0..9 {
            o[m] = f64::from(h.r[m][l]);
        }
        for a in 0..3 {
            o[9 + a] = f64::from(h.p[a][l]);
        }
    }
}

/// The product of exponentials over the block, eq. (2.3), with `column(j, prefix)` called
/// before joint j's factor joins the prefix.
#[inline(always)]
fn poe(chain: &FastChain, block: &Block, mut column: impl FnMut(usize, &Poses)) -> Poses {
    let mut h = identity();
    for (j, joint) in chain.joints.iter().enumerate() {
        column(j, &h);
        compose(&mut h, &joint_exp(joint, &block.theta[j]));
    }
    compose_constant(&mut h, &chain.home);
    h
}

#[inline(always)]
pub(super) fn fk_block(chain: &FastChain, block: &mut Block, q: &[f64], count: usize, out: &mut [f64]) {
    gather(block, q, chain.dof, count);
    let h = poe(chain, block, |_, _| {});
    store_pose(&h, out, 12, count);
}

#[inline(always)]
fn cross(a: &[L; 3], b: &[L; 3]) -> [L; 3] {
    let mut c = [[0.0; LANES]; 3];
    for l in 0..LANES {
        c[0][l] = a[1][l] * b[2][l] - a[2][l] * b[1][l];
        c[1][l] = a[2][l] * b[0][l] - a[0][l] * b[2][l];
        c[2][l] = a[0][l] * b[1][l] - a[1][l] * b[0][l];
    }
    c
}

#[inline(always)]
pub(super) fn jacobian_block(
    chain: &FastChain,
    block: &mut Block,
    q: &[f64],
    count: usize,
    out: &mut [f64],
    frame: Frame,
) {
    gather(block, q, chain.dof, count);
    let mut columns = std::mem::take(&mut block.columns);
    // Space columns (2.7): Ad_prefix S_j, i.e. ω = R ω̂, v = p × ω + R v.
    let h = poe(chain, block, |j, prefix| {
        let joint = &chain.joints[j];
        let mut w = [[0.0; LANES]; 3];
        let mut rv = [[0.0; LANES]; 3];
        for a in 0..3 {
            for k in 0..3 {
                for l in 0..LANES {
                    w[a][l] += prefix.r[3 * a + k][l] * joint.w[k];
                    rv[a][l] += prefix.r[3 * a + k][l] * joint.v[k];
                }
            }
        }
        let pxw = cross(&prefix.p, &w);
        for a in 0..3 {
            columns[j][a] = w[a];
            for l in 0..LANES {
                columns[j][3 + a][l] = pxw[a][l] + rv[a][l];
            }
        }
    });
    let stride = 12 + 6 * chain.dof;
    store_pose(&h, out, stride, count);
    for (j, col) in columns.iter_mut().enumerate() {
        let w = [col[0], col[1], col[2]];
        let v = [col[3], col[4], col[5]];
        match frame {
            Frame::Space => {}
            Frame::Body => {
                // Ad_{H⁻¹}: ω ← Rᵀ ω, v ← Rᵀ (v − p × ω).
                let pxw = cross(&h.p, &w);
                for a in 0..3 {
                    col[a] = [0.0; LANES];
                    col[3 + a] = [0.0; LANES];
                    for k in 0..3 {
                        for l in 0..LANES {
                            col[a][l] += h.r[3 * k + a][l] * w[k][l];
                            col[3 + a][l] += h.r[3 * k + a][l] * (v[k][l] - pxw[k][l]);
                        }
                    }
                }
            }
            Frame::WorldAligned => {
                // v ← v + ω × p.
                let wxp = cross(&w, &h.p);
                for a in 0..3 {
                    for l in 0..LANES {
                        col[3 + a][l] = v[a][l] + wxp[a][l];
                    }
                }
            }
        }
        for l in 0..count {
            let o = &mut out[l * stride + 12 + 6 * j..l * stride + 18 + 6 * j];
            for e in 0..6 {
                o[e] = f64::from(col[e][l]);
            }
        }
    }
    block.columns = columns;
}

/// Runs `$block` compiled for the best instruction set found at run time.
macro_rules! dispatch {
    ($name:ident, $block:ident, ($($arg:ident: $ty:ty),*)) => {
        pub(super) fn $name(chain: &FastChain, block: &mut Block, q: &[f64], count: usize, out: &mut [f64] $(, $arg: $ty)*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                fn avx512(chain: &FastChain, block: &mut Block, q: &[f64], count: usize, out: &mut [f64] $(, $arg: $ty)*) {
                    $block(chain, block, q, count, out $(, $arg)*)
                }
                #[target_feature(enable = "avx2,fma")]
                fn avx2(chain: &FastChain, block: &mut Block, q: &[f64], count: usize, out: &mut [f64] $(, $arg: $ty)*) {
                    $block(chain, block, q, count, out $(, $arg)*)
                }
                if std::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has AVX-512F, checked just above.
                    return unsafe { avx512(chain, block, q, count, out $(, $arg)*) };
                }
                if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                    // SAFETY: the CPU has AVX2 and FMA, checked just above.
                    return unsafe { avx2(chain, block, q, count, out $(, $arg)*) };
                }
            }
            $block(chain, block, q, count, out $(, $arg)*)
        }
    };
}

dispatch!(dispatch_fk, fk_block, ());
dispatch!(dispatch_jacobian, jacobian_block, (frame: Frame));
