//! The fast f32 path behind the batched API ([`crate::fast`]).

use nalgebra::Vector3;

use super::kernels::{IkBatch, Kernels, in_f64};
use super::{Jacobians, Joints, Poses};
use crate::dynamics::batch::run_coupled;
use crate::dynamics::{Algorithm, Batch};
use crate::error::Result;
use crate::fast::{self, FastChain, dynamics::FastModel};
use crate::kinematics::Frame;
use crate::kinematics::ik::IkSolution;
use crate::layout::{Precision, Real};
use crate::model::Chain;

/// The fast CPU path: f32, SIMD across configurations, on every core, reading and writing the
/// typed batches' layouts directly in the batch's scalar type. A coupled chain's dynamics run on
/// its joints (and those of its branches), reduced to the coordinates in f64 ([`run_coupled`]).
pub struct Fast {
    chain: Chain,
    kinematics: FastChain,
}

impl Fast {
    /// Refuses a chain whose kinematic constants f32 cannot hold ([`Chain::check_precision`]).
    pub fn new(chain: &Chain) -> Result<Self> {
        Ok(Self { chain: chain.clone(), kinematics: FastChain::checked(chain)? })
    }

    /// The kinematic constants the kernels read.
    pub(crate) fn kinematics(&self) -> &FastChain {
        &self.kinematics
    }

    /// The chain's coordinates.
    pub(crate) fn dof(&self) -> usize {
        self.chain.dof()
    }
}

impl Kernels for Fast {
    fn describe(&self) -> String {
        super::Backend::Fast.describe()
    }
    fn precision(&self) -> Precision {
        Precision::F32
    }

    fn fk<T: Real>(&self, q: &Joints<T>, poses: &mut Poses<T>) -> Result<()> {
        fast::fk_matrices_into(&self.kinematics, q.as_slice(), poses.as_mut_slice());
        Ok(())
    }

    fn jacobian<T: Real>(
        &self,
        q: &Joints<T>,
        frame: Frame,
        poses: &mut Poses<T>,
        jacobians: &mut Jacobians<T>,
    ) -> Result<()> {
        let k = &self.kinematics;
        fast::jacobian_matrices_into(k, q.as_slice(), frame, poses.as_mut_slice(), jacobians.as_mut_slice());
        Ok(())
    }

    /// A plain chain's dynamics written into `out` by the kernel; a coupled or branched one's
    /// reduced in f64 on the host. The dynamics model is built per call and per serial part (the
    /// chain, its branches), for the call's gravity (its constants are a few hundred scalars).
    fn dynamics<T: Real>(
        &self,
        algo: Algorithm,
        state: &Batch<T>,
        gravity: &Vector3<f64>,
        out: &mut [T],
    ) -> Result<()> {
        if self.chain.is_coupled() || !self.chain.branches().is_empty() {
            return in_f64(state, out, |state| {
                run_coupled(&self.chain, algo, state, |part, a, b| {
                    fast::dynamics::run(&FastModel::new(part, gravity), a, b)
                })
            });
        }
        fast::dynamics::run_into(&FastModel::new(&self.chain, gravity), algo, state, out)
    }

    fn ik(&self, b: &IkBatch, first: usize) -> Result<Vec<IkSolution>> {
        fast::ik::solve_batch_from(&self.chain, b.targets, first, b.seeds, b.seed, b.options)
    }

    fn ik_every_seed(&self, b: &IkBatch) -> Result<Vec<IkSolution>> {
        fast::ik::solve_all(&self.chain, b.targets, b.seeds, b.seed, b.options)
    }
}
