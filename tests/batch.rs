//! The one batched API (`screwbatch::batch`): every backend through `Robot`, item by item against
//! the f64 reference functions (`kinematics`, `dynamics`), on plain, coupled and branched chains, at sizes
//! that divide neither the fast path's 16 lanes nor a GPU workgroup; and its input checks.
//!
//! The tolerances are those the backends' own tests justify (tests/fast.rs, tests/gpu_*.rs):
//! f32 poses 5e-6 m, Jacobians 1e-5, RNEA and CRBA 1e-5 relative to each row's largest entry,
//! forward dynamics in torque space ([`common::dynamics::TOL_F32_ABA`]); f64 1e-10 (the GPU's
//! f64 sine is its own, `shaders/common/trig.wgsl` in f64, good to a few ulps). What this file
//! adds is the API's own layer: the typed batches' layouts (a transposed Jacobian or a pose with
//! `p` in the wrong column fails by whole units), per-call gravity, and the checks.

mod common;

use std::sync::Arc;

use common::{Rng, max_abs_diff};
use nalgebra::{DMatrix, DVector, Vector3};
use screwbatch::batch::{Backend, IkRequest, Jacobians, Joints, Matrices, Poses, Robot};
use screwbatch::dynamics::{self, Model};
use screwbatch::kinematics::{self, Frame};
use screwbatch::layout::Precision;
use screwbatch::{Chain, Error};

/// The backends this machine has: the reference, the fast path, and the test adapter in f32 and,
/// where it has SHADER_F64, f64.
fn backends() -> Vec<Backend> {
    let mut out = vec![Backend::Reference, Backend::Fast];
    if let Some(ctx) = common::gpu::new_context() {
        let context = Arc::new(ctx);
        out.push(Backend::Gpu { context: context.clone(), precision: Precision::F32 });
        if common::gpu::has_f64(&context) {
            out.push(Backend::Gpu { context, precision: Precision::F64 });
        }
    }
    out
}

struct Tolerances {
    pose: f64,
    jacobian: f64,
    dynamics: f64,
    aba: f64,
}

fn tolerances(p: Precision, dof: usize) -> Tolerances {
    match p {
        Precision::F64 => Tolerances { pose: 1e-10, jacobian: 1e-10, dynamics: 1e-10, aba: 1e-10 },
        Precision::F32 => Tolerances {
            pose: 5e-6,
            jacobian: 1e-5,
            dynamics: common::dynamics::TOL_F32,
            aba: common::dynamics::TOL_F32_ABA * (dof as f64 / 7.0).max(1.0),
        },
    }
}

/// `n` configurations: the zero configuration and the limits first (the edges), then uniform.
fn configurations(rng: &mut Rng, chain: &Chain, n: usize) -> Joints<'static> {
    let limits = chain.sampling_limits().unwrap();
    let edges = [
        vec![0.0; chain.dof()],
        limits.iter().map(|l| l.lower).collect(),
        limits.iter().map(|l| l.upper).collect(),
    ];
    let rows: Vec<Vec<f64>> =
        edges.into_iter().chain(std::iter::repeat_with(|| rng.configuration(chain))).take(n).collect();
    Joints::from_rows(&rows).unwrap()
}

fn uniform(rng: &mut Rng, n: usize, dof: usize, scale: f64) -> Joints<'static> {
    Joints::new((0..n * dof).map(|_| rng.uniform(-scale, scale)).collect(), dof).unwrap()
}

/// `max |a − b| / (1 + max |b|)`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    max_abs_diff(a, b) / (1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs())))
}

fn check_backend(chain: &Chain, backend: &Backend, n: usize, rng: &mut Rng) {
    let robot = Robot::new(chain, backend).unwrap();
    let (dof, who) = (chain.dof(), format!("{} on {}, n={n}", chain.name(), robot.describe()));
    eprintln!("{who}");
    let tol = tolerances(robot.precision(), dof);
    let q = configurations(rng, chain, n);

    let poses = robot.fk(&q).unwrap();
    assert_eq!(poses.shape(), [n, 4, 4], "{who}");
    for (i, qi) in q.rows().enumerate() {
        let want = kinematics::fk_space(chain, qi).to_matrix();
        let err = common::amax(&(poses.matrix(i) - want));
        assert!(err <= tol.pose, "{who}: fk item {i}: {err:e}");
    }
    for frame in Frame::ALL {
        let (p, j) = robot.jacobian(&q, frame).unwrap();
        assert_eq!((p.shape(), j.shape()), ([n, 4, 4], [n, 6, dof]), "{who}");
        assert!(max_abs_diff(p.as_slice(), poses.as_slice()) <= 2.0 * tol.pose, "{who}: {frame:?} poses");
        for (i, qi) in q.rows().enumerate() {
            let err = common::amax(&(j.item(i) - kinematics::jacobian(chain, qi, frame)));
            assert!(err <= tol.jacobian, "{who}: {frame:?} Jacobian item {i}: {err:e}");
        }
    }

    // A float32 batch: read and written as f32 (by the f32 kernels without a widened copy, by
    // an f64 backend widened and rounded once), against the reference at the same f32 inputs.
    let q32 = q.convert::<f32>();
    let f32_tol = tolerances(Precision::F32, dof);
    let poses32 = robot.fk(&q32).unwrap();
    let (p32, j32) = robot.jacobian(&q32, Frame::WorldAligned).unwrap();
    assert_eq!((poses32.shape(), p32.shape(), j32.shape()), ([n, 4, 4], [n, 4, 4], [n, 6, dof]), "{who}");
    for i in 0..n {
        let qi = q32.item(i);
        let want = kinematics::fk_space(chain, qi.as_slice()).to_matrix();
        let err = common::amax(&(poses32.matrix(i) - want)).max(common::amax(&(p32.matrix(i) - want)));
        assert!(err <= f32_tol.pose, "{who}: f32 fk item {i}: {err:e}");
        let err =
            common::amax(&(j32.item(i) - kinematics::jacobian(chain, qi.as_slice(), Frame::WorldAligned)));
        assert!(err <= f32_tol.jacobian, "{who}: f32 Jacobian item {i}: {err:e}");
    }

    // Two gravities through the same Robot: each call uses its own.
    let (qd, qdd, tau) = (uniform(rng, n, dof, 2.0), uniform(rng, n, dof, 5.0), uniform(rng, n, dof, 20.0));
    let model = Model::new(chain);
    for g in [Vector3::new(0.0, 0.0, -9.81), Vector3::new(3.0, -4.0, 1.0)] {
        let got = robot.rnea(&q, &qd, &qdd, &g).unwrap();
        let got_aba = robot.aba(&q, &qd, &tau, &g).unwrap();
        assert_eq!((got.shape(), got_aba.shape()), ([n, dof], [n, dof]), "{who}");
        for i in 0..n {
            let (qi, qdi) = (q.row(i), qd.row(i));
            let want = dynamics::rnea(&model, qi, qdi, qdd.row(i), &g);
            let err = relative(got.row(i), want.as_slice());
            assert!(err <= tol.dynamics, "{who}: rnea item {i}, g={g:?}: {err:e}");
            // Forward dynamics in torque space: |M (q̈_got − q̈_ref)| / (1 + max(|τ|, |b|)).
            let m = dynamics::crba(&model, qi);
            let bias = dynamics::rnea(&model, qi, qdi, &vec![0.0; dof], &g);
            let want = dynamics::aba(&model, qi, qdi, tau.row(i), &g).unwrap();
            let residual = &m * (DVector::from_row_slice(got_aba.row(i)) - &want);
            let scale = 1.0 + tau.row(i).iter().chain(bias.iter()).fold(0.0f64, |a, x| a.max(x.abs()));
            let err = common::amax(&residual) / scale;
            assert!(err <= tol.aba, "{who}: aba item {i}, g={g:?}: {err:e}");
        }
    }
    let m = robot.crba(&q).unwrap();
    assert_eq!(m.shape(), [n, dof, dof], "{who}");
    for (i, qi) in q.rows().enumerate() {
        let want: DMatrix<f64> = dynamics::crba(&model, qi);
        let err = relative(m.item(i).as_slice(), want.as_slice());
        assert!(err <= tol.dynamics, "{who}: crba item {i}: {err:e}");
    }
    // The dynamics of a float32 batch, read and written as f32 (the fast path on a plain chain),
    // or widened and rounded once: against the reference at the same f32 inputs; its RNEA and
    // CRBA to the f32 tolerances, its ABA, as above, in torque space.
    let (qd32, qdd32, tau32) = (qd.convert::<f32>(), qdd.convert::<f32>(), tau.convert::<f32>());
    let g = Vector3::new(0.0, 0.0, -9.81);
    let rnea32 = robot.rnea(&q32, &qd32, &qdd32, &g).unwrap();
    let aba32 = robot.aba(&q32, &qd32, &tau32, &g).unwrap();
    let m32 = robot.crba(&q32).unwrap();
    assert_eq!((rnea32.shape(), aba32.shape(), m32.shape()), ([n, dof], [n, dof], [n, dof, dof]), "{who}");
    for i in 0..n {
        let wide = |x: &Joints<f32>| x.item(i).as_slice().to_vec();
        let (qi, qdi, qddi, taui) = (wide(&q32), wide(&qd32), wide(&qdd32), wide(&tau32));
        let want = dynamics::rnea(&model, &qi, &qdi, &qddi, &g);
        let err = relative(&wide(&rnea32), want.as_slice());
        assert!(err <= f32_tol.dynamics, "{who}: f32 rnea item {i}: {err:e}");
        let m = dynamics::crba(&model, &qi);
        let err = relative(m32.item(i).as_slice(), m.as_slice());
        assert!(err <= f32_tol.dynamics, "{who}: f32 crba item {i}: {err:e}");
        let want = dynamics::aba(&model, &qi, &qdi, &taui, &g).unwrap();
        let bias = dynamics::rnea(&model, &qi, &qdi, &vec![0.0; dof], &g);
        let residual = &m * (DVector::from_row_slice(&wide(&aba32)) - &want);
        let scale = 1.0 + taui.iter().chain(bias.iter()).fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(common::amax(&residual) / scale <= f32_tol.aba, "{who}: f32 aba item {i}");
    }

    // Into the caller's batches, poisoned with NaN: the allocating calls' very values (on the
    // fast path a coupled or branched chain's dynamics take the per-part reduction, a plain
    // chain's the kernel's own writer).
    let mut out = Joints::new(vec![f64::NAN; n * dof], dof).unwrap();
    robot.rnea_into(&q, &qd, &qdd, &g, &mut out).unwrap();
    assert!(out == robot.rnea(&q, &qd, &qdd, &g).unwrap(), "{who}: rnea_into");
    robot.aba_into(&q, &qd, &tau, &g, &mut out).unwrap();
    assert!(out == robot.aba(&q, &qd, &tau, &g).unwrap(), "{who}: aba_into");
    let mut into = Matrices::new(vec![f64::NAN; n * dof * dof], dof).unwrap();
    robot.crba_into(&q, &mut into).unwrap();
    assert!(into == m, "{who}: crba_into");
    let mut out32 = Joints::new(vec![f32::NAN; n * dof], dof).unwrap();
    robot.rnea_into(&q32, &qd32, &qdd32, &g, &mut out32).unwrap();
    assert!(out32 == rnea32, "{who}: f32 rnea_into");
    robot.aba_into(&q32, &qd32, &tau32, &g, &mut out32).unwrap();
    assert!(out32 == aba32, "{who}: f32 aba_into");
    let mut into32 = Matrices::new(vec![f32::NAN; n * dof * dof], dof).unwrap();
    robot.crba_into(&q32, &mut into32).unwrap();
    assert!(into32 == m32, "{who}: f32 crba_into");

    // Bit for bit: a float32 batch gives what the same values given as f64 give, rounded once.
    // (An f32 kernel reads the same f32s either way, and f32 results survive the round trip
    // through f64; an f64 kernel computes the same values in f64.) This holds the f32 upload
    // and read-back paths, padded rows included, to the f64 ones.
    let wide = |x: &Joints<f32>| x.convert::<f64>();
    let narrow = |x: &[f64]| x.iter().map(|&v| v as f32).collect::<Vec<f32>>();
    let (w_q, w_qd, w_qdd, w_tau) = (wide(&q32), wide(&qd32), wide(&qdd32), wide(&tau32));
    let (w_p, w_j) = robot.jacobian(&w_q, Frame::WorldAligned).unwrap();
    let pairs: [(&str, &[f32], Vec<f32>); 6] = [
        ("fk", poses32.as_slice(), narrow(robot.fk(&w_q).unwrap().as_slice())),
        ("jacobian poses", p32.as_slice(), narrow(w_p.as_slice())),
        ("jacobian", j32.as_slice(), narrow(w_j.as_slice())),
        ("rnea", rnea32.as_slice(), narrow(robot.rnea(&w_q, &w_qd, &w_qdd, &g).unwrap().as_slice())),
        ("aba", aba32.as_slice(), narrow(robot.aba(&w_q, &w_qd, &w_tau, &g).unwrap().as_slice())),
        ("crba", m32.as_slice(), narrow(robot.crba(&w_q).unwrap().as_slice())),
    ];
    for (what, got, want) in pairs {
        assert_eq!(got.len(), want.len(), "{who}: f32 {what}");
        let differs = got.iter().zip(&want).position(|(a, b)| a.to_bits() != b.to_bits());
        assert!(differs.is_none(), "{who}: f32 {what} differs from f64-in, rounded, at {differs:?}");
    }
}

/// Three revolute joints in series, the third driven by the second (`q3 = 0.1 − q2 / 2`), then a
/// slide driven by the first (`d4 = 0.02 + 0.3 q1`): coupling scales a slide as it does a turn.
const COUPLED_SERIAL: &str = r#"<robot name="coupled-serial">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0 0 0.1"/><mass value="1.0"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="0.8"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="c"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/><inertia ixx="0.005" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.25 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="j2" multiplier="-0.5" offset="0.1"/></joint>
  <link name="d"><inertial><origin xyz="0.02 0 0"/><mass value="0.2"/><inertia ixx="0.001" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j4" type="prismatic"><parent link="c"/><child link="d"/><origin xyz="0.1 0 0"/><axis xyz="0.6 0 0.8"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/><mimic joint="j1" multiplier="0.3" offset="0.02"/></joint>
</robot>"#;

#[test]
fn every_backend_matches_the_reference_item_by_item() {
    let mut rng = Rng::fresh("batch_every_backend");
    let pr2 =
        Chain::from_urdf_file(common::shared("urdf/pr2.urdf"), Some("r_gripper_l_finger_tip_link")).unwrap();
    assert!(pr2.is_coupled(), "the PR2's gripper drives several joints from one coordinate");
    // The Panda to its left finger: a branch (the right finger mimics it), not coupled.
    let fingers = screwbatch::model::urdf::chain_from_str(
        screwbatch::model::builtin::urdf_source("panda").unwrap(),
        "panda-leftfinger",
        Some("panda_leftfinger"),
    )
    .unwrap();
    assert!(!fingers.is_coupled() && fingers.branches().len() == 1);
    // A serial arm whose last joints mimic others on it: coupled, without a branch.
    let serial =
        screwbatch::model::urdf::chain_from_str(COUPLED_SERIAL, "coupled-serial", Some("d")).unwrap();
    assert!(serial.is_coupled() && serial.branches().is_empty() && serial.dof() == 2);
    let chains = [Chain::builtin("panda").unwrap(), Chain::builtin("ur5e").unwrap(), pr2, fingers, serial];
    for backend in backends() {
        for chain in &chains {
            for n in [1, 37] {
                check_backend(chain, &backend, n, &mut rng);
            }
        }
    }
}

/// On the GPU the batched API writes each chunk's results straight from the read-back mapping
/// into the caller's batches: with chunks of 1000 items, a batch of 4321 has five, the last
/// part-filled, and every item lands in its place (a chunk written at another item's offset, or
/// not at all, fails against the reference, or against the same kernels in one chunk; the kept
/// batches start as NaN), in f32 and, where the adapter has it, f64, from f64 and f32 inputs.
#[test]
fn gpu_batches_larger_than_a_chunk_land_in_place() {
    let Some(mut ctx) = common::gpu::new_context() else { return };
    let whole = Arc::new(common::gpu::new_context().unwrap());
    ctx.set_max_chunk_items(Some(1000));
    let context = Arc::new(ctx);
    let chain = Chain::builtin("panda").unwrap();
    let mut rng = Rng::fresh("batch_gpu_chunks");
    let n = 4_321;
    let q = configurations(&mut rng, &chain, n);
    let mut precisions = vec![Precision::F32];
    if common::gpu::has_f64(&context) {
        precisions.push(Precision::F64);
    }
    for precision in precisions {
        let robot = Robot::new(&chain, &Backend::Gpu { context: context.clone(), precision }).unwrap();
        let who = robot.describe();
        let tol = tolerances(precision, 7);
        let mut poses = Poses::new(vec![f64::NAN; 16 * n]).unwrap();
        let mut jacobians = Jacobians::new(vec![f64::NAN; 6 * 7 * n], 7).unwrap();
        robot.jacobian_into(&q, Frame::Body, &mut poses, &mut jacobians).unwrap();
        let mut fk = Poses::new(vec![f64::NAN; 16 * n]).unwrap();
        robot.fk_into(&q, &mut fk).unwrap();
        // Bit for bit the same (compared without printing the batches).
        assert!(poses == fk, "{who}: jacobian_into's poses against fk_into's");
        assert!(jacobians == robot.jacobian(&q, Frame::Body).unwrap().1, "{who}: into and allocating");
        for (i, qi) in q.rows().enumerate() {
            let err = common::amax(&(poses.matrix(i) - kinematics::fk_space(&chain, qi).to_matrix()));
            assert!(err <= tol.pose, "{who}: fk item {i}: {err:e}");
            let err = common::amax(&(jacobians.item(i) - kinematics::jacobian(&chain, qi, Frame::Body)));
            assert!(err <= tol.jacobian, "{who}: Jacobian item {i}: {err:e}");
        }
        let q32 = q.convert::<f32>();
        let (p32, j32) = robot.jacobian(&q32, Frame::Body).unwrap();
        let f32_tol = tolerances(Precision::F32, 7);
        for i in 0..n {
            let qi = q32.item(i);
            let err =
                common::amax(&(p32.matrix(i) - kinematics::fk_space(&chain, qi.as_slice()).to_matrix()));
            assert!(err <= f32_tol.pose, "{who}: f32 fk item {i}: {err:e}");
            let err = common::amax(&(j32.item(i) - kinematics::jacobian(&chain, qi.as_slice(), Frame::Body)));
            assert!(err <= f32_tol.jacobian, "{who}: f32 Jacobian item {i}: {err:e}");
        }
        // The dynamics, bit for bit those of one chunk (which tests/gpu_dynamics.rs holds
        // against the reference).
        let one = Robot::new(&chain, &Backend::Gpu { context: whole.clone(), precision }).unwrap();
        let g = Vector3::new(0.0, 0.0, -9.81);
        let (qd, x) = (uniform(&mut rng, n, 7, 1.0), uniform(&mut rng, n, 7, 5.0));
        let mut out = Joints::new(vec![f64::NAN; 7 * n], 7).unwrap();
        robot.rnea_into(&q, &qd, &x, &g, &mut out).unwrap();
        assert!(out == one.rnea(&q, &qd, &x, &g).unwrap(), "{who}: rnea in chunks");
        robot.aba_into(&q, &qd, &x, &g, &mut out).unwrap();
        assert!(out == one.aba(&q, &qd, &x, &g).unwrap(), "{who}: aba in chunks");
        let mut m = Matrices::new(vec![f64::NAN; 49 * n], 7).unwrap();
        robot.crba_into(&q, &mut m).unwrap();
        assert!(m == one.crba(&q).unwrap(), "{who}: crba in chunks");
        let mut m32 = Matrices::new(vec![f32::NAN; 49 * n], 7).unwrap();
        robot.crba_into(&q32, &mut m32).unwrap();
        assert!(m32 == one.crba(&q32).unwrap(), "{who}: f32 crba in chunks");
    }
}

/// A batch whose output is larger than one storage binding (lavapipe's and llvmpipe's are
/// 128 MiB) runs in chunks sized by the larger of an item's input and output rows: Panda
/// Jacobians in f32 (the pose and the 6×7 Jacobian, over 200 bytes an item on the device,
/// against 28 of input), one binding's worth and more, each 997th item and the last against the
/// reference. An adapter whose binding would take more than 2 million of them is not tried.
#[test]
fn a_batch_past_one_storage_binding_runs_in_chunks_of_its_largest_rows() {
    let Some(ctx) = common::gpu::new_context() else { return };
    let n = (ctx.adapter().max_binding_bytes() / 200) as usize + 1;
    if n > 2_000_000 {
        return eprintln!("{}: a binding of {n} Jacobians is too large to try", ctx.adapter().name);
    }
    let chain = Chain::builtin("panda").unwrap();
    let mut rng = Rng::fresh("batch_past_one_binding");
    let q: Vec<f32> = (0..n).flat_map(|_| rng.configuration(&chain)).map(|x| x as f32).collect();
    let q = Joints::new(q, 7).unwrap();
    let robot =
        Robot::new(&chain, &Backend::Gpu { context: Arc::new(ctx), precision: Precision::F32 }).unwrap();
    let (poses, jacobians) = robot.jacobian(&q, Frame::WorldAligned).unwrap();
    let tol = tolerances(Precision::F32, 7);
    for i in (0..n).step_by(997).chain([n - 1]) {
        let qi = q.item(i);
        let want = kinematics::fk_space(&chain, qi.as_slice()).to_matrix();
        let err = common::amax(&(poses.matrix(i) - want));
        assert!(err <= tol.pose, "item {i} of {n}: pose {err:e}");
        let want = kinematics::jacobian(&chain, qi.as_slice(), Frame::WorldAligned);
        let err = common::amax(&(jacobians.item(i) - want));
        assert!(err <= tol.jacobian, "item {i} of {n}: Jacobian {err:e}");
    }
}

#[test]
fn inverse_kinematics_reaches_targets_on_every_backend() {
    let mut rng = Rng::fresh("batch_ik");
    // The PR2's arm to its gripper: coupled, the IK kernel's constants extend the chain's.
    let pr2 =
        Chain::from_urdf_file(common::shared("urdf/pr2.urdf"), Some("r_gripper_l_finger_tip_link")).unwrap();
    for chain in [Chain::builtin("iiwa14").unwrap(), pr2] {
        reaches_targets(&chain, &mut rng);
    }
}

fn reaches_targets(chain: &Chain, rng: &mut Rng) {
    let reference = Robot::new(chain, &Backend::Reference).unwrap();
    let (n, dof) = (19, chain.dof());
    let goals = configurations(rng, chain, n + 3);
    // Skip the edges: the zero configuration and the limits are singular or at a limit.
    let goals = Joints::from_rows(&goals.rows().skip(3).collect::<Vec<_>>()).unwrap();
    let targets = reference.fk(&goals).unwrap();
    for backend in backends() {
        let robot = Robot::new(chain, &backend).unwrap();
        for polish in [false, true] {
            let found = robot.ik(&targets, &IkRequest { seeds: 16, seed: 7, options: None, polish }).unwrap();
            let who = format!("{} on {} polish={polish}", chain.name(), robot.describe());
            assert_eq!((found.len(), found.q.shape()), (n, [n, dof]), "{who}");
            // What each precision reaches (kinematics::ik::IkOptions), checked in f64 here.
            let (p_tol, r_tol) =
                if polish || robot.precision() == Precision::F64 { (1e-9, 1e-9) } else { (1e-5, 1e-4) };
            let reached = reference.fk(&found.q).unwrap();
            for i in 0..n {
                assert!(found.converged[i], "{who}: target {i} not reached");
                let (h, t) = (reached.item(i), targets.item(i));
                let p = (h.p - t.p).norm();
                let r = screwbatch::lie::so3::log(&(t.r * h.r.transpose())).norm();
                assert!(p <= p_tol && r <= r_tol, "{who}: target {i}: {p:e} m, {r:e} rad");
                assert!(
                    (found.position_error[i] - p).abs() <= 1e-6,
                    "{who}: the reported error is the error"
                );
            }
        }
    }
}

/// `ik_every_seed` keeps every seed's solve: `targets × seeds` rows, target by target. On the
/// reference, each target's first converged row is the solve `ik` returns (it stops there), to
/// the bit; on every backend the polished converged rows reach their own target to 1e-9.
#[test]
fn every_seed_is_kept_on_every_backend() {
    let mut rng = Rng::fresh("batch_ik_every_seed");
    let chain = Chain::builtin("panda").unwrap();
    let reference = Robot::new(&chain, &Backend::Reference).unwrap();
    let (n, seeds) = (3, 21);
    let goals = configurations(&mut rng, &chain, n + 3);
    let goals = Joints::from_rows(&goals.rows().skip(3).collect::<Vec<_>>()).unwrap();
    let targets = reference.fk(&goals).unwrap();
    let request = IkRequest { seeds, seed: 11, options: None, polish: true };
    let best = reference.ik(&targets, &request).unwrap();
    for backend in backends() {
        let robot = Robot::new(&chain, &backend).unwrap();
        let who = robot.describe();
        let all = robot.ik_every_seed(&targets, &request).unwrap();
        assert_eq!(all.q.shape(), [n * seeds, 7], "{who}");
        let reached = reference.fk(&all.q).unwrap();
        for t in 0..n {
            let rows = t * seeds..(t + 1) * seeds;
            assert!(rows.clone().any(|k| all.converged[k]), "{who}: target {t}: no seed converged");
            for k in rows.clone().filter(|&k| all.converged[k]) {
                let (h, g) = (reached.item(k), targets.item(t));
                let p = (h.p - g.p).norm();
                let r = screwbatch::lie::so3::log(&(g.r * h.r.transpose())).norm();
                assert!(p <= 1e-9 && r <= 1e-9, "{who}: row {k} misses target {t}: {p:e} m, {r:e} rad");
            }
            if matches!(backend, Backend::Reference) {
                let first = rows.clone().find(|&k| all.converged[k]).unwrap();
                let row = |j: &Joints, i: usize| j.as_slice()[7 * i..7 * (i + 1)].to_vec();
                assert_eq!(row(&all.q, first), row(&best.q, t), "target {t}");
            }
        }
        // Unpolished, an f32 backend's rows are as its kernel left them: converged within f32's
        // tolerances (`IkOptions::f32`), and not all of them within the 1e-9 of a polish.
        if robot.precision() == Precision::F32 {
            let f32_options = screwbatch::kinematics::ik::IkOptions::f32();
            let raw = robot.ik_every_seed(&targets, &IkRequest { polish: false, ..request }).unwrap();
            let converged: Vec<usize> = (0..n * seeds).filter(|&k| raw.converged[k]).collect();
            assert!(
                converged.iter().all(|&k| raw.position_error[k] <= f32_options.position_tolerance
                    && raw.orientation_error[k] <= f32_options.orientation_tolerance),
                "{who}: unpolished rows beyond f32's tolerances"
            );
            assert!(
                converged.iter().any(|&k| raw.position_error[k].max(raw.orientation_error[k]) > 1e-9),
                "{who}: every unpolished row within 1e-9: polished anyway?"
            );
        }
    }
}

/// `Backend::choose` on the GPU: an f64 input runs in f64 where the adapter has SHADER_F64, else
/// in f32 with a note that says why; f32 asked for, or an f32 input, runs in f32; f64 asked for
/// stays f64, never quietly less (the kernels refuse it where the adapter lacks it). CI runs this
/// on lavapipe (with f64) and on GL's llvmpipe (without).
#[test]
fn the_gpu_runs_the_precision_asked_for_or_says_why_not() {
    use screwbatch::batch::BackendName;
    let Some(ctx) = common::gpu::new_context() else { return };
    let f64_here = ctx.supports_f64();
    let ctx = Arc::new(ctx);
    let pick = |asked: Option<Precision>, input: Precision| {
        let (backend, note) = Backend::choose(BackendName::Gpu, asked, input, || Ok(ctx.clone())).unwrap();
        assert!(matches!(backend, Backend::Gpu { .. }), "{}", backend.describe());
        (backend.precision(), note)
    };
    let (precision, note) = pick(None, Precision::F64);
    if f64_here {
        assert_eq!((precision, note), (Precision::F64, None));
    } else {
        assert_eq!(precision, Precision::F32);
        assert!(
            note.as_deref().is_some_and(|n| n.contains("lacks SHADER_F64: computing in f32")),
            "{note:?}"
        );
    }
    assert_eq!(pick(None, Precision::F32), (Precision::F32, None));
    assert_eq!(pick(Some(Precision::F32), Precision::F64), (Precision::F32, None));
    assert_eq!(pick(Some(Precision::F64), Precision::F32), (Precision::F64, None));
}

/// A solve has converged when it meets both tolerances, not either: with one out of reach
/// (1e-30, below any rounding) and the other met from the first step (1 km), no backend calls a
/// seed converged, in `ik` or `ik_every_seed`, and each runs its full three iterations.
#[test]
fn converged_means_both_tolerances_on_every_backend() {
    use screwbatch::kinematics::ik::IkOptions;
    let mut rng = Rng::fresh("batch_ik_both_tolerances");
    let chain = Chain::builtin("panda").unwrap();
    let targets =
        Robot::new(&chain, &Backend::Reference).unwrap().fk(&configurations(&mut rng, &chain, 4)).unwrap();
    for backend in backends() {
        let robot = Robot::new(&chain, &backend).unwrap();
        let who = robot.describe();
        for (p, r) in [(1e3, 1e-30), (1e-30, 1e3)] {
            let options = IkOptions {
                position_tolerance: p,
                orientation_tolerance: r,
                max_iterations: 3,
                damping: 1e-3,
            };
            let request = IkRequest { seeds: 5, seed: 3, options: Some(options), polish: false };
            for (call, found) in [
                ("ik", robot.ik(&targets, &request)),
                ("ik_every_seed", robot.ik_every_seed(&targets, &request)),
            ] {
                let found = found.unwrap();
                assert_eq!(found.converged.len(), if call == "ik" { 4 } else { 20 }, "{who}: {call}");
                for k in 0..found.converged.len() {
                    let (ep, er) = (found.position_error[k], found.orientation_error[k]);
                    assert!(
                        !found.converged[k] && found.iterations[k] == 3 && ep <= 1e3 && er <= 1e3,
                        "{who}: {call}, tolerances ({p:e}, {r:e}), row {k}: converged {} after {} \
                         iterations at {ep:e} m, {er:e} rad",
                        found.converged[k],
                        found.iterations[k]
                    );
                }
            }
        }
    }
}

/// The GPU's IK kernel starts its damping at 1e-3, written into its code: another starting
/// damping, larger or smaller, is refused there by name rather than run as 1e-3; the CPU
/// backends take it.
#[test]
fn the_gpu_refuses_an_ik_damping_that_its_kernel_does_not_use() {
    let mut rng = Rng::fresh("batch_gpu_damping");
    let chain = Chain::builtin("panda").unwrap();
    let targets =
        Robot::new(&chain, &Backend::Reference).unwrap().fk(&configurations(&mut rng, &chain, 2)).unwrap();
    for backend in backends() {
        let robot = Robot::new(&chain, &backend).unwrap();
        let gpu = matches!(backend, Backend::Gpu { .. });
        for damping in [1e-2, 1e-4] {
            let options = screwbatch::kinematics::ik::IkOptions {
                damping,
                ..screwbatch::kinematics::ik::IkOptions::f32()
            };
            let request = IkRequest { seeds: 2, seed: 1, options: Some(options), polish: false };
            match robot.ik(&targets, &request) {
                Err(e) => {
                    let e = e.to_string();
                    assert!(
                        gpu && e.contains("damping is 1e-3") && e.contains(&format!("{damping:e}")),
                        "{e}"
                    );
                }
                Ok(found) => {
                    assert!(!gpu && found.converged.len() == 2, "{}: damping {damping}", robot.describe())
                }
            }
        }
    }
}

/// `fk_into`, `jacobian_into`, `rnea_into`, `crba_into` and `aba_into` write the allocating
/// calls' very values, in f64 and f32, into batches poisoned with NaN and then again into the
/// same (now full) ones, on every backend, at a size no block divides; an output of the wrong
/// size or width is refused by name.
#[test]
fn outputs_into_reused_batches_are_the_allocating_calls_values() {
    let chain = Chain::builtin("panda").unwrap();
    let mut rng = Rng::fresh("into_reused");
    let n = 1_037;
    let q = configurations(&mut rng, &chain, n);
    let q2 = configurations(&mut rng, &chain, n);
    for backend in backends() {
        let robot = Robot::new(&chain, &backend).unwrap();
        let who = robot.describe();
        let mut poses = Poses::new(vec![f64::NAN; 16 * n]).unwrap();
        let mut jacobians = Jacobians::new(vec![f64::NAN; 6 * 7 * n], 7).unwrap();
        for q in [&q, &q2] {
            robot.fk_into(q, &mut poses).unwrap();
            assert_eq!(poses, robot.fk(q).unwrap(), "{who}: fk_into");
            robot.jacobian_into(q, Frame::Body, &mut poses, &mut jacobians).unwrap();
            assert_eq!(
                (&poses, &jacobians),
                (&robot.fk(q).unwrap(), &robot.jacobian(q, Frame::Body).unwrap().1),
                "{who}: jacobian_into"
            );
        }
        let q32 = q.convert::<f32>();
        let mut p32 = Poses::new(vec![f32::NAN; 16 * n]).unwrap();
        let mut j32 = Jacobians::new(vec![f32::NAN; 6 * 7 * n], 7).unwrap();
        robot.fk_into(&q32, &mut p32).unwrap();
        assert_eq!(p32, robot.fk(&q32).unwrap(), "{who}: f32 fk_into");
        robot.jacobian_into(&q32, Frame::WorldAligned, &mut p32, &mut j32).unwrap();
        assert_eq!(
            (p32, j32),
            robot.jacobian(&q32, Frame::WorldAligned).unwrap(),
            "{who}: f32 jacobian_into"
        );

        let g = Vector3::new(0.0, 0.0, -9.81);
        let (qd, x) = (uniform(&mut rng, n, 7, 1.0), uniform(&mut rng, n, 7, 1.0));
        let mut out = Joints::new(vec![f64::NAN; 7 * n], 7).unwrap();
        let mut m = Matrices::new(vec![f64::NAN; 49 * n], 7).unwrap();
        for _ in 0..2 {
            robot.rnea_into(&q, &qd, &x, &g, &mut out).unwrap();
            assert_eq!(out, robot.rnea(&q, &qd, &x, &g).unwrap(), "{who}: rnea_into");
            robot.crba_into(&q, &mut m).unwrap();
            assert_eq!(m, robot.crba(&q).unwrap(), "{who}: crba_into");
            robot.aba_into(&q, &qd, &x, &g, &mut out).unwrap();
            assert_eq!(out, robot.aba(&q, &qd, &x, &g).unwrap(), "{who}: aba_into");
        }
        let (qd32, x32) = (qd.convert::<f32>(), x.convert::<f32>());
        let mut out32 = Joints::new(vec![f32::NAN; 7 * n], 7).unwrap();
        let mut m32 = Matrices::new(vec![f32::NAN; 49 * n], 7).unwrap();
        robot.rnea_into(&q32, &qd32, &x32, &g, &mut out32).unwrap();
        assert_eq!(out32, robot.rnea(&q32, &qd32, &x32, &g).unwrap(), "{who}: f32 rnea_into");
        robot.crba_into(&q32, &mut m32).unwrap();
        assert_eq!(m32, robot.crba(&q32).unwrap(), "{who}: f32 crba_into");
        robot.aba_into(&q32, &qd32, &x32, &g, &mut out32).unwrap();
        assert_eq!(out32, robot.aba(&q32, &qd32, &x32, &g).unwrap(), "{who}: f32 aba_into");
        let e = robot.crba_into(&q, &mut Matrices::zeros(n, 6).unwrap()).unwrap_err().to_string();
        assert!(e.contains("out") && e.contains("sized for 6 coordinates"), "{who}: {e}");
        let e = robot.aba_into(&q, &qd, &x, &g, &mut Joints::zeros(n + 1, 7)).unwrap_err().to_string();
        assert!(
            e.contains("out") && e.contains(&format!("{} items for {n} configurations", n + 1)),
            "{who}: {e}"
        );

        let e = robot.fk_into(&q, &mut Poses::zeros(n - 1)).unwrap_err().to_string();
        assert!(
            e.contains("out") && e.contains(&format!("{} items for {n} configurations", n - 1)),
            "{who}: {e}"
        );
        let e =
            robot.jacobian_into(&q, Frame::Space, &mut Poses::zeros(n), &mut Jacobians::zeros(n, 6).unwrap());
        let e = e.unwrap_err().to_string();
        assert!(
            e.contains("jacobians") && e.contains("sized for 6 coordinates, where q has 7"),
            "{who}: {e}"
        );
    }
}

#[test]
fn bad_batches_are_refused_by_name_on_every_backend() {
    let chain = Chain::builtin("panda").unwrap();
    let g = Vector3::new(0.0, 0.0, -9.81);
    for backend in backends() {
        let robot = Robot::new(&chain, &backend).unwrap();
        let who = robot.describe();
        let message = |e: Error| e.to_string();

        let six = Joints::zeros(2, 6);
        let e = message(robot.fk(&six).unwrap_err());
        assert!(
            e.contains("q:") && e.contains("6 values per row") && e.contains("7 coordinates"),
            "{who}: {e}"
        );

        let mut bad = vec![0.0; 14];
        bad[7 + 3] = f64::NAN;
        let e = message(robot.jacobian(&Joints::new(bad.clone(), 7).unwrap(), Frame::Body).unwrap_err());
        assert!(e.contains("row 1") && e.contains("panda_joint4") && e.contains("NaN"), "{who}: {e}");
        let bad32 = Joints::new(bad.iter().map(|&x| x as f32).collect(), 7).unwrap();
        let e = message(robot.fk(&bad32).unwrap_err());
        assert!(e.contains("row 1") && e.contains("panda_joint4") && e.contains("NaN"), "{who}, f32: {e}");
        let e = message(robot.fk(&Joints::<f32>::new(vec![0.0; 12], 6).unwrap()).unwrap_err());
        assert!(e.contains("6 values per row"), "{who}, f32: {e}");

        // Beyond the f32 kernels' exact range reduction: an error there, computed in f64.
        let mut far = vec![0.0; 14];
        far[7 + 5] = 2e5;
        let far = Joints::new(far, 7).unwrap();
        match robot.precision() {
            Precision::F32 => {
                let e = message(robot.fk(&far).unwrap_err());
                assert!(
                    e.contains("row 1") && e.contains("panda_joint6") && e.contains("modulo 2π"),
                    "{who}: {e}"
                );
            }
            Precision::F64 => assert!(robot.fk(&far).is_ok(), "{who}"),
        }
        assert!(robot.fk(&Joints::new(vec![-1e5; 7], 7).unwrap()).is_ok(), "{who}: 1e5 rad is within range");
        if robot.precision() == Precision::F32 {
            let e = message(robot.fk(&far.convert::<f32>()).unwrap_err());
            assert!(e.contains("row 1") && e.contains("panda_joint6"), "{who}, f32: {e}");
        }
        // Velocities, accelerations and torques go through no sine: 2e5 is taken in f32 too.
        let (rest, big) = (Joints::zeros(2, 7), Joints::new(vec![2e5; 14], 7).unwrap());
        for (algo, out) in
            [("rnea", robot.rnea(&rest, &big, &big, &g)), ("aba", robot.aba(&rest, &big, &big, &g))]
        {
            let out = out.unwrap_or_else(|e| panic!("{who}: {algo} of 2e5: {e}")).into_vec();
            assert!(out.iter().all(|x| x.is_finite()), "{who}: {algo} of 2e5");
        }

        let (q, short) = (Joints::zeros(3, 7), Joints::zeros(2, 7));
        let e = message(robot.rnea(&q, &short, &q, &g).unwrap_err());
        assert!(e.contains("qd:") && e.contains("2 rows, but q has 3"), "{who}: {e}");
        let e = message(robot.aba(&q, &q, &q, &Vector3::new(0.0, f64::INFINITY, 0.0)).unwrap_err());
        assert!(e.contains("gravity"), "{who}: {e}");

        let mut skew = Poses::from_poses(&[screwbatch::Pose::identity(); 2]).into_vec();
        skew[16] = 2.0; // item 1's R[0][0]
        let e = message(robot.ik(&Poses::new(skew).unwrap(), &IkRequest::default()).unwrap_err());
        assert!(e.contains("targets: pose 1") && e.contains("not a rotation"), "{who}: {e}");
        let e = message(
            robot.ik(&robot.fk(&q).unwrap(), &IkRequest { seeds: 0, ..Default::default() }).unwrap_err(),
        );
        assert!(e.contains("seeds = 0") && e.contains("at least one seed"), "{who}: {e}");
        // 3 targets × 2^31 seeds: past the seeds' 32-bit index, refused before anything is drawn.
        let many = IkRequest { seeds: 1 << 31, ..Default::default() };
        let e = message(robot.ik_every_seed(&robot.fk(&q).unwrap(), &many).unwrap_err());
        assert!(e.contains("3 targets × 2147483648 seeds") && e.contains("would repeat"), "{who}: {e}");

        // Empty batches are empty results, not errors.
        let none = Joints::zeros(0, 7);
        assert_eq!(robot.fk(&none).unwrap().shape(), [0, 4, 4], "{who}");
        assert_eq!(robot.crba(&none).unwrap().shape(), [0, 7, 7], "{who}");
    }
}

/// An allocating call checks `q`'s width before it sizes its result: one row of 100,000 values
/// would have asked CRBA for 10^10 scalars (80 GB). Refused at once, on every CPU backend.
#[test]
fn a_mis_shaped_batch_sizes_no_result() {
    let chain = Chain::builtin("panda").unwrap();
    let q = Joints::new(vec![0.0; 100_000], 100_000).unwrap();
    for backend in [Backend::Reference, Backend::Fast] {
        let robot = Robot::new(&chain, &backend).unwrap();
        let zero = Joints::zeros(1, 100_000);
        let g = Vector3::zeros();
        let errors = [
            robot.crba(&q).unwrap_err(),
            robot.jacobian(&q, Frame::Body).unwrap_err(),
            robot.rnea(&q, &zero, &zero, &g).unwrap_err(),
            robot.aba(&q, &zero, &zero, &g).unwrap_err(),
            robot.fk(&q).unwrap_err(),
        ];
        for e in errors {
            let e = e.to_string();
            assert!(e.contains("100000 values per row") && e.contains("7 coordinates"), "{e}");
        }
    }
}

#[test]
fn typed_batches_refuse_ragged_data() {
    assert!(Joints::new(vec![0.0; 7], 0).is_err());
    assert!(
        Joints::from_rows(&[vec![0.0; 3], vec![0.0; 2]]).unwrap_err().to_string().contains("row 1 has 2")
    );
    assert!(Poses::new(vec![0.0; 15]).is_err());
    assert!(screwbatch::batch::Jacobians::new(vec![0.0; 13], 2).is_err());
    assert!(screwbatch::batch::Matrices::new(vec![0.0; 5], 2).is_err());
}

/// Free bodies through `Backend::simulate`, the one signature of the three backends, against the
/// single-body reference: f32 2e-5 of each state's size after 300 steps (tests/gpu_bodies.rs
/// measured 4e-6), f64 1e-11. A batch of 37 bodies with a wrench on every other one.
#[test]
fn free_bodies_on_every_backend() {
    use screwbatch::dynamics::rigid::{Integrator, Steps};
    let mut rng = Rng::fresh("batch_bodies");
    let run = common::bodies::random(&mut rng, 37);
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    for backend in backends() {
        let tol = if backend.precision() == Precision::F64 { 1e-11 } else { 2e-5 };
        for integrator in Integrator::ALL {
            let steps = Steps { integrator, dt: 1e-3, steps: 300, record_every: 100 };
            let got = backend.simulate(&run.0, &run.1, &run.2, &gravity, &steps).unwrap();
            let worst = common::bodies::worst_error(&run, &gravity, &steps, &got);
            assert!(worst <= tol, "{} {}: {worst:e} > {tol:e}", backend.describe(), integrator.name());
        }
        // No wrenches is no wrenches; a wrench count that is neither 0 nor one per body is an error.
        let steps = Steps { integrator: Integrator::Rkmk4, dt: 1e-3, steps: 10, record_every: 0 };
        let zero = vec![screwbatch::Wrench::zero(); 37];
        let (a, _) = backend.simulate(&run.0, &run.1, &[], &gravity, &steps).unwrap();
        let (b, _) = backend.simulate(&run.0, &run.1, &zero, &gravity, &steps).unwrap();
        assert!(a.iter().zip(&b).all(|(a, b)| common::bodies::error(a, b) == 0.0), "{}", backend.describe());
        let e = backend.simulate(&run.0, &run.1, &zero[..3], &gravity, &steps).unwrap_err().to_string();
        assert!(e.contains("37 bodies, 37 states and 3 body wrenches"), "{}: {e}", backend.describe());
    }
}

/// `ik_with_progress` solves in blocks, each target with the seeds of its index in the batch:
/// its solutions are `ik`'s to the bit on every backend (polished or not), its progress hears
/// the targets solved after each block, from the first block's up to all of them, and an error
/// from it stops the solve there, which returns it.
#[test]
fn ik_in_blocks_is_ik_on_every_backend() {
    use screwbatch::batch::IK_FIRST_BLOCK;
    let mut rng = Rng::fresh("batch_ik_blocks");
    let chain = Chain::builtin("ur5e").unwrap();
    let reference = Robot::new(&chain, &Backend::Reference).unwrap();
    let n = 3 * IK_FIRST_BLOCK + 37;
    let targets = reference.fk(&configurations(&mut rng, &chain, n)).unwrap();
    for backend in backends() {
        let robot = Robot::new(&chain, &backend).unwrap();
        let who = robot.describe();
        for polish in [false, true] {
            let request = IkRequest { seeds: 5, seed: 3, options: None, polish };
            let whole = robot.ik(&targets, &request).unwrap();
            let mut heard = Vec::new();
            let blocks = robot
                .ik_with_progress(&targets, &request, |done| {
                    heard.push(done);
                    Ok(())
                })
                .unwrap();
            assert_eq!(blocks.q, whole.q, "{who}, polish {polish}");
            assert_eq!(blocks.converged, whole.converged, "{who}");
            assert_eq!(blocks.iterations, whole.iterations, "{who}");
            assert_eq!(blocks.position_error, whole.position_error, "{who}");
            assert_eq!(heard[0], IK_FIRST_BLOCK as u64, "{who}");
            assert!(heard.windows(2).all(|p| p[0] < p[1]) && heard.last() == Some(&(n as u64)), "{heard:?}");
        }
        let mut calls = 0;
        let request = IkRequest { seeds: 5, ..Default::default() };
        let stopped = robot.ik_with_progress(&targets, &request, |_| {
            calls += 1;
            Err(Error::Interrupted)
        });
        assert!(matches!(stopped, Err(Error::Interrupted)) && calls == 1, "{who}");
    }
}

/// Numbers finite in f64 but beyond f32 are refused by name where the kernels compute in f32
/// (the fast path and the GPU in f32), and computed where they compute in f64: a robot's frame
/// (when its kernels are built), an inertia (by the dynamics alone), gravity, the velocities and
/// torques beside `q`, and the targets of inverse kinematics.
#[test]
fn numbers_beyond_f32_are_refused_where_the_kernels_take_f32() {
    let text = screwbatch::model::builtin::urdf_source("ur5e").unwrap();
    let far = text.replacen(r#"<origin xyz="0 0 0.1625""#, r#"<origin xyz="1e300 0 0.1625""#, 1);
    let far = Chain::from_urdf_str(&far, "far.urdf", None).unwrap();
    let heavy = text.replacen(r#"<mass value="3.761"/>"#, r#"<mass value="1e300"/>"#, 1);
    let heavy = Chain::from_urdf_str(&heavy, "heavy.urdf", None).unwrap();
    let ur5e = Chain::builtin("ur5e").unwrap();
    let q = Joints::new(vec![0.1; 12], 6).unwrap();
    let zero = Joints::new(vec![0.0; 12], 6).unwrap();
    let mut fast_qd = vec![0.1; 12];
    fast_qd[8] = -1e300;
    let far_qd = Joints::new(fast_qd, 6).unwrap();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let far_g = Vector3::new(1e300, 0.0, 0.0);
    let mut targets = Robot::new(&ur5e, &Backend::Reference).unwrap().fk(&q).unwrap().into_vec();
    targets[16 + 3] = 1e300;
    let far_targets = Poses::new(targets).unwrap();
    for backend in backends() {
        let f32 = backend.precision() == Precision::F32;
        let who = backend.describe();
        let built = Robot::new(&far, &backend);
        assert_eq!(built.is_err(), f32, "{who}");
        if let Err(e) = built {
            let e = e.to_string();
            assert!(
                e.contains("joint 'shoulder_pan_joint'") && e.contains("<origin xyz>") && e.contains("1e300"),
                "{e}"
            );
        }
        let robot = Robot::new(&heavy, &backend).unwrap();
        robot.fk(&q).unwrap(); // the kinematics do not take the inertias
        for result in [robot.rnea(&q, &zero, &zero, &g).map(drop), robot.crba(&q).map(drop)] {
            assert_eq!(result.is_err(), f32, "{who}");
            if let Err(e) = result {
                assert!(
                    e.to_string().contains("link 'shoulder_link': its <inertial> <mass value> is 1e300"),
                    "{e}"
                );
            }
        }
        let robot = Robot::new(&ur5e, &backend).unwrap();
        for (what, result) in [
            ("gravity = 1e300 0 0", robot.rnea(&q, &zero, &zero, &far_g).map(drop)),
            ("qd: row 1, joint 'elbow_joint': -1e300", robot.aba(&q, &far_qd, &zero, &g).map(drop)),
            (
                "targets: pose 1: entry (0, 3) is 1e300",
                robot.ik(&far_targets, &IkRequest::default()).map(drop),
            ),
        ] {
            assert_eq!(result.is_err(), f32, "{who}: {what}");
            if let Err(e) = result {
                assert!(
                    e.to_string().starts_with(what) && e.to_string().contains("beyond what f32 holds"),
                    "{e}"
                );
            }
        }
    }
}
