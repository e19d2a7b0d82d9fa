//! The WGSL kernels behind the batched API ([`crate::gpu`]).

use std::sync::Arc;

use nalgebra::Vector3;

use super::types::split_flat;
use super::{Jacobians, Joints, Kernels, Poses};
use crate::dynamics::batch::run_coupled;
use crate::dynamics::{Algorithm, Batch};
use crate::error::{Error, Result};
use crate::gpu::{self, GpuChain, GpuContext, GpuDynamics, ik::GpuIkOptions};
use crate::kinematics::Frame;
use crate::kinematics::ik::{IkOptions, IkSolution};
use crate::layout::Precision;
use crate::lie::Pose;
use crate::model::Chain;

/// The GPU: the chain uploaded once; the dynamics constants uploaded per call, for the call's
/// gravity. A coupled chain's dynamics run on its joints (and those of its branches), reduced to
/// the coordinates in f64 on the host ([`run_coupled`]).
pub struct Gpu {
    context: Arc<GpuContext>,
    chain: GpuChain,
}

impl Gpu {
    /// Refuses f64 on an adapter without `SHADER_F64`, naming the adapter.
    pub fn new(context: Arc<GpuContext>, chain: &Chain, precision: Precision) -> Result<Self> {
        let chain = GpuChain::new(&context, chain, precision)?;
        Ok(Self { context, chain })
    }
}

impl Kernels for Gpu {
    fn describe(&self) -> String {
        super::Backend::Gpu { context: self.context.clone(), precision: self.chain.precision() }.describe()
    }
    fn precision(&self) -> Precision {
        self.chain.precision()
    }

    fn dynamics(&self, algo: Algorithm, batch: &Batch, gravity: &Vector3<f64>) -> Result<Vec<f64>> {
        let (ctx, chain, precision) = (&*self.context, self.chain.chain(), self.chain.precision());
        run_coupled(chain, algo, batch, |part, a, b| {
            gpu::dynamics::run(ctx, &GpuDynamics::new(ctx, part, gravity, precision)?, a, b)
        })
    }

    fn fk(&self, q: &Joints) -> Result<Poses> {
        Ok(Poses::from_flat(&gpu::fk(&self.context, &self.chain, q.as_slice())?))
    }

    fn jacobian(&self, q: &Joints, frame: Frame) -> Result<(Poses, Jacobians)> {
        Ok(split_flat(&gpu::jacobian(&self.context, &self.chain, q.as_slice(), frame)?, q.dof()))
    }

    /// The WGSL solve starts its damping at 1e-3 (`shaders/ik.wgsl`): other starting dampings
    /// are refused rather than ignored.
    fn ik(&self, targets: &[Pose], seeds: usize, seed: u64, options: &IkOptions) -> Result<Vec<IkSolution>> {
        if options.damping != GPU_DAMPING {
            return Err(Error::Unsupported(format!(
                "inverse kinematics on the GPU: the starting damping is {GPU_DAMPING:e} in the kernel, not {:e}",
                options.damping
            )));
        }
        let gpu_options = GpuIkOptions {
            position_tolerance: options.position_tolerance,
            orientation_tolerance: options.orientation_tolerance,
            max_iterations: options.max_iterations as u32,
        };
        gpu::ik::solve_batch(&self.context, &self.chain, targets, seeds, seed, &gpu_options)
    }
}

/// The starting damping of `shaders/ik.wgsl`.
const GPU_DAMPING: f64 = 1e-3;
