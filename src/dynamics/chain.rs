//! The dynamics of a serial chain: inverse dynamics by the recursive Newton–Euler algorithm,
//! the mass matrix by the composite-rigid-body algorithm, forward dynamics by the
//! articulated-body algorithm. `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`.
//!
//! Link `i` is everything that joint `i` moves and joint `i + 1` does not (fixed links and
//! side branches held at zero folded in when the chain was built), in joint frame `i`. The links
//! that a joint off the chain moves with a coordinate are the chain's branches
//! ([`Chain::branches`]), each a serial chain of its own, whose dynamics add to the chain's.

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

use crate::lie::{Pose, SpatialInertia, Twist};
use crate::model::{Chain, Coupling};

/// 9.81 m/s² along the base's −z.
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// What the algorithms need of a chain, computed once: per link, the joint's unit twist `A_i`
/// in its own frame, the pose `B_i = M_{i−1}⁻¹ M_i` of frame `i` in frame `i − 1` at zero, and
/// the link's 6x6 spatial inertia.
///
/// The algorithms take and give values per coordinate ([`Chain::joints`]). Where mimic joints
/// follow a coordinate (`θ = G q`, [`Chain::coupling_matrix`]), they run on the joints and
/// reduce: `τ = Gᵀ τ_θ`, `M = Gᵀ M_θ G`, and forward dynamics solves `M q̈ = τ − Gᵀ h_θ`.
#[derive(Clone, Debug)]
pub struct Model {
    pub axes: Vec<Twist>,
    pub parent_from_link: Vec<Pose>,
    pub inertias: Vec<Matrix6<f64>>,
    /// The same links as mass, centre of mass and rotational inertia.
    pub bodies: Vec<SpatialInertia>,
    /// Per link, the coordinate that drives it, when the chain is coupled.
    coupling: Option<(Vec<Coupling>, usize)>,
    /// The models of the chain's branches ([`Chain::branches`]), whose dynamics add to its own.
    branches: Vec<Model>,
}

impl Model {
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::dynamics::Model;
    /// assert_eq!(Model::new(&Chain::builtin("panda")?).dof(), 7);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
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
            coupling: chain.is_coupled().then(|| (chain.coupling().to_vec(), chain.dof())),
            branches: chain.branches().iter().map(Model::new).collect(),
        }
    }

    /// The number of coordinates: the length of `q`, `q̇`, `τ`.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::dynamics::Model;
    /// assert_eq!(Model::new(&Chain::builtin("ur5e")?).dof(), 6);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn dof(&self) -> usize {
        self.coupling.as_ref().map_or(self.axes.len(), |c| c.1)
    }

    /// The number of links (joints on the chain).
    fn links(&self) -> usize {
        self.axes.len()
    }

    /// `θ = G q`.
    fn expand(&self, q: &[f64]) -> Vec<f64> {
        assert_eq!(q.len(), self.dof(), "one value per coordinate");
        match &self.coupling {
            None => q.to_vec(),
            Some((c, _)) => c.iter().map(|c| c.multiplier * q[c.coordinate]).collect(),
        }
    }

    /// `Gᵀ x` for per-link values `x`.
    fn reduce(&self, x: DVector<f64>) -> DVector<f64> {
        match &self.coupling {
            None => x,
            Some((c, dof)) => {
                let mut out = DVector::zeros(*dof);
                for (i, c) in c.iter().enumerate() {
                    out[c.coordinate] += c.multiplier * x[i];
                }
                out
            }
        }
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

/// `q`, `q̇` per link (joint values `θ`).
fn forward(model: &Model, q: &[f64], qd: &[f64]) -> Pass {
    let n = model.links();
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
///
/// A chain with branches ([`Chain::branches`]) adds theirs: `τ = τ_chain + Σ τ_b`.
///
/// The 3-link arm of Modern Robotics' code library (its `GravityForces`, `VelQuadraticForces`
/// and `MassMatrix` examples), built from its own link frames `M_{i−1,i}`, inertias `G_i` at
/// the links' centres of mass and screw axes `S_i` (the first, `(1, 0, 1, 0, 1, 0)`, as
/// published: not a unit axis, which the reference takes as it is), against its published
/// digits (8 significant: within 1e-7):
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::dynamics::{Model, crba, rnea};
/// use screwbatch::model::{Joint, JointKind};
/// use screwbatch::{Chain, Pose, SpatialInertia, Twist};
/// let frame = |r: [f64; 9], p: [f64; 3]| Pose::new(Matrix3::from_row_slice(&r), Vector3::from(p));
/// let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
/// let m01 = frame(id, [0.0, 0.0, 0.089159]);
/// let m12 = frame([0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0], [0.28, 0.13585, 0.0]);
/// let (m23, m34) = (frame(id, [0.0, -0.1197, 0.395]), frame(id, [0.0, 0.0, 0.14225]));
/// let homes = vec![m01, m01 * m12, m01 * m12 * m23];
/// let body = |m: f64, j: [f64; 3]| {
///     SpatialInertia::from_parts(m, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::from(j)))
/// };
/// let bodies = vec![
///     body(3.7, [0.010267, 0.010267, 0.00666]),
///     body(8.393, [0.22689, 0.22689, 0.0151074]),
///     body(2.275, [0.0494433, 0.0494433, 0.004095]),
/// ];
/// let s = |x: [f64; 6]| Twist::new(Vector3::new(x[0], x[1], x[2]), Vector3::new(x[3], x[4], x[5]));
/// let screws =
///     vec![s([1.0, 0.0, 1.0, 0.0, 1.0, 0.0]), s([0.0, 1.0, 0.0, -0.089, 0.0, 0.0]), s([0.0, 1.0, 0.0, -0.089, 0.0, 0.425])];
/// let joints = (1..=3).map(|i| Joint::new(&format!("j{i}"), JointKind::Revolute, None, &format!("l{i}"))).collect();
/// let tip = homes[2] * m34;
/// let chain = Chain::new("mr".into(), "base".into(), "l3".into(), joints, screws, homes, tip, bodies);
/// let model = Model::new(&chain);
/// let (q, zero) = ([0.1, 0.1, 0.1], [0.0; 3]);
/// let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-7);
/// let g = rnea(&model, &q, &zero, &zero, &Vector3::new(0.0, 0.0, -9.8)); // GravityForces
/// assert!(close(g.as_slice(), &[28.40331262, -37.64094817, -5.4415892]), "{g}");
/// let c = rnea(&model, &q, &[0.1, 0.2, 0.3], &zero, &Vector3::zeros()); // VelQuadraticForces
/// assert!(close(c.as_slice(), &[0.26453118, -0.05505157, -0.00689132]), "{c}");
/// let m = crba(&model, &q); // MassMatrix (symmetric)
/// let published = [
///     [22.5433380, -0.307146754, -0.00718426391],
///     [-0.307146754, 1.96850717, 0.432157368],
///     [-0.00718426391, 0.432157368, 0.191630858],
/// ];
/// assert!(close(m.as_slice(), published.as_flattened()), "{m}");
/// ```
#[doc(alias = "InverseDynamics")]
pub fn rnea(model: &Model, q: &[f64], qd: &[f64], qdd: &[f64], gravity: &Vector3<f64>) -> DVector<f64> {
    let (qj, qdj, qddj) = (model.expand(q), model.expand(qd), model.expand(qdd));
    let own = model.reduce(rnea_links(model, &qj, &qdj, &qddj, gravity));
    model.branches.iter().fold(own, |tau, b| tau + rnea(b, q, qd, qdd, gravity))
}

/// RNEA on joint values.
fn rnea_links(model: &Model, q: &[f64], qd: &[f64], qdd: &[f64], gravity: &Vector3<f64>) -> DVector<f64> {
    let n = model.links();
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
///
/// Against Modern Robotics' `MassMatrix` example (the UR5-like arm of its code library: links'
/// centre-of-mass frames `M_i`, inertias `G_i`, at θ = (0.1, 0.1, 0.1)), written as URDF. Its
/// first screw axis is `(1, 0, 1, 0, 1, 0)`, not a unit revolute axis, which URDF cannot say;
/// the block of joints 2 and 3 does not depend on it (the arm beyond joint 1 moves rigidly with
/// it), and matches the published digits:
/// ```
/// use screwbatch::dynamics::{Model, crba};
/// let urdf = r#"<robot name="mr_ur5"><link name="base"/>
///   <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
///   <link name="l1"><inertial><origin xyz="0 0 0.089159"/><mass value="3.7"/>
///     <inertia ixx="0.010267" iyy="0.010267" izz="0.00666" ixy="0" ixz="0" iyz="0"/></inertial></link>
///   <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.089"/><axis xyz="0 1 0"/></joint>
///   <link name="l2"><inertial><origin xyz="0.28 0.13585 0.000159" rpy="0 1.5707963267948966 0"/><mass value="8.393"/>
///     <inertia ixx="0.22689" iyy="0.22689" izz="0.0151074" ixy="0" ixz="0" iyz="0"/></inertial></link>
///   <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0.425 0 0"/><axis xyz="0 1 0"/></joint>
///   <link name="l3"><inertial><origin xyz="0.25 0.01615 0.000159" rpy="0 1.5707963267948966 0"/><mass value="2.275"/>
///     <inertia ixx="0.0494433" iyy="0.0494433" izz="0.004095" ixy="0" ixz="0" iyz="0"/></inertial></link>
/// </robot>"#;
/// let chain = screwbatch::Chain::from_urdf_str(urdf, "mr_ur5", None)?;
/// let m = crba(&Model::new(&chain), &[0.1, 0.1, 0.1]);
/// let published = [[1.96850717, 0.432157368], [0.432157368, 0.191630858]];
/// for i in 0..2 {
///     for j in 0..2 {
///         assert!((m[(i + 1, j + 1)] - published[i][j]).abs() < 1e-8, "M[{i}][{j}] = {}", m[(i + 1, j + 1)]);
///     }
/// }
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[doc(alias = "MassMatrix")]
///
/// A chain with branches ([`Chain::branches`]) adds theirs: `M = M_chain + Σ M_b`.
pub fn crba(model: &Model, q: &[f64]) -> DMatrix<f64> {
    model.branches.iter().fold(crba_own(model, q), |m, b| m + crba(b, q))
}

/// CRBA of the chain's own links, in its coordinates.
fn crba_own(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let m = crba_links(model, &model.expand(q));
    match &model.coupling {
        None => m,
        Some((c, dof)) => {
            // Gᵀ M G, one entry a_i per row of G.
            let mut out = DMatrix::zeros(*dof, *dof);
            for (i, ci) in c.iter().enumerate() {
                for (j, cj) in c.iter().enumerate() {
                    out[(ci.coordinate, cj.coordinate)] += ci.multiplier * cj.multiplier * m[(i, j)];
                }
            }
            out
        }
    }
}

/// CRBA on joint values.
fn crba_links(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let n = model.links();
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
///
/// A coupled chain (mimic joints), or one with branches, has no articulated-body recursion in
/// its coordinates: there it solves `M q̈ = τ − h` with CRBA's `M` and RNEA's `h` (`q̈ = 0`), by
/// Cholesky.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::Chain;
/// use screwbatch::dynamics::{Model, aba, rnea};
/// let model = Model::new(&Chain::builtin("iiwa14")?);
/// let (q, qd, qdd) = ([0.5, -0.3, 0.2, 1.1, -0.4, 0.9, 0.1], [0.2; 7], [1.0, -0.5, 0.3, 0.0, 2.0, -1.0, 0.4]);
/// let g = Vector3::new(0.0, 0.0, -9.81);
/// let tau = rnea(&model, &q, &qd, &qdd, &g);
/// let back = aba(&model, &q, &qd, tau.as_slice(), &g).unwrap(); // forward dynamics inverts inverse
/// assert!(back.iter().zip(qdd).all(|(a, b)| (a - b).abs() < 1e-9));
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[doc(alias = "ForwardDynamics")]
pub fn aba(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Option<DVector<f64>> {
    assert_eq!(tau.len(), model.dof(), "τ has one entry per coordinate");
    if model.coupling.is_some() || !model.branches.is_empty() {
        let h = rnea(model, q, qd, &vec![0.0; model.dof()], gravity);
        let rhs = DVector::from_column_slice(tau) - h;
        return crba(model, q).cholesky().map(|m| m.solve(&rhs));
    }
    aba_links(model, q, qd, tau, gravity)
}

/// ABA on joint values.
fn aba_links(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Option<DVector<f64>> {
    let n = model.links();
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
            // (2.16)–(2.19): what link i shows its parent with its joint free, `P_i I^A_i`
            // (here `I^A_i − u uᵀ / d`).
            let axis = DMatrix::from_column_slice(6, 1, p.a[i].as_slice());
            let projected = super::articulated::projector(&inertia[i], &axis)? * inertia[i];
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

/// The kinetic energy `Σ ½ T_iᵀ I_i T_i` of the links' body twists (1.35), branches included.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::dynamics::{Model, crba, kinetic_energy};
/// let model = Model::new(&Chain::builtin("ur5e")?);
/// let (q, qd) = ([0.3, -1.2, 1.4, -0.6, 1.1, 0.2], nalgebra::DVector::from_vec(vec![0.5, -0.2, 0.1, 0.3, -0.4, 0.6]));
/// let half_qmq = 0.5 * qd.dot(&(crba(&model, &q) * &qd)); // ½ q̇ᵀ M q̇
/// assert!((kinetic_energy(&model, &q, qd.as_slice()) - half_qmq).abs() < 1e-12);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn kinetic_energy(model: &Model, q: &[f64], qd: &[f64]) -> f64 {
    let p = forward(model, &model.expand(q), &model.expand(qd));
    let own: f64 = p.t.iter().zip(&model.inertias).map(|(t, i)| 0.5 * t.dot(&(i * t))).sum();
    own + model.branches.iter().map(|b| kinetic_energy(b, q, qd)).sum::<f64>()
}

/// The potential energy `−Σ m_i gᵀ c_i` of the links' centres of mass `c_i` in the base frame,
/// branches included.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::Chain;
/// use screwbatch::dynamics::{Model, potential_energy, rnea};
/// // The gravity torques are the potential's gradient: check joint 2 by central differences.
/// let model = Model::new(&Chain::builtin("ur5e")?);
/// let g = Vector3::new(0.0, 0.0, -9.81);
/// let mut q = [0.3, -1.2, 1.4, -0.6, 1.1, 0.2];
/// let tau = rnea(&model, &q, &[0.0; 6], &[0.0; 6], &g);
/// let h = 1e-6;
/// q[1] += h;
/// let up = potential_energy(&model, &q, &g);
/// q[1] -= 2.0 * h;
/// let down = potential_energy(&model, &q, &g);
/// assert!(((up - down) / (2.0 * h) - tau[1]).abs() < 1e-6);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn potential_energy(model: &Model, q: &[f64], gravity: &Vector3<f64>) -> f64 {
    let theta = model.expand(q);
    let mut pose = Pose::identity();
    let own: f64 = (0..model.links())
        .map(|i| {
            pose = pose * model.link_in_parent(i, theta[i]);
            let b = &model.bodies[i];
            -b.mass * gravity.dot(&pose.transform_point(&b.com))
        })
        .sum();
    own + model.branches.iter().map(|b| potential_energy(b, q, gravity)).sum::<f64>()
}
