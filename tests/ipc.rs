//! The intrinsically passive controller (section 3.3.4) on a robot: a Panda with one "fingertip"
//! and the Allegro hand with four settle where the springs put them; the energy never rises
//! while the supervisor is still; the balance with a moving supervisor holds with its work, to
//! the integrator's order; stiffer springs settle faster; bad items are named.

mod common;

use nalgebra::Vector3;
use screwbatch::dynamics::ipc::{Ipc, IpcGains, IpcItem, IpcRun};
use screwbatch::dynamics::network::{NetworkSteps, Supervisor};
use screwbatch::lie::{Pose, Twist};
use screwbatch::model::{Base, Tree};

fn gains() -> IpcGains {
    IpcGains {
        k_tip: 400.0,
        k_tip_rot: 10.0,
        k_v: 200.0,
        k_v_rot: 5.0,
        damping: 40.0,
        mass: 1.0,
        joint_damping: 0.5,
    }
}

fn panda() -> (Tree, usize) {
    let tree = Tree::builtin("panda", Base::Fixed).unwrap();
    let hand = tree.frame_index("panda_hand").unwrap();
    (tree, hand)
}

/// The Panda at a bent configuration, its fingers half open.
fn panda_q(tree: &Tree) -> Vec<f64> {
    let mut q = tree.neutral();
    q[..7].copy_from_slice(&[0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8]);
    q
}

/// The supervisor 5 cm off the object along x and y and turned by 0.2 rad about z: where the
/// grasp is to go.
fn offset() -> Pose {
    Pose::exp(&Twist::new(Vector3::new(0.0, 0.0, 0.2), Vector3::new(0.05, -0.05, 0.0)))
}

/// The Panda's tool at `panda_q`: where the object starts.
fn panda_tool(tree: &Tree, hand: usize) -> Pose {
    screwbatch::kinematics::tree::frame_pose(tree, &tree.placements(&panda_q(tree)), hand)
}

fn total(run: &IpcRun, k: usize) -> f64 {
    run.robot_energy[k] + run.controller_energy[k]
}

#[test]
fn a_panda_settles_where_the_springs_put_its_tool() {
    let (tree, hand) = panda();
    let ipc = Ipc { tree: &tree, tips: vec![hand], squeeze: 0.0 };
    let start = panda_tool(&tree, hand);
    let goal = start * offset();
    let item = IpcItem { q0: panda_q(&tree), gains: gains(), supervisor: Some(Supervisor::still(goal)) };
    let steps = NetworkSteps { dt: 1e-3, steps: 4000, record_every: 20 };
    let run = ipc.simulate(&[item], &steps).unwrap().remove(0);
    // One spring to the tool and one to the supervisor, both at rest at the end: the tool where
    // the supervisor is (the object started on the tool).
    let (tip, target) = (run.tips[0], run.tip_targets[0]);
    eprintln!("tool {:?} → {:?}, goal {:?}", start.p, tip.p, goal.p);
    assert!(
        (tip.p - goal.p).norm() < 1e-3 && (target.p - goal.p).norm() < 1e-3,
        "{:?} vs {:?}",
        tip.p,
        goal.p
    );
    assert!((tip.r.transpose() * goal.r).trace() > 3.0 - 1e-5, "orientation");
    // At rest but for the arm's slow self-motion, which only the joints' friction damps.
    assert!(run.settled(screwbatch::dynamics::ipc::SETTLED), "{:?}", run.v);
    // Passive: with the supervisor still the energy only falls (to the integrator's error).
    let h0 = total(&run, 0);
    assert!(h0 > 0.1, "the offset stores energy to spend: {h0}");
    assert!(run.largest_rise < 1e-6 * h0, "rose by {:e} of {h0:e}", run.largest_rise);
    for k in 0..run.time.len() {
        // The integrator's error: 1.3e-4 of the energy measured at 1 ms.
        assert!(run.residual(k).abs() < 5e-4 * h0, "record {k}: residual {:e}", run.residual(k));
    }
}

#[test]
fn the_allegro_hand_closes_on_its_object_and_comes_to_rest() {
    let tree = Tree::from_urdf_file(common::shared("urdf/allegro_right_hand.urdf"), Base::Fixed).unwrap();
    let tips: Vec<usize> = ["link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"]
        .iter()
        .map(|f| tree.frame_index(f).unwrap())
        .collect();
    let ipc = Ipc { tree: &tree, tips, squeeze: 0.2 };
    // Fingers half bent; the thumb (joints 12 to 15) turned in.
    let mut q = vec![0.0, 0.6, 0.6, 0.6, 0.0, 0.6, 0.6, 0.6, 0.0, 0.6, 0.6, 0.6, 1.0, 0.4, 0.4, 0.4];
    q.truncate(tree.nq());
    let g = IpcGains {
        k_tip: 60.0,
        k_tip_rot: 0.0,
        k_v: 100.0,
        k_v_rot: 1.0,
        damping: 2.0,
        mass: 0.1,
        joint_damping: 0.02,
    };
    let item = IpcItem { q0: q, gains: g, supervisor: None };
    let steps = NetworkSteps { dt: 2e-4, steps: 20_000, record_every: 100 };
    let run = ipc.simulate(&[item], &steps).unwrap().remove(0);
    let h0 = total(&run, 0);
    let last = run.time.len() - 1;
    eprintln!(
        "H {h0:e} → {:e}, dissipated {:e}, largest rise {:e}",
        total(&run, last),
        run.dissipated[last],
        run.largest_rise
    );
    // The squeeze tensions the springs; the fingers close and the energy goes into the dampers.
    assert!(h0 > 0.0 && total(&run, last) < 0.5 * h0);
    assert!(run.largest_rise < 1e-6 * h0, "rose by {:e} of {h0:e}", run.largest_rise);
    assert!(run.settled(screwbatch::dynamics::ipc::SETTLED), "{:?}", run.v);
    // Each fingertip moved towards its rest point on the object.
    for (k, (tip, target)) in run.tips.iter().zip(&run.tip_targets).enumerate() {
        assert!((tip.p - target.p).norm() < 0.02, "finger {k}: {:?} vs {:?}", tip.p, target.p);
    }
}

#[test]
fn with_a_moving_supervisor_the_balance_holds_with_its_work_to_second_order() {
    let (tree, hand) = panda();
    let ipc = Ipc { tree: &tree, tips: vec![hand], squeeze: 0.0 };
    let moving = Supervisor {
        start: panda_tool(&tree, hand),
        twist: Twist::new(Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.05, 0.0, 0.0)),
    };
    let lossless = IpcGains { damping: 0.0, joint_damping: 0.0, ..gains() };
    let item = IpcItem { q0: panda_q(&tree), gains: lossless, supervisor: Some(moving) };
    let worst = |dt: f64| {
        let steps = NetworkSteps { dt, steps: (0.5 / dt).round() as usize, record_every: 1 };
        let run = ipc.simulate(std::slice::from_ref(&item), &steps).unwrap().remove(0);
        let work = *run.supervisor_work.last().unwrap();
        ((0..run.time.len()).map(|k| run.residual(k).abs()).fold(0.0, f64::max), work)
    };
    let (e1, work) = worst(2e-3);
    let (e2, _) = worst(1e-3);
    let slope = (e1 / e2).log2();
    eprintln!("residual {e1:e} at 2 ms, {e2:e} at 1 ms: slope {slope:.2}; the supervisor's work {work:e} J");
    assert!(work.abs() > 1e-3, "{work}");
    assert!((1.7..2.3).contains(&slope), "slope {slope}");
    assert!(e2 < 1e-3 * work.abs(), "{e2:e}");
}

#[test]
fn stiffer_springs_settle_faster() {
    let (tree, hand) = panda();
    let ipc = Ipc { tree: &tree, tips: vec![hand], squeeze: 0.0 };
    let steps = NetworkSteps { dt: 1e-3, steps: 3000, record_every: 10 };
    let goal = panda_tool(&tree, hand) * offset();
    // The time from which the tool stays within 2 mm of the goal.
    let settling = |k: f64| {
        let g = IpcGains { k_v: k, k_tip: 2.0 * k, ..gains() };
        let item = IpcItem { q0: panda_q(&tree), gains: g, supervisor: Some(Supervisor::still(goal)) };
        let run = ipc.simulate(&[item], &steps).unwrap().remove(0);
        let near: Vec<bool> = run.tip_path.iter().map(|p| (p[0] - goal.p).norm() < 2e-3).collect();
        let from = near.iter().rposition(|n| !n).map_or(0, |k| k + 1);
        assert!(from < near.len(), "k = {k}: never within 2 mm");
        run.time[from]
    };
    let (soft, stiff) = (settling(100.0), settling(400.0));
    eprintln!("within 2 mm from {soft} s at k_v = 100, from {stiff} s at k_v = 400");
    assert!(stiff < soft, "{stiff} ≥ {soft}");
}

#[test]
fn bad_items_are_named() {
    let (tree, hand) = panda();
    let ipc = Ipc { tree: &tree, tips: vec![hand], squeeze: 0.0 };
    let steps = NetworkSteps { dt: 1e-3, steps: 10, record_every: 0 };
    let good = IpcItem { q0: panda_q(&tree), gains: gains(), supervisor: None };
    let mut items = vec![good.clone(), good.clone(), good.clone()];
    items[2].gains.mass = 0.0;
    let e = ipc.simulate(&items, &steps).unwrap_err().to_string();
    assert!(e.contains("item 2") && e.contains("mass"), "{e}");
    items[2].gains.mass = 1.0;
    items[1].gains.k_tip = f64::NAN;
    let e = ipc.simulate(&items, &steps).unwrap_err().to_string();
    assert!(e.contains("item 1") && e.contains("k_tip"), "{e}");
    items[1].gains.k_tip = 1.0;
    items[0].q0.pop();
    let e = ipc.simulate(&items, &steps).unwrap_err().to_string();
    assert!(e.contains("item 0") && e.contains("q0"), "{e}");
    let free = Tree::builtin("panda", Base::Free).unwrap();
    let e = Ipc { tree: &free, tips: vec![hand], squeeze: 0.0 }
        .simulate(std::slice::from_ref(&good), &steps)
        .unwrap_err()
        .to_string();
    assert!(e.contains("fixed base"), "{e}");
    let e =
        Ipc { tree: &tree, tips: vec![], squeeze: 0.0 }.simulate(&[good], &steps).unwrap_err().to_string();
    assert!(e.contains("fingertip"), "{e}");
}
