//! `screwbatch fk`: poses (and Jacobians) of a batch of configurations, read from NPY.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::{Backend, GpuArgs, RobotArgs};
use screwbatch::Result;
use screwbatch::batch::{Joints, Robot};
use screwbatch::io::npy;
use screwbatch::kinematics::Frame;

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
    /// cpu: the fast f32 SIMD path on every core (in f64, the reference on every core);
    /// cpu-ref: the f64 reference; gpu: the WGSL kernels.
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
    let what = format!("configurations ({} joints, in `info`'s order)", chain.dof());
    input.expect_2d(&args.q, &what, Some(chain.dof()))?;
    let name = args.q.display().to_string();
    chain.check_rows(&input.data, &name, !args.ignore_limits)?;
    let robot = Robot::new(&chain, &args.backend.open(&args.gpu, input.dtype)?)?;
    let q = Joints::new(input.data, chain.dof())?;
    let poses = match (args.jacobian, &args.jacobian_out) {
        (Some(frame), Some(path)) => {
            let (poses, j) = robot.jacobian(&q, frame.into())?;
            npy::write(path, &j.shape(), j.as_slice())?;
            poses
        }
        _ => robot.fk(&q)?,
    };
    npy::write(&args.out, &poses.shape(), poses.as_slice())
}
