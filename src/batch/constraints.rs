//! Ideal constraints on a chain's tool over a batch (section 2.3.3): the projector of eq. (2.25)
//! and the constrained forward dynamics, from the backend's Jacobians, mass matrices and RNEA,
//! each item's small solve in f64 (`dynamics::constraints`).

use nalgebra::{DMatrix, DVector, Vector3};
use rayon::prelude::*;

use super::robot::results_fit;
use super::{Joints, Matrices, Robot};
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
        if self.k > nv {
            return Err(shape(format!(
                "{} wrenches, but the arm has {nv} coordinates: at most {nv} independent constraints",
                self.k
            )));
        }
        Ok(())
    }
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
        let solved: Vec<_> =
            (0..q.len()).into_par_iter().map(|i| projector(&m.item(i), &(z.item(i) * j.item(i)))).collect();
        let (mut p, mut forces) =
            (Vec::with_capacity(q.len() * nv * nv), Vec::with_capacity(q.len() * nv * nv));
        for (pi, fi) in in_order(solved)? {
            // Row-major, as every batch of matrices.
            p.extend(pi.transpose().iter().map(|&x| T::from_f64(x)));
            forces.extend(fi.transpose().iter().map(|&x| T::from_f64(x)));
        }
        Ok((Matrices::new(p, nv)?, Matrices::new(forces, nv)?))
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
        let solved: Vec<_> = (0..q.len())
            .into_par_iter()
            .map(|i| {
                let zi = z.item(i);
                let (qi, qdi) = (q.item(i), qd.item(i));
                let bias = world_aligned_bias(chain, qi.as_slice(), qdi.as_slice()).to_vector();
                let b = &zi * DVector::from_column_slice(bias.as_slice());
                constrained_accelerations(&m.item(i), &h.item(i), &tau.item(i), &(&zi * j.item(i)), &b)
            })
            .collect();
        let (mut qdd, mut lambda) = (Vec::with_capacity(q.len() * nv), Vec::with_capacity(q.len() * z.k()));
        for (a, l) in in_order(solved)? {
            qdd.extend(a.iter().map(|&x| T::from_f64(x)));
            lambda.extend(l.iter().map(|&x| T::from_f64(x)));
        }
        Ok((Joints::new(qdd, nv)?, Joints::new(lambda, z.k())?))
    }
}
