//! The self-motion study in the f64 reference.

mod common;

use common::Rng;
use screwbatch::batch::{Backend, Robot};
use screwbatch::kinematics::fk_space;
use screwbatch::kinematics::ik::pose_error;
use screwbatch::model;
use screwbatch::studies::redundancy::{self, Options, arm_angle};

#[test]
fn self_motion_samples_reach_the_target_in_order() {
    let mut rng = Rng::fresh("redundancy_samples");
    for name in ["panda", "iiwa14"] {
        let chain = model::load(name, None).unwrap();
        // A target from the middle half of every joint's range: near the limits the self-motion
        // can be a sliver (once, 0.07 rad of arm angle, with 28 of 400 seeds converging), and the
        // spread checked below is a property of the arm, not of every pose.
        let q0: Vec<f64> = chain
            .sampling_limits()
            .unwrap()
            .iter()
            .map(|l| {
                let (mid, half) = (0.5 * (l.lower + l.upper), 0.25 * (l.upper - l.lower));
                rng.uniform(mid - half, mid + half)
            })
            .collect();
        let target = fk_space(&chain, &q0);
        let options = Options { seed: rng.next_u64(), ..Options::new(400) };
        let robot = Robot::new(&chain, &Backend::Reference).unwrap();
        let study = redundancy::run(&robot, &target, &options).unwrap();
        assert!(study.branches >= 1 && study.samples.len() > 10, "{name}: {} samples", study.samples.len());
        let mut psi = Vec::new();
        for (k, s) in study.samples.iter().enumerate() {
            let e = pose_error(&fk_space(&chain, &s.q), &target);
            assert!(e.norm() < 1e-9, "{name}: sample {k} misses the target by {e}");
            for (x, j) in s.q.iter().zip(chain.joints()) {
                assert!(j.limits.unwrap().contains(*x));
            }
            // The inertia-weighted inverse gives the least kinetic energy (2.24).
            assert!(
                s.weighted_energy <= s.euclidean_energy * (1.0 + 1e-6) + 1e-15,
                "{name}: sample {k}: J# T has {} J, J⁺ T {} J (σ_min {:e})",
                s.weighted_energy,
                s.euclidean_energy,
                s.measures.sigma_min
            );
            assert!(s.limit_margin >= 0.0);
            psi.extend(s.arm_angle);
            // Consecutive samples of a branch are one continuation step apart.
            if k > 0 && study.samples[k - 1].branch == s.branch {
                let d = common::max_abs_diff(&s.q, &study.samples[k - 1].q);
                assert!(
                    d < 5.0 * options.step,
                    "{name}: a jump of {d} rad between samples {} and {k}",
                    k - 1
                );
            }
        }
        let spread = psi.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - psi.iter().copied().fold(f64::INFINITY, f64::min);
        eprintln!(
            "{name}: {} converged of 400, {} branch(es), {} samples, arm angle spread {spread:.2} rad",
            study.converged,
            study.branches,
            study.samples.len()
        );
        assert!(spread > 0.2, "{name}: the self-motion moves the elbow");
    }
}

#[test]
fn the_arm_angle_ignores_the_base_yaw() {
    // Turning joint 1 turns the shoulder-wrist line and the reference plane together.
    let mut rng = Rng::fresh("redundancy_arm_angle");
    let chain = model::load("panda", None).unwrap();
    for _ in 0..100 {
        let q = rng.configuration(&chain);
        let mut turned = q.clone();
        turned[0] = rng.uniform(-2.8, 2.8);
        match (arm_angle(&chain, &q), arm_angle(&chain, &turned)) {
            (Some(a), Some(b)) => {
                let d = (a - b + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                    - std::f64::consts::PI;
                assert!(d.abs() < 1e-9, "{a} vs {b}");
            }
            (a, b) => assert_eq!(a.is_some(), b.is_some()),
        }
    }
    assert!(arm_angle(&model::load("ur5e", None).unwrap(), &[0.0; 6]).is_none());
}

/// The arm angle's value, by the arms' mirror symmetry. At q = 0 the Panda and the iiwa lie in
/// the base's xz plane, their joints 1, 3, 5, 7 turning about axes in it and 2, 4, 6 about axes
/// normal to it: so (−q1, q2, −q3, q4, −q5, q6, −q7) is the mirror image of q through that plane,
/// and its arm angle is −ψ. With q1 = q3 = q5 = q7 = 0 the elbow lies in the plane of the
/// shoulder–wrist line and the vertical: ψ is 0 or π.
#[test]
fn the_arm_angle_is_odd_under_the_mirror_and_0_or_pi_in_the_plane() {
    let mut rng = Rng::fresh("redundancy_arm_angle_mirror");
    for name in ["panda", "iiwa14"] {
        let chain = model::load(name, None).unwrap();
        let (mut odd, mut planar) = (0, 0);
        for _ in 0..200 {
            let q = rng.configuration(&chain);
            let mirror: Vec<f64> =
                q.iter().enumerate().map(|(k, &x)| if k % 2 == 0 { -x } else { x }).collect();
            if let (Some(a), Some(b)) = (arm_angle(&chain, &q), arm_angle(&chain, &mirror)) {
                assert!((a + b).sin().abs() < 1e-9 && (a + b).cos() > 0.0, "{name}: ψ {a}, mirrored {b}");
                odd += 1;
            }
            let flat: Vec<f64> =
                q.iter().enumerate().map(|(k, &x)| if k % 2 == 0 { 0.0 } else { x }).collect();
            if let Some(psi) = arm_angle(&chain, &flat) {
                assert!(psi.sin().abs() < 1e-9, "{name}: ψ = {psi} in the plane, q = {flat:?}");
                planar += 1;
            }
        }
        assert!(odd > 150 && planar > 150, "{name}: {odd} mirrored, {planar} planar");
    }
}

/// The built-in arm with every revolute joint made continuous: nothing ends its self-motion.
fn continuous(name: &str) -> screwbatch::Chain {
    let text =
        model::builtin::urdf_source(name).unwrap().replace(r#"type="revolute""#, r#"type="continuous""#);
    let chain = screwbatch::Chain::from_urdf_str(&text, name, model::builtin::default_tip(name)).unwrap();
    assert!(chain.periodic().iter().all(|&p| p));
    chain
}

/// The joint-space distance of two configurations of a continuous arm, the short way round.
fn round_distance(a: &[f64], b: &[f64]) -> f64 {
    use std::f64::consts::{PI, TAU};
    common::worst(a.iter().zip(b).map(|(x, y)| ((x - y + PI).rem_euclid(TAU) - PI).abs()))
}

/// Without limits the self-motion of one target is a closed loop, along which the elbow goes
/// once round the shoulder–wrist line; on the Panda and the iiwa each loop also turns two of the
/// joints a full turn (24 of 24 tried), so that it closes only on the circle of those joints,
/// not in ℝ⁷. The continuation must come home and stop there (not walk `max_steps` round and
/// round, then as far the other way), the study must trace each loop once, and no branch may be
/// another's loop found again from a solution 2π away.
#[test]
fn a_continuous_arms_self_motion_closes_on_itself() {
    use std::f64::consts::{PI, TAU};
    let mut rng = Rng::fresh("redundancy_continuous_loops");
    for name in ["panda", "iiwa14"] {
        let chain = continuous(name);
        let options = Options { seed: rng.next_u64(), ..Options::new(200) };
        let mut turned = 0;
        for _ in 0..4 {
            let q0 = rng.configuration(&chain);
            let target = fk_space(&chain, &q0);
            let path = redundancy::continuation(&chain, &target, &q0, &options);
            assert!(path.len() < options.max_steps, "{name}: {} steps, never home", path.len());
            let (first, last) = (&path[0], &path[path.len() - 1]);
            assert!(round_distance(first, last) < options.step, "{name}: the loop ends away from its start");
            turned += usize::from(first.iter().zip(last).any(|(a, b)| (a - b).abs() > PI));
            // The loop is the whole self-motion: the elbow's angle leaves no gap round the circle.
            let mut psi: Vec<f64> = path.iter().filter_map(|q| arm_angle(&chain, q)).collect();
            psi.sort_by(f64::total_cmp);
            let gap = (psi.windows(2).map(|w| w[1] - w[0])).fold(psi[0] + TAU - psi[psi.len() - 1], f64::max);
            assert!(gap < 0.1, "{name}: the loop's arm angles leave a gap of {gap} rad");
            for (k, q) in path.iter().enumerate() {
                let e = pose_error(&fk_space(&chain, q), &target);
                assert!(e.norm() < 1e-9, "{name}: step {k} misses the target by {e}");
            }
            // And the study through the batched API: its branches are distinct loops.
            let robot = Robot::new(&chain, &Backend::Reference).unwrap();
            let study = redundancy::run(&robot, &target, &options).unwrap();
            let paths: Vec<Vec<&Vec<f64>>> = (0..study.branches)
                .map(|b| study.samples.iter().filter(|s| s.branch == b).map(|s| &s.q).collect())
                .collect();
            for (a, pa) in paths.iter().enumerate() {
                assert!(pa.len() < options.max_steps, "{name}: branch {a} has {} samples", pa.len());
                for (b, pb) in paths.iter().enumerate().skip(a + 1) {
                    let near = pb.iter().map(|q| round_distance(q, pa[0])).fold(f64::INFINITY, f64::min);
                    assert!(
                        near > options.branch_radius,
                        "{name}: branches {a} and {b} are one loop ({near} rad apart)"
                    );
                }
            }
            eprintln!(
                "{name}: a loop of {} steps; the study: {} branches, {} samples",
                path.len(),
                study.branches,
                study.samples.len()
            );
        }
        assert!(turned > 0, "{name}: no loop turned a joint round, so nothing tested the wrap");
    }
}

/// The arm angle's zero and sense: ψ turns the elbow right-handed about the line from the
/// shoulder to the wrist, from the half-plane on the side of the base's +z. So turning the
/// elbow's offset from that line back by ψ about it (Rodrigues, not the atan2 of `arm_angle`)
/// lands it on that half-plane; and the Panda's ready pose, elbow up, has ψ = 0.
#[test]
fn the_arm_angle_turns_right_handed_about_the_shoulder_wrist_line() {
    use nalgebra::{Rotation3, Unit, Vector3};
    let mut rng = Rng::fresh("redundancy_arm_angle_sense");
    for name in ["panda", "iiwa14"] {
        let chain = model::load(name, None).unwrap();
        let mut checked = 0;
        for _ in 0..200 {
            let q = rng.configuration(&chain);
            let Some(psi) = arm_angle(&chain, &q) else { continue };
            let links = screwbatch::kinematics::fk_links(&chain, &q);
            let (s, e, w) = (links[1].p, links[3].p, links[5].p);
            let u = Unit::new_normalize(w - s);
            let back = Rotation3::from_axis_angle(&u, -psi) * (e - s);
            let (off_line, up) = (back - u.into_inner() * back.dot(&u), Vector3::z() - u.into_inner() * u.z);
            if off_line.norm() < 1e-3 || up.norm() < 1e-3 {
                continue; // the angle is ill-conditioned there
            }
            let miss = (off_line.normalize() - up.normalize()).norm();
            assert!(
                miss < 1e-9,
                "{name}: ψ = {psi}: turned back by ψ the elbow is {miss} off the +z half-plane"
            );
            checked += 1;
        }
        assert!(checked > 150, "{name}: {checked} checked");
    }
    let panda = model::load("panda", None).unwrap();
    let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    assert!(arm_angle(&panda, &ready).unwrap().abs() < 1e-9);
}

/// The limit margin counts the limits of the mimic joints a coordinate drives: the Panda to its
/// right finger, whose joint follows the left finger's coordinate, with the right finger's range
/// halved to [0, 0.02] m: at 0.015 m the margin is the right finger's 0.005, not the left's
/// 0.015; an unlimited arm has none.
#[test]
fn the_limit_margin_counts_the_mimic_joints_limits() {
    let text = model::builtin::urdf_source("panda").unwrap();
    let (at, right) = (text.find(r#"<joint name="panda_finger_joint2""#).unwrap(), r#"upper="0.04""#);
    let narrowed = format!("{}{}", &text[..at], text[at..].replacen(right, r#"upper="0.02""#, 1));
    let chain = screwbatch::Chain::from_urdf_str(&narrowed, "panda", Some("panda_rightfinger")).unwrap();
    let q = [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0, 0.015];
    assert!((redundancy::limit_margin(&chain, &q) - 0.005).abs() < 1e-12);
    let plain = screwbatch::Chain::from_urdf_str(text, "panda", Some("panda_rightfinger")).unwrap();
    assert!((redundancy::limit_margin(&plain, &q) - 0.015).abs() < 1e-12);
    assert_eq!(redundancy::limit_margin(&continuous("panda"), &[9.0; 7]), f64::INFINITY);
}
