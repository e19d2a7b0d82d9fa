//! Dynamics: free rigid bodies (section 1.6.3) and the chain algorithms of section 2.3 (RNEA,
//! CRBA, ABA) in the f64 reference.
//!
//! Every link works in its own joint frame. Twists are `(ω, v)`, wrenches `(m, f)`
//! (`CONVENTIONS.md`); the Euler equation of each link is (1.40), `W = I Ṫ − ad_Tᵀ I T`.
//! Gravity enters as an acceleration of the base, `Ṫ_0 = (0, −g)`, as in Featherstone's
//! algorithms and Modern Robotics' `InverseDynamics`.

pub mod articulated;
pub mod batch;
pub mod chain;
pub mod rigid;
pub(crate) mod steps;

pub use articulated::{articulated_inertia, projector};
pub use batch::{Algorithm, Batch, run_cpu};
pub use chain::{Model, STANDARD_GRAVITY, aba, crba, kinetic_energy, potential_energy, rnea};
