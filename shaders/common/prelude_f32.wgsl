// Precision prelude, f32. Every shader names its scalar `real`; the f64 build swaps this file
// for prelude_f64.wgsl. One formula, two precisions.
alias real = f32;

// Below this θ² the exp/log coefficients use their Taylor series (to the θ⁴ term): the
// truncation there is θ⁶/5040 ≈ 2e-10 relative, far below f32 rounding.
const TAYLOR_THETA_SQ: real = 1e-2;

// π/2 split for Cody–Waite range reduction: HI is the f32 nearest to π/2, LO the remainder.
const PIO2_HI: real = 1.5707963705062866;
const PIO2_LO: real = -4.371139000186243e-8;
// Newton steps that refine the f32 atan2 seed: none is needed in f32.
const ATAN_NEWTON_STEPS: u32 = 0u;
