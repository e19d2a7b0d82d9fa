//! Forward kinematics and Jacobians of a batch of configurations, on the fast f32 SIMD path and
//! on the f64 reference, and how closely the two agree.
//!
//! ```sh
//! cargo run --example fk_jacobian            # the CPU backends
//! cargo run --example fk_jacobian -- --gpu   # the GPU as well, where an adapter opens
//! ```

use screwbatch::batch::{Backend, Joints, Robot};
use screwbatch::model::configurations::Counter;
use screwbatch::{Chain, Frame};

/// The largest difference between two batches' values.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn main() -> screwbatch::Result<()> {
    // A built-in robot (also "ur5e", "iiwa14"); `Chain::from_urdf_file` reads your own.
    let chain = Chain::builtin("panda")?;
    let n = 10_000;
    // n configurations uniform within the joint limits, one row of `dof` values each: the same
    // rows for the same seed on every machine.
    let q = Joints::new(Counter::new(7).configurations(&chain, n)?, chain.dof())?;

    // A `Robot` is a chain on a backend. The reference is f64 on every core; the fast path
    // computes in f32, across SIMD lanes and cores, and reads and writes this f64 batch.
    let reference = Robot::new(&chain, &Backend::Reference)?;
    let fast = Robot::new(&chain, &Backend::Fast)?;
    println!("{} configurations of the {} ({} joints)", n, chain.name(), chain.dof());

    let mut others = vec![fast];
    if std::env::args().any(|a| a == "--gpu") {
        others.extend(gpu(&chain));
    }

    // Tip poses (n, 4, 4) and world-aligned Jacobians (n, 6, dof), rows (ω, v).
    let poses = reference.fk(&q)?;
    let (_, jacobians) = reference.jacobian(&q, Frame::WorldAligned)?;
    let tip = poses.item(0).p;
    println!("first tip at ({:.4}, {:.4}, {:.4}) m", tip.x, tip.y, tip.z);
    println!("{}: the reference the others are held to", reference.describe());
    for robot in &others {
        let p = robot.fk(&q)?;
        let (_, j) = robot.jacobian(&q, Frame::WorldAligned)?;
        let (dp, dj) =
            (max_diff(p.as_slice(), poses.as_slice()), max_diff(j.as_slice(), jacobians.as_slice()));
        println!("{}: poses within {dp:.1e}, Jacobians within {dj:.1e} of the reference", robot.describe());
        // f32 holds about 7 digits: the README's tolerances are 5e-6 m and 1e-5.
        assert!(dp < 5e-6 && dj < 1e-5, "the backends disagree");
    }
    Ok(())
}

/// The GPU's kernels in f32, where an adapter opens; where none does, a note and nothing else.
#[cfg(feature = "gpu")]
fn gpu(chain: &Chain) -> Option<Robot> {
    use screwbatch::gpu::{GpuContext, GpuOptions};
    let opened = GpuContext::new(&GpuOptions::from_env()).and_then(|context| {
        let backend = Backend::Gpu { context: context.into(), precision: screwbatch::layout::Precision::F32 };
        Robot::new(chain, &backend)
    });
    opened.map_err(|e| println!("no GPU: {e}")).ok()
}

#[cfg(not(feature = "gpu"))]
fn gpu(_: &Chain) -> Option<Robot> {
    println!("no GPU: built without the `gpu` feature");
    None
}
