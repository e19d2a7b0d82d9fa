//! `screwbatch fk`: poses (and Jacobians) of a batch of configurations, read from NPY.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::{Backend, GpuArgs, RobotArgs};
use screwbatch::Result;
use screwbatch::gpu::{self, GpuChain};
use screwbatch::io::npy;
use screwbatch::kinematics::{self, Frame};

#[derive(Args)]
pub struct FkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Configurations, shape (N, dof), float64 or float32, joints in `info` order.
    #[arg(long)]
    q: PathBuf,
    /// Tip poses out: float64 (N, 4, 4).
    #[arg(long)]
    out: PathBuf,
    /// Also compute the Jacobian in this frame.
    #[arg(long, value_enum, requires = "jacobian_out")]
    jacobian: Option<JacobianFrame>,
    /// Jacobians out: float64 (N, 6, dof), rows (ω, v).
    #[arg(long, requires = "jacobian")]
    jacobian_out: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "cpu")]
    backend: Backend,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Accept configurations outside the joint limits.
    #[arg(long)]
    ignore_limits: bool,
}

#[derive(ValueEnum, Clone, Copy)]
enum JacobianFrame {
    Space,
    Body,
    WorldAligned,
}

impl From<JacobianFrame> for Frame {
    fn from(f: JacobianFrame) -> Frame {
        match f {
            JacobianFrame::Space => Frame::Space,
            JacobianFrame::Body => Frame::Body,
            JacobianFrame::WorldAligned => Frame::WorldAligned,
        }
    }
}

pub fn run(args: FkArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let input = npy::read(&args.q)?;
    let (n, dof) = input.expect_2d(&args.q, "configurations", None)?;
    let name = args.q.display().to_string();
    for (row, q) in input.data.chunks_exact(dof.max(1)).enumerate().take(n) {
        chain.check_configuration(q, &name, row, !args.ignore_limits)?;
    }
    let frame = args.jacobian.map(Frame::from);
    let (poses, jacobians) = match args.backend {
        Backend::CpuRef => cpu_reference(&chain, &input.data, n, frame),
        Backend::Cpu => cpu_fast(&chain, &input.data, frame),
        Backend::Gpu => on_gpu(&args.gpu, &chain, &input.data, frame)?,
    };
    npy::write(&args.out, &[n, 4, 4], &poses)?;
    if let (Some(path), Some(j)) = (&args.jacobian_out, jacobians) {
        npy::write(path, &[n, 6, chain.dof()], &j)?;
    }
    Ok(())
}

/// The same outputs from the GPU kernels, widened to f64.
fn on_gpu(
    args: &GpuArgs,
    chain: &screwbatch::Chain,
    q: &[f64],
    frame: Option<Frame>,
) -> Result<(Vec<f64>, Option<Vec<f64>>)> {
    let ctx = args.context()?;
    let gc = GpuChain::new(&ctx, chain, args.precision())?;
    Ok(match frame {
        None => (gpu::fk(&ctx, &gc, q)?.chunks_exact(12).flat_map(homogeneous).collect(), None),
        Some(frame) => split_flat(&gpu::jacobian(&ctx, &gc, q, frame)?, chain.dof()),
    })
}

/// The fast f32 CPU path, widened to f64 in the same layouts as the GPU's.
fn cpu_fast(chain: &screwbatch::Chain, q: &[f64], frame: Option<Frame>) -> (Vec<f64>, Option<Vec<f64>>) {
    let fc = screwbatch::fast::FastChain::new(chain);
    match frame {
        None => (screwbatch::fast::fk(&fc, q).chunks_exact(12).flat_map(homogeneous).collect(), None),
        Some(frame) => split_flat(&screwbatch::fast::jacobian(&fc, q, frame), chain.dof()),
    }
}

/// A flat pose (12) as a row-major 4x4.
fn homogeneous(flat: &[f64]) -> Vec<f64> {
    let m = gpu::kernels::pose_from_flat(flat).to_matrix();
    m.transpose().iter().copied().collect()
}

/// Flat pose-and-Jacobian items into row-major 4x4 poses and row-major 6×dof Jacobians.
fn split_flat(out: &[f64], dof: usize) -> (Vec<f64>, Option<Vec<f64>>) {
    let (mut poses, mut jac) = (Vec::new(), Vec::new());
    for item in out.chunks_exact(12 + 6 * dof) {
        let (pose, j) = gpu::kernels::split_pose_jacobian(item, dof);
        poses.extend(homogeneous(&gpu::kernels::pose_to_flat(&pose)));
        jac.extend(j.transpose().iter());
    }
    (poses, Some(jac))
}

/// Row-major 4x4 poses and 6×dof Jacobians from the f64 reference.
fn cpu_reference(
    chain: &screwbatch::Chain,
    q: &[f64],
    n: usize,
    frame: Option<Frame>,
) -> (Vec<f64>, Option<Vec<f64>>) {
    let dof = chain.dof();
    let mut poses = Vec::with_capacity(n * 16);
    let mut jac = frame.map(|_| Vec::with_capacity(n * 6 * dof));
    for qi in q.chunks_exact(dof) {
        let m = kinematics::fk_space(chain, qi).to_matrix();
        poses.extend(m.transpose().iter()); // nalgebra is column-major: transpose to rows
        if let (Some(frame), Some(out)) = (frame, jac.as_mut()) {
            out.extend(kinematics::jacobian(chain, qi, frame).transpose().iter());
        }
    }
    (poses, jac)
}
