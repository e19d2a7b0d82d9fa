// Precision prelude, f32. Every shader names its scalar `real`; the f64 build swaps this file
// for prelude_f64.wgsl. One formula, two precisions.
alias real = f32;

// Below this θ² the exp/log coefficients use their Taylor series (to the θ⁴ term): the
// truncation there is θ⁶/5040 ≈ 2e-10 relative, far below f32 rounding.
const TAYLOR_THETA_SQ: real = 1e-2;
// The unit roundoff: 2⁻²³.
const EPSILON: real = 1.1920928955078125e-7;

// π/2 in three parts for Cody–Waite reduction (Cephes' sinf constants, doubled): A and B have
// few enough bits that k·A and k·B are exact in f32 for the k of any joint angle.
const PIO2_A: real = 1.5703125;
const PIO2_B: real = 4.837512969970703125e-4;
const PIO2_C: real = 7.54978995489188216e-8;
// Newton steps that refine the f32 atan2 seed: none is needed in f32.
const ATAN_NEWTON_STEPS: u32 = 0u;
