//! The f64 reference behind the batched API: [`crate::kinematics`] and [`crate::dynamics`] item
//! by item, on every core.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::{Jacobians, Joints, Kernels, Poses};
use crate::dynamics::{self, Algorithm, Batch};
use crate::error::Result;
use crate::kinematics::ik::{self, IkOptions, IkSolution};
use crate::kinematics::{self as kin, Frame};
use crate::layout::{Precision, pose_to_flat};
use crate::lie::Pose;
use crate::model::Chain;

/// The f64 reference on every core.
pub struct Reference {
    chain: Chain,
}

impl Reference {
    pub fn new(chain: &Chain) -> Self {
        Self { chain: chain.clone() }
    }
}

impl Kernels for Reference {
    fn describe(&self) -> String {
        super::Backend::Reference.describe()
    }
    fn precision(&self) -> Precision {
        Precision::F64
    }

    fn dynamics(&self, algo: Algorithm, batch: &Batch, gravity: &Vector3<f64>) -> Result<Vec<f64>> {
        dynamics::run_cpu(&self.chain, algo, batch, gravity)
    }

    fn fk(&self, q: &Joints) -> Result<Poses> {
        let flat: Vec<[f64; 12]> = q
            .as_slice()
            .par_chunks_exact(q.dof())
            .map(|q| pose_to_flat(&kin::fk_space(&self.chain, q)))
            .collect();
        Ok(Poses::from_flat(flat.as_flattened()))
    }

    fn jacobian(&self, q: &Joints, frame: Frame) -> Result<(Poses, Jacobians)> {
        let dof = q.dof();
        let items: Vec<(Pose, Vec<f64>)> = q
            .as_slice()
            .par_chunks_exact(dof)
            .map(|q| {
                // nalgebra is column-major: transpose to rows.
                (
                    kin::fk_space(&self.chain, q),
                    kin::jacobian(&self.chain, q, frame).transpose().as_slice().to_vec(),
                )
            })
            .collect();
        let poses: Vec<Pose> = items.iter().map(|(h, _)| *h).collect();
        let j = items.into_iter().flat_map(|(_, j)| j).collect();
        Ok((Poses::from_poses(&poses), Jacobians::new(j, dof)?))
    }

    fn ik(
        &self,
        targets: &[Pose],
        first: usize,
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>> {
        ik::solve_batch_from(&self.chain, targets, first, seeds, seed, options)
    }

    fn ik_every_seed(
        &self,
        targets: &[Pose],
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>> {
        ik::solve_all(&self.chain, targets, seeds, seed, options)
    }
}
