//! Inverse kinematics and the resolution of redundancy in the f64 reference.

mod common;

use common::{Rng, random_chain};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use screwbatch::dynamics::{Model, crba};
use screwbatch::kinematics::ik::{
    IkOptions, IkSolution, best, first_converged, pose_error, solve, solve_batch,
};
use screwbatch::kinematics::redundancy::{min_norm_inverse, null_space_projector, weighted_inverse};
use screwbatch::kinematics::{Frame, fk_space, jacobian};
use screwbatch::model;

#[test]
fn reachable_targets_are_reached_within_limits() {
    // Targets from random configurations within limits; 32 seeds per target. The success rate
    // is measured and printed (README); the goal of the redundancy issue is 99.5% on the Panda.
    let mut rng = Rng::fresh("ik_reachable");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        let n = 1000;
        let targets: Vec<_> = (0..n).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
        let solutions = solve_batch(&chain, &targets, 32, rng.next_u64(), &IkOptions::f64()).unwrap();
        let mut converged = 0;
        for (s, t) in solutions.iter().zip(&targets) {
            for (x, j) in s.q.iter().zip(chain.joints()) {
                let l = j.limits.unwrap();
                assert!(l.contains(*x), "{name}: {} = {x} outside [{}, {}]", j.name, l.lower, l.upper);
            }
            if s.converged {
                converged += 1;
                let e = pose_error(&fk_space(&chain, &s.q), t);
                assert!(
                    e.fixed_rows::<3>(3).norm() <= 1e-10 && e.fixed_rows::<3>(0).norm() <= 1e-10,
                    "{name}: {e}"
                );
            }
        }
        let rate = converged as f64 / n as f64;
        eprintln!("{name}: {converged}/{n} targets reached with 32 seeds ({:.1}%)", 100.0 * rate);
        assert!(rate >= 0.995, "{name}: success rate {rate}");
    }
}

#[test]
fn the_first_converged_solution_is_the_quickest_then_the_closest() {
    let run = |converged, iterations, error| IkSolution {
        q: vec![error],
        converged,
        iterations,
        position_error: error,
        orientation_error: 0.0,
    };
    // Converged in 7 iterations beats converged in 9 with a smaller error, and a closer
    // unconverged one; among the 7s, the smaller error; among equals, the first.
    let runs = [
        run(false, 100, 1e-9),
        run(true, 9, 1e-8),
        run(true, 7, 3e-6),
        run(true, 7, 2e-6),
        run(true, 7, 2e-6),
    ];
    assert_eq!(first_converged(&runs).q, vec![2e-6]);
    assert!(std::ptr::eq(first_converged(&runs), &runs[3]));
    // None converged: the best, the smallest error.
    let none = [run(false, 100, 3e-3), run(false, 100, 1e-3), run(false, 40, 2e-3)];
    assert!(std::ptr::eq(first_converged(&none), &none[1]));
    assert!(std::ptr::eq(first_converged(&none), best(&none)));
}

#[test]
fn a_solve_reports_its_errors_honestly() {
    // An unreachable target (2 m away) does not converge, and says how far it is.
    let chain = model::load("panda", None).unwrap();
    let mut target = fk_space(&chain, &[0.0; 7]);
    target.p.x += 2.0;
    let s = solve(&chain, &target, &[0.0; 7], &IkOptions::f64());
    assert!(!s.converged && s.position_error > 0.5, "{s:?}");
    let e = pose_error(&fk_space(&chain, &s.q), &target);
    assert!((e.fixed_rows::<3>(3).norm() - s.position_error).abs() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn pseudo_inverses_invert_and_minimise_their_norms(seed in any::<u64>()) {
        let mut rng = Rng::new(seed);
        let dof = 7 + rng.below(4);
        let chain = random_chain(&mut rng, dof);
        let q = rng.configuration(&chain);
        let j = jacobian(&chain, &q, Frame::WorldAligned);
        prop_assume!(nalgebra::SVD::new(j.clone(), false, false).singular_values.min() > 1e-3);
        let identity = DMatrix::<f64>::identity(6, 6);
        // Minimum norm: nalgebra's SVD pseudo-inverse, and J J⁺ = 1.
        let pinv = min_norm_inverse(&j, 0.0).unwrap();
        let svd = j.clone().pseudo_inverse(1e-12).unwrap();
        prop_assert!((&pinv - &svd).amax() < 1e-8 * (1.0 + svd.amax()), "against nalgebra");
        prop_assert!((&j * &pinv - &identity).amax() < 1e-9);
        // Inertia-weighted (2.24): J J# = 1, and no other solution has less kinetic energy.
        let m = crba(&Model::new(&chain), &q);
        let w = weighted_inverse(&j, &m).unwrap();
        prop_assert!((&j * &w - &identity).amax() < 1e-9);
        let task = DVector::from_iterator(6, (0..6).map(|_| rng.uniform(-1.0, 1.0)));
        let qd = &w * &task;
        let energy = |v: &DVector<f64>| 0.5 * v.dot(&(&m * v));
        let n = null_space_projector(&j, &w);
        for _ in 0..5 {
            let z = DVector::from_iterator(dof, (0..dof).map(|_| rng.uniform(-1.0, 1.0)));
            let other = &qd + &n * z;
            prop_assert!((&j * &other - &task).amax() < 1e-9, "the same task twist");
            prop_assert!(energy(&other) >= energy(&qd) - 1e-12, "{} < {}", energy(&other), energy(&qd));
        }
        // The projectors: J N = 0 and N N = N, for both inverses.
        for inverse in [&pinv, &w] {
            let n = null_space_projector(&j, inverse);
            prop_assert!((&j * &n).amax() < 1e-9);
            prop_assert!((&n * &n - &n).amax() < 1e-9);
        }
        // Damping bounds the inverse near a singularity.
        let damped = min_norm_inverse(&j, 0.01).unwrap();
        prop_assert!(damped.norm() <= pinv.norm() + 1e-12);
        // One damping convention: the IK's step is the damped inverse applied to the error, and
        // λ enters as J Jᵀ + λ 1 (each singular value σ of J becomes σ / (σ² + λ) in J⁺).
        let e = nalgebra::Vector6::from_iterator((0..6).map(|_| rng.uniform(-1.0, 1.0)));
        let step = screwbatch::kinematics::ik::dls_step(&j, &e, 0.01);
        let applied = &damped * DVector::from_column_slice(e.as_slice());
        prop_assert!((&step - &applied).amax() < 1e-9 * (1.0 + applied.amax()));
        let sigma = nalgebra::SVD::new(j.clone(), false, false).singular_values;
        let want = sigma.iter().map(|&s| s / (s * s + 0.01)).fold(0.0, f64::max);
        let got = damped.clone().svd(false, false).singular_values.max();
        prop_assert!((got - want).abs() < 1e-9 * want, "largest singular value of J⁺: {got} != {want}");
    }
}

#[test]
fn batched_resolution_matches_one_by_one() {
    use screwbatch::kinematics::redundancy::{Resolution, resolve_batch};
    let mut rng = Rng::fresh("resolve_batch");
    let chain = model::load("panda", None).unwrap();
    let n = 37;
    let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(&chain)).collect();
    let twists: Vec<f64> = (0..6 * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let model = Model::new(&chain);
    for resolution in [
        Resolution::MinimumNorm { damping: 0.0 },
        Resolution::MinimumNorm { damping: 0.0025 },
        Resolution::InertiaWeighted,
    ] {
        let (qd, projectors) = resolve_batch(&chain, &q, &twists, resolution).unwrap();
        assert_eq!((qd.len(), projectors.len()), (7 * n, 49 * n));
        for i in 0..n {
            let qi = &q[7 * i..7 * i + 7];
            let j = jacobian(&chain, qi, Frame::WorldAligned);
            let inverse = match resolution {
                Resolution::MinimumNorm { damping } => min_norm_inverse(&j, damping).unwrap(),
                Resolution::InertiaWeighted => weighted_inverse(&j, &crba(&model, qi)).unwrap(),
            };
            let expected = &inverse * DVector::from_column_slice(&twists[6 * i..6 * i + 6]);
            assert!(common::max_abs_diff(&qd[7 * i..7 * i + 7], expected.as_slice()) < 1e-12);
            let p = DMatrix::from_row_slice(7, 7, &projectors[49 * i..49 * i + 49]);
            assert!((&p - null_space_projector(&j, &inverse)).amax() < 1e-12);
        }
    }
    // A short twist buffer is refused, and the message counts what was needed.
    let error =
        resolve_batch(&chain, &q, &twists[..12], Resolution::InertiaWeighted).unwrap_err().to_string();
    assert!(
        error.contains("task twists") && error.contains("37 configurations need 222 twist values, not 12"),
        "{error}"
    );
}
