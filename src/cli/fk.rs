//! `screwbatch fk`: poses (and Jacobians) of a batch of configurations, read from NPY.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::{Backend, GpuArgs, RobotArgs};
use screwbatch::Result;
use screwbatch::gpu::{self, GpuChain, Precision};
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
    let (n, _) = input.expect_2d(&args.q, &what, Some(chain.dof()))?;
    let name = args.q.display().to_string();
    chain.check_rows(&input.data, &name, !args.ignore_limits)?;
    let frame = args.jacobian.map(Frame::from);
    let f64_asked = args.gpu.precision_for(input.dtype) == Precision::F64;
    let (poses, jacobians) = match args.backend {
        // f64 on the CPU is the reference on every core: never the f32 fast path.
        Backend::CpuRef => cpu_reference(&chain, &input.data, frame),
        Backend::Cpu if f64_asked => cpu_reference(&chain, &input.data, frame),
        Backend::Cpu => cpu_fast(&chain, &input.data, frame),
        Backend::Gpu => on_gpu(&args.gpu, &chain, &input, frame)?,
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
    input: &npy::Array,
    frame: Option<Frame>,
) -> Result<(Vec<f64>, Option<Vec<f64>>)> {
    let ctx = args.context()?;
    let gc = GpuChain::new(&ctx, chain, args.gpu_precision(&ctx, input.dtype))?;
    let q = &input.data;
    Ok(match frame {
        None => (gpu::fk(&ctx, &gc, q)?.chunks_exact(12).flat_map(homogeneous).collect(), None),
        Some(frame) => split_flat(chain.dof(), &gpu::jacobian(&ctx, &gc, q, frame)?),
    })
}

/// The fast f32 CPU path, widened to f64 in the same layouts as the GPU's.
fn cpu_fast(chain: &screwbatch::Chain, q: &[f64], frame: Option<Frame>) -> (Vec<f64>, Option<Vec<f64>>) {
    let fc = screwbatch::fast::FastChain::new(chain);
    match frame {
        None => (screwbatch::fast::fk(&fc, q).chunks_exact(12).flat_map(homogeneous).collect(), None),
        Some(frame) => split_flat(chain.dof(), &screwbatch::fast::jacobian(&fc, q, frame)),
    }
}

/// A flat pose (12) as a row-major 4x4.
fn homogeneous(flat: &[f64]) -> Vec<f64> {
    let m = screwbatch::layout::pose_from_flat(flat).to_matrix();
    m.transpose().iter().copied().collect()
}

/// Flat pose-and-Jacobian items into row-major 4x4 poses and row-major 6×dof Jacobians.
fn split_flat(dof: usize, out: &[f64]) -> (Vec<f64>, Option<Vec<f64>>) {
    let (mut poses, mut jac) = (Vec::new(), Vec::new());
    for item in out.chunks_exact(12 + 6 * dof) {
        let (pose, j) = screwbatch::layout::split_pose_jacobian(item, dof);
        poses.extend(homogeneous(&screwbatch::layout::pose_to_flat(&pose)));
        jac.extend(j.transpose().iter());
    }
    (poses, Some(jac))
}

/// Row-major 4x4 poses and 6×dof Jacobians from the f64 reference, on every core.
fn cpu_reference(chain: &screwbatch::Chain, q: &[f64], frame: Option<Frame>) -> (Vec<f64>, Option<Vec<f64>>) {
    use rayon::prelude::*;
    let dof = chain.dof();
    let items: Vec<(Vec<f64>, Vec<f64>)> = q
        .par_chunks_exact(dof)
        .map(|qi| {
            // nalgebra is column-major: transpose to rows.
            let pose = kinematics::fk_space(chain, qi).to_matrix().transpose().as_slice().to_vec();
            let j = frame
                .map_or(Vec::new(), |f| kinematics::jacobian(chain, qi, f).transpose().as_slice().to_vec());
            (pose, j)
        })
        .collect();
    let (poses, jac): (Vec<Vec<f64>>, Vec<Vec<f64>>) = items.into_iter().unzip();
    (poses.concat(), frame.map(|_| jac.concat()))
}
