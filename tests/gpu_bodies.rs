//! Free rigid bodies on the GPU against the f64 reference, per integrator, outputs poisoned
//! with NaN first, at batch sizes that do not divide the workgroup.

mod common;

use common::{Rng, bodies};
use nalgebra::Vector3;
use screwbatch::dynamics::rigid::{self, BodyState, Integrator, Loads, simulate};
use screwbatch::gpu::bodies::Steps;
use screwbatch::gpu::{self, Precision};
use screwbatch::lie::{Twist, Wrench};

#[test]
fn gpu_integrators_follow_the_reference() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_bodies");
    let run = bodies::random(&mut rng, 67);
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    // f32 rounding (6e-8 per operation) accumulates over the steps; relative to each state's size.
    // Measured: about 4e-6 after 300 steps in f32, 1.2e-15 in f64 (README).
    let precisions: &[(Precision, f64)] = if common::gpu::has_f64(ctx) {
        &[(Precision::F32, 2e-5), (Precision::F64, 1e-11)]
    } else {
        &[(Precision::F32, 2e-5)]
    };
    for &(precision, tol) in precisions.iter().rev() {
        for integrator in Integrator::ALL {
            let steps = Steps { integrator, dt: 1e-3, steps: 300, record_every: 100 };
            let got =
                gpu::bodies::simulate(ctx, precision, &run.0, &run.1, &run.2, &gravity, &steps).unwrap();
            let worst = bodies::worst_error(&run, &gravity, &steps, &got);
            eprintln!(
                "{} {}: max relative error {worst:.2e} (tolerance {tol:.0e})",
                integrator.name(),
                precision.name()
            );
            assert!(worst <= tol, "{} {}: {worst} > {tol}", integrator.name(), precision.name());
        }
    }
}

#[test]
fn gpu_midpoint_keeps_energy_in_f32() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_bodies_energy");
    let n = 130;
    let bodies: Vec<_> = (0..n).map(|_| rng.inertia()).collect();
    let states: Vec<BodyState> = (0..n)
        .map(|_| BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(3.0), rng.vector(1.0)) })
        .collect();
    let steps = Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: 2000, record_every: 0 };
    let zero = vec![Wrench::zero(); n];
    let (finals, _) =
        gpu::bodies::simulate(ctx, Precision::F32, &bodies, &states, &zero, &Vector3::zeros(), &steps)
            .unwrap();
    let g = Vector3::zeros();
    let worst = common::worst((0..n).map(|i| rigid::drift(&bodies[i], &states[i], &finals[i], &g).0));
    eprintln!("midpoint f32, 2000 steps: relative energy drift {worst:.2e}");
    // f32 rounding alone: measured 1.8e-6 to 6.2e-6 (worst of 130 bodies, twelve seeds) after
    // 2000 steps. With ω taken as m times a rounded 1/J (its error the same every step), 5e-5 to
    // 1.6e-4; before the centre's velocity was carried in the inertial frame and R
    // re-orthonormalised, 0.15.
    assert!(worst < 2e-5, "{worst}");
    let skew = bodies::worst_skew(&finals);
    eprintln!("midpoint f32, 2000 steps: max |RᵀR − 1| {skew:.2e}");
    assert!(skew < 1e-6, "{skew}");
}

#[test]
fn bad_runs_are_refused() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::new(3);
    let b = vec![rng.inertia()];
    let s = vec![BodyState {
        pose: rng.pose(1.0),
        twist: Twist::new(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros()),
    }];
    let steps = Steps { integrator: Integrator::Rkmk4, dt: 1e-3, steps: 10, record_every: 0 };
    let e = gpu::bodies::simulate(ctx, Precision::F32, &b, &s, &[Wrench::zero()], &Vector3::zeros(), &steps)
        .unwrap_err();
    assert!(e.to_string().contains("body 0"), "{e}");
    let e = gpu::bodies::simulate(
        ctx,
        Precision::F32,
        &b,
        &s,
        &[Wrench::zero()],
        &Vector3::zeros(),
        &Steps { dt: -1.0, ..steps },
    )
    .unwrap_err();
    assert!(e.to_string().contains("dt = -1"), "{e}");
    // A resident run (the bench's kernel-only timing) is one dispatch without records: up to
    // 3000 steps, the segment that llvmpipe's loop limit allows.
    let s = vec![BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(1.0), Vector3::zeros()) }];
    let resident = |steps: &Steps| {
        gpu::bodies::resident(ctx, Precision::F32, &b, &s, &[Wrench::zero()], &Vector3::zeros(), steps)
    };
    let one = Steps { steps: 3000, ..steps };
    resident(&one).unwrap().run(ctx).unwrap();
    for bad in [Steps { steps: 3001, ..steps }, Steps { record_every: 5, ..steps }] {
        let e = resident(&bad).err().expect("refused").to_string();
        assert!(e.contains("resident") && e.contains("up to 3000 steps"), "{e}");
    }
}

#[test]
fn runs_longer_than_one_dispatch_segment() {
    // 7000 steps go in three dispatches of 3000, 3000 and 1000 (llvmpipe's loop limit); records
    // every 700 steps fall at offsets within them that differ from segment to segment (the
    // second's first at 500, the third's at 300), and the segments hold 4, 4 and 2 of them. In
    // f64 the GPU must follow the reference to rounding.
    let Some(ctx) = common::gpu::context() else { return };
    if !common::gpu::has_f64(ctx) {
        return;
    }
    let mut rng = Rng::fresh("gpu_bodies_segments");
    let bodies: Vec<_> = (0..5).map(|_| rng.inertia()).collect();
    let states: Vec<BodyState> = (0..5)
        .map(|_| BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(3.0), rng.vector(1.0)) })
        .collect();
    let zero = vec![Wrench::zero(); 5];
    for integrator in Integrator::ALL {
        let steps = Steps { integrator, dt: 1e-3, steps: 7000, record_every: 700 };
        let (finals, records) =
            gpu::bodies::simulate(ctx, Precision::F64, &bodies, &states, &zero, &Vector3::zeros(), &steps)
                .unwrap();
        for i in 0..5 {
            let (f, r) =
                simulate(&bodies[i], &states[i], &Loads::none(), integrator, 1e-3, 7000, 700).unwrap();
            assert_eq!((records[i].len(), r.len()), (10, 10));
            let worst = records[i]
                .iter()
                .zip(&r)
                .map(|(a, b)| bodies::error(a, b))
                .fold(bodies::error(&finals[i], &f), f64::max);
            assert!(worst < 1e-10, "{}: {worst}", integrator.name());
        }
    }
}
