//! Ideal contacts on links of a tree (section 2.3.3 on the whole robot): a free-floating Solo-12
//! standing on point contacts at its feet, a humanoid's hand on a table, an arm on a free base.
//! Each link's `J̇ v` against finite differences of its frame Jacobian through `integrate`; the
//! constrained dynamics against a KKT solve of the tree's CRBA and RNEA and against the feet's
//! accelerations by differences; the projector against the kinetic co-energy's minimum; the fast
//! path against the reference; bad contacts refused by name.
//!
//! Tolerances (f64): `J̇ v` by central differences at h = 1e-6 (truncation ~h² and rounding
//! ~1e-16 / h): 1e-7 relative. The dynamics against a KKT solve with that `J̇ v`: 1e-6 in torque
//! space (M's conditioning); the projector's products, 1e-10 (the contacts' conditions stay
//! below 1e5 here). The fast path's f32 CRBA, RNEA and Jacobians through the small solve (measured
//! at most 1.4e-5 relative, on v̇ in torque space, λ and P): 2e-4, as a chain's contact is held.

mod common;

use common::Rng;
use nalgebra::{DMatrix, DVector, Vector3};
use screwbatch::Frame;
use screwbatch::batch::{Backend, Joints, TreeRobot, WrenchBases};
use screwbatch::dynamics::STANDARD_GRAVITY;
use screwbatch::kinematics::tree::{frame_bias, frame_jacobian};
use screwbatch::model::{Base, Tree};

fn solo() -> Tree {
    Tree::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/solo12.urdf"), Base::Free)
        .unwrap()
}

/// Point contacts: the three forces at a link's origin, `(m, f)` rows.
fn point() -> WrenchBases {
    let mut data = vec![0.0; 18];
    for k in 0..3 {
        data[6 * k + 3 + k] = 1.0;
    }
    WrenchBases::new(data, 3).unwrap()
}

fn random_contacts(rng: &mut Rng, n: usize, k: usize) -> WrenchBases {
    common::unit_wrench_bases(rng, n, k)
}

/// `n` random states: configurations by `Tree::random`, velocities to 1, forces to 5.
fn states(tree: &Tree, rng: &mut Rng, n: usize) -> (Joints<'static>, Joints<'static>, Joints<'static>) {
    let q: Vec<f64> = (0..n).flat_map(|i| tree.random(rng.next_u64(), i as u32).unwrap()).collect();
    let nv = tree.nv();
    let v = common::trees::uniform(rng, n * nv, 1.0);
    let tau = common::trees::uniform(rng, n * nv, 5.0);
    (Joints::new(q, tree.nq()).unwrap(), Joints::new(v, nv).unwrap(), Joints::new(tau, nv).unwrap())
}

/// `J̇ v` of frame `f`'s world-aligned Jacobian by central differences along `v`, through
/// `integrate`.
fn bias_by_differences(tree: &Tree, q: &[f64], v: &[f64], f: usize) -> DVector<f64> {
    let h = 1e-6;
    let at =
        |s: f64| frame_jacobian(tree, &tree.placements(&tree.integrate(q, v, s)), f, Frame::WorldAligned);
    (at(h) - at(-h)) / (2.0 * h) * DVector::from_column_slice(v)
}

fn gravity() -> Vector3<f64> {
    Vector3::from(STANDARD_GRAVITY)
}

#[test]
fn a_links_bias_is_its_jacobians_derivative_along_the_velocity() {
    let mut rng = Rng::fresh("tree_contact_bias");
    let g1 = Tree::from_urdf_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/g1_29dof_rev_1_0_with_inspire_hand_DFQ.urdf"),
        Base::Free,
    )
    .unwrap();
    for tree in [
        solo(),
        g1,
        Tree::builtin("panda", Base::Planar).unwrap(),
        Tree::builtin("ur5e", Base::Fixed).unwrap(),
    ] {
        let (q, v, _) = states(&tree, &mut rng, 6);
        for i in 0..q.len() {
            let bodies = tree.placements(q.row(i));
            for f in 0..tree.frames().len() {
                let got = frame_bias(&tree, &bodies, f, v.row(i)).to_vector();
                let want = bias_by_differences(&tree, q.row(i), v.row(i), f);
                let err = (DVector::from_column_slice(got.as_slice()) - &want).amax();
                let name = &tree.frames()[f].name;
                assert!(
                    err < 1e-7 * (1.0 + want.amax()),
                    "{}, item {i}, {name}: {got:?} vs {want}",
                    tree.name()
                );
            }
        }
    }
}

/// The KKT solve `[[M, −Aᵀ], [A, 0]] [v̇; λ] = [τ − h; −b]`, by LU of the whole system.
fn kkt(
    m: &DMatrix<f64>,
    a: &DMatrix<f64>,
    force: &DVector<f64>,
    b: &DVector<f64>,
) -> (DVector<f64>, DVector<f64>) {
    let (n, k) = (m.nrows(), a.nrows());
    let mut x = DMatrix::zeros(n + k, n + k);
    x.view_mut((0, 0), (n, n)).copy_from(m);
    x.view_mut((0, n), (n, k)).copy_from(&-a.transpose());
    x.view_mut((n, 0), (k, n)).copy_from(a);
    let mut rhs = DVector::zeros(n + k);
    rhs.rows_mut(0, n).copy_from(force);
    rhs.rows_mut(n, k).copy_from(&-b);
    let s = x.lu().solve(&rhs).unwrap();
    (s.rows(0, n).into_owned(), s.rows(n, k).into_owned())
}

#[test]
fn a_quadruped_on_its_four_feet_is_the_kkt_solve_and_its_feet_do_not_move() {
    let mut rng = Rng::fresh("tree_contact_feet");
    let tree = solo();
    let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
    let feet = tree.select_frames("FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT").unwrap();
    let contacts: Vec<_> = feet.iter().map(|&f| (f, point())).collect();
    let (q, v, tau) = states(&tree, &mut rng, 7);
    let g = gravity();
    let (a, lambda) = robot.constrained_aba(&q, &v, &tau, &contacts, &g).unwrap();
    assert_eq!((a.shape(), lambda.shape()), ([7, 18], [7, 12]));
    let m = robot.crba(&q).unwrap();
    let h = robot.rnea(&q, &v, &Joints::zeros(7, 18), &g, None).unwrap();
    for i in 0..q.len() {
        let bodies = tree.placements(q.row(i));
        let mut stacked = DMatrix::zeros(12, 18);
        let mut b = DVector::zeros(12);
        for (c, &f) in feet.iter().enumerate() {
            // A point contact's Z picks the rows of f: the foot's origin velocity.
            let j = frame_jacobian(&tree, &bodies, f, Frame::WorldAligned);
            stacked.rows_mut(3 * c, 3).copy_from(&j.rows(3, 3));
            b.rows_mut(3 * c, 3).copy_from(&bias_by_differences(&tree, q.row(i), v.row(i), f).rows(3, 3));
        }
        let (want_a, want_lambda) = kkt(&m.item(i), &stacked, &(tau.item(i) - h.item(i)), &b);
        let err = (m.item(i) * (a.item(i) - &want_a)).amax() / (1.0 + tau.item(i).amax());
        assert!(err < 1e-6, "item {i}: v̇ {} vs {want_a}", a.item(i));
        let l = (lambda.item(i) - &want_lambda).amax() / (1.0 + want_lambda.amax());
        assert!(l < 1e-6, "item {i}: λ {} vs {want_lambda}", lambda.item(i));
        // The feet's origins do not accelerate: their velocities, at v + v̇ dt after q moved by
        // v dt + ½ v̇ dt², stay what they were, to second order.
        let dt = 1e-5;
        let moved = |s: f64| {
            let step: Vec<f64> =
                v.row(i).iter().zip(a.item(i).iter()).map(|(v, a)| s * v + 0.5 * s * s * a).collect();
            let qs = tree.integrate(q.row(i), &step, 1.0);
            let vs: Vec<f64> = v.row(i).iter().zip(a.item(i).iter()).map(|(v, a)| v + s * a).collect();
            let bodies = tree.placements(&qs);
            feet.iter()
                .map(|&f| {
                    (frame_jacobian(&tree, &bodies, f, Frame::WorldAligned) * DVector::from_vec(vs.clone()))
                        .rows(3, 3)
                        .into_owned()
                })
                .collect::<Vec<_>>()
        };
        let (ahead, behind) = (moved(dt), moved(-dt));
        for (c, (x, y)) in ahead.iter().zip(&behind).enumerate() {
            let acceleration = (x - y) / (2.0 * dt);
            assert!(
                acceleration.amax() < 1e-4 * (1.0 + v.row(i).iter().fold(0.0f64, |m, x| m.max(x.abs()))),
                "item {i}, foot {c}: {acceleration}"
            );
        }
    }
}

#[test]
fn the_projector_keeps_the_contacts_and_is_the_kinetic_co_energys_minimum() {
    let mut rng = Rng::fresh("tree_contact_projector");
    for tree in [solo(), Tree::builtin("panda", Base::Free).unwrap()] {
        let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
        let leaves = tree.select_frames(&tree.leaves().join(",")).unwrap();
        let (q, v, _) = states(&tree, &mut rng, 5);
        let contacts: Vec<_> = leaves.iter().take(2).map(|&f| (f, random_contacts(&mut rng, 5, 2))).collect();
        let (p, forces) = robot.constraint_projector(&q, &contacts).unwrap();
        let m = robot.crba(&q).unwrap();
        for i in 0..q.len() {
            let bodies = tree.placements(q.row(i));
            let a = DMatrix::from_rows(
                &contacts
                    .iter()
                    .flat_map(|(f, z)| {
                        let za = z.item(i) * frame_jacobian(&tree, &bodies, *f, Frame::WorldAligned);
                        (0..za.nrows()).map(move |r| za.row(r).into_owned()).collect::<Vec<_>>()
                    })
                    .collect::<Vec<_>>(),
            );
            let (pi, vi, mi) = (p.item(i), v.item(i), m.item(i));
            let kept = &pi * &vi;
            assert!((&a * &kept).amax() < 1e-10 * (1.0 + vi.amax()), "{}, item {i}: A P v", tree.name());
            // The KKT solve of min ½ (x − v)ᵀ M (x − v) with A x = 0.
            let (want, _) = kkt(&mi, &a, &(&mi * &vi), &DVector::zeros(a.nrows()));
            assert!(
                (&kept - &want).amax() < 1e-10 * (1.0 + vi.amax()),
                "{}, item {i}: P v {kept} vs {want}",
                tree.name()
            );
            let complement = &pi + forces.item(i).transpose() - DMatrix::identity(tree.nv(), tree.nv());
            assert!(complement.amax() < 1e-12, "{}, item {i}: P + (1 − Pᵀ)ᵀ = 1", tree.name());
        }
    }
}

#[test]
fn the_fast_path_matches_the_reference() {
    let mut rng = Rng::fresh("tree_contact_fast");
    let tree = solo();
    let feet = tree.select_frames("FL_FOOT,HR_FOOT").unwrap();
    let (reference, fast) =
        (TreeRobot::new(&tree, &Backend::Reference).unwrap(), TreeRobot::new(&tree, &Backend::Fast).unwrap());
    let g = gravity();
    // Sizes that divide neither the lanes nor a task.
    for n in [1, 17, 131] {
        let (q, v, tau) = states(&tree, &mut rng, n);
        let contacts: Vec<_> = feet.iter().map(|&f| (f, point())).collect();
        let (want_a, want_lambda) = reference.constrained_aba(&q, &v, &tau, &contacts, &g).unwrap();
        let (a, lambda) = fast.constrained_aba(&q, &v, &tau, &contacts, &g).unwrap();
        let (want_p, _) = reference.constraint_projector(&q, &contacts).unwrap();
        let (p, _) = fast.constraint_projector(&q, &contacts).unwrap();
        let m = reference.crba(&q).unwrap();
        let (mut worst_a, mut worst_l, mut worst_p) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            let scale = 1.0 + tau.item(i).amax() + (want_lambda.item(i)).amax();
            worst_a = worst_a.max((m.item(i) * (a.item(i) - want_a.item(i))).amax() / scale);
            worst_l = worst_l.max((lambda.item(i) - want_lambda.item(i)).amax() / scale);
            worst_p = worst_p.max((p.item(i) - want_p.item(i)).amax() / (1.0 + want_p.item(i).amax()));
        }
        eprintln!("fast, n = {n}: v̇ {worst_a:e}, λ {worst_l:e}, P {worst_p:e}");
        assert!(
            worst_a < 2e-4 && worst_l < 2e-4 && worst_p < 2e-4,
            "n = {n}: {worst_a:e} {worst_l:e} {worst_p:e}"
        );
    }
}

#[test]
fn bad_contacts_are_refused_by_name() {
    let tree = solo();
    let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
    let (q, v, tau) = states(&tree, &mut Rng::fresh("tree_contact_bad"), 3);
    let g = gravity();
    let e = robot.constraint_projector(&q, &[]).unwrap_err().to_string();
    assert!(e.contains("contacts") && e.contains("at least one"), "{e}");
    let e = robot.constrained_aba(&q, &v, &tau, &[(999, point())], &g).unwrap_err().to_string();
    assert!(e.contains("999") && e.contains("17 frames"), "{e}");
    // Seven point contacts are 21 constraints on 18 velocities.
    let foot = tree.frame_index("FL_FOOT").unwrap();
    let many: Vec<_> = (0..7).map(|_| (foot, point())).collect();
    let e = robot.constraint_projector(&q, &many).unwrap_err().to_string();
    assert!(e.contains("21 wrenches") && e.contains("18 velocities"), "{e}");
    // Two point contacts on one foot are dependent: a singular contact, named by its row.
    let e =
        robot.constrained_aba(&q, &v, &tau, &[(foot, point()), (foot, point())], &g).unwrap_err().to_string();
    assert!(e.contains("row 0") && e.contains("singular"), "{e}");
    // A contact per row must match the rows.
    let e = robot
        .constraint_projector(&q, &[(foot, random_contacts(&mut Rng::fresh("x"), 2, 1))])
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 items for 3 configurations"), "{e}");
    // A non-finite τ is named, as by the tree's ABA.
    let bad = Joints::new(vec![f64::NAN; 3 * 18], 18).unwrap();
    let e = robot.constrained_aba(&q, &v, &bad, &[(foot, point())], &g).unwrap_err().to_string();
    assert!(e.contains("tau") && e.contains("not finite"), "{e}");
}
