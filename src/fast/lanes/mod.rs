//! One block of [`LANES`] configurations, structure of arrays: every scalar is an [`F`], an
//! array over the lanes whose operations loop over the lanes innermost, so that the compiler
//! vectorises them.
//!
//! This file holds the lane type and the choice of instruction set; `algebra` the 3×3 lane
//! algebra, `trig` the sine, cosine and arctangent, `lie` the exponentials and logs of
//! SO(3) and SE(3), `poses` the poses and the per-block scratch, `kernels` the forward
//! kinematics and Jacobian kernels.

mod algebra;
mod kernels;
mod lie;
mod poses;
mod trig;

pub use algebra::*;
pub(in crate::fast) use kernels::*;
pub use lie::*;
pub use poses::*;
pub use trig::*;

use std::ops::{Add, Div, Mul, Neg, Sub};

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
/// memory, at half the speed of the whole step. The closures given to it in the integrators and
/// the chain dynamics are `#[inline(always)]` too: the bodies ran 2.6x faster so, and the chain
/// dynamics, where `perf` showed their closures out of line, faster with the FMA of their
/// rotations (BENCHMARKS.md: the log's entries on `lanes::array` and on the fast path's chain
/// dynamics). In IK LLVM still decides.
#[inline(always)]
pub fn array<T: Copy + Default, const N: usize>(f: impl Fn(usize) -> T) -> [T; N] {
    let mut out = [T::default(); N];
    for (i, x) in out.iter_mut().enumerate() {
        *x = f(i);
    }
    out
}

/// Every scalar of `x` in every lane, `[F::splat(x[0]), …]`, always inlined: `[T; N]::map` is
/// not, and LLVM has left it out of line in some builds (with a copy of its output), where ABA
/// then ran at half speed end to end (BENCHMARKS.md: the log's entry on ABA's maps).
#[inline(always)]
pub fn splat_all<const N: usize>(x: &[f32; N]) -> [F; N] {
    array(
        #[inline(always)]
        |i| F::splat(x[i]),
    )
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
            // Lane by lane with a splat, not through `map`'s closure, which LLVM may leave out
            // of line, outside `with_best_simd`'s instruction set.
            #[inline(always)]
            fn $f(self, o: f32) -> F {
                self $op F::splat(o)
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
    /// `self · b + c` in one rounding, lane by lane: one FMA instruction where
    /// [`with_best_simd`] runs with FMA (AVX2, AVX-512), a library call per lane in the baseline.
    #[inline(always)]
    pub fn mul_add(self, b: F, c: F) -> F {
        let mut out = self;
        for l in 0..LANES {
            out.0[l] = self.0[l].mul_add(b.0[l], c.0[l]);
        }
        out
    }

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
    with_simd_up_to(Simd::Avx512, f)
}

/// [`with_best_simd`], at most at `cap`: for a kernel that runs faster compiled for a narrower
/// instruction set (CRBA: AVX2 on a machine with AVX-512).
#[inline(always)]
pub fn with_simd_up_to<R>(cap: Simd, f: impl FnOnce() -> R) -> R {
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
        match Simd::chosen().min(cap) {
            // SAFETY: Simd::chosen found AVX-512F on this CPU.
            Simd::Avx512 => return unsafe { avx512(f) },
            // SAFETY: Simd::chosen found AVX2 and FMA on this CPU (AVX-512 implies neither, so
            // a capped AVX-512 machine is checked for them too).
            Simd::Avx2 if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") => {
                return unsafe { avx2(f) };
            }
            _ => {}
        }
    }
    let _ = cap;
    f()
}
