//! Sine, cosine and arctangent over the lanes, as `shaders/common/trig.wgsl`.

use super::{F, LANES};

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

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::super::{F, LANES, array};
    use super::*;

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
    }
}
