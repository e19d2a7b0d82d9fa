//! The f64 reference behind the batched API: [`crate::kinematics`] and [`crate::dynamics`] item
//! by item, on every core.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::kernels::{IkBatch, Kernels, in_f64};
use super::{Jacobians, Joints, Poses};
use crate::dynamics::{self, Algorithm, Batch};
use crate::error::Result;
use crate::kinematics::ik::{self, IkSolution};
use crate::kinematics::{self as kin, Frame};
use crate::layout::{Precision, Real};
use crate::lie::Pose;
use crate::model::Chain;

/// The f64 reference on every core: a batch in f32 is read in f64 and its results rounded once.
pub struct Reference {
    chain: Chain,
}

impl Reference {
    pub fn new(chain: &Chain) -> Self {
        Self { chain: chain.clone() }
    }
}

/// A pose's 4x4 matrix, row-major, into `out` (16 values).
fn write_pose<T: Real>(pose: &Pose, out: &mut [T]) {
    let m = pose.to_matrix();
    for (r, row) in out.chunks_exact_mut(4).enumerate() {
        for (c, o) in row.iter_mut().enumerate() {
            *o = T::from_f64(m[(r, c)]);
        }
    }
}

impl Kernels for Reference {
    fn describe(&self) -> String {
        super::Backend::Reference.describe()
    }
    fn precision(&self) -> Precision {
        Precision::F64
    }

    fn fk<T: Real>(&self, q: &Joints<T>, poses: &mut Poses<T>) -> Result<()> {
        let dof = q.dof();
        poses
            .as_mut_slice()
            .par_chunks_exact_mut(16)
            .zip(q.as_slice().par_chunks_exact(dof))
            .for_each(|(out, q)| write_pose(&kin::fk_space(&self.chain, &T::widened(q)), out));
        Ok(())
    }

    fn jacobian<T: Real>(
        &self,
        q: &Joints<T>,
        frame: Frame,
        poses: &mut Poses<T>,
        jacobians: &mut Jacobians<T>,
    ) -> Result<()> {
        let (nq, nv) = (self.chain.nq(), self.chain.nv());
        let rows = q.as_slice().par_chunks_exact(nq);
        let outs = poses
            .as_mut_slice()
            .par_chunks_exact_mut(16)
            .zip(jacobians.as_mut_slice().par_chunks_exact_mut(6 * nv));
        outs.zip(rows).for_each(|((pose, jacobian), q)| {
            let q = T::widened(q);
            write_pose(&kin::fk_space(&self.chain, &q), pose);
            let j = kin::jacobian(&self.chain, &q, frame);
            for (k, o) in jacobian.iter_mut().enumerate() {
                *o = T::from_f64(j[(k / nv, k % nv)]);
            }
        });
        Ok(())
    }

    fn dynamics<T: Real>(
        &self,
        algo: Algorithm,
        state: &Batch<T>,
        gravity: &Vector3<f64>,
        out: &mut [T],
    ) -> Result<()> {
        in_f64(state, out, |state| dynamics::run_cpu(&self.chain, algo, state, gravity))
    }

    fn ik(&self, b: &IkBatch, first: usize) -> Result<Vec<IkSolution>> {
        ik::solve_batch_from(&self.chain, b.targets, first, b.seeds, b.seed, b.options)
    }

    fn ik_every_seed(&self, b: &IkBatch) -> Result<Vec<IkSolution>> {
        ik::solve_all(&self.chain, b.targets, b.seeds, b.seed, b.options)
    }
}
