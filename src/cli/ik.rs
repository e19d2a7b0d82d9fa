//! `screwbatch ik`: the best of many seeded solves per target pose, read from NPY.

use std::path::PathBuf;

use clap::Args;

use super::{GpuArgs, RobotArgs};
use screwbatch::Result;
use screwbatch::batch::{Backend, IkRequest, Poses, Robot, TreeIkRequest, TreeRobot};
use screwbatch::io::npy;
use screwbatch::kinematics::tree_ik::FrameWeight;
use screwbatch::model::{Loaded, Tree};

#[derive(Args)]
pub struct IkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Target tip poses, (N, 4, 4), float64 or float32; with --frames, (N, F, 4, 4): every
    /// frame's target of a row, solved together.
    #[arg(long)]
    targets: PathBuf,
    /// The link frames of the whole tree to solve for at once, separated by commas (both feet
    /// and a hand); with a free or planar base the base is part of the solution. Solutions are
    /// (N, nq), in the f64 reference.
    #[arg(long, conflicts_with = "tip")]
    frames: Option<String>,
    /// With --frames, per frame the weights of its position and orientation, "p,o" pairs
    /// separated by spaces ("1,1 1,0": the first frame's pose, the second's position); by
    /// default every frame's whole pose.
    #[arg(long, requires = "frames", allow_hyphen_values = true)]
    weights: Option<String>,
    /// Seeds per target, uniform within the joint limits: 1 to 4294967296 (2^32), and at most
    /// 2^32 in all (targets times seeds).
    #[arg(long, allow_negative_numbers = true, default_value_t = IkRequest::default().seeds, value_parser = super::values::whole_usize(1, 1 << 32))]
    seeds: usize,
    /// The seeds' seed: any whole number from 0 to 2^64 − 1.
    #[arg(long, allow_negative_numbers = true, default_value_t = IkRequest::default().seed, value_parser = super::values::any_whole)]
    seed: u64,
    /// The best solution per target, float64 (N, dof).
    #[arg(long)]
    out: PathBuf,
    /// Per target, float64 (N, 3): converged (0 or 1), position error (m), orientation error (rad).
    #[arg(long)]
    status_out: Option<PathBuf>,
    /// cpu: the fast f32 SIMD path (5e-6 m, 5e-5 rad; in f64, the reference on every core);
    /// cpu-ref: the f64 reference (1e-10); gpu: the WGSL kernel.
    #[arg(long, value_parser = super::values::named::<super::Backend>(), default_value = "cpu")]
    backend: super::Backend,
    /// Polish the f32 solutions (cpu, gpu) in f64 on the CPU (to 1e-10).
    #[arg(long)]
    refine: bool,
    #[command(flatten)]
    gpu: GpuArgs,
    #[command(flatten)]
    block: super::stream::BlockArgs,
}

pub fn run(args: IkArgs) -> Result<()> {
    let mut outputs = vec![("--out", args.out.as_path())];
    outputs.extend(args.status_out.as_deref().map(|p| ("--status-out", p)));
    screwbatch::io::output::distinct(&outputs, &[("--targets", &args.targets)])?;
    let chain = match args.robot.load_model(args.frames.is_some())? {
        Loaded::Chain(chain) => chain,
        Loaded::Tree(tree) => return run_tree(&args, &tree),
    };
    // The targets are streamed a block at a time ([`super::stream`]), as `fk` streams its input:
    // each target's seeds are those of its index in the file, so the blocks change no solution.
    let mut input = npy::RowReader::open(&args.targets)?;
    let n = input.expect_items("target poses", &[4, 4])?;
    let name = args.targets.display().to_string();
    let dof = chain.dof();
    // Both files, or (on an error, when the writers are dropped) neither: a path that cannot be
    // written is refused before the solve.
    let mut q_out = npy::Writer::<f64>::create(&args.out, &[n, dof])?;
    let status_out = args.status_out.as_deref().map(|path| npy::Writer::<f64>::create(path, &[n, 3]));
    let mut status_out = status_out.transpose()?;
    let robot = Robot::new(&chain, &super::open(args.backend, &args.gpu, input.dtype())?)?;
    let request =
        IkRequest { seeds: args.seeds, seed: args.seed, polish: args.refine, ..IkRequest::default() };
    screwbatch::kinematics::ik::check_seed_pairs(n as u64, args.seeds)?;
    let mut converged = 0;
    super::stream::blocks(
        n,
        args.block.rows(16 + dof + 3),
        |first| {
            let targets = Poses::new(input.read(args.block.rows(16 + dof + 3))?)?;
            targets.check_rigid_from(&name, first)?;
            robot.ik_from(&targets, first, &request)
        },
        |solutions| {
            converged += solutions.converged.iter().filter(|&&c| c).count();
            q_out.write(solutions.q.as_slice())?;
            if let Some(out) = &mut status_out {
                out.write(&status_rows(&solutions))?;
            }
            Ok(())
        },
    )?;
    if let Some(out) = status_out {
        out.finish()?;
    }
    q_out.finish()?;
    say!("{converged}/{n} targets reached with {} seeds each", args.seeds);
    Ok(())
}

/// `--weights`: one "p,o" pair per frame.
fn weights(text: &str, frames: usize) -> Result<Vec<FrameWeight>> {
    let bad = |message: String| screwbatch::Error::Usage(format!("--weights '{text}': {message}"));
    let pairs: Vec<&str> = text.split_whitespace().collect();
    if pairs.len() != frames {
        return Err(bad(format!("{} pairs for {frames} frames: give one \"p,o\" per frame", pairs.len())));
    }
    pairs
        .iter()
        .map(|pair| {
            let (p, o) = pair.split_once(',').ok_or_else(|| bad(format!("'{pair}' is not \"p,o\"")))?;
            let number = |x: &str| x.trim().parse::<f64>().map_err(|_| bad(format!("'{x}' is not a number")));
            Ok(FrameWeight { position: number(p)?, orientation: number(o)? })
        })
        .collect()
}

/// `ik --frames` (or a whole tree): every row's targets of the frames at once, streamed as
/// [`run`] streams a chain's, each row with the seeds of its index in the file.
fn run_tree(args: &IkArgs, tree: &Tree) -> Result<()> {
    let Some(spec) = args.frames.as_deref() else {
        return Err(screwbatch::Error::Usage(format!(
            "'{}' is a whole tree (leaves: {}): name the --frames to solve for",
            tree.name(),
            tree.leaves().join(", ")
        )));
    };
    if args.refine {
        return Err(screwbatch::Error::Usage(
            "--refine: a tree's solves are the f64 reference's already".into(),
        ));
    }
    let frames = tree.select_frames(spec)?;
    let f = frames.len();
    let request = TreeIkRequest {
        seeds: args.seeds,
        seed: args.seed,
        weights: args.weights.as_deref().map(|w| weights(w, f)).transpose()?.unwrap_or_default(),
        ..TreeIkRequest::default()
    };
    let mut input = npy::RowReader::open(&args.targets)?;
    let n = input.expect_items(&format!("target poses of {f} frames"), &[f, 4, 4])?;
    let name = args.targets.display().to_string();
    let nq = tree.nq();
    let robot = TreeRobot::new(tree, &Backend::Reference)?;
    screwbatch::kinematics::ik::check_seed_pairs(n as u64, args.seeds)?;
    // The request checked once, before any output is made or target read (whatever N, 0
    // included): its weights, seeds and frames, on an empty batch.
    robot.ik(&frames, &Poses::<f64>::new(Vec::new())?, &request)?;
    let mut q_out = npy::Writer::<f64>::create(&args.out, &[n, nq])?;
    let status_out = args.status_out.as_deref().map(|path| npy::Writer::<f64>::create(path, &[n, 3]));
    let mut status_out = status_out.transpose()?;
    let block = args.block.rows(16 * f + nq + 3);
    let files = [("targets", name.as_str())];
    let mut converged = 0;
    super::stream::blocks(
        n,
        block,
        |first| {
            let targets = Poses::new(input.read(block)?)?;
            let request = TreeIkRequest { first, ..request.clone() };
            robot
                .ik(&frames, &targets, &request)
                .map_err(|e| TreeRobot::rows_from(e.in_file(first, &files), first, &files))
        },
        |solutions| {
            converged += solutions.converged.iter().filter(|&&c| c).count();
            q_out.write(solutions.q.as_slice())?;
            if let Some(out) = &mut status_out {
                out.write(&status_rows(&solutions))?;
            }
            Ok(())
        },
    )?;
    if let Some(out) = status_out {
        out.finish()?;
    }
    q_out.finish()?;
    say!("{converged}/{n} targets reached with {} seeds each, {f} frames at once", args.seeds);
    Ok(())
}

/// `--status-out`'s rows: per target, converged (0 or 1), position error (m), orientation error
/// (rad).
fn status_rows<T: screwbatch::layout::Real>(solutions: &screwbatch::batch::IkSolutions<T>) -> Vec<f64> {
    (0..solutions.len())
        .flat_map(|i| {
            let c = if solutions.converged[i] { 1.0 } else { 0.0 };
            [c, solutions.position_error[i], solutions.orientation_error[i]]
        })
        .collect()
}
