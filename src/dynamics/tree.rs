//! The dynamics of a kinematic tree on its base (section 2.3, over a tree as Featherstone runs
//! it): inverse dynamics by Newton–Euler, the mass matrix by composite rigid bodies, forward
//! dynamics by articulated bodies. `τ = M(q) v̇ + C(q, v) v + g(q) − Σ Jᵀ W_ext`.
//!
//! Every joint works in its own frame; a joint of several degrees of freedom (a free or planar
//! base) has the columns of its motion subspace ([`crate::model::Motion::subspace`], constant in its frame).
//! A mimic joint's column adds, times its multiplier, to its master's: the algorithms run on the
//! joints and reduce (`τ = Gᵀ τ_θ`, `M = Gᵀ M_θ G`).

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

use crate::lie::{Twist, Wrench};
use crate::model::Tree;

fn ad(t: &Vector6<f64>) -> Matrix6<f64> {
    Twist::from_vector(t).ad()
}

/// The world's acceleration that stands for gravity: `(0, −g)`.
fn world_acceleration(gravity: &Vector3<f64>) -> Vector6<f64> {
    let mut a0 = Vector6::zeros();
    a0.fixed_rows_mut::<3>(3).copy_from(&-gravity);
    a0
}

/// Per joint: `Ad_{H_parent^i}` (the parent's twist coordinates to the joint's), its columns
/// `(S, entry of v, multiplier)`, and its twist `T_i = X_i T_parent + S v_i` with `S v_i`.
struct Pass {
    x: Vec<Matrix6<f64>>,
    columns: Vec<Vec<(Vector6<f64>, usize, f64)>>,
    t: Vec<Vector6<f64>>,
    joint_twist: Vec<Vector6<f64>>,
}

fn forward(tree: &Tree, q: &[f64], v: &[f64]) -> Pass {
    let n = tree.joints().len();
    let mut pass = Pass {
        x: Vec::with_capacity(n),
        columns: Vec::with_capacity(n),
        t: Vec::new(),
        joint_twist: Vec::new(),
    };
    for i in 0..n {
        let x = tree.local(i, q).inverse().adjoint();
        let columns: Vec<_> = tree.columns(i).map(|(s, at, a)| (s.to_vector(), at, a)).collect();
        let sv: Vector6<f64> = columns.iter().map(|(s, at, a)| s * (a * v[*at])).sum();
        let parent = tree.joints()[i].parent.map_or(Vector6::zeros(), |p| pass.t[p]);
        pass.t.push(x * parent + sv);
        pass.joint_twist.push(sv);
        pass.x.push(x);
        pass.columns.push(columns);
    }
    pass
}

/// External wrenches on links, each in its own link's frame, `(m, f)`, gathered per joint (in
/// its frame); `fext[k]` is on [`Tree::frames`]`()[k]`. A link fixed to the world passes its
/// wrench to the world.
fn joint_wrenches(tree: &Tree, fext: &[Wrench]) -> Vec<Vector6<f64>> {
    let mut out = vec![Vector6::zeros(); tree.joints().len()];
    for (frame, w) in tree.frames().iter().zip(fext) {
        if let Some(body) = frame.body {
            out[body] += frame.placement.act_wrench(w).to_vector();
        }
    }
    out
}

/// Inverse dynamics, the recursive Newton–Euler algorithm over the tree: outward,
/// `Ṫ_i = X_i Ṫ_parent + S v̇_i + ad_{T_i} S v_i` (gravity as the world's acceleration `(0, −g)`);
/// inward, each body's wrench by (1.40), `W_i = I_i Ṫ_i − ad_{T_i}ᵀ I_i T_i − W_ext,i + Σ_children
/// X_cᵀ W_c`, and `τ_i = Sᵀ W_i`. With a free base, the first six are the wrench that the base
/// needs, in the root frame.
///
/// `fext`, empty or one wrench per link of [`Tree::frames`], each in its link's frame.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::dynamics::tree::rnea;
/// use screwbatch::model::{Base, Tree};
/// // A free robot at rest holds its own weight: the base needs the force m g, up, and no joint
/// // torque beyond what holds the arm against gravity.
/// let tree = Tree::builtin("ur5e", Base::Free)?;
/// let zero = vec![0.0; tree.nv()];
/// let g = Vector3::new(0.0, 0.0, -9.81);
/// let tau = rnea(&tree, &tree.neutral(), &zero, &zero, &g, &[]);
/// let mass: f64 = tree.joints().iter().map(|j| j.inertia.mass).sum();
/// assert!((tau[5] - mass * 9.81).abs() < 1e-9 && tau[3].abs() + tau[4].abs() < 1e-9);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn rnea(
    tree: &Tree,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
    fext: &[Wrench],
) -> DVector<f64> {
    let pass = forward(tree, q, v);
    let n = tree.joints().len();
    let external = joint_wrenches(tree, fext);
    let mut acc: Vec<Vector6<f64>> = Vec::with_capacity(n);
    let mut wrench: Vec<Vector6<f64>> = Vec::with_capacity(n);
    for i in 0..n {
        let parent = tree.joints()[i].parent.map_or(world_acceleration(gravity), |p| acc[p]);
        let sa: Vector6<f64> = pass.columns[i].iter().map(|(s, at, k)| s * (k * a[*at])).sum();
        let ai = pass.x[i] * parent + sa + ad(&pass.t[i]) * pass.joint_twist[i];
        let inertia = tree.joints()[i].inertia.matrix();
        let ti = pass.t[i];
        wrench.push(inertia * ai - ad(&ti).transpose() * (inertia * ti) - external[i]);
        acc.push(ai);
    }
    let mut tau = DVector::zeros(tree.nv());
    for i in (0..n).rev() {
        for (s, at, k) in &pass.columns[i] {
            tau[*at] += k * s.dot(&wrench[i]);
        }
        if let Some(p) = tree.joints()[i].parent {
            let up = pass.x[i].transpose() * wrench[i];
            wrench[p] += up;
        }
    }
    tau
}

/// The mass matrix `M(q)`, `nv × nv`, by the composite-rigid-body algorithm: each joint's
/// composite inertia `I^c_i = I_i + Σ_children X_cᵀ I^c_c X_c`, and `M_ij = S_jᵀ X_{j←i}ᵀ I^c_i
/// S_i` for `j` on the path from `i` to the root.
///
/// ```
/// use screwbatch::dynamics::tree::crba;
/// use screwbatch::model::{Base, Tree};
/// // The free base's block at the neutral pose is the whole robot's spatial inertia in the
/// // root frame: its mass on the translational diagonal.
/// let tree = Tree::builtin("ur5e", Base::Free)?;
/// let m = crba(&tree, &tree.neutral());
/// let mass: f64 = tree.joints().iter().map(|j| j.inertia.mass).sum();
/// assert!((m[(3, 3)] - mass).abs() < 1e-12 && (m[(5, 5)] - mass).abs() < 1e-12);
/// assert!((m.clone() - m.transpose()).abs().max() < 1e-12);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn crba(tree: &Tree, q: &[f64]) -> DMatrix<f64> {
    let pass = forward(tree, q, &vec![0.0; tree.nv()]);
    let n = tree.joints().len();
    let mut composite: Vec<Matrix6<f64>> = tree.joints().iter().map(|j| j.inertia.matrix()).collect();
    for i in (0..n).rev() {
        if let Some(p) = tree.joints()[i].parent {
            let up = pass.x[i].transpose() * composite[i] * pass.x[i];
            composite[p] += up;
        }
    }
    let mut m = DMatrix::zeros(tree.nv(), tree.nv());
    for i in 0..n {
        for (s, at, k) in &pass.columns[i] {
            let mut f = composite[i] * s * *k;
            for (s2, at2, k2) in &pass.columns[i] {
                m[(*at2, *at)] += k2 * s2.dot(&f);
            }
            let (mut child, mut up) = (i, tree.joints()[i].parent);
            while let Some(j) = up {
                f = pass.x[child].transpose() * f;
                for (s2, at2, k2) in &pass.columns[j] {
                    let value = k2 * s2.dot(&f);
                    m[(*at2, *at)] += value;
                    m[(*at, *at2)] += value;
                }
                (child, up) = (j, tree.joints()[j].parent);
            }
        }
    }
    m
}

/// Forward dynamics: `v̇ = M(q)⁻¹ (τ − C(q, v) v − g(q) + Σ Jᵀ W_ext)`, by the articulated-body
/// algorithm (its inertias of (2.16) over each joint's subspace); with mimic joints, by `M v̇ = τ
/// − h` from [`crba`] and [`rnea`]. `None` where a joint's articulated inertia (or `M`) is
/// singular: a massless subtree.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::dynamics::tree::{aba, rnea};
/// use screwbatch::model::{Base, Tree};
/// // With no torque, a free robot falls: what RNEA asks for that motion is zero.
/// let tree = Tree::builtin("panda", Base::Free)?;
/// let (q, zero) = (tree.random(3, 0)?, vec![0.0; tree.nv()]);
/// let g = Vector3::new(0.0, 0.0, -9.81);
/// let a = aba(&tree, &q, &zero, &zero, &g, &[]).unwrap();
/// let back = rnea(&tree, &q, &zero, a.as_slice(), &g, &[]);
/// assert!(back.amax() < 1e-9, "{back}");
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn aba(
    tree: &Tree,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
    fext: &[Wrench],
) -> Option<DVector<f64>> {
    if tree.joints().iter().any(|j| j.mimic.is_some()) {
        let h = rnea(tree, q, v, &vec![0.0; tree.nv()], gravity, fext);
        let rhs = DVector::from_column_slice(tau) - h;
        // Dense, one item at a time: the batched backends' factorization along the branches
        // ([`aba_by_blocks`]) derives its order from the tree once per call, which per item
        // made this reference twice as slow; and a different solve here checks that one.
        return spd_solve(crba(tree, q), &rhs);
    }
    let pass = forward(tree, q, v);
    let n = tree.joints().len();
    let external = joint_wrenches(tree, fext);
    let mut inertia: Vec<Matrix6<f64>> = tree.joints().iter().map(|j| j.inertia.matrix()).collect();
    let mut bias: Vec<Vector6<f64>> =
        (0..n).map(|i| -ad(&pass.t[i]).transpose() * (inertia[i] * pass.t[i]) - external[i]).collect();
    let c: Vec<Vector6<f64>> = (0..n).map(|i| ad(&pass.t[i]) * pass.joint_twist[i]).collect();
    // Per joint: U = I^A S, D⁻¹ = (Sᵀ U)⁻¹, u = τ − Sᵀ p^A.
    let mut solved: Vec<(DMatrix<f64>, DMatrix<f64>, DVector<f64>)> = Vec::with_capacity(n);
    for i in (0..n).rev() {
        let s = subspace(&pass.columns[i]);
        let u = DMatrix::from_fn(6, s.ncols(), |r, k| (inertia[i] * s.column(k))[r]);
        let d_inv = spd_inverse(s.transpose() * &u)?;
        let own: DVector<f64> =
            DVector::from_iterator(s.ncols(), pass.columns[i].iter().map(|(_, at, _)| tau[*at]));
        let bias_i = DVector::from_column_slice(bias[i].as_slice());
        let small = own - s.transpose() * &bias_i;
        if let Some(p) = tree.joints()[i].parent {
            let ud = &u * &d_inv;
            let articulated = DMatrix::from_column_slice(6, 6, inertia[i].as_slice()) - &ud * u.transpose();
            let articulated = Matrix6::from_column_slice(articulated.as_slice());
            let pa = bias[i] + articulated * c[i] + Vector6::from_column_slice((&ud * &small).as_slice());
            let x = pass.x[i];
            inertia[p] += x.transpose() * articulated * x;
            bias[p] += x.transpose() * pa;
        }
        solved.push((u, d_inv, small));
    }
    solved.reverse();
    let mut acc: Vec<Vector6<f64>> = Vec::with_capacity(n);
    let mut out = DVector::zeros(tree.nv());
    for i in 0..n {
        let parent = tree.joints()[i].parent.map_or(world_acceleration(gravity), |p| acc[p]);
        let a_prime = pass.x[i] * parent + c[i];
        let (u, d_inv, small) = &solved[i];
        let qdd = d_inv * (small - u.transpose() * DVector::from_column_slice(a_prime.as_slice()));
        let mut ai = a_prime;
        for ((s, at, _), x) in pass.columns[i].iter().zip(qdd.iter()) {
            out[*at] = *x;
            ai += s * *x;
        }
        acc.push(ai);
    }
    Some(out)
}

/// The inverse of a symmetric positive-definite matrix, by Cholesky; `None` where it is singular
/// to working precision: a pivot `l_ii²` below `1e-12` of the largest diagonal entry (the
/// rounding of f64 sums, times ten thousand). A massless root link on a free base leaves the
/// base's turn about the first joint's axis without inertia of its own: that is singular.
fn spd_inverse(a: DMatrix<f64>) -> Option<DMatrix<f64>> {
    spd_cholesky(a).map(|c| c.inverse())
}

fn spd_solve(a: DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    spd_cholesky(a).map(|c| c.solve(b))
}

/// The Cholesky factor of a symmetric positive-definite `a`, `None` where `a` is singular by
/// [`spd_inverse`]'s rule.
fn spd_cholesky(a: DMatrix<f64>) -> Option<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    let largest = a.diagonal().amax();
    let cholesky = a.cholesky()?;
    let smallest = cholesky.l_dirty().diagonal().iter().fold(f64::INFINITY, |m, x| m.min(x * x));
    (smallest > 1e-12 * largest).then_some(cholesky)
}

/// Rows per block of [`aba_by_blocks`]: a block's mass matrices are `BLOCK × nv²` scalars, 5.9
/// MB for TALOS's 38 velocities in f64, so that the solves read them from the cache the kernel
/// wrote them to (4096 rows, 46 MB, ran TALOS's ABA at 1e4 rows at about half the speed).
const BLOCK: usize = 512;

/// The forward dynamics of a tree with mimic joints from its mass matrices and bias forces, as
/// [`aba`] computes them there, for a backend that computes those: `v̇ = M⁻¹ (τ − h)` in f64
/// on every core, block by block of rows, with `M` (`nv × nv`, row-major) and `h = rnea(q, v,
/// 0)` (with any external wrenches) of the block's rows from `mass_and_bias(rows, m, h)`, `M`
/// factored along the tree's branches ([`super::ltdl::Branches::of`] the tree). Returns the
/// first row whose `M` is singular by [`super::ltdl::Branches::solve`]'s rule, if one is.
///
/// ```
/// use screwbatch::dynamics::{ltdl::Branches, tree::aba_by_blocks};
/// // A one-velocity tree, two rows: M = 4, h = 1 and τ = 9 give 2; M = 0 is singular.
/// let mut out = [0.0; 2];
/// let one = Branches::from_pattern(vec![vec![true]]);
/// let singular = aba_by_blocks(&one, &[9.0, 9.0], &mut out, |rows, m, h| {
///     assert_eq!(rows, 0..2);
///     m.copy_from_slice(&[4.0, 0.0]);
///     h.fill(1.0);
///     Ok::<(), screwbatch::Error>(())
/// })?;
/// assert_eq!((singular, out[0]), (Some(1), 2.0));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn aba_by_blocks<T: crate::layout::Real, E>(
    branches: &super::ltdl::Branches,
    tau: &[T],
    out: &mut [T],
    mut mass_and_bias: impl FnMut(std::ops::Range<usize>, &mut [T], &mut [T]) -> std::result::Result<(), E>,
) -> std::result::Result<Option<usize>, E> {
    use rayon::prelude::*;
    let nv = branches.parents().len();
    let n = out.len() / nv.max(1);
    let (mut m, mut h) = (Vec::new(), Vec::new());
    for first in (0..n).step_by(BLOCK) {
        let rows = first..(first + BLOCK).min(n);
        m.resize(rows.len() * nv * nv, T::default());
        h.resize(rows.len() * nv, T::default());
        mass_and_bias(rows.clone(), &mut m, &mut h)?;
        let (tau, out) = (&tau[rows.start * nv..rows.end * nv], &mut out[rows.start * nv..rows.end * nv]);
        let singular = out
            .par_chunks_exact_mut(nv)
            .zip(m.par_chunks_exact(nv * nv))
            .zip(h.par_chunks_exact(nv).zip(tau.par_chunks_exact(nv)))
            .enumerate()
            .map_init(
                || (vec![0.0; nv * nv], vec![0.0; nv]),
                |(mf, x), (row, ((o, m), (h, tau)))| {
                    mf.iter_mut().zip(m).for_each(|(a, b)| *a = b.to_f64());
                    x.iter_mut().zip(tau.iter().zip(h)).for_each(|(x, (t, h))| *x = t.to_f64() - h.to_f64());
                    if !branches.solve(mf, x) {
                        return Some(row);
                    }
                    o.iter_mut().zip(x.iter()).for_each(|(o, a)| *o = T::from_f64(*a));
                    None
                },
            )
            .flatten()
            .min();
        if let Some(row) = singular {
            return Ok(Some(first + row));
        }
    }
    Ok(None)
}

/// A joint's columns as a `6 × k` matrix.
fn subspace(columns: &[(Vector6<f64>, usize, f64)]) -> DMatrix<f64> {
    DMatrix::from_fn(6, columns.len(), |r, k| columns[k].0[r])
}

/// The kinetic energy `½ Σ T_iᵀ I_i T_i` of the bodies (1.35), `= ½ vᵀ M v`.
pub fn kinetic_energy(tree: &Tree, q: &[f64], v: &[f64]) -> f64 {
    let pass = forward(tree, q, v);
    pass.t.iter().zip(tree.joints()).map(|(t, j)| 0.5 * t.dot(&(j.inertia.matrix() * t))).sum()
}
