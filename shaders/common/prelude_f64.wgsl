// Precision prelude, f64 (adapters with SHADER_F64). See prelude_f32.wgsl.
alias real = f64;

// Series to the θ⁴ term below θ² = 1e-4: truncation θ⁶/5040 ≈ 2e-16 relative, as on the CPU.
const TAYLOR_THETA_SQ: real = 1e-4;

// fdlibm's pio2_1 (33 bits, so k·HI is exact) and pio2_1t.
const PIO2_HI: real = 1.57079632673412561417e+00;
const PIO2_LO: real = 6.07710050650619224932e-11;
// Two Newton steps take the f32 atan2 seed (error ~1e-7) to f64 rounding.
const ATAN_NEWTON_STEPS: u32 = 2u;
