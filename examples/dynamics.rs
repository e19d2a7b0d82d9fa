//! Chain dynamics of a batch: inverse dynamics (RNEA), the mass matrix (CRBA) and forward
//! dynamics (ABA), on the f64 reference and the fast f32 path; ABA undoes RNEA.
//!
//! ```sh
//! cargo run --example dynamics            # the CPU backends
//! cargo run --example dynamics -- --gpu   # the GPU as well, where an adapter opens
//! ```

use nalgebra::Vector3;
use screwbatch::batch::{Backend, Joints, Robot};
use screwbatch::layout::Precision;
use screwbatch::model::configurations::Counter;
use screwbatch::{Chain, Result};

/// The largest difference between two batches' values, over the largest value of `b`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn main() -> Result<()> {
    let chain = Chain::builtin("panda")?;
    let (n, dof) = (5_000, chain.dof());
    // Positions within the joint limits; velocities and accelerations of the same size (rad/s,
    // rad/s²), each batch from its own seed.
    let batch = |seed| -> Result<Joints> { Joints::new(Counter::new(seed).configurations(&chain, n)?, dof) };
    let (q, qd, qdd) = (batch(1)?, batch(2)?, batch(3)?);
    let gravity = Vector3::new(0.0, 0.0, -9.81); // m/s², in the base frame, an argument of every call

    let mut robots = vec![Robot::new(&chain, &Backend::Reference)?, Robot::new(&chain, &Backend::Fast)?];
    if std::env::args().any(|a| a == "--gpu") {
        robots.extend(gpu(&chain));
    }
    println!("{n} states of the {} ({dof} joints)", chain.name());
    for robot in &robots {
        // τ = M(q) q̈ + C(q, q̇) q̇ + g(q): the torques that give these accelerations.
        let tau = robot.rnea(&q, &qd, &qdd, &gravity)?;
        // M(q), (n, dof, dof): with the bias torques (RNEA at q̈ = 0), M q̈ gives τ back.
        let m = robot.crba(&q)?;
        let bias = robot.rnea(&q, &qd, &Joints::zeros(n, dof), &gravity)?;
        let mut m_qdd = Vec::with_capacity(n * dof);
        for i in 0..n {
            // Item i as nalgebra: M a (dof × dof) matrix, q̈ and the bias (dof) vectors.
            m_qdd.extend((m.item(i) * qdd.item(i) + bias.item(i)).iter());
        }
        // q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)): ABA from those torques gives the accelerations back.
        let back = robot.aba(&q, &qd, &tau, &gravity)?;
        println!("{}", robot.describe());
        println!("  first item's torques (N m): {:.3?}", tau.row(0));
        let (e_m, e_aba) = (relative(&m_qdd, tau.as_slice()), relative(back.as_slice(), qdd.as_slice()));
        println!("  M q̈ + bias against RNEA's τ: {e_m:.1e} of the largest torque");
        println!("  ABA(RNEA(q̈)) against q̈:      {e_aba:.1e} of the largest acceleration");
        // f64 agrees to rounding; f32 to a few digits (the inverse of M amplifies its errors).
        let bound = if robot.precision() == Precision::F64 { 1e-9 } else { 1e-3 };
        assert!(e_m < bound && e_aba < bound, "the three algorithms disagree");
    }
    Ok(())
}

/// The GPU's kernels in f32, where an adapter opens; where none does, a note and nothing else.
#[cfg(feature = "gpu")]
fn gpu(chain: &Chain) -> Option<Robot> {
    use screwbatch::gpu::{GpuContext, GpuOptions};
    let opened = GpuContext::new(&GpuOptions::from_env()).and_then(|context| {
        let backend = Backend::Gpu { context: context.into(), precision: Precision::F32 };
        Robot::new(chain, &backend)
    });
    opened.map_err(|e| println!("no GPU: {e}")).ok()
}

#[cfg(not(feature = "gpu"))]
fn gpu(_: &Chain) -> Option<Robot> {
    println!("no GPU: built without the `gpu` feature");
    None
}
