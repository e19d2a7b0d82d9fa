// Our own sine, cosine and arctangent, in `real` precision, so that accuracy does not depend on
// the driver.
// (f64 sin/cos are not in GLSL.std.450: lavapipe compiles them and returns 0. The WGSL spec
// promises only 2^-11 absolute error for f32 sin/cos on [−π, π].)
//
// Cody–Waite reduction to r ∈ [−π/4, π/4], x = k π/2 + r, then fdlibm's minimax kernels
// (__kernel_sin, __kernel_cos), accurate to about 1 ulp in f64.

const SIN_S1 = -1.66666666666666324348e-01;
const SIN_S2 = 8.33333333332248946124e-03;
const SIN_S3 = -1.98412698298579493134e-04;
const SIN_S4 = 2.75573137070700676789e-06;
const SIN_S5 = -2.50507602534068634195e-08;
const SIN_S6 = 1.58969099521155010221e-10;
const COS_C1 = 4.16666666666666019037e-02;
const COS_C2 = -1.38888888888741095749e-03;
const COS_C3 = 2.48015872894767294178e-05;
const COS_C4 = -2.75573143513906633035e-07;
const COS_C5 = 2.08757232129817482790e-09;
const COS_C6 = -1.13596475577881948265e-11;
const TWO_OVER_PI = 0.636619772367581343076;

// (sin x, cos x).
fn sincos(x: real) -> vec2<real> {
    let k = round(x * real(TWO_OVER_PI));
    // No fma: a driver may not fuse it, and each product here is exact anyway.
    let r = ((x - k * PIO2_A) - k * PIO2_B) - k * PIO2_C;
    let z = r * r;
    let s = r + r * z * (real(SIN_S1) + z * (real(SIN_S2) + z * (real(SIN_S3) + z * (real(SIN_S4)
        + z * (real(SIN_S5) + z * real(SIN_S6))))));
    let c = real(1.0) - real(0.5) * z + z * z * (real(COS_C1) + z * (real(COS_C2) + z * (real(COS_C3)
        + z * (real(COS_C4) + z * (real(COS_C5) + z * real(COS_C6))))));
    // The quadrant picks and signs by select, not by a switch: a branch per lane would make the
    // rest of the kernel divergent on a SIMD driver such as lavapipe. The quadrant is k mod 4 in
    // `real`, exact for |k| < 2²⁴ (every step is an integer or a power-of-two scaling of one),
    // not `i32(k) & 3`: WGSL's conversion saturates, and Mesa 25's lavapipe does that one lane at
    // a time (a convert, two compares and two moves per lane and joint, a fifth of FK's code).
    // The fast path reads the same quadrant from its rounder's bits (src/fast/lanes/trig.rs).
    let quadrant = k - real(4.0) * floor(k * real(0.25));
    let odd = abs(quadrant - real(2.0)) == real(1.0);  // 1 or 3
    let sin_part = select(s, c, odd);
    let cos_part = select(c, s, odd);
    return vec2<real>(select(sin_part, -sin_part, quadrant >= real(2.0)),  // 2 or 3
                      select(cos_part, -cos_part, abs(quadrant - real(1.5)) < real(1.0)));  // 1 or 2
}

// Cephes' atanf in f32, the twin of atan2_upper_one in src/fast/lanes/trig.rs operation for
// operation (and its constants the same f32s), so that a CPU and a driver that rounds each
// operation alike agree to the bit: atan2(y, x) for y ≥ 0, the argument reduced to
// [0, tan(π/8)] through π/4 and π/2 (so that no quotient overflows), then its odd polynomial.
const TAN_PI_8: f32 = 0.41421356237309503;
const TAN_3PI_8: f32 = 2.414213562373095;
const ATAN_P0: f32 = 8.05374449538e-2;
const ATAN_P1: f32 = -1.38776856032e-1;
const ATAN_P2: f32 = 1.99777106478e-1;
const ATAN_P3: f32 = -3.33329491539e-1;
const FRAC_PI_2_F32: f32 = 1.5707963267948966;
const FRAC_PI_4_F32: f32 = 0.7853981633974483;
const PI_F32: f32 = 3.141592653589793;

fn atan2_upper_f32(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    var num = y;
    var den = ax;
    var base = 0.0;
    if (y > TAN_3PI_8 * ax) {
        num = -ax;
        den = y;
        base = FRAC_PI_2_F32;
    } else if (y > TAN_PI_8 * ax) {
        num = y - ax;
        den = y + ax;
        base = FRAC_PI_4_F32;
    }
    // y = x = 0 gives 0, as atan2 does.
    let t = select(0.0, num / den, den > 0.0);
    let z = t * t;
    let a = base + (((ATAN_P0 * z + ATAN_P1) * z + ATAN_P2) * z + ATAN_P3) * z * t + t;
    return select(a, PI_F32 - a, x < 0.0);
}

// atan2(y, x) over the whole plane, within 4 ulp: atan2_upper_f32 of |y|, negated below the x
// axis (atan2_one in src/fast/lanes/trig.rs).
fn atan2_f32(y: f32, x: f32) -> f32 {
    let a = atan2_upper_f32(abs(y), x);
    return select(a, -a, y < 0.0);
}

// atan2(y, x) in `real`: atan2_f32 as a seed, then Newton steps on y cos θ − x sin θ = 0 with
// our own sincos (ATAN_NEWTON_STEPS, from the prelude: 0 in f32, 2 in f64).
fn atan2_real(y: real, x: real) -> real {
    var theta = real(atan2_f32(f32(y), f32(x)));
    for (var step = 0u; step < ATAN_NEWTON_STEPS; step++) {
        let sc = sincos(theta);
        theta += (y * sc.y - x * sc.x) / (y * sc.x + x * sc.y);
    }
    return theta;
}
