//! Chain dynamics in the f64 reference: a pendulum by hand, then the identities that tie RNEA,
//! CRBA and ABA together and to independent quantities (the potential energy's gradient, the
//! links' twists by finite differences of FK, the power balance along a step).

mod common;

use common::{Rng, random_chain};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::prelude::*;
use screwbatch::dynamics::{
    self, Model, STANDARD_GRAVITY, aba, crba, kinetic_energy, potential_energy, rnea,
};
use screwbatch::kinematics::fk_links;
use screwbatch::lie::{Pose, SpatialInertia, Twist};
use screwbatch::model::{self, Chain, Joint, JointKind};

fn gravity() -> Vector3<f64> {
    Vector3::from(STANDARD_GRAVITY)
}

fn zeros(n: usize) -> Vec<f64> {
    vec![0.0; n]
}

/// A rod of mass m hanging a length l below a revolute axis along y.
fn pendulum(m: f64, l: f64, j_yy: f64) -> Chain {
    let inertia = SpatialInertia::new(
        m,
        Vector3::new(0.0, 0.0, -l),
        Matrix3::from_diagonal(&Vector3::new(j_yy, j_yy, 1e-4)),
    )
    .unwrap();
    Chain::new(
        "pendulum".into(),
        "base".into(),
        "rod".into(),
        vec![Joint::new("hinge", JointKind::Revolute, None, "rod")],
        vec![Twist::revolute(&Vector3::y(), &Vector3::zeros())],
        vec![Pose::identity()],
        Pose::from_translation(Vector3::new(0.0, 0.0, -2.0 * l)),
        vec![inertia],
    )
}

#[test]
fn pendulum_by_hand() {
    let (m, l, j) = (1.5, 0.4, 0.02);
    let model = Model::new(&pendulum(m, l, j));
    let g = 9.81;
    // The centre of mass sits at (−l sin q, 0, −l cos q): torque m g l sin q holds it still.
    for q in [-2.0, -0.3, 0.0, 0.7, 3.0] {
        let inertia = j + m * l * l;
        let m_q = crba(&model, &[q]);
        assert!((m_q[(0, 0)] - inertia).abs() < 1e-12, "M = {} vs {inertia}", m_q[(0, 0)]);
        let hold = rnea(&model, &[q], &[0.0], &[0.0], &gravity())[0];
        assert!((hold - m * g * l * q.sin()).abs() < 1e-12, "g(q) = {hold}");
        let tau = rnea(&model, &[q], &[1.3], &[0.5], &gravity())[0];
        assert!((tau - (inertia * 0.5 + m * g * l * q.sin())).abs() < 1e-12);
        let qdd = aba(&model, &[q], &[1.3], &[0.2], &gravity()).unwrap()[0];
        assert!((qdd - (0.2 - m * g * l * q.sin()) / inertia).abs() < 1e-12);
        assert!((potential_energy(&model, &[q], &gravity()) + m * g * l * q.cos()).abs() < 1e-12);
    }
}

/// Random chains (their link inertias random and physical) and the built-ins.
fn chains(seed: u64) -> Vec<Chain> {
    let mut rng = Rng::new(seed);
    let mut out: Vec<Chain> = model::builtin::NAMES.iter().map(|n| model::load(n, None).unwrap()).collect();
    out.extend((0..3).map(|_| {
        let n = 1 + rng.below(9);
        random_chain(&mut rng, n)
    }));
    out
}

fn state(rng: &mut Rng, chain: &Chain) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = chain.dof();
    let q = rng.configuration(chain);
    let qd = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
    let qdd = (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect();
    (q, qd, qdd)
}

/// `|a − b| ≤ tol · (1 + |b|)` entry by entry.
fn close(a: &DVector<f64>, b: &DVector<f64>, tol: f64, what: &str) {
    for (x, y) in a.iter().zip(b.iter()) {
        assert!((x - y).abs() <= tol * (1.0 + y.abs()), "{what}: {a} vs {b}");
    }
}

/// The kinetic energy from the links' body twists `T_i = (H_i⁻¹ Ḣ_i)^∨`, taken by central
/// differences of FK: nothing of the dynamics code.
fn kinetic_energy_by_fk(chain: &Chain, q: &[f64], qd: &[f64]) -> f64 {
    let h = 1e-6;
    let at = |s: f64| fk_links(chain, &q.iter().zip(qd).map(|(a, b)| a + s * b).collect::<Vec<_>>());
    let (now, ahead, behind) = (at(0.0), at(h), at(-h));
    chain
        .link_inertias()
        .iter()
        .enumerate()
        .map(|(i, inertia)| {
            let inv = now[i].inverse();
            let t = ((inv * ahead[i]).log() - (inv * behind[i]).log()) * (0.5 / h);
            inertia.co_energy(&t)
        })
        .sum()
}

/// One RK4 step of `(q, q̇)` under constant τ, by ABA.
fn rk4(model: &Model, q: &[f64], qd: &[f64], tau: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let f = |q: &[f64], qd: &[f64]| -> (Vec<f64>, Vec<f64>) {
        (qd.to_vec(), aba(model, q, qd, tau, &gravity()).unwrap().iter().copied().collect())
    };
    let add =
        |x: &[f64], k: &[f64], s: f64| -> Vec<f64> { x.iter().zip(k).map(|(a, b)| a + s * b).collect() };
    let (k1q, k1v) = f(q, qd);
    let (k2q, k2v) = f(&add(q, &k1q, h / 2.0), &add(qd, &k1v, h / 2.0));
    let (k3q, k3v) = f(&add(q, &k2q, h / 2.0), &add(qd, &k2v, h / 2.0));
    let (k4q, k4v) = f(&add(q, &k3q, h), &add(qd, &k3v, h));
    let comb = |x: &[f64], a: &[f64], b: &[f64], c: &[f64], d: &[f64]| -> Vec<f64> {
        (0..x.len()).map(|i| x[i] + h / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i])).collect()
    };
    (comb(q, &k1q, &k2q, &k3q, &k4q), comb(qd, &k1v, &k2v, &k3v, &k4v))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_and_rnea_agrees(seed in any::<u64>()) {
        let mut rng = Rng::new(seed);
        for chain in chains(seed) {
            let model = Model::new(&chain);
            let (q, qd, qdd) = state(&mut rng, &chain);
            let n = chain.dof();
            let m = crba(&model, &q);
            prop_assert!((&m - m.transpose()).amax() <= 1e-12 * (1.0 + m.amax()), "{}: M not symmetric", chain.name());
            prop_assert!(m.clone().cholesky().is_some(), "{}: M not positive definite: {m}", chain.name());
            // M q̈ + rnea(q, q̇, 0) = rnea(q, q̇, q̈)
            let lhs = &m * DVector::from_column_slice(&qdd) + rnea(&model, &q, &qd, &zeros(n), &gravity());
            close(&lhs, &rnea(&model, &q, &qd, &qdd, &gravity()), 1e-10, chain.name());
            // aba(q, q̇, rnea(q, q̇, q̈)) = q̈
            let tau: Vec<f64> = rnea(&model, &q, &qd, &qdd, &gravity()).iter().copied().collect();
            let back = aba(&model, &q, &qd, &tau, &gravity()).unwrap();
            close(&back, &DVector::from_column_slice(&qdd), 1e-8, chain.name());
        }
    }

    #[test]
    fn gravity_torque_is_the_gradient_of_potential_energy(seed in any::<u64>()) {
        let mut rng = Rng::new(seed);
        for chain in chains(seed) {
            let model = Model::new(&chain);
            let n = chain.dof();
            let q = rng.configuration(&chain);
            let g = rnea(&model, &q, &zeros(n), &zeros(n), &gravity());
            let h = 1e-6;
            let grad = DVector::from_iterator(n, (0..n).map(|j| {
                let mut a = q.clone();
                let mut b = q.clone();
                a[j] += h;
                b[j] -= h;
                (potential_energy(&model, &a, &gravity()) - potential_energy(&model, &b, &gravity())) / (2.0 * h)
            }));
            close(&g, &grad, 1e-6, chain.name());
        }
    }

    #[test]
    fn kinetic_energy_is_the_sum_of_link_co_energies(seed in any::<u64>()) {
        let mut rng = Rng::new(seed);
        for chain in chains(seed) {
            let model = Model::new(&chain);
            let (q, qd, _) = state(&mut rng, &chain);
            let m = crba(&model, &q);
            let v = DVector::from_column_slice(&qd);
            let quadratic = 0.5 * v.dot(&(&m * &v));
            let by_links = kinetic_energy(&model, &q, &qd);
            prop_assert!((quadratic - by_links).abs() <= 1e-10 * (1.0 + by_links), "{}: {quadratic} vs {by_links}", chain.name());
            let by_fk = kinetic_energy_by_fk(&chain, &q, &qd);
            prop_assert!((by_fk - by_links).abs() <= 1e-6 * (1.0 + by_links), "{}: FK {by_fk} vs {by_links}", chain.name());
        }
    }

    #[test]
    fn power_balance_along_a_step(seed in any::<u64>()) {
        // d/dt (kinetic + potential energy) = q̇ᵀ τ: central difference over RK4 steps of ±h.
        let mut rng = Rng::new(seed);
        for chain in chains(seed) {
            let model = Model::new(&chain);
            let n = chain.dof();
            let (q, qd, _) = state(&mut rng, &chain);
            let tau: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let energy = |q: &[f64], qd: &[f64]| kinetic_energy(&model, q, qd) + potential_energy(&model, q, &gravity());
            let h = 1e-4;
            let (qa, va) = rk4(&model, &q, &qd, &tau, h);
            let (qb, vb) = rk4(&model, &q, &qd, &tau, -h);
            let rate = (energy(&qa, &va) - energy(&qb, &vb)) / (2.0 * h);
            let power: f64 = qd.iter().zip(&tau).map(|(a, b)| a * b).sum();
            prop_assert!((rate - power).abs() <= 1e-5 * (1.0 + power.abs() + energy(&q, &qd).abs()), "{}: dE/dt {rate} vs q̇ᵀτ {power}", chain.name());
        }
    }

    #[test]
    fn projector_is_idempotent_and_does_no_work_on_the_joint(
        i1 in common::strategies::inertia(),
        i2 in common::strategies::inertia(),
        z in common::strategies::twist(3.0),
    ) {
        prop_assume!(z.to_vector().norm() > 0.1);
        let z = DMatrix::from_column_slice(6, 1, z.to_vector().as_slice());
        let (a, b) = (i1.matrix(), i2.matrix());
        let p = dynamics::projector(&b, &z).unwrap();
        prop_assert!((p * p - p).amax() < 1e-9, "P P = P (2.18)");
        prop_assert!((p.transpose() * &z).amax() < 1e-9, "Zᵀ P W = 0: no power on the joint's motion");
        let ia = dynamics::articulated_inertia(&a, &b, &z).unwrap();
        prop_assert!((ia - ia.transpose()).amax() < 1e-9 && (ia - (a + p * b)).amax() < 1e-12, "(2.16) = (2.19)");
        // Free along Z, body 2 adds less inertia than when rigidly attached.
        prop_assert!(((a + b) - ia).symmetric_eigenvalues().min() > -1e-9);
    }
}

#[test]
fn everything_that_moves_is_counted() {
    // The links' masses sum to the URDF's, less the base's: fixed links and the Panda's fingers
    // fold into the links they hang from.
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        let text = model::builtin::urdf_source(name).unwrap();
        // The masses as the XML has them, read apart from the loader.
        let doc = roxmltree::Document::parse(text).unwrap();
        let mass = |link: roxmltree::Node| -> f64 {
            link.descendants()
                .find(|n| n.has_tag_name("mass"))
                .map_or(0.0, |m| m.attribute("value").unwrap().parse().unwrap())
        };
        let links: Vec<roxmltree::Node> =
            doc.root_element().children().filter(|n| n.has_tag_name("link")).collect();
        let total: f64 = links.iter().map(|&l| mass(l)).sum();
        let base = mass(*links.iter().find(|l| l.attribute("name") == Some(chain.base_link())).unwrap());
        let counted: f64 = Model::new(&chain).bodies.iter().map(|b| b.mass).sum();
        assert!((counted - (total - base)).abs() < 1e-12, "{name}: {counted} vs {}", total - base);
    }
}

#[test]
fn aba_refuses_a_massless_link() {
    let mut rng = Rng::new(1);
    let chain = common::without_mass(&random_chain(&mut rng, 3), 2);
    assert!(aba(&Model::new(&chain), &[0.1; 3], &[0.0; 3], &[0.0; 3], &gravity()).is_none());
}
