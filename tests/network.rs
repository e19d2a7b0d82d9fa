//! Chapter 3's networks of bodies, springs, dampers, gravity and a supervisor, simulated: the
//! energy balance `H(t) − H(0) + dissipated(t) − work(t)` held to the integrator's order, the
//! order measured, dampers that only take energy, and the masses alone as the free bodies'
//! midpoint steps.

mod common;

use common::Rng;
use nalgebra::{Matrix3, Vector3};
use screwbatch::dynamics::network::{
    DamperLink, End, Network, NetworkSteps, SpringLink, Supervisor, simulate_batch,
};
use screwbatch::dynamics::rigid::{BodyState, Integrator, Loads, simulate};
use screwbatch::lie::{Damper, Pose, SpatialInertia, Spring, Twist};

fn spring(rng: &mut Rng) -> Spring {
    let c = rng.uniform(-0.5, 0.5);
    let k_c = Matrix3::new(c, 0.0, 0.0, 0.0, 0.0, c, 0.0, c, 0.0);
    Spring::new(
        Matrix3::identity() * rng.uniform(1.0, 5.0),
        Matrix3::identity() * rng.uniform(50.0, 200.0),
        k_c + k_c.transpose(),
    )
    .unwrap()
}

/// Two bodies: one hung from a fixed frame, the other from the first and from the supervisor,
/// under gravity, started moving; with `damping`, a damper on each.
fn network(rng: &mut Rng, damping: f64, supervisor: Twist) -> Network {
    let bodies = vec![rng.inertia(), rng.inertia()];
    let states = (0..2)
        .map(|_| BodyState { pose: rng.pose(0.2), twist: Twist::new(rng.vector(1.0), rng.vector(0.5)) })
        .collect();
    let on = |body, rng: &mut Rng| End::Body { body, offset: rng.pose(0.05) };
    let springs = vec![
        SpringLink {
            spring: spring(rng),
            a: on(0, rng),
            b: End::Fixed(Pose::from_translation(Vector3::new(0.0, 0.0, 0.3))),
        },
        SpringLink { spring: spring(rng), a: on(1, rng), b: on(0, rng) },
        SpringLink { spring: spring(rng), a: End::Supervisor, b: on(1, rng) },
    ];
    let dampers = if damping > 0.0 {
        (0..2).map(|body| DamperLink { damper: Damper::isotropic(0.1 * damping, damping), body }).collect()
    } else {
        vec![]
    };
    Network {
        bodies,
        states,
        springs,
        dampers,
        supervisor: Supervisor {
            start: Pose::from_translation(Vector3::new(0.1, 0.0, -0.2)),
            twist: supervisor,
        },
        gravity: Vector3::new(0.0, 0.0, -9.81),
    }
}

/// The largest |residual| of the balance over a run of `time` seconds at `dt`.
fn worst_residual(net: &Network, dt: f64, time: f64) -> f64 {
    let steps = NetworkSteps { dt, steps: (time / dt).round() as usize, record_every: 1 };
    let run = net.simulate(&steps).unwrap();
    (0..run.balances.len()).map(|k| run.residual(k).abs()).fold(0.0, f64::max)
}

/// The slope of log(error) against log(dt) over halvings of `dt`.
fn order(net: &Network, dts: &[f64], time: f64) -> (Vec<f64>, f64) {
    let errors: Vec<f64> = dts.iter().map(|&dt| worst_residual(net, dt, time)).collect();
    let n = dts.len() as f64;
    let (x, y): (Vec<f64>, Vec<f64>) = dts.iter().zip(&errors).map(|(d, e)| (d.ln(), e.ln())).unzip();
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let slope = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum::<f64>()
        / x.iter().map(|a| (a - mx).powi(2)).sum::<f64>();
    (errors, slope)
}

#[test]
fn without_dampers_the_energy_is_kept_to_second_order() {
    // The splitting is second order: the energy's error falls as dt², and stays bounded over
    // the run (no drift). Measured slope 2.00 on this seed: 3.5e-2 J at 4 ms down to 5.5e-4 J
    // at 0.5 ms, of 25 J.
    let mut rng = Rng::fresh("network_order");
    let net = network(&mut rng, 0.0, Twist::zero());
    let (errors, slope) = order(&net, &[4e-3, 2e-3, 1e-3, 5e-4], 2.0);
    eprintln!("energy error at dt = 4, 2, 1, 0.5 ms: {errors:?}, slope {slope:.3}");
    assert!((1.9..2.1).contains(&slope), "slope {slope}: {errors:?}");
    // Bounded: ten times longer, the error at 1 ms grows by far less than ten times.
    let long = worst_residual(&net, 1e-3, 20.0);
    assert!(long < 3.0 * errors[2], "{long:e} over 20 s against {:e} over 2 s", errors[2]);
}

#[test]
fn with_a_moving_supervisor_the_balance_holds_with_its_work() {
    let mut rng = Rng::fresh("network_supervisor");
    let net = network(&mut rng, 0.0, Twist::new(Vector3::new(0.0, 0.0, 0.5), Vector3::new(0.2, 0.0, 0.0)));
    let steps = NetworkSteps { dt: 1e-3, steps: 2000, record_every: 10 };
    let run = net.simulate(&steps).unwrap();
    let work = run.balances.last().unwrap().work;
    let worst = (0..run.balances.len()).map(|k| run.residual(k).abs()).fold(0.0, f64::max);
    let scale = run.balances[0].total().abs() + work.abs();
    eprintln!("supervisor's work {work:e} J, worst residual {worst:e}, scale {scale:e} J");
    // The supervisor does real work, and the balance accounts for it to the integrator's error
    // (at 1 ms, measured 1e-3 of the energies in play, the undamped network's own).
    assert!(work.abs() > 1e-2, "{work}");
    assert!(worst < 3e-3 * scale, "{worst:e}");
    let (_, slope) = order(&net, &[2e-3, 1e-3, 5e-4], 1.0);
    assert!((1.8..2.2).contains(&slope), "slope {slope}");
}

#[test]
fn with_dampers_the_energy_only_falls() {
    let mut rng = Rng::fresh("network_damped");
    let net = network(&mut rng, 2.0, Twist::zero());
    let steps = NetworkSteps { dt: 1e-3, steps: 5000, record_every: 10 };
    let run = net.simulate(&steps).unwrap();
    let h: Vec<f64> = run.balances.iter().map(|b| b.total()).collect();
    eprintln!("H {:e} → {:e}", h[0], h[h.len() - 1]);
    for k in 1..run.balances.len() {
        let (b, before) = (&run.balances[k], &run.balances[k - 1]);
        assert!(b.dissipated >= before.dissipated, "record {k}: the dampers gave energy back");
        assert!(h[k] <= h[k - 1] + 1e-9, "record {k}: H rose from {} to {}", h[k - 1], h[k]);
        // The integrator's error, as without dampers: 1e-3 of the energy at 1 ms.
        assert!(run.residual(k).abs() < 3e-3 * h[0].abs(), "record {k}: residual {}", run.residual(k));
    }
    // After 5 s the bodies have all but stopped (the dampers' time constants are about 1 s),
    // and the energy they lost is in the dampers.
    let last = run.balances.last().unwrap();
    assert!(last.kinetic < 2e-3 * h[0], "{last:?}");
    assert!((last.dissipated - (h[0] - last.total())).abs() < 3e-3 * h[0], "{last:?}");
}

#[test]
fn masses_alone_are_the_free_bodies_midpoint_steps() {
    // Eq. (3.21) with no springs: the network's step is the midpoint step of `bodies`.
    let mut rng = Rng::fresh("network_masses");
    let bodies: Vec<SpatialInertia> = (0..3).map(|_| rng.inertia()).collect();
    let states: Vec<BodyState> = (0..3)
        .map(|_| BodyState { pose: rng.pose(1.0), twist: Twist::new(rng.vector(2.0), rng.vector(1.0)) })
        .collect();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let net = Network {
        bodies: bodies.clone(),
        states: states.clone(),
        springs: vec![],
        dampers: vec![],
        supervisor: Supervisor::still(Pose::identity()),
        gravity: g,
    };
    let run = net.simulate(&NetworkSteps { dt: 1e-2, steps: 100, record_every: 0 }).unwrap();
    for (i, (b, s)) in bodies.iter().zip(&states).enumerate() {
        let loads = Loads { body_wrench: screwbatch::Wrench::zero(), gravity: g };
        let (want, _) = simulate(b, s, &loads, Integrator::Midpoint, 1e-2, 100, 0).unwrap();
        let got = run.states[i];
        assert!(
            (got.pose.p - want.pose.p).norm() < 1e-12
                && (got.twist.to_vector() - want.twist.to_vector()).amax() < 1e-12,
            "body {i}"
        );
    }
}

#[test]
fn a_batch_runs_each_network_and_names_a_bad_one() {
    let mut rng = Rng::fresh("network_batch");
    let nets: Vec<Network> = (0..5).map(|i| network(&mut rng, i as f64, Twist::zero())).collect();
    let steps = NetworkSteps { dt: 1e-3, steps: 100, record_every: 50 };
    let runs = simulate_batch(&nets, &steps).unwrap();
    assert_eq!(runs.len(), 5);
    for (net, run) in nets.iter().zip(&runs) {
        assert_eq!(run.balances.len(), 3);
        assert_eq!(run.states, net.simulate(&steps).unwrap().states);
    }
    let mut bad = nets.clone();
    bad[3].dampers.push(DamperLink { damper: Damper::isotropic(1.0, 1.0), body: 7 });
    let e = simulate_batch(&bad, &steps).unwrap_err().to_string();
    assert!(e.contains("item 3") && e.contains("damper") && e.contains("body 7"), "{e}");
    let mut massless = nets[0].clone();
    massless.bodies[1] = SpatialInertia::from_parts(0.0, Vector3::zeros(), Matrix3::zeros());
    let e = massless.simulate(&steps).unwrap_err().to_string();
    assert!(e.contains("body 1") && e.contains("mass"), "{e}");
    let e = nets[0].simulate(&NetworkSteps { dt: 0.0, ..steps }).unwrap_err().to_string();
    assert!(e.contains("dt"), "{e}");
}
