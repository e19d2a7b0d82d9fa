//! Ideal constraints over a batch (section 2.3.3), on a chain's tool or on links of a tree: the
//! projector of eq. (2.25) and the constrained forward dynamics, from the backend's Jacobians,
//! mass matrices and RNEA, each item's small solve in f64 (`dynamics::constraints`).

use nalgebra::{DMatrix, DVector, Vector3};
use rayon::prelude::*;

use super::robot::results_fit;
use super::{Joints, Matrices, Robot, TreeRobot};
use crate::dynamics::constraints::{ConstraintError, constrained_accelerations, projector};
use crate::error::{Error, Result};
use crate::kinematics::Frame;
use crate::kinematics::jacobian::world_aligned_bias;
use crate::layout::Real;

/// The wrench bases `Z` of a batch of contacts: per item, `k` wrenches (rows `(m, f)`) that span
/// the contact's constraint forces on the tool, in world-aligned axes at the tool's origin (the
/// frame of the world-aligned Jacobian), so that the contact allows the tool twists `T` with
/// `Z T = 0`. One item stands for every configuration of a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct WrenchBases {
    data: Vec<f64>,
    k: usize,
}

impl WrenchBases {
    /// `data` is `(n, k, 6)` row-major; `k` from 1 to 6, every value finite.
    ///
    /// ```
    /// use screwbatch::batch::WrenchBases;
    /// // A frictionless table under the tool: the force along z.
    /// let z = WrenchBases::new(vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 1)?;
    /// assert_eq!((z.len(), z.k()), (1, 1));
    /// assert!(WrenchBases::new(vec![0.0; 42], 7).is_err()); // at most six wrenches
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn new(data: Vec<f64>, k: usize) -> Result<Self> {
        let shape = |message: String| Error::Shape { input: "Z".into(), message };
        if !(1..=6).contains(&k) {
            return Err(shape(format!(
                "{k} wrenches per item: a contact's constraint wrenches number 1 to 6"
            )));
        }
        if !data.len().is_multiple_of(6 * k) {
            return Err(shape(format!("{} values are not items of {k} wrenches of 6", data.len())));
        }
        if let Some(at) = data.iter().position(|x| !x.is_finite()) {
            let (item, row, col) = (at / (6 * k), at / 6 % k, at % 6);
            let message = format!("wrench {row}, entry {col} is {}, not finite", data[at]);
            return Err(Error::Constraint { input: "Z".into(), row: item, message });
        }
        Ok(Self { data, k })
    }

    /// Items.
    pub fn len(&self) -> usize {
        self.data.len() / (6 * self.k)
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Wrenches per item.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Item `i`'s basis, `k × 6`; the one item, for any `i`, when there is one.
    pub fn item(&self, i: usize) -> DMatrix<f64> {
        let i = if self.len() == 1 { 0 } else { i };
        DMatrix::from_row_slice(self.k, 6, &self.data[6 * self.k * i..6 * self.k * (i + 1)])
    }

    fn check_against(&self, n: usize, nv: usize) -> Result<()> {
        let shape = |message: String| Error::Shape { input: "Z".into(), message };
        if self.len() != n && self.len() != 1 {
            return Err(shape(format!(
                "{} items for {n} configurations (give one, or one per configuration)",
                self.len()
            )));
        }
        check_count(self.k, nv)
    }
}

/// `k` constraint wrenches in all on a robot of `nv` velocities: at most `nv` independent ones.
fn check_count(k: usize, nv: usize) -> Result<()> {
    if k > nv {
        let message =
            format!("{k} wrenches, but the robot has {nv} velocities: at most {nv} independent constraints");
        return Err(Error::Shape { input: "Z".into(), message });
    }
    Ok(())
}

/// Each item's projector and its complement, row-major in `T`, or the first item's error.
fn projectors<T: Real>(
    n: usize,
    nv: usize,
    solve: impl Fn(usize) -> std::result::Result<(DMatrix<f64>, DMatrix<f64>), ConstraintError> + Sync + Send,
) -> Result<(Matrices<T>, Matrices<T>)> {
    let solved: Vec<_> = (0..n).into_par_iter().map(solve).collect();
    let (mut p, mut forces) = (Vec::with_capacity(n * nv * nv), Vec::with_capacity(n * nv * nv));
    for (pi, fi) in in_order(solved)? {
        // Row-major, as every batch of matrices.
        p.extend(pi.transpose().iter().map(|&x| T::from_f64(x)));
        forces.extend(fi.transpose().iter().map(|&x| T::from_f64(x)));
    }
    Ok((Matrices::new(p, nv)?, Matrices::new(forces, nv)?))
}

/// Each item's `(q̈, λ)` in `T`, `nv` and `k` wide, or the first item's error.
fn accelerations<T: Real>(
    n: usize,
    nv: usize,
    k: usize,
    solve: impl Fn(usize) -> std::result::Result<(DVector<f64>, DVector<f64>), ConstraintError> + Sync + Send,
) -> Result<(Joints<'static, T>, Joints<'static, T>)> {
    let solved: Vec<_> = (0..n).into_par_iter().map(solve).collect();
    let (mut qdd, mut lambda) = (Vec::with_capacity(n * nv), Vec::with_capacity(n * k));
    for (a, l) in in_order(solved)? {
        qdd.extend(a.iter().map(|&x| T::from_f64(x)));
        lambda.extend(l.iter().map(|&x| T::from_f64(x)));
    }
    Ok((Joints::new(qdd, nv)?, Joints::new(lambda, k)?))
}

/// An item's constraint error, named by its row.
fn at_item(i: usize, e: ConstraintError) -> Error {
    Error::Constraint { input: "Z".into(), row: i, message: e.to_string() }
}

/// The first error by item index of a parallel map, else its values in order.
fn in_order<V: Send>(results: Vec<std::result::Result<V, ConstraintError>>) -> Result<Vec<V>> {
    results.into_iter().enumerate().map(|(i, r)| r.map_err(|e| at_item(i, e))).collect()
}

impl Robot {
    /// The projector of eq. (2.25) at each configuration, with the tool against the contact of
    /// basis `z`: `P = 1 − M⁻¹ Aᵀ (A M⁻¹ Aᵀ)⁻¹ A` with `A = Z J` (`J` the world-aligned
    /// Jacobian), and its complement on joint forces `1 − Pᵀ`, each `(n, dof, dof)`
    /// ([`crate::dynamics::constraints::projector`]). `J` and `M` come from the backend; each
    /// item's solve runs in f64.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, Joints, Robot, WrenchBases};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("panda")?, &Backend::Reference)?;
    /// let q = Joints::new(vec![0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8], 7)?;
    /// let table = WrenchBases::new(vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 1)?; // no motion along z
    /// let (p, _) = robot.constraint_projector(&q, &table)?;
    /// let (_, j) = robot.jacobian(&q, screwbatch::Frame::WorldAligned)?;
    /// let moved = j.item(0) * p.item(0) * nalgebra::DVector::from_element(7, 1.0);
    /// assert!(moved[5].abs() < 1e-12); // the projected velocity keeps the tool on the table
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn constraint_projector<T: Real>(
        &self,
        q: &Joints<T>,
        z: &WrenchBases,
    ) -> Result<(Matrices<T>, Matrices<T>)> {
        let nv = self.chain().nv();
        z.check_against(q.len(), nv)?;
        results_fit(q, 2 * nv * nv + 6 * nv + 16)?;
        let (_, j) = self.jacobian(q, Frame::WorldAligned)?;
        let m = self.crba(q)?;
        projectors(q.len(), nv, |i| projector(&m.item(i), &(z.item(i) * j.item(i))))
    }

    /// The constrained forward dynamics at each state, the tool against the contact of basis
    /// `z`: `(q̈, λ)`, `(n, dof)` and `(n, k)`, with `M q̈ + h = τ + Aᵀ λ` and `A q̈ + Z J̇ q̇ = 0`
    /// (`A = Z J`, `J` world-aligned; [`crate::dynamics::constraints::constrained_accelerations`]).
    /// The contact pushes the tool with the wrench `Zᵀ λ`. `M`, `h = C q̇ + g` and `J` come from
    /// the backend (CRBA, RNEA at `q̈ = 0`, the Jacobian); `J̇ q̇` and each item's solve run in f64.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::batch::{Backend, Joints, Robot, WrenchBases};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("panda")?, &Backend::Reference)?;
    /// let q = Joints::new(vec![0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8], 7)?;
    /// let zero = Joints::zeros(1, 7);
    /// let table = WrenchBases::new(vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 1)?;
    /// let g = Vector3::new(0.0, 0.0, -9.81);
    /// let (qdd, lambda) = robot.constrained_aba(&q, &zero, &zero, &table, &g)?;
    /// let (_, j) = robot.jacobian(&q, screwbatch::Frame::WorldAligned)?;
    /// let tool = j.item(0) * qdd.item(0);
    /// assert!(tool[5].abs() < 1e-9); // falling onto the table, the tool does not sink into it
    /// assert!(lambda.row(0)[0] > 0.0); // the table holds the arm up
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn constrained_aba<T: Real>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        tau: &Joints<T>,
        z: &WrenchBases,
        gravity: &Vector3<f64>,
    ) -> Result<(Joints<'static, T>, Joints<'static, T>)> {
        let nv = self.chain().nv();
        self.check_state(q, &[(qd, "qd"), (tau, "tau")], gravity)?;
        z.check_against(q.len(), nv)?;
        results_fit(q, nv * nv + 8 * nv + 16 + z.k())?;
        let (_, j) = self.jacobian(q, Frame::WorldAligned)?;
        let m = self.crba(q)?;
        let h = self.rnea(q, qd, &Joints::zeroed(q.len(), nv), gravity)?;
        let chain = self.chain();
        accelerations(q.len(), nv, z.k(), |i| {
            let zi = z.item(i);
            let (qi, qdi) = (q.item(i), qd.item(i));
            let bias = world_aligned_bias(chain, qi.as_slice(), qdi.as_slice()).to_vector();
            let b = &zi * DVector::from_column_slice(bias.as_slice());
            constrained_accelerations(&m.item(i), &h.item(i), &tau.item(i), &(&zi * j.item(i)), &b)
        })
    }
}

/// Ideal contacts on links of a tree: each a link frame (an index into
/// [`crate::model::Tree::frames`]) and the wrench bases of its contact, in world-aligned axes at
/// that link's origin. Their constraints stack: `A = [Z_1 J_1; Z_2 J_2; …]`, with `J_c` the
/// link's world-aligned frame Jacobian, and `λ` lists the contacts' multipliers in the same order.
pub type Contacts = [(usize, WrenchBases)];

impl TreeRobot {
    /// Checks the contacts against `n` configurations: their frames, each basis's items, and
    /// `Σ k ≤ nv`. Their frames, and `Σ k`.
    fn check_contacts(&self, contacts: &Contacts, n: usize) -> Result<(Vec<usize>, usize)> {
        let tree = self.tree();
        if contacts.is_empty() {
            return Err(Error::parameter("contacts", "(none)", "give at least one (link, Z)"));
        }
        for (frame, z) in contacts {
            if *frame >= tree.frames().len() {
                return Err(Error::parameter(
                    "contacts",
                    frame,
                    format!("'{}' has {} frames", tree.name(), tree.frames().len()),
                ));
            }
            z.check_against(n, tree.nv())?;
        }
        let k = contacts.iter().map(|(_, z)| z.k()).sum();
        check_count(k, tree.nv())?;
        Ok((contacts.iter().map(|(f, _)| *f).collect(), k))
    }

    /// Item `i`'s `A = [Z_c J_c]` from the contacts' frame Jacobians (`(n, contacts, 6, nv)`).
    fn stacked<T: Real>(
        contacts: &Contacts,
        j: &super::FrameJacobians<T>,
        i: usize,
        k: usize,
    ) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(k, j.shape()[3]);
        let mut row = 0;
        for (c, (_, z)) in contacts.iter().enumerate() {
            a.rows_mut(row, z.k()).copy_from(&(z.item(i) * j.item(i, c)));
            row += z.k();
        }
        a
    }

    /// The projector of eq. (2.25) at each configuration with the links of `contacts` held:
    /// `P = 1 − M⁻¹ Aᵀ (A M⁻¹ Aᵀ)⁻¹ A` on the tree's velocities, and `1 − Pᵀ` on its forces, each
    /// `(n, nv, nv)`, as [`Robot::constraint_projector`] on a chain's tool.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, Joints, TreeRobot, WrenchBases};
    /// use screwbatch::model::{Base, Tree};
    /// use screwbatch::Frame;
    /// // A free-floating Panda whose hand is held on a frictionless table (no motion along z).
    /// let tree = Tree::builtin("panda", Base::Free)?;
    /// let robot = TreeRobot::new(&tree, &Backend::Reference)?;
    /// let (q, tool) = (Joints::new(tree.random(0, 1)?, tree.nq())?, tree.select_frames("panda_hand")?);
    /// let table = WrenchBases::new(vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 1)?;
    /// let (p, _) = robot.constraint_projector(&q, &[(tool[0], table)])?;
    /// let (_, j) = robot.jacobian(&q, &tool, Frame::WorldAligned)?;
    /// let moved = j.item(0, 0) * p.item(0) * nalgebra::DVector::from_element(tree.nv(), 1.0);
    /// assert!(moved[5].abs() < 1e-12); // the projected velocity keeps the tool on the table
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn constraint_projector<T: Real>(
        &self,
        q: &Joints<T>,
        contacts: &Contacts,
    ) -> Result<(Matrices<T>, Matrices<T>)> {
        let nv = self.tree().nv();
        let (frames, k) = self.check_contacts(contacts, q.len())?;
        results_fit(q, 2 * nv * nv + 6 * nv * frames.len() + 16 * frames.len())?;
        let (_, j) = self.jacobian(q, &frames, Frame::WorldAligned)?;
        let m = self.crba(q)?;
        projectors(q.len(), nv, |i| projector(&m.item(i), &Self::stacked(contacts, &j, i, k)))
    }

    /// The constrained forward dynamics at each state with the links of `contacts` held: `(v̇,
    /// λ)`, `(n, nv)` and `(n, Σ k)`, with `M v̇ + h = τ + Aᵀ λ` and `A v̇ + b = 0`, `b` the
    /// contacts' `Z_c J̇_c v` ([`crate::kinematics::tree::frame_bias`]); as
    /// [`Robot::constrained_aba`] on a chain's tool. Contact `c` pushes its link with `Z_cᵀ λ_c`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::batch::{Backend, Joints, TreeRobot, WrenchBases};
    /// use screwbatch::model::{Base, Tree};
    /// // A free-floating Panda falling with its hand on a frictionless table: the table holds the
    /// // hand up (λ > 0), which does not sink into it.
    /// let tree = Tree::builtin("panda", Base::Free)?;
    /// let robot = TreeRobot::new(&tree, &Backend::Reference)?;
    /// let (q, tool) = (Joints::new(tree.neutral(), tree.nq())?, tree.select_frames("panda_hand")?);
    /// let zero = Joints::zeros(1, tree.nv());
    /// let table = WrenchBases::new(vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 1)?;
    /// let g = Vector3::new(0.0, 0.0, -9.81);
    /// let (a, lambda) = robot.constrained_aba(&q, &zero, &zero, &[(tool[0], table)], &g)?;
    /// let (_, j) = robot.jacobian(&q, &tool, screwbatch::Frame::WorldAligned)?;
    /// assert!((j.item(0, 0) * a.item(0))[5].abs() < 1e-9 && lambda.row(0)[0] > 0.0);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn constrained_aba<T: Real>(
        &self,
        q: &Joints<T>,
        v: &Joints<T>,
        tau: &Joints<T>,
        contacts: &Contacts,
        gravity: &Vector3<f64>,
    ) -> Result<(Joints<'static, T>, Joints<'static, T>)> {
        let tree = self.tree();
        let nv = tree.nv();
        self.check_state(q, &[(v, "v"), (tau, "tau")], gravity, None)?;
        let (frames, k) = self.check_contacts(contacts, q.len())?;
        results_fit(q, nv * nv + 8 * nv + (6 * nv + 16) * frames.len() + k)?;
        let (_, j) = self.jacobian(q, &frames, Frame::WorldAligned)?;
        let m = self.crba(q)?;
        let h = self.rnea(q, v, &Joints::zeroed(q.len(), nv), gravity, None)?;
        accelerations(q.len(), nv, k, |i| {
            let (qi, vi) = (q.item(i), v.item(i));
            let bodies = tree.placements(qi.as_slice());
            let mut b = DVector::zeros(k);
            let mut row = 0;
            for (frame, z) in contacts {
                let bias =
                    crate::kinematics::tree::frame_bias(tree, &bodies, *frame, vi.as_slice()).to_vector();
                b.rows_mut(row, z.k()).copy_from(&(z.item(i) * DVector::from_column_slice(bias.as_slice())));
                row += z.k();
            }
            constrained_accelerations(
                &m.item(i),
                &h.item(i),
                &tau.item(i),
                &Self::stacked(contacts, &j, i, k),
                &b,
            )
        })
    }
}
