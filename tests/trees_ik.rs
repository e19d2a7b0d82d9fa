//! Inverse kinematics of several frames of a tree at once (`TreeRobot::ik`, the f64 reference):
//! targets made by FK from random configurations, so that each is reachable.
//!
//! Tolerance: the solver's own, `IkOptions::f64()` (1e-10 m and rad), checked again on the FK of
//! the solution by the same function (`frame_poses`), so exactly; a free base's quaternion unit
//! to 1e-12 (it is normalised after each step); the limits by `Tree::check_rows` (mimics too).

use nalgebra::Vector3;
use screwbatch::Pose;
use screwbatch::batch::{Backend, Joints, Poses, TreeIkRequest, TreeIkSolutions, TreeRobot};
use screwbatch::kinematics::ik::{IkOptions, pose_error};
use screwbatch::kinematics::tree::frame_poses;
use screwbatch::kinematics::tree_ik::FrameWeight;
use screwbatch::lie::so3;
use screwbatch::model::{Base, Motion, Tree};

const TOL: f64 = 1e-10;

fn load(file: &str, base: Base) -> Tree {
    Tree::from_urdf_file(format!("{}/tests/data/urdf/{file}", env!("CARGO_MANIFEST_DIR")), base).unwrap()
}

/// The poses of `frames` at `n` random configurations of the stream `seed`, row by row.
fn targets(robot: &TreeRobot, frames: &[usize], n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<Pose>) {
    let tree = robot.tree();
    let goals: Vec<Vec<f64>> = (0..n as u32).map(|i| tree.random(seed, i).unwrap()).collect();
    let poses = goals.iter().flat_map(|q| frame_poses(tree, q, frames)).collect();
    (goals, poses)
}

/// Every row converged, its FK within the tolerances of each weighted part (and the reported
/// errors those of its FK), its quaternions unit, its joints within their limits.
fn check_solved(
    tree: &Tree,
    frames: &[usize],
    targets: &[Pose],
    weights: &[FrameWeight],
    s: &TreeIkSolutions,
) {
    let f = frames.len();
    for i in 0..s.len() {
        let q = s.q.row(i);
        assert!(
            s.converged[i],
            "row {i}: not converged ({:e} m, {:e} rad)",
            s.position_error[i], s.orientation_error[i]
        );
        let (mut worst_p, mut worst_o) = (0.0f64, 0.0f64);
        for (k, h) in frame_poses(tree, q, frames).iter().enumerate() {
            let e = pose_error(h, &targets[i * f + k]);
            let (p, o) = (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm());
            if weights[k].position > 0.0 {
                assert!(p <= TOL, "row {i}, frame {k}: {p:e} m");
                worst_p = worst_p.max(p);
            }
            if weights[k].orientation > 0.0 {
                assert!(o <= TOL, "row {i}, frame {k}: {o:e} rad");
                worst_o = worst_o.max(o);
            }
        }
        assert_eq!(
            (s.position_error[i], s.orientation_error[i]),
            (worst_p, worst_o),
            "row {i}: the reported errors"
        );
        for j in tree.joints().iter().filter(|j| j.mimic.is_none() && j.motion == Motion::Free) {
            let norm = q[j.q_index + 3..j.q_index + 7].iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() <= 1e-12, "row {i}: quaternion norm {norm}");
        }
        tree.check_rows(q, "solution", true).unwrap();
    }
}

fn solve(
    tree: &Tree,
    names: &str,
    weights: Vec<FrameWeight>,
    n: usize,
    seeds: usize,
) -> (Vec<usize>, Vec<Pose>, TreeIkSolutions) {
    let robot = TreeRobot::new(tree, &Backend::Reference).unwrap();
    let frames = tree.select_frames(names).unwrap();
    let (_, poses) = targets(&robot, &frames, n, 11);
    let request = TreeIkRequest { seeds, seed: 3, weights: weights.clone(), ..Default::default() };
    let s = robot.ik(&frames, &Poses::from_poses(&poses), &request).unwrap();
    assert_eq!((s.len(), s.q.dof()), (n, tree.nq()));
    check_solved(tree, &frames, &poses, &weights, &s);
    (frames, poses, s)
}

#[test]
fn solo12_on_a_free_base_reaches_its_four_feet_in_a_batch_of_seven() {
    let tree = load("solo12.urdf", Base::Free);
    solve(&tree, "FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT", vec![FrameWeight::POSITION; 4], 7, 8);
}

#[test]
fn g1_on_a_free_base_reaches_both_feet_and_a_hand() {
    let tree = load("g1_29dof_rev_1_0_with_inspire_hand_DFQ.urdf", Base::Free);
    let weights = vec![FrameWeight::POSE, FrameWeight::POSE, FrameWeight::POSITION];
    solve(&tree, "left_ankle_roll_link,right_ankle_roll_link,L_hand_base_link", weights, 3, 16);
}

#[test]
fn baxter_on_a_fixed_base_reaches_both_grippers() {
    let tree = load("baxter.urdf", Base::Fixed);
    solve(&tree, "left_gripper,right_gripper", vec![FrameWeight::POSE; 2], 3, 16);
}

#[test]
fn the_same_seed_gives_the_same_solution_and_a_guess_at_the_goal_stops_at_once() {
    let tree = load("solo12.urdf", Base::Free);
    let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
    let frames = tree.select_frames("FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT").unwrap();
    let (goals, poses) = targets(&robot, &frames, 3, 5);
    let targets = Poses::from_poses(&poses);
    let request =
        TreeIkRequest { seeds: 4, seed: 9, weights: vec![FrameWeight::POSITION; 4], ..Default::default() };
    let a = robot.ik(&frames, &targets, &request).unwrap();
    assert_eq!(a, robot.ik(&frames, &targets, &request).unwrap());
    let guess = Joints::new(goals.concat(), tree.nq()).unwrap();
    let from_goal = robot.ik(&frames, &targets, &TreeIkRequest { initial: Some(guess), ..request }).unwrap();
    assert_eq!(from_goal.iterations, vec![0; 3]);
    // The guess itself, its quaternions normalised again (to the last bit).
    assert!(from_goal.q.as_slice().iter().zip(goals.concat()).all(|(a, b)| (a - b).abs() <= 1e-15));
}

#[test]
fn a_zero_weight_drops_a_part_of_a_frame() {
    let tree = load("baxter.urdf", Base::Fixed);
    let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
    let frames = tree.select_frames("left_gripper,right_gripper").unwrap();
    let (_, mut poses) = targets(&robot, &frames, 2, 21);
    // Each target turned by 2.5 rad about a skew axis, where the wrist cannot follow with the
    // position held: without its orientation, each position is still reachable.
    let turn = so3::exp(&(Vector3::new(1.0, 2.0, -1.0).normalize() * 2.5));
    for h in &mut poses {
        h.r = turn * h.r;
    }
    let weights = vec![FrameWeight::POSITION, FrameWeight { position: 2.0, orientation: 0.0 }];
    let request = TreeIkRequest { seeds: 8, weights: weights.clone(), ..Default::default() };
    let s = robot.ik(&frames, &Poses::from_poses(&poses), &request).unwrap();
    check_solved(&tree, &frames, &poses, &weights, &s);
    assert_eq!(s.orientation_error, vec![0.0; 2], "no frame's orientation counts");
}

#[test]
fn an_unreachable_target_is_not_converged_and_says_how_far() {
    let tree = load("baxter.urdf", Base::Fixed);
    let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
    let frames = tree.select_frames("left_gripper,right_gripper").unwrap();
    let (_, mut poses) = targets(&robot, &frames, 1, 4);
    poses[0].p += Vector3::new(10.0, 0.0, 0.0);
    let options = IkOptions { max_iterations: 60, ..IkOptions::f64() };
    let request = TreeIkRequest { seeds: 2, options: Some(options), ..Default::default() };
    let s = robot.ik(&frames, &Poses::from_poses(&poses), &request).unwrap();
    assert!(!s.converged[0]);
    assert_eq!(s.iterations[0], 60);
    // Baxter's arm reaches about 1.3 m from its shoulder: the gripper ends at least 8 m short.
    assert!(s.position_error[0] > 8.0 && s.position_error[0] < 10.0, "{}", s.position_error[0]);
    let reached = frame_poses(&tree, s.q.row(0), &frames);
    let far = (0..2).map(|k| (poses[k].p - reached[k].p).norm()).fold(0.0, f64::max);
    assert_eq!(s.position_error[0], far);
    tree.check_rows(s.q.row(0), "solution", true).unwrap();
}

#[test]
fn bad_inputs_are_errors_that_name_them() {
    let tree = load("solo12.urdf", Base::Free);
    let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
    let frames = tree.select_frames("FL_FOOT,FR_FOOT").unwrap();
    let (_, poses) = targets(&robot, &frames, 2, 1);
    let good = Poses::from_poses(&poses);
    let request = TreeIkRequest { seeds: 2, ..Default::default() };
    let error = |frames: &[usize], targets: &Poses, request: &TreeIkRequest| {
        robot.ik(frames, targets, request).unwrap_err().to_string()
    };
    let mut skewed = poses.clone();
    skewed[3].r *= 2.0;
    assert_eq!(
        error(&frames, &Poses::from_poses(&skewed), &request),
        "targets: row 1, frame 'FR_FOOT': the rotation block is not a rotation (RᵀR ≠ 1 or det R ≠ 1)"
    );
    let mut nan = good.as_slice().to_vec();
    nan[16 + 3] = f64::NAN;
    assert_eq!(
        error(&frames, &Poses::new(nan).unwrap(), &request),
        "targets: row 0, frame 'FR_FOOT': entry (0, 3) is NaN, not finite"
    );
    assert!(error(&frames, &Poses::from_poses(&poses[..3]), &request).starts_with("targets: 3 poses"));
    let count = tree.frames().len();
    assert_eq!(
        error(&[4, count], &good, &request),
        format!("frames = {count}: '{}' has {count} frames", tree.name())
    );
    assert_eq!(error(&[4, 4], &good, &request), "frames = 4: frame 'FL_FOOT' is given twice");
    assert!(error(&[], &good, &request).starts_with("frames = (none)"));
    let weighted = |weights: Vec<FrameWeight>| TreeIkRequest { weights, ..request.clone() };
    let negative = weighted(vec![FrameWeight::POSE, FrameWeight { position: -1.0, orientation: 1.0 }]);
    assert_eq!(
        error(&frames, &good, &negative),
        "weights = -1: frame 'FR_FOOT': its position weight must be finite and ≥ 0"
    );
    let nan = weighted(vec![FrameWeight { position: 1.0, orientation: f64::NAN }, FrameWeight::POSE]);
    assert!(
        error(&frames, &good, &nan).starts_with("weights = NaN: frame 'FL_FOOT': its orientation weight")
    );
    let zero = FrameWeight { position: 0.0, orientation: 0.0 };
    assert!(error(&frames, &good, &weighted(vec![zero, zero])).starts_with("weights = 0: every weight is 0"));
    assert!(
        error(&frames, &good, &weighted(vec![FrameWeight::POSE]))
            .starts_with("weights = 1: give one weight per frame")
    );
    assert_eq!(
        error(&frames, &good, &TreeIkRequest { seeds: 0, ..request.clone() }),
        "seeds = 0: inverse kinematics needs at least one seed per target"
    );
    let options = Some(IkOptions { damping: 0.0, ..IkOptions::f64() });
    assert!(error(&frames, &good, &TreeIkRequest { options, ..request.clone() }).starts_with("damping = 0"));
    let mut q = [tree.neutral(), tree.neutral()].concat();
    q[tree.nq() + 3] = 0.5;
    let initial = Some(Joints::new(q, tree.nq()).unwrap());
    assert!(
        error(&frames, &good, &TreeIkRequest { initial, ..request.clone() })
            .starts_with("initial: row 1, joint 'root_joint': its quaternion")
    );
    let initial = Some(Joints::new(tree.neutral(), tree.nq()).unwrap());
    assert!(
        error(&frames, &good, &TreeIkRequest { initial, ..request.clone() }).starts_with("initial: 1 rows")
    );
}
