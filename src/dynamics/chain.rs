//! The dynamics of a serial chain: inverse dynamics by the recursive Newton–Euler algorithm,
//! the mass matrix by the composite-rigid-body algorithm, forward dynamics by the
//! articulated-body algorithm. `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`.
//!
//! Link `i` is everything that joint `i` moves and joint `i + 1` does not (fixed links and
//! side branches folded in when the chain was built), in joint frame `i`.

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

use crate::lie::{Pose, SpatialInertia, Twist};
use crate::model::Chain;

/// 9.81 m/s² along the base's −z.
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// What the algorithms need of a chain, computed once: per link, the joint's unit twist `A_i`
/// in its own frame, the pose `B_i = M_{i−1}⁻¹ M_i` of frame `i` in frame `i − 1` at zero, and
/// the link's 6x6 spatial inertia.
#[derive(Clone, Debug)]
pub struct Model {
    pub axes: Vec<Twist>,
    pub parent_from_link: Vec<Pose>,
    pub inertias: Vec<Matrix6<f64>>,
    /// The same links as mass, centre of mass and rotational inertia.
    pub bodies: Vec<SpatialInertia>,
}

impl Model {
    pub fn new(chain: &Chain) -> Self {
        let homes = chain.link_homes();
        let axes = chain.space_screws().iter().zip(homes).map(|(s, m)| m.inverse().act_twist(s)).collect();
        let parent_from_link = (0..homes.len())
            .map(|i| if i == 0 { homes[0] } else { homes[i - 1].inverse() * homes[i] })
            .collect();
        let li = chain.link_inertias();
        Self {
            axes,
            parent_from_link,
            inertias: li.iter().map(|b| b.matrix()).collect(),
            bodies: li.to_vec(),
        }
    }

    pub fn dof(&self) -> usize {
        self.axes.len()
    }

    /// `H_i^{i−1}(q_i) = B_i exp(A_i q_i)`: frame `i` in frame `i − 1`.
    fn link_in_parent(&self, i: usize, qi: f64) -> Pose {
        self.parent_from_link[i] * Pose::exp(&(self.axes[i] * qi))
    }
}

fn vec6(t: &Twist) -> Vector6<f64> {
    t.to_vector()
}

fn ad(t: &Vector6<f64>) -> Matrix6<f64> {
    Twist::from_vector(t).ad()
}

/// The forward pass shared by all three algorithms: per link, `X_i = Ad_{H_{i−1}^i}` (parent
/// twist coordinates to link coordinates), the body twist `T_i = X_i T_{i−1} + A_i q̇_i` and the
/// velocity-product acceleration `c_i = ad_{T_i} A_i q̇_i`.
struct Pass {
    x: Vec<Matrix6<f64>>,
    a: Vec<Vector6<f64>>,
    t: Vec<Vector6<f64>>,
    c: Vec<Vector6<f64>>,
}

fn forward(model: &Model, q: &[f64], qd: &[f64]) -> Pass {
    let n = model.dof();
    assert!(q.len() == n && qd.len() == n, "q and q̇ have one entry per joint");
    let mut pass = Pass { x: Vec::with_capacity(n), a: Vec::with_capacity(n), t: Vec::new(), c: Vec::new() };
    let mut parent = Vector6::zeros();
    for i in 0..n {
        let x = model.link_in_parent(i, q[i]).inverse().adjoint();
        let a = vec6(&model.axes[i]);
        let t = x * parent + a * qd[i];
        pass.c.push(ad(&t) * a * qd[i]);
        pass.x.push(x);
        pass.a.push(a);
        pass.t.push(t);
        parent = t;
    }
    pass
}

fn base_acceleration(gravity: &Vector3<f64>) -> Vector6<f64> {
    let mut a0 = Vector6::zeros();
    a0.fixed_rows_mut::<3>(3).copy_from(&-gravity);
    a0
}

/// Inverse dynamics, the recursive Newton–Euler algorithm: `τ = M q̈ + C q̇ + g`. Outward,
/// `Ṫ_i = X_i Ṫ_{i−1} + A_i q̈_i + c_i`; inward, each link's wrench by (1.40),
/// `W_i = I_i Ṫ_i − ad_{T_i}ᵀ I_i T_i + X_{i+1}ᵀ W_{i+1}`, and `τ_i = A_iᵀ W_i`.
pub fn rnea(model: &Model, q: &[f64], qd: &[f64], qdd: &[f64], gravity: &Vector3<f64>) -> DVector<f64> {
    let n = model.dof();
    assert_eq!(qdd.len(), n, "q̈ has one entry per joint");
    let p = forward(model, q, qd);
    let mut wrenches = vec![Vector6::zeros(); n];
    let mut acc = base_acceleration(gravity);
    for i in 0..n {
        acc = p.x[i] * acc + p.a[i] * qdd[i] + p.c[i];
        let inertia = &model.inertias[i];
        wrenches[i] = inertia * acc - ad(&p.t[i]).transpose() * (inertia * p.t[i]);
    }
    let mut tau = DVector::zeros(n);
    for i in (0..n).rev() {
        tau[i] = p.a[i].dot(&wrenches[i]);
        if i > 0 {
            let to_parent = p.x[i].transpose() * wrenches[i];
            wrenches[i - 1] += to_parent;
        }
    }
    tau
}

/// The joint-space mass matrix, the composite-rigid-body algorithm: the composite inertia
/// `I^c_i = I_i + X_{i+1}ᵀ I^c_{i+1} X_{i+1}` (section 1.6.2's change of frame), then
/// `M_ij = A_jᵀ X_{j+1}ᵀ ··· X_iᵀ I^c_i A_i` for `j ≤ i`. Symmetric positive definite.
pub fn crba(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    let p = forward(model, q, &vec![0.0; n]);
    let mut composite = model.inertias.clone();
    for i in (1..n).rev() {
        let moved = p.x[i].transpose() * composite[i] * p.x[i];
        composite[i - 1] += moved;
    }
    let mut m = DMatrix::zeros(n, n);
    for i in 0..n {
        let mut f = composite[i] * p.a[i];
        m[(i, i)] = p.a[i].dot(&f);
        for j in (0..i).rev() {
            f = p.x[j + 1].transpose() * f;
            m[(i, j)] = p.a[j].dot(&f);
            m[(j, i)] = m[(i, j)];
        }
    }
    m
}

/// Forward dynamics, the articulated-body algorithm: `q̈ = M⁻¹ (τ − C q̇ − g)` in O(n).
/// Inward, each link's articulated inertia `I^A_{i−1} += X_iᵀ P_i I^A_i X_i` with the projector
/// `P_i = 1 − I^A_i A_i (A_iᵀ I^A_i A_i)⁻¹ A_iᵀ` of (2.16)–(2.17), and its bias wrench likewise
/// (2.22–2.23); outward, the accelerations. `None` if a link on a joint has no inertia.
pub fn aba(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Option<DVector<f64>> {
    let n = model.dof();
    assert_eq!(tau.len(), n, "τ has one entry per joint");
    let p = forward(model, q, qd);
    let mut inertia = model.inertias.clone();
    // Bias wrenches: what each link needs, beyond its inertia, to keep its velocity (1.40).
    let mut bias: Vec<Vector6<f64>> =
        (0..n).map(|i| -ad(&p.t[i]).transpose() * (model.inertias[i] * p.t[i])).collect();
    let mut u = vec![Vector6::zeros(); n];
    let mut d = vec![0.0; n];
    let mut torque = vec![0.0; n];
    for i in (0..n).rev() {
        u[i] = inertia[i] * p.a[i];
        d[i] = p.a[i].dot(&u[i]);
        if !(d[i] > 0.0) {
            return None;
        }
        torque[i] = tau[i] - p.a[i].dot(&bias[i]);
        if i > 0 {
            // (2.16)–(2.19): what link i shows its parent with its joint free.
            let projected = inertia[i] - u[i] * u[i].transpose() / d[i];
            let wrench = bias[i] + projected * p.c[i] + u[i] * (torque[i] / d[i]);
            let (moved, wrench) = (p.x[i].transpose() * projected * p.x[i], p.x[i].transpose() * wrench);
            inertia[i - 1] += moved;
            bias[i - 1] += wrench;
        }
    }
    let mut qdd = DVector::zeros(n);
    let mut acc = base_acceleration(gravity);
    for i in 0..n {
        acc = p.x[i] * acc + p.c[i];
        qdd[i] = (torque[i] - u[i].dot(&acc)) / d[i];
        acc += p.a[i] * qdd[i];
    }
    Some(qdd)
}

/// The kinetic energy `Σ ½ T_iᵀ I_i T_i` of the links' body twists (1.35).
pub fn kinetic_energy(model: &Model, q: &[f64], qd: &[f64]) -> f64 {
    let p = forward(model, q, qd);
    p.t.iter().zip(&model.inertias).map(|(t, i)| 0.5 * t.dot(&(i * t))).sum()
}

/// The potential energy `−Σ m_i gᵀ c_i` of the links' centres of mass `c_i` in the base frame.
pub fn potential_energy(model: &Model, q: &[f64], gravity: &Vector3<f64>) -> f64 {
    let mut pose = Pose::identity();
    (0..model.dof())
        .map(|i| {
            pose = pose * model.link_in_parent(i, q[i]);
            let b = &model.bodies[i];
            -b.mass * gravity.dot(&pose.transform_point(&b.com))
        })
        .sum()
}
