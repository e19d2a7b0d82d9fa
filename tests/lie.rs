//! The f64 reference of chapter 1: identities as properties, and hand-picked edge cases.

mod common;

use approx::assert_relative_eq;
use common::strategies::*;
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use screwbatch::lie::inertia::InertiaError;
use screwbatch::lie::{Pose, Screw, SpatialInertia, Twist, Wrench, so3};
use std::f64::consts::PI;

fn pose_close(a: &Pose, b: &Pose, eps: f64) -> bool {
    (a.to_matrix() - b.to_matrix()).abs().max() <= eps
}

proptest! {
    #[test]
    fn so3_vee_hat(x in vector3(3.0)) {
        prop_assert_eq!(so3::vee(&so3::hat(&x)), x);
    }

    #[test]
    fn se3_vee_hat(t in twist(PI)) {
        prop_assert_eq!(Twist::vee(&t.hat()), t);
    }

    #[test]
    fn exp_of_log_is_identity(h in pose()) {
        prop_assert!(pose_close(&Pose::exp(&h.log()), &h, 1e-12), "{:?}", h);
    }

    #[test]
    fn log_of_exp_is_identity_in_principal_range(t in twist(PI - 1e-3)) {
        let back = Pose::exp(&t).log();
        prop_assert!((back - t).to_vector().abs().max() < 1e-10, "{:?} -> {:?}", t, back);
    }

    #[test]
    fn exp_is_a_rigid_motion(t in twist(PI)) {
        let r = Pose::exp(&t).r;
        prop_assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn adjoint_of_product(a in pose(), b in pose()) {
        let lhs = (a * b).adjoint();
        let rhs = a.adjoint() * b.adjoint();
        prop_assert!((lhs - rhs).abs().max() < 1e-12);
    }

    #[test]
    fn adjoint_is_conjugation(h in pose(), t in twist(PI)) {
        let via_ad = Twist::from_vector(&(h.adjoint() * t.to_vector()));
        let via_matrix = Twist::vee(&(h.to_matrix() * t.hat() * h.inverse().to_matrix()));
        prop_assert!((via_ad - via_matrix).to_vector().abs().max() < 1e-12);
        prop_assert!((h.act_twist(&t) - via_ad).to_vector().abs().max() < 1e-12);
    }

    #[test]
    fn bracket_is_ad_and_matrix_commutator(a in twist(PI), b in twist(PI)) {
        let via_ad = Twist::from_vector(&(a.ad() * b.to_vector()));
        let commutator = Twist::vee(&(a.hat() * b.hat() - b.hat() * a.hat()));
        prop_assert!((a.bracket(&b) - via_ad).to_vector().abs().max() < 1e-12);
        prop_assert!((a.bracket(&b) - commutator).to_vector().abs().max() < 1e-12);
    }

    #[test]
    fn power_is_frame_invariant(h in pose(), t in twist(PI), w in wrench()) {
        // Twist and wrench both given in frame i, moved to frame j by h = H_i^j.
        let before = w.power(&t);
        let after = h.act_wrench(&w).power(&h.act_twist(&t));
        prop_assert!((before - after).abs() < 1e-10 * (1.0 + before.abs()));
        // And the transpose rule: (W^i)ᵀ = Ad_{H_i^j}ᵀ (W^j)ᵀ.
        let back = h.adjoint().transpose() * h.act_wrench(&w).to_vector();
        prop_assert!((back - w.to_vector()).abs().max() < 1e-10);
    }

    #[test]
    fn chasles_round_trip(t in twist(PI)) {
        let back = Screw::of_twist(&t).to_twist();
        prop_assert!((back - t).to_vector().abs().max() < 1e-12);
    }

    #[test]
    fn chasles_axis_is_fixed_by_the_motion(t in twist(PI)) {
        // Points on the screw axis move only along it (section 1.3.2).
        match Screw::of_twist(&t) {
            Screw::Finite { axis, pitch, magnitude } => {
                let r = axis.closest_point_to_origin();
                let velocity = t.v + t.w.cross(&r);
                prop_assert!((velocity - axis.direction * pitch * magnitude).norm() < 1e-10);
            }
            other => prop_assert!(t.w.norm() == 0.0, "a twist with ω = {:?} gave {other:?}", t.w),
        }
    }

    #[test]
    fn poinsot_round_trip(w in wrench()) {
        let back = Screw::of_wrench(&w).to_wrench();
        prop_assert!((back.to_vector() - w.to_vector()).abs().max() < 1e-12);
    }

    #[test]
    fn co_energy_is_frame_invariant(i in inertia(), h in pose(), t in twist(PI)) {
        let moved = i.transformed(&h);
        let e = i.co_energy(&t);
        prop_assert!((moved.co_energy(&h.act_twist(&t)) - e).abs() < 1e-10 * (1.0 + e));
        // The structured change of frame equals Ad_{H_k^i}ᵀ I^i Ad_{H_k^i}.
        let ad = h.inverse().adjoint();
        prop_assert!((moved.matrix() - ad.transpose() * i.matrix() * ad).abs().max() < 1e-10);
    }

    #[test]
    fn twists_and_wrenches_add_and_scale_as_their_coordinates(
        a in twist(PI), b in twist(PI), f in wrench(), g in wrench(), s in -3.0..3.0f64,
    ) {
        let (x, y) = (a.to_vector(), b.to_vector());
        prop_assert_eq!((a + b).to_vector(), x + y);
        prop_assert_eq!((a - b).to_vector(), x - y);
        prop_assert_eq!((-a).to_vector(), -x);
        prop_assert_eq!((a * s).to_vector(), x * s);
        let (x, y) = (f.to_vector(), g.to_vector());
        prop_assert_eq!((f + g).to_vector(), x + y);
        prop_assert_eq!((-f).to_vector(), -x);
        prop_assert_eq!((f * s).to_vector(), x * s);
    }

    #[test]
    fn momentum_transforms_like_a_wrench(i in inertia(), h in pose(), t in twist(PI)) {
        let moved = i.transformed(&h).momentum(&h.act_twist(&t));
        prop_assert!((moved.to_vector() - h.act_wrench(&i.momentum(&t)).to_vector()).abs().max() < 1e-9);
    }
}

/// The hand-picked angles of the text's edge cases, about random axes.
#[test]
fn exp_log_at_edge_angles() {
    let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
    let v = Vector3::new(0.3, 0.1, -0.7);
    for theta in [0.0, 1e-8, 1e-4, 1e-2, 0.1, PI - 1e-6, PI] {
        let t = Twist::new(axis * theta, v);
        let h = Pose::exp(&t);
        assert!(pose_close(&Pose::exp(&h.log()), &h, 1e-13), "θ = {theta}");
        let back = h.log();
        if theta < PI {
            assert_relative_eq!(back.to_vector(), t.to_vector(), epsilon = 1e-9);
        } else {
            // At π the axis sign is free; the rotation angle is not.
            assert_relative_eq!(back.w.norm(), PI, epsilon = 1e-12);
        }
    }
}

/// The logarithm of a small turn about x with `p ⊥ x`, against its closed form: the exponential
/// gives `p = a v + b x̂ × v` (`a = sin θ/θ`, `b = (1 − cos θ)/θ = 2 sin²(θ/2)/θ`, no
/// cancellation), so `v = (a p − b x̂ × p)/(a² + b²)`. Below the Taylor switch (θ = 0.01) the log
/// uses the series of `(1 − (θ/2) cot(θ/2))/θ²`: its next term is ~1e-18 of it, so `v` is held to
/// 1e-15 on either side of the switch (a series term off by its sign moves `v` by ~5e-11).
#[test]
fn log_of_a_small_turn_matches_its_closed_form() {
    let p = Vector3::new(0.0, 1.5, -1.2);
    for theta in [1e-6f64, 1e-3, 5e-3, 0.0099, 0.0101, 0.02, 0.3] {
        let (a, b) = (theta.sin() / theta, 2.0 * (0.5 * theta).sin().powi(2) / theta);
        let want = (p * a - Vector3::x().cross(&p) * b) / (a * a + b * b);
        let h = Pose::new(so3::exp(&(Vector3::x() * theta)), p);
        let t = h.log();
        assert!((t.w - Vector3::x() * theta).norm() < 1e-14 * theta, "θ = {theta}: ω = {:?}", t.w);
        assert!((t.v - want).abs().max() < 1e-15, "θ = {theta}: {:e}", (t.v - want).abs().max());
    }
}

/// Across the Taylor switch, the coefficients and the exponential are continuous to rounding.
/// `C = (θ − sin θ)/θ³` cancels to about ε/θ² just above the switch (1e-12 relative), but it
/// multiplies `ω̃²`, of size θ², so the pose itself stays at rounding: that is what is held here.
#[test]
fn exp_continuous_across_switch() {
    let switch = screwbatch::lie::TAYLOR_THETA_SQ_F64;
    let (below, above) = (so3::exp_coefficients(switch * (1.0 - 1e-12)), so3::exp_coefficients(switch));
    assert_relative_eq!(below.0, above.0, epsilon = 1e-15);
    assert_relative_eq!(below.1, above.1, epsilon = 1e-15);
    assert_relative_eq!(below.2, above.2, epsilon = 1e-11);
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    let v = Vector3::new(1.0, 2.0, -1.0);
    let at = |t2: f64| Pose::exp(&Twist::new(axis * t2.sqrt(), v)).to_matrix();
    // θ itself moves by 5e-15 between the two points, so the pose may move by about 1e-14.
    assert!((at(switch * (1.0 - 1e-12)) - at(switch)).abs().max() < 5e-14);
}

/// Against values computed by hand: a quarter turn about z with v = (1, 0, 0).
#[test]
fn exp_golden_value() {
    let h = Pose::exp(&Twist::new(Vector3::new(0.0, 0.0, PI / 2.0), Vector3::new(1.0, 0.0, 0.0)));
    // p = V v with V = 1 + (1 − cos θ)/θ² ω̃ + (θ − sin θ)/θ³ ω̃², θ = π/2.
    let t = PI / 2.0;
    assert_relative_eq!(h.p, Vector3::new(1.0 - (t - 1.0) / t, 1.0 / t, 0.0), epsilon = 1e-15);
    assert_relative_eq!(h.r, Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0), epsilon = 1e-15);
}

#[test]
fn log_near_pi_keeps_the_axis() {
    let axis = Vector3::new(0.2, 0.9, -0.4).normalize();
    for d in [0.0, 1e-12, 1e-9, 1e-6, 1e-3] {
        let r = so3::exp(&(axis * (PI - d)));
        let w = so3::log(&r);
        assert_relative_eq!(w, axis * (PI - d), epsilon = 1e-9);
        assert_relative_eq!(so3::exp(&w), r, epsilon = 1e-14);
    }
}

#[test]
fn pure_translation() {
    let t = Twist::new(Vector3::zeros(), Vector3::new(0.5, -1.0, 2.0));
    let h = Pose::exp(&t);
    assert_eq!(h.r, Matrix3::identity());
    assert_eq!(h.p, t.v);
    assert_eq!(h.log(), t);
    match Screw::of_twist(&t) {
        Screw::Infinite { direction, magnitude } => {
            assert_relative_eq!(direction * magnitude, t.v, epsilon = 1e-15);
        }
        other => panic!("a pure translation has infinite pitch, got {other:?}"),
    }
    assert_eq!(Screw::of_twist(&Twist::zero()), Screw::Zero);
}

#[test]
fn pure_rotation_and_couple() {
    let point = Vector3::new(0.1, 0.2, 0.3);
    let t = Twist::revolute(&Vector3::z(), &point);
    let s = Screw::of_twist(&t);
    assert!(s.is_pure_rotation(1e-15), "{s:?}");
    let Screw::Finite { axis, .. } = s else { panic!("a revolute twist is a finite screw, got {s:?}") };
    // The axis passes through the point, and its Plücker moment is point × direction.
    assert_relative_eq!(axis.moment, point.cross(&Vector3::z()), epsilon = 1e-15);
    assert_relative_eq!(axis.closest_point_to_origin(), Vector3::new(0.1, 0.2, 0.0), epsilon = 1e-15);
    let couple = Wrench::new(Vector3::new(0.0, 0.0, 2.0), Vector3::zeros());
    assert!(matches!(Screw::of_wrench(&couple), Screw::Infinite { magnitude, .. } if magnitude == 2.0));
}

#[test]
fn inertia_rejects_unphysical() {
    let c = Vector3::zeros();
    assert!(matches!(SpatialInertia::new(-1.0, c, Matrix3::identity()), Err(InertiaError::Mass(_))));
    assert!(matches!(
        SpatialInertia::new(1.0, c, Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0))),
        Err(InertiaError::NotPositiveDefinite(_))
    ));
    assert!(matches!(
        SpatialInertia::new(1.0, c, Matrix3::from_diagonal(&Vector3::new(1.0, 0.2, 0.3))),
        Err(InertiaError::Triangle(_))
    ));
    let mut skew = Matrix3::identity();
    skew[(0, 1)] = 0.1;
    assert!(matches!(SpatialInertia::new(1.0, c, skew), Err(InertiaError::NotSymmetric)));
    assert!(matches!(
        SpatialInertia::new(0.0, c, Matrix3::identity()),
        Err(InertiaError::MasslessWithInertia)
    ));
    assert!(SpatialInertia::new(0.0, c, Matrix3::zeros()).is_ok());
}

/// A flat plate lies on the triangle inequality's boundary (`J_zz = J_xx + J_yy` for a lamina):
/// physical, and accepted however it is turned, its rounding within the check's relative slack.
#[test]
fn inertia_accepts_the_triangle_boundary() {
    let mut rng = common::Rng::fresh("inertia_boundary");
    for _ in 0..200 {
        let axis = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        let r = so3::exp(&(axis * 1.5));
        let [a, b] = [rng.uniform(0.001, 0.1), rng.uniform(0.001, 0.1)];
        let body = SpatialInertia::from_second_moments(2.0, Vector3::zeros(), [a, b, 0.0], &r);
        assert!(body.is_ok(), "a lamina of second moments ({a}, {b}) turned by {axis:?}: {body:?}");
    }
    // Just past the boundary is refused: J_zz 1e-6 more than J_xx + J_yy.
    let past = Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.3 + 1e-6));
    assert!(matches!(SpatialInertia::new(1.0, Vector3::zeros(), past), Err(InertiaError::Triangle(_))));
}

/// URDF's `rpy`: fixed-axis roll about x, then pitch about y, then yaw about z,
/// `R = Rz(y) Ry(p) Rx(r)`, written out by hand.
#[test]
fn rpy_is_roll_then_pitch_then_yaw_about_fixed_axes() {
    let (r, p, y) = (0.3f64, -0.7f64, 1.9f64);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    let h = Pose::from_xyz_rpy([0.1, 0.2, 0.3], [r, p, y]);
    assert_relative_eq!(h.r, rz * ry * rx, epsilon = 1e-15);
    assert_eq!(h.p, Vector3::new(0.1, 0.2, 0.3));
}

#[test]
fn combined_inertia_equals_matrix_sum() {
    let a = SpatialInertia::new(
        2.0,
        Vector3::new(0.1, 0.0, 0.2),
        Matrix3::from_diagonal(&Vector3::new(0.3, 0.4, 0.5)),
    )
    .unwrap();
    let b = SpatialInertia::new(
        1.0,
        Vector3::new(-0.3, 0.2, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.1)),
    )
    .unwrap();
    assert_relative_eq!(a.combined(&b).matrix(), a.matrix() + b.matrix(), epsilon = 1e-14);
}
