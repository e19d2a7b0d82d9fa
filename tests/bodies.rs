//! Free rigid bodies in the f64 reference: conservation per integrator, orders of convergence,
//! a constant wrench on a body at rest, and Dzhanibekov's flip.

mod common;

use common::Rng;
use nalgebra::Vector3;
use screwbatch::dynamics::rigid::{
    self, BodyState, Integrator, Loads, Principal, from_principal, simulate, to_principal,
};
use screwbatch::lie::{Pose, SpatialInertia, Twist, Wrench};

fn random_state(rng: &mut Rng) -> BodyState {
    BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(3.0), rng.vector(1.0)) }
}

fn pose_error(a: &Pose, b: &Pose) -> f64 {
    (a.r - b.r).amax().max((a.p - b.p).amax())
}

fn state_error(a: &BodyState, b: &BodyState) -> f64 {
    pose_error(&a.pose, &b.pose).max((a.twist.to_vector() - b.twist.to_vector()).amax())
}

/// Torque-free drifts of energy and inertial momentum, by the library's own measure.
fn drifts(body: &SpatialInertia, s0: &BodyState, s1: &BodyState) -> (f64, f64) {
    rigid::drift(body, s0, s1, &Vector3::zeros())
}

#[test]
fn principal_frame_round_trip() {
    let mut rng = Rng::fresh("bodies_principal");
    for _ in 0..50 {
        let body = rng.inertia();
        let p = Principal::of(&body).unwrap();
        assert!(p.frame.r.determinant() > 0.0);
        let s = random_state(&mut rng);
        let back = from_principal(&p, &to_principal(&p, &s));
        assert!(state_error(&back, &s) < 1e-12);
        // The energy is the same in either frame.
        let c = to_principal(&p, &s);
        let principal =
            SpatialInertia::new(p.mass, Vector3::zeros(), nalgebra::Matrix3::from_diagonal(&p.moments))
                .unwrap();
        assert!(
            (principal.co_energy(&c.twist) - body.co_energy(&s.twist)).abs()
                < 1e-12 * (1.0 + body.co_energy(&s.twist))
        );
    }
}

#[test]
fn torque_free_bodies_keep_energy_and_momentum() {
    // 1000 steps of 1 ms at up to 5 rad/s. Bounds per integrator (measured worst over fresh
    // seeds, with room): midpoint to rounding, about 10 ε per step; RKMK4 by its O(Δt⁴) error; Lie–Euler drifts O(Δt).
    let mut rng = Rng::fresh("bodies_conservation");
    let bounds = [
        (Integrator::Midpoint, 1e-11, 1e-11),
        (Integrator::Rkmk4, 1e-9, 1e-9),
        (Integrator::LieEuler, 0.1, 0.1),
    ];
    for _ in 0..20 {
        let body = rng.inertia();
        let s0 = random_state(&mut rng);
        for (integrator, energy_bound, momentum_bound) in bounds {
            let (s1, _) = simulate(&body, &s0, &Loads::none(), integrator, 1e-3, 1000, 0).unwrap();
            let (de, dn) = drifts(&body, &s0, &s1);
            assert!(de <= energy_bound, "{}: energy drift {de:e}", integrator.name());
            assert!(dn <= momentum_bound, "{}: momentum drift {dn:e}", integrator.name());
            assert!((s1.pose.r.transpose() * s1.pose.r - nalgebra::Matrix3::identity()).amax() < 1e-12);
        }
    }
}

#[test]
fn orders_of_convergence_by_halving_the_step() {
    let mut rng = Rng::fresh("bodies_order");
    let body = rng.inertia();
    let s0 = random_state(&mut rng);
    let loads = Loads {
        body_wrench: Wrench::new(rng.vector(0.5), rng.vector(2.0)),
        gravity: Vector3::new(0.0, 0.0, -9.81),
    };
    let t = 0.5;
    let (reference, _) = simulate(&body, &s0, &loads, Integrator::Rkmk4, t / 4096.0, 4096, 0).unwrap();
    // Step counts in each scheme's asymptotic range: Lie–Euler needs small steps to show its
    // order (at 64 steps one seed in ~50 measured 1.43), RKMK4 large ones to stay above rounding.
    for (integrator, order, steps) in
        [(Integrator::LieEuler, 1.0, 512), (Integrator::Midpoint, 2.0, 128), (Integrator::Rkmk4, 4.0, 64)]
    {
        let err = |n: usize| {
            let (s, _) = simulate(&body, &s0, &loads, integrator, t / n as f64, n, 0).unwrap();
            state_error(&s, &reference)
        };
        let (e1, e2) = (err(steps), err(2 * steps));
        let measured = (e1 / e2).log2();
        eprintln!("{}: error {e1:.2e} → {e2:.2e}, order {measured:.2}", integrator.name());
        assert!((measured - order).abs() < 0.3, "{}: order {measured}, expected {order}", integrator.name());
    }
}

#[test]
fn a_constant_force_on_a_body_at_rest() {
    // A force through the centre of mass, none of it turning: the centre moves as ½ a t².
    let mut rng = Rng::fresh("bodies_force");
    let body = rng.inertia();
    let p = Principal::of(&body).unwrap();
    let pose = rng.pose(1.0);
    let f_body = rng.vector(3.0);
    // The force acts at the centre of mass: its moment about the body origin is c × f.
    let loads = Loads {
        body_wrench: Wrench::new(body.com.cross(&f_body), f_body),
        gravity: Vector3::new(0.0, 0.0, -9.81),
    };
    let s0 = BodyState { pose, twist: Twist::zero() };
    let (dt, steps) = (1e-3, 500);
    let t = dt * steps as f64;
    let a = pose.r * f_body / body.mass + loads.gravity;
    let c0 = pose.transform_point(&body.com);
    for (integrator, tol) in
        [(Integrator::Midpoint, 1e-12), (Integrator::Rkmk4, 1e-12), (Integrator::LieEuler, a.norm() * t * dt)]
    {
        let (s1, _) = simulate(&body, &s0, &loads, integrator, dt, steps, 0).unwrap();
        let c1 = s1.pose.transform_point(&body.com);
        let err = (c1 - (c0 + a * (0.5 * t * t))).amax();
        assert!(err <= tol, "{}: centre of mass off by {err:e}", integrator.name());
        assert!((s1.pose.r - pose.r).amax() < 1e-12, "{}: it turned", integrator.name());
        let p1 = to_principal(&p, &s1);
        assert!((p1.pose.r * p1.twist.v - a * t).amax() < 1e-10, "{}: velocity", integrator.name());
    }
}

#[test]
fn dzhanibekov_flip() {
    // Spinning near the intermediate axis, the body flips over and back; the midpoint scheme
    // keeps its energy through the flips.
    let body = SpatialInertia::new(
        1.0,
        Vector3::zeros(),
        nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
    )
    .unwrap();
    let s0 = BodyState {
        pose: Pose::identity(),
        twist: Twist::new(Vector3::new(0.01, 5.0, 0.01), Vector3::zeros()),
    };
    let (_, records) = simulate(&body, &s0, &Loads::none(), Integrator::Midpoint, 1e-3, 20_000, 10).unwrap();
    let signs: Vec<bool> = records.iter().map(|s| s.twist.w.y > 0.0).collect();
    let flips = signs.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(flips >= 2, "ω_y changed sign {flips} times in 20 s");
    let (de, _) = drifts(&body, &s0, records.last().unwrap());
    assert!(de < 1e-12, "energy drift {de:e}");
}
