//! The WGSL kernels behind the batched API ([`crate::gpu`]).

use std::sync::Arc;

use nalgebra::Vector3;

use super::kernels::{IkBatch, Kernels, in_f64};
use super::types::write_pose_jacobian_rows;
use super::{Jacobians, Joints, Poses};
use crate::dynamics::batch::run_coupled;
use crate::dynamics::{Algorithm, Batch};
use crate::error::{Error, Result};
use crate::gpu::{self, DeviceValues, GpuChain, GpuContext, GpuDynamics, ik::GpuIkOptions};
use crate::kinematics::Frame;
use crate::kinematics::ik::{IkOptions, IkSolution};
use crate::layout::{Precision, Real};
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

    pub(crate) fn context(&self) -> &GpuContext {
        &self.context
    }

    /// The chain as uploaded.
    pub(crate) fn chain(&self) -> &GpuChain {
        &self.chain
    }
}

impl Gpu {
    /// A chain whose joints are its coordinates and that has no branches: its dynamics run in
    /// one kernel, with no reduction on the host.
    fn plain(&self) -> bool {
        let chain = self.chain.chain();
        !chain.is_coupled() && chain.branches().is_empty()
    }
}

/// The batch's scalars go up and come back in their own type, converted on the way where the
/// kernel computes in the other: from the read-back mapping straight into the caller's batch.
impl Kernels for Gpu {
    fn describe(&self) -> String {
        super::Backend::Gpu { context: self.context.clone(), precision: self.chain.precision() }.describe()
    }
    fn precision(&self) -> Precision {
        self.chain.precision()
    }

    fn fk<T: Real>(&self, q: &Joints<T>, poses: &mut Poses<T>) -> Result<()> {
        gpu::fk_with(&self.context, &self.chain, q.as_slice(), |rows| match rows.values {
            DeviceValues::F32(v) => poses.write_flat(rows.first, v, rows.stride),
            DeviceValues::F64(v) => poses.write_flat(rows.first, v, rows.stride),
        })
    }

    fn jacobian<T: Real>(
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

    /// A plain chain's dynamics in one kernel, written into `out` from the read-back mapping; a
    /// coupled or branched one's per serial part, reduced in f64 on the host. The constants are
    /// uploaded per call, for the call's gravity.
    fn dynamics<T: Real>(
        &self,
        algo: Algorithm,
        state: &Batch<T>,
        gravity: &Vector3<f64>,
        out: &mut [T],
    ) -> Result<()> {
        let (ctx, chain, precision) = (&*self.context, self.chain.chain(), self.chain.precision());
        if !self.plain() {
            return in_f64(state, out, |state| {
                run_coupled(chain, algo, state, |part, a, b| {
                    gpu::dynamics::run(ctx, &GpuDynamics::new(ctx, part, gravity, precision)?, a, b)
                })
            });
        }
        gpu::dynamics::run_into(ctx, &GpuDynamics::new(ctx, chain, gravity, precision)?, algo, state, out)
    }

    fn ik(&self, b: &IkBatch, first: usize) -> Result<Vec<IkSolution>> {
        let options = gpu_ik_options(b.options)?;
        gpu::ik::solve_batch_from(&self.context, &self.chain, b.targets, first, b.seeds, b.seed, &options)
    }

    fn ik_every_seed(&self, b: &IkBatch) -> Result<Vec<IkSolution>> {
        let options = gpu_ik_options(b.options)?;
        gpu::ik::solve_all(&self.context, &self.chain, b.targets, b.seeds, b.seed, &options)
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
