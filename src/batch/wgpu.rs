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
use crate::layout::{Precision, Real};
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

impl Gpu {
    /// The batch's scalars go up and come back in their own type, converted on the way where
    /// the kernel computes in the other.
    fn fk_in<T: Real>(&self, q: &Joints<T>) -> Result<Poses<T>> {
        Ok(Poses::from_flat(&gpu::fk(&self.context, &self.chain, q.as_slice())?))
    }

    fn jacobian_in<T: Real>(&self, q: &Joints<T>, frame: Frame) -> Result<(Poses<T>, Jacobians<T>)> {
        Ok(split_flat(&gpu::jacobian(&self.context, &self.chain, q.as_slice(), frame)?, q.dof()))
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

    /// f32 uploaded and read back as it is on a plain chain (converted on the way where the
    /// kernel computes in f64); a coupled chain, or one with branches, is reduced in f64 on the
    /// host, so it goes through [`Kernels::dynamics`] ([`super::widened_dynamics`]).
    fn dynamics_f32(&self, algo: Algorithm, batch: &Batch<f32>, gravity: &Vector3<f64>) -> Result<Vec<f32>> {
        let (ctx, chain, precision) = (&*self.context, self.chain.chain(), self.chain.precision());
        if chain.is_coupled() || !chain.branches().is_empty() {
            return super::widened_dynamics(self, algo, batch, gravity);
        }
        gpu::dynamics::run(ctx, &GpuDynamics::new(ctx, chain, gravity, precision)?, algo, batch)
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

    fn ik(&self, targets: &[Pose], seeds: usize, seed: u64, options: &IkOptions) -> Result<Vec<IkSolution>> {
        gpu::ik::solve_batch(&self.context, &self.chain, targets, seeds, seed, &gpu_ik_options(options)?)
    }

    fn ik_every_seed(
        &self,
        targets: &[Pose],
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>> {
        gpu::ik::solve_all(&self.context, &self.chain, targets, seeds, seed, &gpu_ik_options(options)?)
    }
}

/// The kernel's options: the WGSL solve starts its damping at 1e-3 (`shaders/ik.wgsl`), so
/// other starting dampings are refused rather than ignored.
fn gpu_ik_options(options: &IkOptions) -> Result<GpuIkOptions> {
    if options.damping != GPU_DAMPING {
        return Err(Error::KernelLimit {
            kernel: "inverse kinematics on the GPU",
            message: format!(
                "the starting damping is {GPU_DAMPING:e} in the kernel, not {:e}",
                options.damping
            ),
        });
    }
    Ok(GpuIkOptions {
        position_tolerance: options.position_tolerance,
        orientation_tolerance: options.orientation_tolerance,
        max_iterations: options.max_iterations as u32,
    })
}

/// The starting damping of `shaders/ik.wgsl`.
const GPU_DAMPING: f64 = 1e-3;
