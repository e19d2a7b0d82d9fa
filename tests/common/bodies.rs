//! The rigid-body checks that every batched backend (GPU, fast CPU path) is held to against the
//! f64 reference.

use nalgebra::Vector3;
use screwbatch::dynamics::rigid::{BodyState, Loads, Steps, simulate};
use screwbatch::lie::{SpatialInertia, Twist, Wrench};

use super::Rng;

/// The largest difference of pose and twist, relative to the state's size; infinite where `a`
/// is not finite (`f64::max` would pass over a NaN).
pub fn error(a: &BodyState, b: &BodyState) -> f64 {
    if !(a.pose.is_finite() && a.twist.is_finite()) {
        return f64::INFINITY;
    }
    let scale = 1.0 + b.twist.to_vector().amax() + b.pose.p.amax();
    (a.pose.r - b.pose.r)
        .amax()
        .max((a.pose.p - b.pose.p).amax())
        .max((a.twist.to_vector() - b.twist.to_vector()).amax())
        / scale
}

/// `n` random bodies, states spinning at up to 3√3 rad/s, and a body wrench on every other one.
pub fn random(rng: &mut Rng, n: usize) -> (Vec<SpatialInertia>, Vec<BodyState>, Vec<Wrench>) {
    let bodies: Vec<_> = (0..n).map(|_| rng.inertia()).collect();
    let states: Vec<BodyState> = (0..n)
        .map(|_| BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(3.0), rng.vector(1.0)) })
        .collect();
    let wrenches: Vec<Wrench> = (0..n)
        .map(|i| if i % 2 == 0 { Wrench::zero() } else { Wrench::new(rng.vector(0.3), rng.vector(2.0)) })
        .collect();
    (bodies, states, wrenches)
}

/// The worst [`error`] of a batched run's finals and records against the reference's.
pub fn worst_error(
    (bodies, states, wrenches): &(Vec<SpatialInertia>, Vec<BodyState>, Vec<Wrench>),
    gravity: &Vector3<f64>,
    steps: &Steps,
    (finals, records): &(Vec<BodyState>, Vec<Vec<BodyState>>),
) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..bodies.len() {
        let loads = Loads { body_wrench: wrenches[i], gravity: *gravity };
        let (f, r) = simulate(
            &bodies[i],
            &states[i],
            &loads,
            steps.integrator,
            steps.dt,
            steps.steps,
            steps.record_every,
        )
        .unwrap();
        assert_eq!(records[i].len(), steps.records());
        worst = worst.max(error(&finals[i], &f));
        for (a, b) in records[i].iter().zip(&r) {
            worst = worst.max(error(a, b));
        }
    }
    worst
}

/// The largest |RᵀR − 1| of the states' orientations. The midpoint step's Newton iteration
/// towards the nearest rotation holds it at f32's rounding of the last step (measured 2e-7 after
/// 2000 steps on lavapipe); without it the steps' rounding adds up (7e-5 there).
pub fn worst_skew(states: &[BodyState]) -> f64 {
    let one = nalgebra::Matrix3::identity();
    super::worst(states.iter().map(|s| super::amax(&(s.pose.r.transpose() * s.pose.r - one))))
}
