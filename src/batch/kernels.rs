//! The batched operations that every backend implements, one method each, generic over the
//! batch's scalar type.

use nalgebra::Vector3;

use super::{Jacobians, Joints, Matrices, Poses};
use crate::dynamics::{Algorithm, Batch};
use crate::error::Result;
use crate::kinematics::Frame;
use crate::kinematics::ik::{IkOptions, IkSolution};
use crate::layout::{Precision, Real};
use crate::lie::Pose;

/// The batched operations, implemented by `Reference`, `Fast` and `Gpu`, each writing into the caller's typed batch in the caller's scalar type `T`
/// (f32 or f64): a backend that computes in the other type converts on the way, once. Their
/// inputs have been checked by [`super::Robot`], which allocates for the allocating forms:
/// `q` holds the chain's `nq` coordinates per row, the velocities and forces its `nv` (equal
/// for a chain of revolute, prismatic and mimic joints), as many rows in each, every value
/// finite, and each output is sized for them.
pub trait Kernels: Send + Sync {
    /// Which backend, in which precision, on what: "cpu-ref (f64 reference, 2 threads)".
    fn describe(&self) -> String;
    /// The scalar type it computes in.
    fn precision(&self) -> Precision;

    /// Tip poses by the product of exponentials (2.3), `(n, 4, 4)`.
    fn fk<T: Real>(&self, q: &Joints<T>, poses: &mut Poses<T>) -> Result<()>;

    /// Tip poses and the Jacobians `(n, 6, nv)` in `frame` (space (3.54), body (3.56), or
    /// world-aligned at the tip).
    fn jacobian<T: Real>(
        &self,
        q: &Joints<T>,
        frame: Frame,
        poses: &mut Poses<T>,
        jacobians: &mut Jacobians<T>,
    ) -> Result<()>;

    /// A chain algorithm on a state ([`Batch`]), into `out` (`n × algo.out_len(nv)` values,
    /// row-major): the one entry behind [`Kernels::rnea`], [`Kernels::crba`] and
    /// [`Kernels::aba`].
    fn dynamics<T: Real>(
        &self,
        algo: Algorithm,
        state: &Batch<T>,
        gravity: &Vector3<f64>,
        out: &mut [T],
    ) -> Result<()>;

    /// Joint torques from `(q, q̇, q̈)`: the inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`.
    fn rnea<T: Real>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        qdd: &Joints<T>,
        gravity: &Vector3<f64>,
        tau: &mut Joints<'static, T>,
    ) -> Result<()> {
        let state = Batch { q: q.as_slice(), qd: qd.as_slice(), qdd_or_tau: qdd.as_slice() };
        self.dynamics(Algorithm::Rnea, &state, gravity, tau.as_mut_slice())
    }

    /// Mass matrices `M(q)`, `(n, nv, nv)`.
    fn crba<T: Real>(&self, q: &Joints<T>, mass: &mut Matrices<T>) -> Result<()> {
        let state = Batch { q: q.as_slice(), qd: &[], qdd_or_tau: &[] };
        self.dynamics(Algorithm::Crba, &state, &Vector3::zeros(), mass.as_mut_slice())
    }

    /// Joint accelerations from `(q, q̇, τ)`: the forward dynamics
    /// `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`.
    fn aba<T: Real>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        tau: &Joints<T>,
        gravity: &Vector3<f64>,
        qdd: &mut Joints<'static, T>,
    ) -> Result<()> {
        let state = Batch { q: q.as_slice(), qd: qd.as_slice(), qdd_or_tau: tau.as_slice() };
        self.dynamics(Algorithm::Aba, &state, gravity, qdd.as_mut_slice())
    }

    /// Per target, the first of `batch.seeds` seeded damped-least-squares solves that converges,
    /// or else the best ([`crate::kinematics::ik::first_converged`]); the seeds are
    /// [`crate::kinematics::ik::seeds`]`(chain, seed, first + target, seeds)` on every backend,
    /// `first` the batch index of `targets[0]` where they are a block of a larger batch.
    fn ik(&self, batch: &IkBatch, first: usize) -> Result<Vec<IkSolution>>;

    /// Every one of `batch.seeds` seeded solves of each target, target by target (`targets.len()
    /// × seeds`), none stopped early (a self-motion study wants them all); the seeds as in
    /// [`Kernels::ik`].
    fn ik_every_seed(&self, batch: &IkBatch) -> Result<Vec<IkSolution>>;
}

/// Targets and how their solves are seeded, as the kernels take them: `seeds` per target from the
/// stream `seed`, each solve within `options`.
pub(crate) struct IkBatch<'a> {
    pub targets: &'a [Pose],
    pub seeds: usize,
    pub seed: u64,
    pub options: &'a IkOptions,
}

/// A chain's dynamics that a backend computes in f64 (the reference; a coupled or branched
/// chain's reduction on the host): `run` on the state in f64 (borrowed where it is f64
/// already), its values rounded once into `out`.
pub(crate) fn in_f64<T: Real>(
    state: &Batch<T>,
    out: &mut [T],
    run: impl FnOnce(&Batch<f64>) -> Result<Vec<f64>>,
) -> Result<()> {
    let (q, qd, x) = (T::widened(state.q), T::widened(state.qd), T::widened(state.qdd_or_tau));
    let values = run(&Batch { q: &q, qd: &qd, qdd_or_tau: &x })?;
    assert_eq!(values.len(), out.len(), "the dynamics' output is sized by Robot's checks");
    for (o, v) in out.iter_mut().zip(values) {
        *o = T::from_f64(v);
    }
    Ok(())
}
