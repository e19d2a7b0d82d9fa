//! Ideal constraints on the tool (section 2.3.3): the projector of eq. (2.25) against a KKT solve
//! of its minimum, the force complement's work on allowed motions, `J̇ q̇` against finite
//! differences of the Jacobian, the constrained dynamics against a KKT solve from RNEA and CRBA
//! and against RNEA at the accelerations they give, and every backend against the reference.
//!
//! Tolerances (f64): the projector is a few products of order-1 matrices, whose rounding grows
//! with the condition of `A M⁻¹ Aᵀ` (random contacts reach 1e8): 1e-15 × that condition, plus
//! 1e-12. The dynamics are held against a KKT solve whose `J̇ q̇` comes from finite differences
//! of `J` at h = 1e-6 (truncation ~h² |∂³FK| and rounding ~1e-16 / h, so 1e-8 on `J̇ q̇`, and
//! 1e-6 on the accelerations), and against RNEA at 1e-9. The fast path's f32 (measured at most
//! 1.2e-5 on q̈ in torque space, 1.9e-5 on λ and 4.5e-6 on P, relative): 2e-4; the GPU's f64
//! (2.4e-13): 1e-11.

mod common;

use common::Rng;
use nalgebra::{DMatrix, DVector, Vector3};
use screwbatch::batch::{Backend, Joints, Robot, WrenchBases};
use screwbatch::dynamics::STANDARD_GRAVITY;
use screwbatch::kinematics::jacobian::world_aligned_bias;
use screwbatch::model::load;
use screwbatch::{Chain, Frame};

/// The chains: the built-ins, and the Panda to its right finger, which follows the left (a mimic
/// joint: one coordinate drives two joints).
fn chains() -> Vec<Chain> {
    let mut out: Vec<Chain> =
        ["panda", "ur5e", "iiwa14"].iter().map(|n| Chain::builtin(n).unwrap()).collect();
    out.push(load("panda", Some("panda_rightfinger")).unwrap());
    out
}

fn contacts(rng: &mut Rng, n: usize, k: usize) -> WrenchBases {
    common::unit_wrench_bases(rng, n, k)
}

/// Random states: configurations within limits, velocities to 2 rad/s, torques to 20 N·m.
fn states(rng: &mut Rng, chain: &Chain, n: usize) -> (Joints<'static>, Joints<'static>, Joints<'static>) {
    let (q, qd, _, tau) = common::dynamics::states(rng, chain, n);
    let dof = chain.dof();
    (Joints::new(q, dof).unwrap(), Joints::new(qd, dof).unwrap(), Joints::new(tau, dof).unwrap())
}

fn gravity() -> Vector3<f64> {
    Vector3::from(STANDARD_GRAVITY)
}

/// `J̇ q̇` of the world-aligned Jacobian by central differences along `q̇`.
fn bias_by_differences(chain: &Chain, q: &[f64], qd: &[f64]) -> DVector<f64> {
    let h = 1e-6;
    let at = |s: f64| {
        let moved: Vec<f64> = q.iter().zip(qd).map(|(x, v)| x + s * v).collect();
        screwbatch::kinematics::jacobian(chain, &moved, Frame::WorldAligned)
    };
    (at(h) - at(-h)) / (2.0 * h) * DVector::from_column_slice(qd)
}

fn relative(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    (got - want).amax() / (1.0 + want.amax())
}

#[test]
fn the_bias_is_the_jacobians_derivative_along_the_velocity() {
    let mut rng = Rng::fresh("constraint_bias");
    for chain in chains() {
        let (q, qd, _) = states(&mut rng, &chain, 20);
        for i in 0..q.len() {
            let got = world_aligned_bias(&chain, q.row(i), qd.row(i)).to_vector();
            let want = bias_by_differences(&chain, q.row(i), qd.row(i));
            let err = (DVector::from_column_slice(got.as_slice()) - &want).amax();
            assert!(err < 1e-8 * (1.0 + want.amax()), "{}, item {i}: {got:?} vs {want:?}", chain.name());
        }
    }
}

/// The KKT solve of eq. (2.25)'s minimum, `min ½ (x − v)ᵀ M (x − v)` subject to `A x = 0`, by LU
/// of the whole system: `[[M, Aᵀ], [A, 0]] [x; μ] = [M v; 0]`.
fn nearest_allowed(m: &DMatrix<f64>, a: &DMatrix<f64>, v: &DVector<f64>) -> DVector<f64> {
    let (n, k) = (m.nrows(), a.nrows());
    let mut kkt = DMatrix::zeros(n + k, n + k);
    kkt.view_mut((0, 0), (n, n)).copy_from(m);
    kkt.view_mut((0, n), (n, k)).copy_from(&a.transpose());
    kkt.view_mut((n, 0), (k, n)).copy_from(a);
    let mut rhs = DVector::zeros(n + k);
    rhs.rows_mut(0, n).copy_from(&(m * v));
    kkt.lu().solve(&rhs).unwrap().rows(0, n).into_owned()
}

/// The condition number of `A M⁻¹ Aᵀ`, which the projector's and the dynamics' f64 rounding
/// grows with (measured: 1.8e-17 × it on `P² − P`).
fn condition(m: &DMatrix<f64>, a: &DMatrix<f64>) -> f64 {
    let s = a * m.clone().try_inverse().unwrap() * a.transpose();
    let e = s.symmetric_eigenvalues();
    e.max() / e.min()
}

#[test]
fn the_projector_keeps_the_contact_and_is_the_kinetic_co_energys_minimum() {
    let mut rng = Rng::fresh("constraint_projector");
    for chain in chains() {
        let robot = Robot::new(&chain, &Backend::Reference).unwrap();
        let dof = chain.dof();
        // One wrench, three, and six: on the six-coordinate UR5e six leave no motion, P = 0.
        for k in [1, 3, 6] {
            let (q, qd, tau) = states(&mut rng, &chain, 9);
            let z = contacts(&mut rng, q.len(), k);
            let (p, forces) = robot.constraint_projector(&q, &z).unwrap();
            let (_, j) = robot.jacobian(&q, Frame::WorldAligned).unwrap();
            let m = robot.crba(&q).unwrap();
            for i in 0..q.len() {
                let (pi, fi, a, mi) = (p.item(i), forces.item(i), z.item(i) * j.item(i), m.item(i));
                let tol = 1e-15 * condition(&mi, &a) + 1e-12;
                let name = format!("{}, k = {k}, item {i} (tolerance {tol:e})", chain.name());
                // A projector onto the motions that keep the contact.
                assert!(relative(&(&pi * &pi), &pi) < tol, "{name}: P² ≠ P");
                let v = qd.item(i);
                let allowed = &pi * &v;
                assert!((&a * &allowed).amax() < tol * (1.0 + v.amax()), "{name}: A P q̇ ≠ 0");
                // The nearest allowed motion in kinetic co-energy (2.25).
                let kkt = nearest_allowed(&mi, &a, &v);
                assert!((&allowed - &kkt).amax() < tol * (1.0 + v.amax()), "{name}: {allowed} vs {kkt}");
                // An allowed motion is its own projection.
                assert!((&pi * &allowed - &allowed).amax() < tol * (1.0 + v.amax()), "{name}");
                // The force complement: in the span of Aᵀ, no work on allowed motions, and with
                // Pᵀ the whole force.
                let t = tau.item(i);
                let taken = &fi * &t;
                assert!(
                    allowed.dot(&taken).abs() < tol * (1.0 + v.amax()) * (1.0 + t.amax()),
                    "{name}: work"
                );
                assert!(relative(&(pi.transpose() + &fi), &DMatrix::identity(dof, dof)) < 1e-12, "{name}");
                let (_, residual) = least_squares(&a.transpose(), &taken);
                assert!(residual < tol * (1.0 + t.amax()), "{name}: not in the span of Aᵀ");
            }
        }
    }
}

/// The least-squares solution of `b ≈ X c` and its residual.
fn least_squares(x: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, f64) {
    let c = x.clone().svd(true, true).solve(b, 1e-14).unwrap();
    let residual = (x * &c - b).amax();
    (c, residual)
}

#[test]
fn the_constrained_dynamics_are_the_kkt_solve_of_rnea_and_crba() {
    let mut rng = Rng::fresh("constraint_dynamics");
    let g = gravity();
    for chain in chains() {
        let robot = Robot::new(&chain, &Backend::Reference).unwrap();
        let dof = chain.dof();
        for k in [1, 2, 6] {
            let (q, qd, tau) = states(&mut rng, &chain, 9);
            let z = contacts(&mut rng, q.len(), k);
            let (qdd, lambda) = robot.constrained_aba(&q, &qd, &tau, &z, &g).unwrap();
            assert_eq!((qdd.shape(), lambda.shape()), ([9, dof], [9, k]));
            let (_, j) = robot.jacobian(&q, Frame::WorldAligned).unwrap();
            let m = robot.crba(&q).unwrap();
            let h = robot.rnea(&q, &qd, &Joints::zeros(q.len(), dof), &g).unwrap();
            for i in 0..q.len() {
                let name = format!("{}, k = {k}, item {i}", chain.name());
                let (zi, a) = (z.item(i), z.item(i) * j.item(i));
                // [[M, −Aᵀ], [A, 0]] [q̈; λ] = [τ − h; −Z J̇ q̇], with J̇ q̇ by differences.
                let b = &zi * bias_by_differences(&chain, q.row(i), qd.row(i));
                let mut kkt = DMatrix::zeros(dof + k, dof + k);
                kkt.view_mut((0, 0), (dof, dof)).copy_from(&m.item(i));
                kkt.view_mut((0, dof), (dof, k)).copy_from(&-a.transpose());
                kkt.view_mut((dof, 0), (k, dof)).copy_from(&a);
                let mut rhs = DVector::zeros(dof + k);
                rhs.rows_mut(0, dof).copy_from(&(tau.item(i) - h.item(i)));
                rhs.rows_mut(dof, k).copy_from(&-b);
                let x = kkt.lu().solve(&rhs).unwrap();
                let (want_qdd, want_lambda) = (x.rows(0, dof).into_owned(), x.rows(dof, k).into_owned());
                let (got_qdd, got_lambda) = (qdd.item(i), lambda.item(i));
                // The accelerations, in torque space (M's conditioning): as close as the
                // differences' 1e-8 allow.
                let err = (m.item(i) * (&got_qdd - &want_qdd)).amax() / (1.0 + tau.item(i).amax());
                assert!(err < 1e-6, "{name}: q̈ {got_qdd} vs {want_qdd}");
                assert!((&got_lambda - &want_lambda).amax() < 1e-6 * (1.0 + want_lambda.amax()), "{name}: λ");
                // RNEA at those accelerations needs τ + Aᵀ λ: the contact's wrench Zᵀ λ on the
                // tool, mapped by Jᵀ.
                let at = robot
                    .rnea(
                        &Joints::new(q.row(i).to_vec(), dof).unwrap(),
                        &Joints::new(qd.row(i).to_vec(), dof).unwrap(),
                        &Joints::new(got_qdd.as_slice().to_vec(), dof).unwrap(),
                        &g,
                    )
                    .unwrap()
                    .item(0);
                let needed = tau.item(i) + a.transpose() * &got_lambda;
                assert!((&at - &needed).amax() < 1e-9 * (1.0 + needed.amax()), "{name}: {at} vs {needed}");
            }
        }
    }
}

#[test]
fn the_contact_does_no_work_on_the_motions_it_allows() {
    // Ideal: the contact's power Zᵀλ · T vanishes on every tool twist it allows, T = J P q̇.
    let mut rng = Rng::fresh("constraint_work");
    let chain = Chain::builtin("panda").unwrap();
    let robot = Robot::new(&chain, &Backend::Reference).unwrap();
    let (q, qd, tau) = states(&mut rng, &chain, 16);
    let z = contacts(&mut rng, 16, 2);
    let (_, lambda) = robot.constrained_aba(&q, &qd, &tau, &z, &gravity()).unwrap();
    let (p, _) = robot.constraint_projector(&q, &z).unwrap();
    let (_, j) = robot.jacobian(&q, Frame::WorldAligned).unwrap();
    for i in 0..16 {
        let wrench = z.item(i).transpose() * lambda.item(i);
        let twist = j.item(i) * p.item(i) * qd.item(i);
        let power = wrench.dot(&twist);
        assert!(power.abs() < 1e-9 * (1.0 + wrench.amax()) * (1.0 + twist.amax()), "item {i}: {power}");
    }
}

/// The worst errors of `backend` against the reference on `chain`: q̈ in torque space relative to
/// the torques, as the chain's forward dynamics are checked (tests/common/dynamics.rs); λ and P
/// relative to their items' largest entries.
fn backend_errors(backend: &Backend, chain: &Chain, rng: &mut Rng, n: usize, k: usize) -> (f64, f64, f64) {
    let (q, qd, tau) = states(rng, chain, n);
    let z = contacts(rng, n, k);
    let reference = Robot::new(chain, &Backend::Reference).unwrap();
    let robot = Robot::new(chain, backend).unwrap();
    let g = gravity();
    // The backend in its precision; the reference at the same (rounded) inputs.
    let precision = backend.precision();
    let round = |x: &Joints| match precision {
        screwbatch::layout::Precision::F32 => x.convert::<f32>().convert::<f64>(),
        screwbatch::layout::Precision::F64 => x.convert::<f64>(),
    };
    let (q, qd, tau) = (round(&q), round(&qd), round(&tau));
    let (want_qdd, want_lambda) = reference.constrained_aba(&q, &qd, &tau, &z, &g).unwrap();
    let (want_p, _) = reference.constraint_projector(&q, &z).unwrap();
    let m = reference.crba(&q).unwrap();
    let (got_qdd, got_lambda, got_p) = match precision {
        screwbatch::layout::Precision::F32 => {
            let (q32, qd32, tau32) = (q.convert::<f32>(), qd.convert::<f32>(), tau.convert::<f32>());
            let (a, l) = robot.constrained_aba(&q32, &qd32, &tau32, &z, &g).unwrap();
            let (p, _) = robot.constraint_projector(&q32, &z).unwrap();
            (a.convert::<f64>(), l.convert::<f64>(), p.convert::<f64>())
        }
        screwbatch::layout::Precision::F64 => {
            let (a, l) = robot.constrained_aba(&q, &qd, &tau, &z, &g).unwrap();
            (a, l, robot.constraint_projector(&q, &z).unwrap().0)
        }
    };
    let (mut e_qdd, mut e_lambda, mut e_p): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let d = m.item(i) * (got_qdd.item(i) - want_qdd.item(i));
        e_qdd = e_qdd.max(common::worst([d.amax() / (1.0 + tau.item(i).amax())]));
        let l = (got_lambda.item(i) - want_lambda.item(i)).amax() / (1.0 + want_lambda.item(i).amax());
        e_lambda = e_lambda.max(common::worst([l]));
        e_p = e_p.max(common::worst([relative(&got_p.item(i), &want_p.item(i))]));
    }
    (e_qdd, e_lambda, e_p)
}

#[test]
fn the_fast_path_matches_the_reference() {
    let mut rng = Rng::fresh("constraint_fast");
    for chain in chains() {
        // Sizes that divide neither the 16 lanes nor a task.
        for (n, k) in [(1, 1), (17, 3), (1041, 2)] {
            let (qdd, lambda, p) = backend_errors(&Backend::Fast, &chain, &mut rng, n, k);
            eprintln!("fast, {}, n = {n}, k = {k}: q̈ {qdd:e}, λ {lambda:e}, P {p:e}", chain.name());
            assert!(qdd < 2e-4 && lambda < 2e-4 && p < 2e-4, "{}: {qdd:e} {lambda:e} {p:e}", chain.name());
        }
    }
}

#[cfg(feature = "gpu")]
#[test]
fn the_gpu_matches_the_reference() {
    let Some(ctx) = common::gpu::shared() else { return };
    let mut rng = Rng::fresh("constraint_gpu");
    let chain = Chain::builtin("panda").unwrap();
    let mut cases = vec![(screwbatch::layout::Precision::F32, 2e-4)];
    if common::gpu::has_f64(ctx) {
        cases.push((screwbatch::layout::Precision::F64, 1e-11));
    }
    for (precision, tolerance) in cases {
        let backend = Backend::Gpu { context: ctx.clone(), precision };
        let (qdd, lambda, p) = backend_errors(&backend, &chain, &mut rng, 67, 3);
        eprintln!("gpu {}: q̈ {qdd:e}, λ {lambda:e}, P {p:e}", precision.name());
        assert!(qdd < tolerance && lambda < tolerance && p < tolerance, "{}", precision.name());
    }
}

#[test]
fn one_contact_stands_for_the_whole_batch() {
    let mut rng = Rng::fresh("constraint_broadcast");
    let chain = Chain::builtin("ur5e").unwrap();
    let robot = Robot::new(&chain, &Backend::Reference).unwrap();
    let (q, qd, tau) = states(&mut rng, &chain, 5);
    let one = contacts(&mut rng, 1, 2);
    let every =
        WrenchBases::new(one.item(0).transpose().iter().copied().cycle().take(5 * 12).collect(), 2).unwrap();
    let g = gravity();
    assert_eq!(
        robot.constrained_aba(&q, &qd, &tau, &one, &g).unwrap(),
        robot.constrained_aba(&q, &qd, &tau, &every, &g).unwrap()
    );
    let (empty_qdd, empty_lambda) = robot
        .constrained_aba(&Joints::zeros(0, 6), &Joints::zeros(0, 6), &Joints::zeros(0, 6), &one, &g)
        .unwrap();
    assert!(empty_qdd.is_empty() && empty_lambda.is_empty());
}

#[test]
fn bad_contacts_are_refused_by_name() {
    let chain = Chain::builtin("panda").unwrap();
    let robot = Robot::new(&chain, &Backend::Reference).unwrap();
    let q = Joints::new(vec![0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8, 0.1, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8], 7)
        .unwrap();
    let zero = Joints::zeros(2, 7);
    let g = gravity();
    let message = |z: &WrenchBases| robot.constrained_aba(&q, &zero, &zero, z, &g).unwrap_err().to_string();
    // The same wrench twice: dependent, named by the item.
    let twice = WrenchBases::new([0.0, 0.0, 0.0, 0.0, 0.0, 1.0].repeat(4), 2).unwrap();
    let e = message(&twice);
    assert!(e.starts_with("Z: row 0: A M⁻¹ Aᵀ (A = Z J) is singular"), "{e}");
    // A zero wrench.
    let e = message(&WrenchBases::new(vec![0.0; 12], 1).unwrap());
    assert!(e.starts_with("Z: row 0: ") && e.contains("singular"), "{e}");
    // Three items for two configurations.
    let e = message(&WrenchBases::new(vec![1.0; 18], 1).unwrap());
    assert!(e.contains("3 items for 2 configurations"), "{e}");
    // Bad bases.
    let e = WrenchBases::new(vec![0.0, 1.0, f64::NAN, 0.0, 0.0, 0.0], 1).unwrap_err().to_string();
    assert!(e.starts_with("Z: row 0: wrench 0, entry 2 is NaN, not finite"), "{e}");
    assert!(WrenchBases::new(vec![0.0; 7], 1).unwrap_err().to_string().contains("7 values"));
    assert!(WrenchBases::new(vec![], 0).unwrap_err().to_string().contains("1 to 6"));
    // Six wrenches on a four-coordinate chain: more constraints than coordinates.
    let mut rng = Rng::fresh("constraint_bad");
    let short = common::random_chain(&mut rng, 4);
    let robot4 = Robot::new(&short, &Backend::Reference).unwrap();
    let e =
        robot4.constraint_projector(&Joints::zeros(1, 4), &contacts(&mut rng, 1, 6)).unwrap_err().to_string();
    assert!(e.contains("6 wrenches") && e.contains("4 velocities"), "{e}");
    // The Panda stretched straight up is singular (joints 1 and 3 share an axis): a contact
    // that holds the tool's every motion is degenerate there, at the batch's second row.
    let held: Vec<f64> = (0..6).flat_map(|r| (0..6).map(move |c| f64::from(u8::from(r == c)))).collect();
    let straight = Joints::new([q.row(0), &[0.0; 7]].concat(), 7).unwrap();
    let e =
        robot.constraint_projector(&straight, &WrenchBases::new(held, 6).unwrap()).unwrap_err().to_string();
    assert!(e.starts_with("Z: row 1: ") && e.contains("singularity"), "{e}");
    let up = WrenchBases::new(vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 1).unwrap();
    // The state's own checks still name q, qd and tau.
    let mut bad = zero.clone().into_vec();
    bad[3] = f64::NAN;
    let e = robot.constrained_aba(&q, &zero, &Joints::new(bad, 7).unwrap(), &up, &g).unwrap_err().to_string();
    assert!(e.contains("tau"), "{e}");
}
