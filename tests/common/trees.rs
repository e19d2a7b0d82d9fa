//! Trees for the tests of every backend: those of the Pinocchio fixtures (`tests/data/trees/`)
//! and built-ins on every base, and the check of a backend's tree kernels against the f64
//! reference on fresh batches.

use nalgebra::{DVector, Vector3};
use screwbatch::batch::{Joints, TreeRobot};
use screwbatch::kinematics::Frame;
use screwbatch::model::{Base, Tree};
use serde_json::Value;

use super::Rng;

/// The fixtures of tests/data/trees, by file name.
pub fn fixtures() -> Vec<(String, Value)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/trees");
    let mut out: Vec<(String, Value)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| {
            (p.display().to_string(), serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap())
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(out.len() >= 6, "the fixtures of tests/data/trees are there: {}", out.len());
    out
}

pub fn tree_of(fixture: &Value) -> Tree {
    let path = format!("{}/{}", env!("CARGO_MANIFEST_DIR"), fixture["urdf"].as_str().unwrap());
    let base: Base = fixture["base"].as_str().unwrap().parse().unwrap();
    Tree::from_urdf_file(&path, base).unwrap()
}

/// The trees of the fixtures (Solo-12 and G1 on free bases, Allegro, Baxter, PR2 on a planar
/// base, a double pendulum) and two built-ins on every base.
pub fn trees() -> Vec<Tree> {
    let mut out: Vec<Tree> = fixtures().iter().map(|(_, fx)| tree_of(fx)).collect();
    for name in ["panda", "iiwa14"] {
        for base in Base::ALL {
            out.push(Tree::builtin(name, base).unwrap());
        }
    }
    out.push(Tree::builtin("ur5e", Base::Fixed).unwrap());
    out
}

/// `n` numbers uniform in [−scale, scale).
pub fn uniform(rng: &mut Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| rng.uniform(-scale, scale)).collect()
}

/// How far a backend may stand from the reference, each relative to a result's scale:
/// the poses and Jacobians (over the larger of 1 and their largest entry), RNEA and CRBA (each
/// row over 1 plus its largest entry), and ABA in torque space (`|M (a − a_ref)|` over 1 plus
/// the row's largest torque).
#[derive(Clone, Copy, Debug)]
pub struct Tolerances {
    pub kinematics: f64,
    pub dynamics: f64,
    pub aba: f64,
}

impl Tolerances {
    /// f32 against f64: each joint's turn rounds to a few ulps of f32 (1.2e-7), and a frame deep
    /// in G1's hand is a dozen joints from the world, within 2 m of it: 1e-5 over the larger of
    /// 1 and the frame's reach holds that with room, as the chains' 5e-6 over their scale does
    /// (tests/fast.rs). The dynamics take the chains' f32 tolerances (tests/common/dynamics.rs):
    /// RNEA and CRBA 1e-5; ABA 3e-5 × max(1, nv / 7), which f32 bounds whatever M's
    /// conditioning.
    pub fn f32(nv: usize) -> Self {
        Self { kinematics: 1e-5, dynamics: 1e-5, aba: 3e-5 * (nv as f64 / 7.0).max(1.0) }
    }

    /// f64 against f64: rounding alone, a few ulps per joint on a path, in two formulations
    /// (axis frames against joint frames); 1e-9 leaves orders of magnitude of room over G1's 48
    /// coordinates and still catches a wrong sign, axis or frame.
    pub fn f64() -> Self {
        Self { kinematics: 1e-9, dynamics: 1e-9, aba: 1e-9 }
    }
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "sizes");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn scale(x: &[f64]) -> f64 {
    x.iter().fold(1.0f64, |m, v| m.max(v.abs()))
}

/// `robot`'s frame poses and frame Jacobians (every frame of the tree, in every frame kind)
/// against the reference's, at the batch sizes `sizes` of fresh configurations.
pub fn check_kinematics(robot: &TreeRobot, rng: &mut Rng, sizes: &[usize], tol: Tolerances) {
    let tree = robot.tree();
    let reference = TreeRobot::new(tree, &screwbatch::batch::Backend::Reference).unwrap();
    let all: Vec<usize> = (0..tree.frames().len()).collect();
    for &n in sizes {
        let seed = rng.next_u64();
        let q: Vec<f64> = (0..n as u32).flat_map(|i| tree.random(seed, i).unwrap()).collect();
        let q = Joints::new(q, tree.nq()).unwrap();
        let want = reference.fk(&q, &all).unwrap();
        let got = robot.fk(&q, &all).unwrap();
        let err = worst(got.as_slice(), want.as_slice());
        let s = scale(want.as_slice());
        assert!(err <= tol.kinematics * s, "{} fk n = {n}: {err:e} (scale {s})", tree.name());
        for kind in Frame::ALL {
            let (gp, gj) = robot.jacobian(&q, &all, kind).unwrap();
            let (rp, rj) = reference.jacobian(&q, &all, kind).unwrap();
            let s = scale(rj.as_slice()).max(scale(rp.as_slice()));
            let err = worst(gp.as_slice(), rp.as_slice());
            assert!(err <= tol.kinematics * s, "{} {kind:?} poses n = {n}: {err:e}", tree.name());
            let err = worst(gj.as_slice(), rj.as_slice());
            assert!(err <= tol.kinematics * s, "{} {kind:?} Jacobians n = {n}: {err:e}", tree.name());
        }
        // A subset, in another order, is the same frames' poses.
        let some: Vec<usize> = all.iter().rev().step_by(3).copied().collect();
        let picked = robot.fk(&q, &some).unwrap();
        for (k, &f) in some.iter().enumerate() {
            for i in 0..n {
                let a = &picked.as_slice()[16 * (i * some.len() + k)..][..16];
                let b = &got.as_slice()[16 * (i * all.len() + f)..][..16];
                assert_eq!(a, b, "{} frame {f} in a subset", tree.name());
            }
        }
    }
}

/// `robot`'s RNEA (with and without external wrenches), ABA (on RNEA's torques, in torque
/// space) and CRBA against the reference's, at the batch sizes `sizes` of fresh states.
pub fn check_dynamics(robot: &TreeRobot, rng: &mut Rng, sizes: &[usize], tol: Tolerances) {
    let tree = robot.tree();
    let reference = TreeRobot::new(tree, &screwbatch::batch::Backend::Reference).unwrap();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let (nq, nv, links) = (tree.nq(), tree.nv(), tree.frames().len());
    for &n in sizes {
        let seed = rng.next_u64();
        let q: Vec<f64> = (0..n as u32).flat_map(|i| tree.random(seed, i).unwrap()).collect();
        let q = Joints::new(q, nq).unwrap();
        let v = Joints::new(uniform(rng, n * nv, 2.0), nv).unwrap();
        let a = Joints::new(uniform(rng, n * nv, 5.0), nv).unwrap();
        let f = Joints::new(uniform(rng, n * 6 * links, 10.0), 6 * links).unwrap();
        let row_relative = |got: &[f64], want: &[f64], w: usize| {
            got.chunks(w)
                .zip(want.chunks(w))
                .map(|(g, r)| worst(g, r) / (1.0 + r.iter().fold(0.0f64, |m, x| m.max(x.abs()))))
                .fold(0.0, f64::max)
        };
        let m = reference.crba(&q).unwrap();
        for fext in [None, Some(&f)] {
            let (got, want) =
                (robot.rnea(&q, &v, &a, &g, fext).unwrap(), reference.rnea(&q, &v, &a, &g, fext).unwrap());
            let err = row_relative(got.as_slice(), want.as_slice(), nv);
            assert!(err <= tol.dynamics, "{} rnea (fext {}) n = {n}: {err:e}", tree.name(), fext.is_some());
            let tau = want;
            let back = robot.aba(&q, &v, &tau, &g, fext).unwrap();
            for i in 0..n {
                let d = DVector::from_iterator(nv, back.row(i).iter().zip(a.row(i)).map(|(x, y)| x - y));
                let r = m.item(i) * d;
                let s = 1.0 + tau.row(i).iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let err = r.amax() / s;
                assert!(
                    err <= tol.aba,
                    "{} ({:?} base) aba (fext {}) row {i} of {n}: {err:e}\n q {:?}\n v {:?}\n got {:?}\n want {:?}",
                    tree.name(),
                    tree.base(),
                    fext.is_some(),
                    q.row(i),
                    v.row(i),
                    back.row(i),
                    a.row(i)
                );
            }
        }
        let got = robot.crba(&q).unwrap();
        let err = row_relative(got.as_slice(), m.as_slice(), nv * nv);
        assert!(err <= tol.dynamics, "{} crba n = {n}: {err:e}", tree.name());
    }
}
