//! `screwbatch ik`: the best of many seeded solves per target pose, read from NPY.

use std::path::PathBuf;

use clap::Args;

use super::{GpuArgs, RobotArgs};
use screwbatch::Result;
use screwbatch::batch::{IkRequest, Poses, Robot};
use screwbatch::io::npy;

#[derive(Args)]
pub struct IkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Target tip poses, (N, 4, 4), float64 or float32.
    #[arg(long)]
    targets: PathBuf,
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
    let chain = args.robot.load()?;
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
                let status: Vec<f64> = (0..solutions.len())
                    .flat_map(|i| {
                        let c = if solutions.converged[i] { 1.0 } else { 0.0 };
                        [c, solutions.position_error[i], solutions.orientation_error[i]]
                    })
                    .collect();
                out.write(&status)?;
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
