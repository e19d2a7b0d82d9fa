//! The f64 reference for chapter 1 of the text: SO(3) and SE(3), twists, wrenches, screws and
//! spatial inertia; and chapter 3's elements that store and dissipate energy between bodies, the
//! spatial spring and the damper.
//!
//! Every coordinate order follows `CONVENTIONS.md`: twists are `(ω, v)`, wrenches `(m, f)`.
//! This module is the ground truth that every GPU kernel is held against, so it is written for
//! clarity first.

pub mod damper;
pub mod inertia;
pub mod screw;
pub mod se3;
pub mod so3;
pub mod spring;
pub mod twist;
pub mod wrench;

pub use damper::Damper;
pub use inertia::SpatialInertia;
pub use screw::{PluckerLine, Screw};
pub use se3::Pose;
pub use spring::Spring;
pub use twist::Twist;
pub use wrench::Wrench;

/// Below this θ² the exp/log coefficients switch to their Taylor series (f64).
///
/// The series are kept to the θ⁴ term, so at the switch their truncation error is about
/// θ⁶/5040 ≈ 2e-16 relative: below f64 rounding on either side of the switch.
pub const TAYLOR_THETA_SQ_F64: f64 = 1e-4;
