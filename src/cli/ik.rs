//! `screwbatch ik`: the best of many seeded solves per target pose, read from NPY.

use std::path::PathBuf;

use clap::Args;

use super::{GpuArgs, RobotArgs};
use screwbatch::Result;
use screwbatch::batch::{IkRequest, Robot};
use screwbatch::io::npy;

#[derive(Args)]
pub struct IkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Target tip poses, (N, 4, 4), float64 or float32.
    #[arg(long)]
    targets: PathBuf,
    /// Seeds per target, uniform within the joint limits.
    #[arg(long, default_value_t = 32)]
    seeds: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The best solution per target, float64 (N, dof).
    #[arg(long)]
    out: PathBuf,
    /// Per target, float64 (N, 3): converged (0 or 1), position error (m), orientation error (rad).
    #[arg(long)]
    status_out: Option<PathBuf>,
    /// cpu: the fast f32 SIMD path (5e-6 m, 5e-5 rad); cpu-ref: the f64 reference (1e-10);
    /// gpu: the WGSL kernel.
    #[arg(long, value_enum, default_value = "cpu")]
    backend: super::Backend,
    /// Polish the f32 solutions (cpu, gpu) in f64 on the CPU (to 1e-10).
    #[arg(long)]
    refine: bool,
    #[command(flatten)]
    gpu: GpuArgs,
}

pub fn run(args: IkArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let (targets, dtype) = super::read_poses(&args.targets)?;
    let robot = Robot::new(&chain, &args.backend.open(&args.gpu, dtype)?)?;
    let request = IkRequest { seeds: args.seeds, seed: args.seed, options: None, polish: args.refine };
    let solutions = robot.ik(&targets, &request)?;
    let n = targets.len();
    npy::write(&args.out, &solutions.q.shape(), solutions.q.as_slice())?;
    if let Some(path) = &args.status_out {
        let status: Vec<f64> = (0..n)
            .flat_map(|i| {
                let c = if solutions.converged[i] { 1.0 } else { 0.0 };
                [c, solutions.position_error[i], solutions.orientation_error[i]]
            })
            .collect();
        npy::write(path, &[n, 3], &status)?;
    }
    let converged = solutions.converged.iter().filter(|&&c| c).count();
    println!("{converged}/{n} targets reached with {} seeds each", args.seeds);
    Ok(())
}
