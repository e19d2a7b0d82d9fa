//! Dynamics: free rigid bodies (section 1.6.3), the chain algorithms of section 2.3 (RNEA,
//! CRBA, ABA) and its ideal constraints (2.3.3), in the f64 reference.
//!
//! Every link works in its own joint frame. Twists are `(ω, v)`, wrenches `(m, f)`
//! (`CONVENTIONS.md`); the Euler equation of each link is (1.40), `W = I Ṫ − ad_Tᵀ I T`.
//! Gravity enters as an acceleration of the base, `Ṫ_0 = (0, −g)`, as in Featherstone's
//! algorithms and Modern Robotics' `InverseDynamics`.

pub mod articulated;
pub mod batch;
pub mod chain;
pub mod constraints;
pub mod ipc;
pub mod ltdl;
pub mod network;
pub mod rigid;
pub mod tree;

pub use articulated::{articulated_inertia, projector};
pub use batch::{Algorithm, Batch, run_cpu};
pub use chain::{Model, STANDARD_GRAVITY, aba, crba, kinetic_energy, potential_energy, rnea};

/// Refuses a gravity that `precision` cannot hold (finite in f64, beyond f32's 3.4e38), by its
/// name, as an option is refused.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::layout::Precision;
/// let far = Vector3::new(1e300, 0.0, 0.0);
/// assert!(screwbatch::dynamics::check_gravity(Precision::F64, &far).is_ok());
/// let e = screwbatch::dynamics::check_gravity(Precision::F32, &far).unwrap_err();
/// assert!(e.to_string().starts_with("gravity = 1e300 0 0: "), "{e}");
/// ```
pub fn check_gravity(
    precision: crate::layout::Precision,
    gravity: &nalgebra::Vector3<f64>,
) -> crate::Result<()> {
    if gravity.iter().all(|&g| precision.holds(g)) {
        return Ok(());
    }
    let value = gravity.iter().map(|&g| crate::error::short(g)).collect::<Vec<_>>().join(" ");
    Err(crate::Error::parameter(
        "gravity",
        value,
        format!(
            "beyond what {} holds (|g| ≤ {} m/s²), in which these kernels compute: compute in f64",
            precision.name(),
            precision.largest_text()
        ),
    ))
}
