//! The fast f32 path behind the batched API ([`crate::fast`]).

use nalgebra::Vector3;

use super::{Jacobians, Joints, Kernels, Poses};
use crate::dynamics::batch::run_coupled;
use crate::dynamics::{Algorithm, Batch};
use crate::error::Result;
use crate::fast::{self, FastChain, dynamics::FastModel};
use crate::kinematics::Frame;
use crate::kinematics::ik::{IkOptions, IkSolution};
use crate::layout::{Precision, Real};
use crate::lie::Pose;
use crate::model::Chain;

/// The fast CPU path: f32, SIMD across configurations, on every core. A coupled chain's dynamics
/// run on its joints (and those of its branches), reduced to the coordinates in f64
/// ([`run_coupled`]).
pub struct Fast {
    chain: Chain,
    kinematics: FastChain,
}

impl Fast {
    /// Refuses a chain whose kinematic constants f32 cannot hold ([`Chain::check_precision`]).
    pub fn new(chain: &Chain) -> Result<Self> {
        Ok(Self { chain: chain.clone(), kinematics: FastChain::checked(chain)? })
    }
}

impl Fast {
    /// The kernels write the typed batches' layouts directly, in the batch's scalar type.
    fn fk_in<T: Real>(&self, q: &Joints<T>) -> Result<Poses<T>> {
        let mut poses = Poses::zeros(q.len());
        self.fk_write(q, &mut poses);
        Ok(poses)
    }

    fn fk_write<T: Real>(&self, q: &Joints<T>, out: &mut Poses<T>) {
        fast::fk_matrices_into(&self.kinematics, q.as_slice(), out.as_mut_slice());
    }

    fn jacobian_in<T: Real>(&self, q: &Joints<T>, frame: Frame) -> Result<(Poses<T>, Jacobians<T>)> {
        let mut poses = Poses::zeros(q.len());
        let mut jacobians = Jacobians::zeros(q.len(), q.dof())?;
        self.jacobian_write(q, frame, &mut poses, &mut jacobians);
        Ok((poses, jacobians))
    }

    /// A plain chain's dynamics written into `out` by the kernel; a coupled or branched one's by
    /// `allocating` (its per-part reduction), copied in.
    fn dynamics_write<T: Real>(
        &self,
        algo: Algorithm,
        batch: &Batch<T>,
        gravity: &Vector3<f64>,
        out: &mut [T],
        allocating: impl FnOnce() -> Result<Vec<T>>,
    ) -> Result<()> {
        if self.chain.is_coupled() || !self.chain.branches().is_empty() {
            out.copy_from_slice(&allocating()?);
            return Ok(());
        }
        fast::dynamics::run_into(&FastModel::new(&self.chain, gravity), algo, batch, out)
    }

    fn jacobian_write<T: Real>(
        &self,
        q: &Joints<T>,
        frame: Frame,
        poses: &mut Poses<T>,
        jacobians: &mut Jacobians<T>,
    ) {
        let k = &self.kinematics;
        fast::jacobian_matrices_into(k, q.as_slice(), frame, poses.as_mut_slice(), jacobians.as_mut_slice());
    }
}

impl Kernels for Fast {
    fn describe(&self) -> String {
        super::Backend::Fast.describe()
    }
    fn precision(&self) -> Precision {
        Precision::F32
    }

    /// The dynamics model is built per call and per serial part (the chain, its branches), for
    /// the call's gravity (its constants are a few hundred scalars).
    fn dynamics(&self, algo: Algorithm, batch: &Batch, gravity: &Vector3<f64>) -> Result<Vec<f64>> {
        run_coupled(&self.chain, algo, batch, |part, a, b| {
            fast::dynamics::run(&FastModel::new(part, gravity), a, b)
        })
    }

    /// f32 in and out on a plain chain; a coupled chain, or one with branches, is reduced in
    /// f64 on the host, so it goes through [`Kernels::dynamics`] ([`super::widened_dynamics`]).
    fn dynamics_f32(&self, algo: Algorithm, batch: &Batch<f32>, gravity: &Vector3<f64>) -> Result<Vec<f32>> {
        if self.chain.is_coupled() || !self.chain.branches().is_empty() {
            return super::widened_dynamics(self, algo, batch, gravity);
        }
        fast::dynamics::run(&FastModel::new(&self.chain, gravity), algo, batch)
    }

    fn dynamics_into(
        &self,
        algo: Algorithm,
        batch: &Batch,
        gravity: &Vector3<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        self.dynamics_write(algo, batch, gravity, out, || self.dynamics(algo, batch, gravity))
    }

    fn dynamics_f32_into(
        &self,
        algo: Algorithm,
        batch: &Batch<f32>,
        gravity: &Vector3<f64>,
        out: &mut [f32],
    ) -> Result<()> {
        self.dynamics_write(algo, batch, gravity, out, || self.dynamics_f32(algo, batch, gravity))
    }

    fn fk(&self, q: &Joints) -> Result<Poses> {
        self.fk_in(q)
    }
    fn jacobian(&self, q: &Joints, frame: Frame) -> Result<(Poses, Jacobians)> {
        self.jacobian_in(q, frame)
    }
    fn fk_f32(&self, q: &Joints<f32>) -> Result<Poses<f32>> {
        self.fk_in(q)
    }
    fn jacobian_f32(&self, q: &Joints<f32>, frame: Frame) -> Result<(Poses<f32>, Jacobians<f32>)> {
        self.jacobian_in(q, frame)
    }
    fn fk_into(&self, q: &Joints, out: &mut Poses) -> Result<()> {
        self.fk_write(q, out);
        Ok(())
    }
    fn fk_f32_into(&self, q: &Joints<f32>, out: &mut Poses<f32>) -> Result<()> {
        self.fk_write(q, out);
        Ok(())
    }
    fn jacobian_into(
        &self,
        q: &Joints,
        frame: Frame,
        poses: &mut Poses,
        jacobians: &mut Jacobians,
    ) -> Result<()> {
        self.jacobian_write(q, frame, poses, jacobians);
        Ok(())
    }
    fn jacobian_f32_into(
        &self,
        q: &Joints<f32>,
        frame: Frame,
        poses: &mut Poses<f32>,
        jacobians: &mut Jacobians<f32>,
    ) -> Result<()> {
        self.jacobian_write(q, frame, poses, jacobians);
        Ok(())
    }

    fn ik(
        &self,
        targets: &[Pose],
        first: usize,
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>> {
        fast::ik::solve_batch_from(&self.chain, targets, first, seeds, seed, options)
    }

    fn ik_every_seed(
        &self,
        targets: &[Pose],
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>> {
        fast::ik::solve_all(&self.chain, targets, seeds, seed, options)
    }
}
