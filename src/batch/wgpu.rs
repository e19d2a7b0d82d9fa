//! The WGSL kernels behind the batched API ([`crate::gpu`]).

use std::sync::Arc;

use nalgebra::Vector3;

use super::types::write_pose_jacobian_rows;
use super::{Jacobians, Joints, Kernels, Poses};
use crate::dynamics::batch::run_coupled;
use crate::dynamics::{Algorithm, Batch};
use crate::error::{Error, Result};
use crate::gpu::{self, DeviceValues, GpuChain, GpuContext, GpuDynamics, ik::GpuIkOptions};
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
    /// the kernel computes in the other: from the read-back mapping straight into `out`.
    fn fk_into_in<T: Real>(&self, q: &Joints<T>, out: &mut Poses<T>) -> Result<()> {
        gpu::fk_with(&self.context, &self.chain, q.as_slice(), |rows| match rows.values {
            DeviceValues::F32(v) => out.write_flat(rows.first, v, rows.stride),
            DeviceValues::F64(v) => out.write_flat(rows.first, v, rows.stride),
        })
    }

    fn jacobian_into_in<T: Real>(
        &self,
        q: &Joints<T>,
        frame: Frame,
        poses: &mut Poses<T>,
        jacobians: &mut Jacobians<T>,
    ) -> Result<()> {
        gpu::jacobian_with(&self.context, &self.chain, q.as_slice(), frame, |rows| match rows.values {
            DeviceValues::F32(v) => write_pose_jacobian_rows(poses, jacobians, rows.first, v, rows.stride),
            DeviceValues::F64(v) => write_pose_jacobian_rows(poses, jacobians, rows.first, v, rows.stride),
        })
    }

    /// A chain whose joints are its coordinates and that has no branches: its dynamics run in
    /// one kernel, with no reduction on the host.
    fn plain(&self) -> bool {
        let chain = self.chain.chain();
        !chain.is_coupled() && chain.branches().is_empty()
    }

    /// A plain chain's dynamics written into `out` from the read-back mapping; a coupled or
    /// branched one's by `allocating` (its per-part reduction on the host), copied in.
    fn dynamics_write<T: Real>(
        &self,
        algo: Algorithm,
        batch: &Batch<T>,
        gravity: &Vector3<f64>,
        out: &mut [T],
        allocating: impl FnOnce() -> Result<Vec<T>>,
    ) -> Result<()> {
        if !self.plain() {
            out.copy_from_slice(&allocating()?);
            return Ok(());
        }
        let (ctx, chain, precision) = (&*self.context, self.chain.chain(), self.chain.precision());
        gpu::dynamics::run_into(ctx, &GpuDynamics::new(ctx, chain, gravity, precision)?, algo, batch, out)
    }

    fn fk_in<T: Real>(&self, q: &Joints<T>) -> Result<Poses<T>> {
        let mut out = Poses::zeros(q.len());
        self.fk_into_in(q, &mut out)?;
        Ok(out)
    }

    fn jacobian_in<T: Real>(&self, q: &Joints<T>, frame: Frame) -> Result<(Poses<T>, Jacobians<T>)> {
        let (mut poses, mut jacobians) = (Poses::zeros(q.len()), Jacobians::zeros(q.len(), q.dof())?);
        self.jacobian_into_in(q, frame, &mut poses, &mut jacobians)?;
        Ok((poses, jacobians))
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
        if !self.plain() {
            return super::widened_dynamics(self, algo, batch, gravity);
        }
        let (ctx, chain, precision) = (&*self.context, self.chain.chain(), self.chain.precision());
        gpu::dynamics::run(ctx, &GpuDynamics::new(ctx, chain, gravity, precision)?, algo, batch)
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
        self.fk_into_in(q, out)
    }
    fn fk_f32_into(&self, q: &Joints<f32>, out: &mut Poses<f32>) -> Result<()> {
        self.fk_into_in(q, out)
    }
    fn jacobian_into(
        &self,
        q: &Joints,
        frame: Frame,
        poses: &mut Poses,
        jacobians: &mut Jacobians,
    ) -> Result<()> {
        self.jacobian_into_in(q, frame, poses, jacobians)
    }
    fn jacobian_f32_into(
        &self,
        q: &Joints<f32>,
        frame: Frame,
        poses: &mut Poses<f32>,
        jacobians: &mut Jacobians<f32>,
    ) -> Result<()> {
        self.jacobian_into_in(q, frame, poses, jacobians)
    }

    fn ik(
        &self,
        targets: &[Pose],
        first: usize,
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>> {
        let options = gpu_ik_options(options)?;
        gpu::ik::solve_batch_from(&self.context, &self.chain, targets, first, seeds, seed, &options)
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
