//! Free rigid bodies on the GPU against the f64 reference, per integrator, outputs poisoned
//! with NaN first, at batch sizes that do not divide the workgroup.

mod common;

use common::Rng;
use nalgebra::Vector3;
use screwbatch::dynamics::rigid::{self, BodyState, Integrator, Loads, simulate};
use screwbatch::gpu::Precision;
use screwbatch::gpu::bodies::{self, Steps};
use screwbatch::lie::{Twist, Wrench};

fn error(a: &BodyState, b: &BodyState) -> f64 {
    let scale = 1.0 + b.twist.to_vector().amax() + b.pose.p.amax();
    (a.pose.r - b.pose.r)
        .amax()
        .max((a.pose.p - b.pose.p).amax())
        .max((a.twist.to_vector() - b.twist.to_vector()).amax())
        / scale
}

#[test]
fn gpu_integrators_follow_the_reference() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_bodies");
    let n = 67;
    let bodies: Vec<_> = (0..n).map(|_| rng.inertia()).collect();
    let states: Vec<BodyState> = (0..n)
        .map(|_| BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(3.0), rng.vector(1.0)) })
        .collect();
    let wrenches: Vec<Wrench> = (0..n)
        .map(|i| if i % 2 == 0 { Wrench::zero() } else { Wrench::new(rng.vector(0.3), rng.vector(2.0)) })
        .collect();
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    // f32 rounding (6e-8 per operation) accumulates over the steps; relative to each state's size.
    // Measured: about 4e-6 after 300 steps in f32, 1.2e-15 in f64 (README).
    let precisions: &[(Precision, f64)] = if ctx.supports_f64() {
        &[(Precision::F32, 2e-5), (Precision::F64, 1e-11)]
    } else {
        &[(Precision::F32, 2e-5)]
    };
    for &(precision, tol) in precisions.iter().rev() {
        for integrator in Integrator::ALL {
            let steps = Steps { integrator, dt: 1e-3, steps: 300, record_every: 100 };
            let (finals, records) =
                bodies::simulate(ctx, precision, &bodies, &states, &wrenches, &gravity, &steps).unwrap();
            let mut worst = 0.0f64;
            for i in 0..n {
                let loads = Loads { body_wrench: wrenches[i], gravity };
                let (f, r) = simulate(
                    &bodies[i],
                    &states[i],
                    &loads,
                    integrator,
                    steps.dt,
                    steps.steps,
                    steps.record_every,
                )
                .unwrap();
                assert_eq!(records[i].len(), 3);
                worst = worst.max(error(&finals[i], &f));
                for (a, b) in records[i].iter().zip(&r) {
                    worst = worst.max(error(a, b));
                }
            }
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
        bodies::simulate(ctx, Precision::F32, &bodies, &states, &zero, &Vector3::zeros(), &steps).unwrap();
    let g = Vector3::zeros();
    let worst = (0..n).map(|i| rigid::drift(&bodies[i], &states[i], &finals[i], &g).0).fold(0.0, f64::max);
    eprintln!("midpoint f32, 2000 steps: relative energy drift {worst:.2e}");
    // f32 rounding alone: measured 3e-6 to 5e-5 (worst of 130 bodies, over fresh seeds) after
    // 2000 steps. Before the centre's velocity was carried in the inertial frame and R
    // re-orthonormalised, it drifted 0.15.
    assert!(worst < 2e-4, "{worst}");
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
    let e = bodies::simulate(ctx, Precision::F32, &b, &s, &[Wrench::zero()], &Vector3::zeros(), &steps)
        .unwrap_err();
    assert!(e.to_string().contains("body 0"), "{e}");
    let e = bodies::simulate(
        ctx,
        Precision::F32,
        &b,
        &s,
        &[Wrench::zero()],
        &Vector3::zeros(),
        &Steps { dt: -1.0, ..steps },
    )
    .unwrap_err();
    assert!(e.to_string().contains("--dt"), "{e}");
}

#[test]
fn runs_longer_than_one_dispatch_segment() {
    // 7000 steps go in three dispatches (llvmpipe's loop limit); records every 1000 steps cross
    // the segment boundaries. In f64 the GPU must follow the reference to rounding.
    let Some(ctx) = common::gpu::context() else { return };
    if !ctx.supports_f64() {
        return;
    }
    let mut rng = Rng::fresh("gpu_bodies_segments");
    let bodies: Vec<_> = (0..5).map(|_| rng.inertia()).collect();
    let states: Vec<BodyState> = (0..5)
        .map(|_| BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(3.0), rng.vector(1.0)) })
        .collect();
    let zero = vec![Wrench::zero(); 5];
    for integrator in Integrator::ALL {
        let steps = Steps { integrator, dt: 1e-3, steps: 7000, record_every: 1000 };
        let (finals, records) =
            bodies::simulate(ctx, Precision::F64, &bodies, &states, &zero, &Vector3::zeros(), &steps)
                .unwrap();
        for i in 0..5 {
            let (f, r) =
                simulate(&bodies[i], &states[i], &Loads::none(), integrator, 1e-3, 7000, 1000).unwrap();
            assert_eq!(records[i].len(), 7);
            let worst =
                records[i].iter().zip(&r).map(|(a, b)| error(a, b)).fold(error(&finals[i], &f), f64::max);
            assert!(worst < 1e-10, "{}: {worst}", integrator.name());
        }
    }
}
