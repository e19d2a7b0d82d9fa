//! The fast f32 path behind the batched API ([`crate::fast`]).

use nalgebra::Vector3;

use super::types::split_flat;
use super::{Jacobians, Joints, Kernels, Poses};
use crate::dynamics::batch::run_coupled;
use crate::dynamics::{Algorithm, Batch};
use crate::error::Result;
use crate::fast::{self, FastChain, dynamics::FastModel};
use crate::kinematics::Frame;
use crate::kinematics::ik::{IkOptions, IkSolution};
use crate::layout::Precision;
use crate::lie::Pose;
use crate::model::Chain;

/// The fast CPU path: f32, SIMD across configurations, on every core. A coupled chain's dynamics
/// run on its joints, reduced to the coordinates in f64 ([`run_coupled`]).
pub struct Fast {
    chain: Chain,
    kinematics: FastChain,
}

impl Fast {
    pub fn new(chain: &Chain) -> Self {
        Self { chain: chain.clone(), kinematics: FastChain::new(chain) }
    }
}

impl Kernels for Fast {
    fn describe(&self) -> String {
        super::Backend::Fast.describe()
    }
    fn precision(&self) -> Precision {
        Precision::F32
    }

    /// The dynamics model is built per call, for the call's gravity (its constants are a few
    /// hundred scalars).
    fn dynamics(&self, algo: Algorithm, batch: &Batch, gravity: &Vector3<f64>) -> Result<Vec<f64>> {
        let model = FastModel::new(&self.chain, gravity);
        run_coupled(&self.chain, algo, batch, |a, b| fast::dynamics::run(&model, a, b))
    }

    fn fk(&self, q: &Joints) -> Result<Poses> {
        Ok(Poses::from_flat(&fast::fk(&self.kinematics, q.as_slice())))
    }

    fn jacobian(&self, q: &Joints, frame: Frame) -> Result<(Poses, Jacobians)> {
        Ok(split_flat(&fast::jacobian(&self.kinematics, q.as_slice(), frame), q.dof()))
    }

    fn ik(&self, targets: &[Pose], seeds: usize, seed: u64, options: &IkOptions) -> Result<Vec<IkSolution>> {
        fast::ik::solve_batch(&self.chain, targets, seeds, seed, options)
    }
}
