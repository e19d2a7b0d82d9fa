//! `screwbatch fk`: poses (and Jacobians) of a batch of configurations, read from NPY.

use std::path::PathBuf;

use clap::Args;

use super::stream::{self, BlockArgs};
use super::{Backend, GpuArgs, RobotArgs};
use screwbatch::batch::{Joints, Robot, TreeRobot};
use screwbatch::io::npy;
use screwbatch::kinematics::Frame;
use screwbatch::model::{Loaded, Tree};
use screwbatch::{Error, Result};

#[derive(Args)]
pub struct FkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Configurations, shape (N, dof), float64 or float32, joints in `info` order.
    #[arg(long)]
    q: PathBuf,
    /// Tip poses out: float64 (N, 4, 4); with --frames, (N, F, 4, 4).
    #[arg(long)]
    out: PathBuf,
    /// The link frames of the whole tree: all, or link names separated by commas. Each
    /// configuration's poses are computed once over the tree. Configurations are (N, nq) in
    /// `info`'s order.
    #[arg(long, conflicts_with = "tip")]
    frames: Option<String>,
    /// Also compute the Jacobian in this frame.
    #[arg(long, value_parser = super::values::named::<Frame>(), requires = "jacobian_out")]
    jacobian: Option<Frame>,
    /// Jacobians out: float64 (N, 6, dof), rows (ω, v); with --frames, (N, F, 6, nv), a zero
    /// column for each velocity that does not move the frame.
    #[arg(long, requires = "jacobian")]
    jacobian_out: Option<PathBuf>,
    /// cpu: the fast f32 SIMD path on every core (in f64, the reference on every core);
    /// cpu-ref: the f64 reference; gpu: the WGSL kernels.
    #[arg(long, value_parser = super::values::named::<Backend>(), default_value = "cpu")]
    backend: Backend,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Accept configurations outside the joint limits.
    #[arg(long)]
    ignore_limits: bool,
    #[command(flatten)]
    block: BlockArgs,
}

/// Streams the file through the kernels a block at a time ([`super::stream`]).
pub fn run(args: FkArgs) -> Result<()> {
    let mut outputs = vec![("--out", args.out.as_path())];
    outputs.extend(args.jacobian_out.as_deref().map(|p| ("--jacobian-out", p)));
    screwbatch::io::output::distinct(&outputs, &[("--q", &args.q)])?;
    let chain = match args.robot.load_model(args.frames.is_some())? {
        Loaded::Chain(chain) => chain,
        Loaded::Tree(tree) => return run_tree(&args, &tree),
    };
    let dof = chain.dof();
    let mut input = npy::RowReader::open(&args.q)?;
    let what = format!("configurations ({dof} joints, in `info`'s order)");
    let (n, _) = input.expect_2d(&what, Some(dof))?;
    let name = args.q.display().to_string();
    let robot = Robot::new(&chain, &super::open(args.backend, &args.gpu, input.dtype())?)?;
    let frame = args.jacobian;
    let mut poses_out = npy::Writer::<f64>::create(&args.out, &[n, 4, 4])?;
    let mut jacobians_out = match (frame, &args.jacobian_out) {
        (Some(_), Some(path)) => Some(npy::Writer::<f64>::create(path, &[n, 6, dof])?),
        _ => None,
    };
    let block = args.block.rows(dof + 16 + if frame.is_some() { 6 * dof } else { 0 });
    stream::blocks(
        n,
        block,
        |first| {
            let rows = input.read(block)?;
            let at = |e: Error| e.in_file(first, &[("q", &name)]);
            chain.check_rows(&rows, &name, !args.ignore_limits).map_err(at)?;
            let q = Joints::new(rows, dof)?;
            Ok(match frame {
                Some(frame) => {
                    let (poses, jacobians) = robot.jacobian(&q, frame).map_err(at)?;
                    (poses, Some(jacobians))
                }
                None => (robot.fk(&q).map_err(at)?, None),
            })
        },
        |(poses, jacobians)| {
            if let (Some(out), Some(j)) = (&mut jacobians_out, jacobians) {
                out.write(j.as_slice())?;
            }
            poses_out.write(poses.as_slice())
        },
    )?;
    // Both files, or (on an error above, when the writers are dropped) neither.
    if let Some(out) = jacobians_out {
        out.finish()?;
    }
    poses_out.finish()
}

/// `fk --frames` (or a whole tree): the poses of the frames, and their Jacobians, streamed as
/// [`run`] streams a chain's.
fn run_tree(args: &FkArgs, tree: &Tree) -> Result<()> {
    let Some(spec) = args.frames.as_deref() else {
        return Err(Error::Usage(format!(
            "'{}' is a whole tree (leaves: {}): name --frames all|LINK,LINK,...{}",
            tree.name(),
            tree.leaves().join(", "),
            if tree.base() == screwbatch::model::Base::Fixed { " or a --tip" } else { "" }
        )));
    };
    let frames = tree.select_frames(spec)?;
    let (nq, nv, f) = (tree.nq(), tree.nv(), frames.len());
    let mut input = npy::RowReader::open(&args.q)?;
    let what = format!("configurations ({nq} coordinates, in `info`'s order)");
    let (n, _) = input.expect_2d(&what, Some(nq))?;
    let name = args.q.display().to_string();
    let robot = TreeRobot::new(tree, &super::open(args.backend, &args.gpu, input.dtype())?)?;
    let frame = args.jacobian;
    let mut poses_out = npy::Writer::<f64>::create(&args.out, &[n, f, 4, 4])?;
    let mut jacobians_out = match (frame, &args.jacobian_out) {
        (Some(_), Some(path)) => Some(npy::Writer::<f64>::create(path, &[n, f, 6, nv])?),
        _ => None,
    };
    let block = args.block.rows(nq + f * (16 + if frame.is_some() { 6 * nv } else { 0 }));
    stream::blocks(
        n,
        block,
        |first| {
            let rows = input.read(block)?;
            // Errors name the file's row: the tree's own (a quaternion, a result that is not
            // finite) as well as those [`Error::in_file`] places.
            let files = [("q", name.as_str())];
            let at = |e: Error| TreeRobot::rows_from(e.in_file(first, &files), first, &files);
            tree.check_rows(&rows, &name, !args.ignore_limits).map_err(at)?;
            let q = Joints::new(rows, nq)?;
            Ok(match frame {
                Some(frame) => {
                    let (poses, jacobians) = robot.jacobian(&q, &frames, frame).map_err(at)?;
                    (poses.into_vec(), Some(jacobians.into_vec()))
                }
                None => (robot.fk(&q, &frames).map_err(at)?.into_vec(), None),
            })
        },
        |(poses, jacobians)| {
            if let (Some(out), Some(j)) = (&mut jacobians_out, jacobians) {
                out.write(&j)?;
            }
            poses_out.write(&poses)
        },
    )?;
    if let Some(out) = jacobians_out {
        out.finish()?;
    }
    poses_out.finish()
}
