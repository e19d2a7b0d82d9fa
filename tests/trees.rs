//! Kinematic trees on their bases, in the f64 reference: against Pinocchio 4.1's numbers
//! (`tests/data/trees/*.json`, written once by `tests/pinocchio/make_tree_fixtures.py`, in our
//! conventions) and against identities of their own.
//!
//! Tolerance: both sides are f64 over the same tree, so they differ by rounding alone, a few
//! ulps per joint on the path; 1e-9 relative to the largest entry of each result (and to 1)
//! leaves three orders of magnitude of room over the deepest tree here (G1's 48 coordinates)
//! and still catches a wrong sign, axis or frame.

mod common;

use nalgebra::{DMatrix, DVector, Matrix4, Vector3, Vector6};
use screwbatch::dynamics::tree::{aba, crba, kinetic_energy, rnea};
use screwbatch::kinematics::Frame;
use screwbatch::kinematics::tree::{frame_jacobian, frame_poses};
use screwbatch::model::{Base, Motion, Tree};
use screwbatch::{Chain, Wrench};
use serde_json::Value;

const TOL: f64 = 1e-9;

use common::trees::{fixtures, tree_of, trees};

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// `got` within [`TOL`] of `want`, relative to the largest entry of `want` (and 1).
fn close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: sizes");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let worst = got.iter().zip(want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= TOL * scale, "{what}: off by {worst:e} (scale {scale:e})\n got {got:?}\nwant {want:?}");
}

#[test]
fn the_joints_and_frames_come_in_pinocchios_order() {
    for (name, fx) in fixtures() {
        let tree = tree_of(&fx);
        assert_eq!(
            (tree.nq(), tree.nv()),
            (fx["nq"].as_u64().unwrap() as usize, fx["nv"].as_u64().unwrap() as usize),
            "{name}"
        );
        let joints: Vec<&str> =
            fx["joints"].as_array().unwrap().iter().map(|j| j["name"].as_str().unwrap()).collect();
        let ours: Vec<&str> = tree.joints().iter().map(|j| j.name.as_str()).collect();
        assert_eq!(ours, joints, "{name}: the joints");
        for (j, p) in tree.joints().iter().zip(fx["joints"].as_array().unwrap()) {
            let want = (p["idx_q"].as_u64().unwrap() as usize, p["idx_v"].as_u64().unwrap() as usize);
            assert_eq!((j.q_index, j.v_index), want, "{name}: where '{}' is in q and v", j.name);
            assert_eq!(
                (j.nq(), j.nv()),
                (p["nq"].as_u64().unwrap() as usize, p["nv"].as_u64().unwrap() as usize)
            );
            let parent = j.parent.map(|i| tree.joints()[i].name.as_str());
            assert_eq!(parent, p["parent"].as_str(), "{name}: the parent of '{}'", j.name);
            match (&j.mimic, p["mimic"].as_object()) {
                (None, None) => {}
                (Some(f), Some(m)) => {
                    assert_eq!(tree.joints()[f.master].name, m["joint"].as_str().unwrap());
                    assert_eq!(
                        (f.multiplier, f.offset),
                        (m["multiplier"].as_f64().unwrap(), m["offset"].as_f64().unwrap())
                    );
                }
                other => panic!("{name}: '{}' mimics {other:?}", j.name),
            }
        }
        let frames: Vec<(&str, Option<&str>)> = fx["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| (f["name"].as_str().unwrap(), f["parent_joint"].as_str()))
            .collect();
        let ours: Vec<(&str, Option<&str>)> = tree
            .frames()
            .iter()
            .map(|f| (f.name.as_str(), f.body.map(|b| tree.joints()[b].name.as_str())))
            .collect();
        assert_eq!(ours, frames, "{name}: the frames, each with the joint that carries it");
    }
}

#[test]
fn every_frame_pose_and_frame_jacobian_matches_pinocchio() {
    for (name, fx) in fixtures() {
        let tree = tree_of(&fx);
        let all: Vec<usize> = (0..tree.frames().len()).collect();
        let chosen: Vec<usize> = fx["jacobian_frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| tree.frame_index(f.as_str().unwrap()).unwrap())
            .collect();
        for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
            let q = numbers(&s["q"]);
            let poses = frame_poses(&tree, &q, &all);
            for (f, (pose, want)) in poses.iter().zip(s["poses"].as_array().unwrap()).enumerate() {
                let got: Vec<f64> = pose.to_matrix().transpose().as_slice().to_vec(); // row-major
                close(
                    &format!("{name} sample {k}: the pose of '{}'", tree.frames()[f].name),
                    &got,
                    &numbers(want),
                );
            }
            let bodies = tree.placements(&q);
            for (frame, key) in [
                (Frame::Space, "world"),
                (Frame::Body, "local"),
                (Frame::WorldAligned, "local_world_aligned"),
            ] {
                for (f, want) in chosen.iter().zip(s["jacobians"][key].as_array().unwrap()) {
                    let j = frame_jacobian(&tree, &bodies, *f, frame);
                    let got: Vec<f64> = j.transpose().as_slice().to_vec();
                    close(
                        &format!("{name} sample {k}: the {key} Jacobian of '{}'", tree.frames()[*f].name),
                        &got,
                        &numbers(want),
                    );
                }
            }
        }
    }
}

fn gravity(fx: &Value) -> Vector3<f64> {
    Vector3::from_column_slice(&numbers(&fx["gravity"]))
}

/// The sample's external wrenches, one per link of the tree (zero where it names none).
fn external(tree: &Tree, s: &Value) -> Vec<Wrench> {
    let mut w = vec![Wrench::zero(); tree.frames().len()];
    for f in s["fext"].as_array().unwrap() {
        let at = tree.frame_index(f["link"].as_str().unwrap()).unwrap();
        w[at] = Wrench::from_vector(&Vector6::from_column_slice(&numbers(&f["wrench"])));
    }
    w
}

#[test]
fn rnea_crba_and_aba_match_pinocchio_with_and_without_external_wrenches() {
    for (name, fx) in fixtures() {
        let tree = tree_of(&fx);
        let g = gravity(&fx);
        for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
            let (q, v, a) = (numbers(&s["q"]), numbers(&s["v"]), numbers(&s["a"]));
            let at = |what: &str| format!("{name} sample {k}: {what}");
            close(&at("rnea"), rnea(&tree, &q, &v, &a, &g, &[]).as_slice(), &numbers(&s["rnea"]));
            close(&at("crba"), crba(&tree, &q).transpose().as_slice(), &numbers(&s["crba"]));
            let tau = numbers(&s["aba_tau"]);
            // Pinocchio's own ABA where it runs (not with mimic joints), else its M⁻¹(τ − h).
            let want = if s["aba"].is_null() { numbers(&s["aba_via_crba"]) } else { numbers(&s["aba"]) };
            close(&at("aba"), aba(&tree, &q, &v, &tau, &g, &[]).unwrap().as_slice(), &want);
            let fext = external(&tree, s);
            close(
                &at("rnea with fext"),
                rnea(&tree, &q, &v, &a, &g, &fext).as_slice(),
                &numbers(&s["rnea_fext"]),
            );
            if !s["aba_fext"].is_null() {
                let got = aba(&tree, &q, &v, &tau, &g, &fext).unwrap();
                close(&at("aba with fext"), got.as_slice(), &numbers(&s["aba_fext"]));
            }
            let energy = kinetic_energy(&tree, &q, &v);
            close(&at("kinetic energy"), &[energy], &[s["kinetic_energy"].as_f64().unwrap()]);
        }
    }
}

/// A deterministic stream of numbers in [−1, 1): the same tests on every run.
fn wiggle(seed: u64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let x = (seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ (i as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9))
            .rotate_left(17);
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

#[test]
fn aba_inverts_rnea_and_the_mass_matrix_is_rneas_columns() {
    let g = Vector3::new(0.3, -0.2, -9.81);
    for (t, tree) in trees().iter().enumerate() {
        for sample in 0..3u32 {
            let q = tree.random(t as u64, sample).unwrap();
            let (v, a) = (wiggle(sample as u64, tree.nv()), wiggle(100 + sample as u64, tree.nv()));
            let tau = rnea(tree, &q, &v, &a, &g, &[]);
            let back = aba(tree, &q, &v, tau.as_slice(), &g, &[]).unwrap();
            close(&format!("{} aba(rnea(a))", tree.name()), back.as_slice(), &a);
            // M's column k is rnea(e_k) − rnea(0) with no velocity and no gravity.
            let m = crba(tree, &q);
            let zero = vec![0.0; tree.nv()];
            let columns = DMatrix::from_fn(tree.nv(), tree.nv(), |r, c| {
                let mut e = zero.clone();
                e[c] = 1.0;
                rnea(tree, &q, &zero, &e, &Vector3::zeros(), &[])[r]
            });
            close(&format!("{} M = RNEA's columns", tree.name()), m.as_slice(), columns.as_slice());
            assert!((m.clone() - m.transpose()).amax() <= TOL * m.amax(), "{}: M is symmetric", tree.name());
            assert!(m.clone().cholesky().is_some(), "{}: M is positive definite", tree.name());
            let v = DVector::from_column_slice(&v);
            let half = 0.5 * v.dot(&(&m * &v));
            close(&format!("{} ½ vᵀ M v", tree.name()), &[kinetic_energy(tree, &q, v.as_slice())], &[half]);
        }
    }
}

#[test]
fn a_free_base_without_inertia_of_its_own_about_the_first_axis_is_singular() {
    // UR5e's base_link is massless: on a free base, the base's yaw and the shoulder's pan turn
    // the same inertia, and M is singular. ABA says so rather than dividing by rounding.
    let tree = Tree::builtin("ur5e", Base::Free).unwrap();
    let q = tree.random(1, 0).unwrap();
    let zero = vec![0.0; tree.nv()];
    assert!(aba(&tree, &q, &zero, &zero, &Vector3::new(0.0, 0.0, -9.81), &[]).is_none());
}

#[test]
fn frame_jacobians_are_the_derivative_of_the_frame_poses_through_integrate() {
    // The body Jacobian maps v to H⁻¹ Ḣ: H(q ⊕ ε v) ≈ H(q) exp(ε J_b v), to O(ε²).
    let eps = 1e-6;
    for (t, tree) in trees().iter().enumerate() {
        let q = tree.random(7 + t as u64, 0).unwrap();
        let v = wiggle(t as u64, tree.nv());
        let bodies = tree.placements(&q);
        let ahead = tree.integrate(&q, &v, eps);
        let behind = tree.integrate(&q, &v, -eps);
        for f in 0..tree.frames().len() {
            let j = frame_jacobian(tree, &bodies, f, Frame::Body);
            let twist = &j * DVector::from_column_slice(&v);
            let (h1, h0) = (frame_poses(tree, &ahead, &[f])[0], frame_poses(tree, &behind, &[f])[0]);
            let numeric = (h0.inverse() * h1).log().to_vector() / (2.0 * eps);
            let scale = twist.amax().max(1.0);
            let worst = (numeric - Vector6::from_column_slice(twist.as_slice())).amax();
            // Central differences: O(ε²) truncation, and rounding of about 1e-16 / ε.
            assert!(
                worst < 1e-6 * scale,
                "{} frame '{}': off by {worst:e}",
                tree.name(),
                tree.frames()[f].name
            );
        }
    }
}

#[test]
fn a_trees_fk_at_a_leaf_is_the_chain_to_that_leaf() {
    for (path, tips) in [
        ("tests/data/urdf/baxter.urdf", vec!["left_gripper", "right_gripper"]),
        (
            "tests/data/urdf/pr2.urdf",
            vec!["r_gripper_l_finger_tip_link", "l_gripper_palm_link", "head_tilt_link"],
        ),
        ("tests/data/urdf/solo12.urdf", vec!["FL_FOOT", "HR_FOOT"]),
    ] {
        let path = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
        let tree = Tree::from_urdf_file(&path, Base::Fixed).unwrap();
        for tip in tips {
            let chain = Chain::from_urdf_file(&path, Some(tip)).unwrap();
            let f = tree.frame_index(tip).unwrap();
            for sample in 0..3u32 {
                let q = tree.random(11, sample).unwrap();
                // The chain's coordinates, by name, from the tree's configuration.
                let qc: Vec<f64> = chain
                    .joints()
                    .iter()
                    .map(|c| q[tree.joints().iter().find(|j| j.name == c.name).unwrap().q_index])
                    .collect();
                let want = screwbatch::kinematics::fk_space(&chain, &qc).to_matrix();
                let got = frame_poses(&tree, &q, &[f])[0].to_matrix();
                close(&format!("{path} at '{tip}'"), got.as_slice(), want.as_slice());
                let bodies = tree.placements(&q);
                let jt = frame_jacobian(&tree, &bodies, f, Frame::Space);
                let jc = screwbatch::kinematics::jacobian(&chain, &qc, Frame::Space);
                for (c, joint) in chain.joints().iter().enumerate() {
                    let at = tree.joints().iter().find(|j| j.name == joint.name).unwrap().v_index;
                    close(
                        &format!("{path} at '{tip}': column '{}'", joint.name),
                        jt.column(at).as_slice(),
                        jc.column(c).as_slice(),
                    );
                }
            }
        }
    }
}

#[test]
fn integrate_and_difference_are_inverse() {
    for (t, tree) in trees().iter().enumerate() {
        for sample in 0..4u32 {
            let (q0, q1) =
                (tree.random(t as u64, sample).unwrap(), tree.random(t as u64, sample + 50).unwrap());
            let back = tree.integrate(&q0, &tree.difference(&q0, &q1), 1.0);
            // The same pose of every link: a quaternion's sign and a planar angle's whole turns
            // are not the configuration's to keep.
            let all: Vec<usize> = (0..tree.frames().len()).collect();
            for (a, b) in frame_poses(tree, &back, &all).iter().zip(frame_poses(tree, &q1, &all)) {
                close(
                    &format!("{}: integrate(q0, q1 ⊖ q0)", tree.name()),
                    a.to_matrix().as_slice(),
                    b.to_matrix().as_slice(),
                );
            }
            for j in tree.joints().iter().filter(|j| j.mimic.is_none()) {
                let r = j.q_index..j.q_index + j.motion.nq();
                match j.motion {
                    Motion::Revolute(_) | Motion::Prismatic(_) => {
                        close("a joint's coordinate", &back[r.clone()], &q1[r])
                    }
                    Motion::Free => {
                        let dot: f64 = back[j.q_index + 3..r.end]
                            .iter()
                            .zip(&q1[j.q_index + 3..r.end])
                            .map(|(a, b)| a * b)
                            .sum();
                        assert!((dot.abs() - 1.0).abs() < 1e-9, "the same unit quaternion up to its sign");
                    }
                    Motion::Planar => {}
                }
            }
            // And difference(q, integrate(q, v)) = v for a step within half a turn.
            let v: Vec<f64> = wiggle(sample as u64 + 9, tree.nv()).iter().map(|x| 0.5 * x).collect();
            close(
                &format!("{}: (q ⊕ v) ⊖ q", tree.name()),
                &tree.difference(&q0, &tree.integrate(&q0, &v, 1.0)),
                &v,
            );
        }
    }
}

#[test]
fn a_free_base_adds_root_joint_and_a_planar_base_moves_in_the_plane() {
    let fixed = Tree::builtin("ur5e", Base::Fixed).unwrap();
    let free = Tree::builtin("ur5e", Base::Free).unwrap();
    let planar = Tree::builtin("ur5e", Base::Planar).unwrap();
    assert_eq!(
        (fixed.nq(), fixed.nv(), free.nq(), free.nv(), planar.nq(), planar.nv()),
        (6, 6, 13, 12, 9, 9)
    );
    assert_eq!(free.joints()[0].name, "root_joint");
    // The root link's pose is the free joint's configuration.
    let mut q = free.neutral();
    q[..7].copy_from_slice(&[0.5, -1.0, 2.0, 0.5f64.sqrt(), 0.0, 0.0, 0.5f64.sqrt()]);
    let root = frame_poses(&free, &q, &[0])[0].to_matrix();
    #[rustfmt::skip]
    let want = Matrix4::new(0.0, -1.0, 0.0, 0.5, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 1.0);
    close("the root's pose", root.as_slice(), want.as_slice());
    // Every link above the base moves with it; with the base at the identity, as on a fixed base.
    let (qf, qb) = (fixed.random(5, 0).unwrap(), free.neutral());
    let mut qb = qb;
    qb[7..].copy_from_slice(&qf);
    let all: Vec<usize> = (0..fixed.frames().len()).collect();
    for (a, b) in frame_poses(&fixed, &qf, &all).iter().zip(frame_poses(&free, &qb, &all)) {
        close("at the neutral base", a.to_matrix().as_slice(), b.to_matrix().as_slice());
    }
    // A quaternion off unit norm is refused, naming the joint.
    q[3] = 2.0;
    assert!(free.check_configuration(&q).unwrap_err().contains("'root_joint'"));
}

#[test]
fn the_fast_paths_frame_poses_and_jacobians_match_the_reference() {
    use screwbatch::batch::{Backend, TreeRobot};
    let mut rng = common::Rng::fresh("fast_tree_kinematics");
    for tree in trees() {
        let fast = TreeRobot::new(&tree, &Backend::Fast).unwrap();
        assert!(fast.describe().starts_with("cpu (f32"), "{}", fast.describe());
        common::trees::check_kinematics(
            &fast,
            &mut rng,
            &[1, 17, 33],
            common::trees::Tolerances::f32(tree.nv()),
        );
    }
}

#[test]
fn the_fast_paths_tree_dynamics_match_the_reference() {
    use screwbatch::batch::{Backend, TreeRobot};
    let mut rng = common::Rng::fresh("fast_tree_dynamics");
    for tree in trees() {
        let fast = TreeRobot::new(&tree, &Backend::Fast).unwrap();
        common::trees::check_dynamics(
            &fast,
            &mut rng,
            &[1, 17, 40],
            common::trees::Tolerances::f32(tree.nv()),
        );
    }
}

#[test]
fn kept_batches_are_written_whole_and_equal_fresh_ones() {
    use screwbatch::batch::{Backend, FrameJacobians, FramePoses, Joints, Matrices, TreeRobot};
    let tree =
        Tree::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/solo12.urdf"), Base::Free)
            .unwrap();
    let (nq, nv) = (tree.nq(), tree.nv());
    let g = Vector3::new(0.0, 0.0, -9.81);
    let frames = tree.select_frames("all").unwrap();
    // 19 rows: a size that divides neither the lanes nor a task.
    let batch = |seed: u64| {
        let q: Vec<f64> = (0..19).flat_map(|i| tree.random(seed, i).unwrap()).collect();
        (Joints::new(q, nq).unwrap(), Joints::new(wiggle(seed, 19 * nv), nv).unwrap())
    };
    for backend in [Backend::Reference, Backend::Fast] {
        let robot = TreeRobot::new(&tree, &backend).unwrap();
        let (q, v) = batch(1);
        let (stale_q, stale_v) = batch(2);
        let (mut poses, mut jp, mut j) =
            (FramePoses::zeros(19, frames.len()), FramePoses::zeros(19, 2), FrameJacobians::zeros(19, 2, nv));
        let (mut m, mut tau, mut a) =
            (Matrices::zeros(19, nv).unwrap(), Joints::zeros(19, nv), Joints::zeros(19, nv));
        // Each batch first holds another batch's results, which the second call must replace.
        for (q, v) in [(&stale_q, &stale_v), (&q, &v)] {
            robot.fk_into(q, &frames, &mut poses).unwrap();
            robot.jacobian_into(q, &frames[..2], Frame::Body, &mut jp, &mut j).unwrap();
            robot.rnea_into(q, v, v, &g, None, &mut tau).unwrap();
            robot.crba_into(q, &mut m).unwrap();
            robot.aba_into(q, v, v, &g, None, &mut a).unwrap();
        }
        let name = backend.describe();
        assert_eq!(poses, robot.fk(&q, &frames).unwrap(), "{name}");
        assert_eq!((jp, j), robot.jacobian(&q, &frames[..2], Frame::Body).unwrap(), "{name}");
        assert_eq!(tau, robot.rnea(&q, &v, &v, &g, None).unwrap(), "{name}");
        assert_eq!(m, robot.crba(&q).unwrap(), "{name}");
        assert_eq!(a, robot.aba(&q, &v, &v, &g, None).unwrap(), "{name}");
        // A batch of the wrong shape is refused by name, and left as it was.
        let mut short = FramePoses::zeros(18, frames.len());
        let e = robot.fk_into(&q, &frames, &mut short).unwrap_err().to_string();
        assert!(e.contains("out") && e.contains("[18, 17, 4, 4]") && e.contains("[19, 17, 4, 4]"), "{e}");
        let mut narrow = Joints::zeros(19, nv - 1);
        let e = robot.rnea_into(&q, &v, &v, &g, None, &mut narrow).unwrap_err().to_string();
        assert!(e.contains("[19, 17]") && e.contains("[19, 18]"), "{e}");
        assert!(narrow.as_slice().iter().all(|&x| x == 0.0));
        let mut small = Matrices::zeros(19, nv - 1).unwrap();
        assert!(robot.crba_into(&q, &mut small).is_err());
    }
}

#[test]
fn the_fast_paths_results_that_overflow_f32_are_named_by_their_row() {
    use screwbatch::batch::{Backend, Joints, TreeRobot};
    let tree =
        Tree::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/solo12.urdf"), Base::Free)
            .unwrap();
    let (nq, nv) = (tree.nq(), tree.nv());
    let fast = TreeRobot::new(&tree, &Backend::Fast).unwrap();
    let q: Vec<f64> = (0..40).flat_map(|i| tree.random(3, i).unwrap()).collect();
    let q = Joints::new(q, nq).unwrap();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let zero = Joints::zeros(40, nv);
    // A velocity of 1e25 at row 29 (past the first tasks' lanes): its square overflows f32.
    let mut v = vec![0.0; 40 * nv];
    v[29 * nv + 7] = 1e25;
    let v = Joints::new(v, nv).unwrap();
    let e = fast.rnea(&q, &v, &zero, &g, None).unwrap_err().to_string();
    assert!(e.contains("row 29: the forces are not finite") && e.contains("f32"), "{e}");
    // The reference computes it in f64; the rows before and after are the fast path's as ever.
    assert!(TreeRobot::new(&tree, &Backend::Reference).unwrap().rnea(&q, &v, &zero, &g, None).is_ok());
    let e = fast.aba(&q, &v, &zero, &g, None).unwrap_err().to_string();
    assert!(e.contains("row 29"), "{e}");
    assert!(fast.crba(&q).is_ok());
}

#[test]
fn the_mass_matrix_factored_along_the_branches_solves_as_dense_cholesky_does() {
    use screwbatch::dynamics::ltdl::Branches;
    let mut rng = common::Rng::fresh("ltdl");
    for tree in trees() {
        let branches = Branches::of(&tree);
        let nv = tree.nv();
        let parents = branches.parents();
        let above = |mut k: usize, j: usize| {
            while let Some(p) = parents[k] {
                if p == j {
                    return true;
                }
                k = p;
            }
            false
        };
        for i in 0..4 {
            let q = tree.random(rng.next_u64(), i).unwrap();
            let m = crba(&tree, &q);
            // Every coupling of M lies on the elimination tree's chains (a mimic across branches
            // included), so that the factorization drops nothing.
            for r in 0..nv {
                for c in 0..r {
                    if m[(r, c)] != 0.0 {
                        assert!(
                            above(r, c),
                            "{}: M[{r}][{c}] = {} off the chain of {r}",
                            tree.name(),
                            m[(r, c)]
                        );
                    }
                }
            }
            let b: Vec<f64> = (0..nv).map(|_| rng.uniform(-5.0, 5.0)).collect();
            let want = m.clone().cholesky().unwrap().solve(&DVector::from_vec(b.clone()));
            let (mut mm, mut x) = (m.as_slice().to_vec(), b);
            assert!(branches.solve(&mut mm, &mut x), "{}: singular", tree.name());
            let err = (DVector::from_vec(x) - &want).amax() / (1.0 + want.amax());
            assert!(err < 1e-9, "{}: off by {err:e}", tree.name());
        }
    }
    // A mimic across branches: velocity 1 drives a body on velocity 2's branch too, so the
    // elimination adds the fill-in between 1 and 2.
    let pattern = vec![vec![true, true, true], vec![true, true, true], vec![true, true, true]];
    assert_eq!(Branches::from_pattern(pattern).parents(), &[None, Some(0), Some(1)]);
    // Singular: a zero pivot is refused, not divided by.
    let one = Branches::from_pattern(vec![vec![true, true], vec![true, true]]);
    assert!(!one.solve(&mut [1.0, 1.0, 1.0, 1.0], &mut [1.0, 2.0]));
}
