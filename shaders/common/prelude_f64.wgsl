// Precision prelude, f64 (adapters with SHADER_F64). See prelude_f32.wgsl.
alias real = f64;

// Series to the θ⁴ term below θ² = 1e-4: truncation θ⁶/5040 ≈ 2e-16 relative, as on the CPU.
const TAYLOR_THETA_SQ: real = 1e-4;
// The unit roundoff: 2⁻⁵².
const EPSILON: real = 2.220446049250313e-16;

// π/2 in three parts: fdlibm's pio2_1 and pio2_2 (33 bits each, so k·A and k·B are exact)
// and pio2_2t.
const PIO2_A: real = 1.57079632673412561417e+00;
const PIO2_B: real = 6.07710050630396597660e-11;
const PIO2_C: real = 2.02226624879595063154e-21;
// Two Newton steps take the f32 atan2 seed (error ~1e-7) to f64 rounding.
const ATAN_NEWTON_STEPS: u32 = 2u;
