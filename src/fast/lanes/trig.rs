//! Sine, cosine and arctangent over the lanes, as `shaders/common/trig.wgsl`.

use super::{F, LANES};

// The sine and cosine of shaders/common/trig.wgsl: three-part Cody–Waite reduction to
// [−π/4, π/4], then fdlibm's kernels, the quadrant chosen without branches.
// The constants are the shader's literals rounded to f32 as the shader compiler rounds them
// (the nearest f32 to the f64 literal), so that the two kernels compute alike bit for bit.
const PIO2_A: f32 = 1.5703125;
const PIO2_B: f32 = 4.837512969970703125e-4_f64 as f32;
const PIO2_C: f32 = 7.54978995489188216e-8_f64 as f32;
const S: [f32; 6] = [
    -1.66666666666666324348e-01_f64 as f32,
    8.33333333332248946124e-03_f64 as f32,
    -1.98412698298579493134e-04_f64 as f32,
    2.75573137070700676789e-06_f64 as f32,
    -2.50507602534068634195e-08_f64 as f32,
    1.58969099521155010221e-10_f64 as f32,
];
const C: [f32; 6] = [
    4.16666666666666019037e-02_f64 as f32,
    -1.38888888888741095749e-03_f64 as f32,
    2.48015872894767294178e-05_f64 as f32,
    -2.75573143513906633035e-07_f64 as f32,
    2.08757232129817482790e-09_f64 as f32,
    -1.13596475577881948265e-11_f64 as f32,
];

/// 1.5·2²³: `x + ROUNDER − ROUNDER` rounds `x` to the nearest integer (ties to even, as WGSL's
/// `round`) for `|x| < 2²²`, and `x + ROUNDER` holds that integer in its low mantissa bits.
const ROUNDER: f32 = 12_582_912.0;

/// The shader's quadrant, `k mod 4` for `k = shifted − ROUNDER`, read from the bits of `shifted`
/// (whose mantissa is `2²² + k`, and 2²² ≡ 0 mod 4) instead of by a conversion: Rust's
/// saturating `k as i32` did not vectorise (a compare, a convert and two moves per lane on
/// AVX-512). Equal for `|k| < 2²²`, that is `|x| < 2²² π/2 ≈ 6.6e6` rad; beyond, where the
/// reduction has lost all precision anyway, the two may differ. `quadrant(ROUNDER − 1) = 3`.
#[inline(always)]
fn quadrant(shifted: f32) -> i32 {
    (shifted.to_bits() & 3) as i32
}

#[inline(always)]
pub fn sincos(x: F) -> (F, F) {
    let (mut s, mut c) = (F::ZERO, F::ZERO);
    for i in 0..LANES {
        let x = x.0[i];
        // Round to nearest by the 1.5·2²³ trick, which vectorises on every x86 level.
        let shifted = x * std::f32::consts::FRAC_2_PI + ROUNDER;
        let k = shifted - ROUNDER;
        let r = ((x - k * PIO2_A) - k * PIO2_B) - k * PIO2_C;
        let z = r * r;
        let ps = r + r * z * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))));
        let pc =
            1.0 - 0.5 * z + z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
        let quadrant = quadrant(shifted);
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
// (f64 literals rounded to f32, as the shader's are.)
const TAN_PI_8: f32 = 0.41421356237309503_f64 as f32;
const TAN_3PI_8: f32 = 2.414213562373095_f64 as f32;
const ATAN_P: [f32; 4] = [
    8.05374449538e-2_f64 as f32,
    -1.38776856032e-1_f64 as f32,
    1.99777106478e-1_f64 as f32,
    -3.33329491539e-1_f64 as f32,
];
const FRAC_PI_2: f32 = std::f64::consts::FRAC_PI_2 as f32;
const FRAC_PI_4: f32 = std::f64::consts::FRAC_PI_4 as f32;
const PI: f32 = std::f64::consts::PI as f32;

/// `atan2(y, x)` for `y ≥ 0` (an angle in `[0, π]`), one value, without branches: the twin of
/// `atan2_upper_f32` in `shaders/common/trig.wgsl`, operation for operation. Within 4 ulp
/// (tested below); `atan2_upper_one(0, 0) = 0`.
#[inline(always)]
pub fn atan2_upper_one(y: f32, x: f32) -> f32 {
    // a = atan(y / |x|) in [0, π/2] from t = y / |x| reduced to [0, tan(π/8)]: near π/2 by
    // −|x| / y, near π/4 by (y − |x|) / (y + |x|), so that no quotient overflows.
    let ax = x.abs();
    let (num, den, base) = if y > TAN_3PI_8 * ax {
        (-ax, y, FRAC_PI_2)
    } else if y > TAN_PI_8 * ax {
        (y - ax, y + ax, FRAC_PI_4)
    } else {
        (y, ax, 0.0)
    };
    // y = x = 0 gives 0, as atan2 does.
    let t = if den > 0.0 { num / den } else { 0.0 };
    let z = t * t;
    let a = base + (((ATAN_P[0] * z + ATAN_P[1]) * z + ATAN_P[2]) * z + ATAN_P[3]) * z * t + t;
    if x < 0.0 { PI - a } else { a }
}

/// `atan2(y, x)` over the whole plane, one value: [`atan2_upper_one`] of `|y|`, negated below
/// the x axis (`atan2_f32` in `shaders/common/trig.wgsl`): `atan2_one(−1, −1) ≈ −3π/4`.
#[inline(always)]
pub fn atan2_one(y: f32, x: f32) -> f32 {
    let a = atan2_upper_one(y.abs(), x);
    if y < 0.0 { -a } else { a }
}

/// [`atan2_upper_one`] over the lanes.
#[inline(always)]
pub fn atan2_upper(y: F, x: F) -> F {
    F(super::array(
        #[inline(always)]
        |l| atan2_upper_one(y.0[l], x.0[l]),
    ))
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

    /// The quadrant from the bits is the shader's `round(k) mod 4`, for `k` of either sign,
    /// at and between the integers, up to the range the doc comment states.
    #[test]
    fn quadrant_from_bits_is_the_rounded_integers() {
        let mut ks: Vec<f32> = (-40..40).map(|i| i as f32 * 0.25).collect();
        ks.extend([4_194_303.0, -4_194_303.0, 4_194_302.5, 1_000_001.0, -1_000_001.0, 1e-30, -1e-30]);
        for k in ks {
            let shifted = k + ROUNDER;
            assert_eq!(shifted - ROUNDER, k.round_ties_even(), "{k}");
            assert_eq!(quadrant(shifted), (k.round_ties_even() as i32) & 3, "{k}");
        }
    }

    /// The sine and cosine against f64 `std` over the ranges of the GPU test
    /// (`our_sincos_is_accurate_whatever_the_driver`): a joint's range and a few turns either
    /// side, [−4π, 4π], on a grid of 2^20 points; a continuous joint turned up to ±1000 rad; and each
    /// residue of k mod 4 near k = ±400 quarter turns. fdlibm's kernels after an exact reduction
    /// err by about 1.5 ulp of the result (measured 9.1e-8, where values in [½, 1) have an ulp of
    /// 6e-8); the bound, 1e-7, is that and a margin, and the GPU's is 1.5e-7 (a driver may
    /// round the same operations otherwise). The computation is IEEE f32 without contraction,
    /// the same on every machine. One of the polynomials' terms with its sign turned, a change
    /// of under one ulp, measured 1.4e-7.
    #[test]
    fn sincos_is_within_1e_7_of_f64() {
        let grid = (0..1 << 20).map(|i| (i as f64 / f64::from(1 << 19) - 1.0) * 4.0 * std::f64::consts::PI);
        let turned = (0..1 << 14).map(|i| (i as f64 / f64::from(1 << 13) - 1.0) * 1000.0);
        let near_400 = (-404..=404)
            .filter(|k: &i32| k.abs() >= 400)
            .map(|k| f64::from(k) * std::f64::consts::FRAC_PI_2 + 0.3);
        let special = [
            0.0,
            1e-8,
            -1e-30,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
        ];
        let x: Vec<f32> = grid.chain(turned).chain(near_400).chain(special).map(|x| x as f32).collect();
        let mut worst = (0.0f64, 0.0f32);
        for chunk in x.chunks(LANES) {
            let lanes = F(array(|l| chunk.get(l).copied().unwrap_or(0.0)));
            let (s, c) = sincos(lanes);
            for (l, &xl) in chunk.iter().enumerate() {
                let (es, ec) = f64::from(xl).sin_cos();
                let err = (f64::from(s.0[l]) - es).abs().max((f64::from(c.0[l]) - ec).abs());
                if err > worst.0 {
                    worst = (err, xl);
                }
            }
        }
        eprintln!("fast sincos: worst error {:e} at x = {}", worst.0, worst.1);
        assert!(worst.0 <= 1e-7, "sincos({}) errs by {:e}", worst.1, worst.0);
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
