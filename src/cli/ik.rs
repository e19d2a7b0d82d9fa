//! `screwbatch ik`: the best of many seeded solves per target pose, read from NPY.

use std::path::PathBuf;

use clap::Args;

use super::{Backend, GpuArgs, RobotArgs};
use screwbatch::gpu::ik::{GpuIkOptions, solve_batch as gpu_solve};
use screwbatch::gpu::{GpuChain, Precision};
use screwbatch::io::npy;
use screwbatch::kinematics::ik::{IkOptions, IkSolution, better, solve, solve_batch};
use screwbatch::lie::Pose;
use screwbatch::{Error, Result};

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

/// Reads (N, 4, 4) poses, refusing a row that is not a rigid transform; and their dtype.
fn read_targets(path: &std::path::Path) -> Result<(Vec<Pose>, npy::Dtype)> {
    let a = npy::read(path)?;
    let bad = |message: String| Error::Shape { input: path.display().to_string(), message };
    if a.shape.len() != 3 || a.shape[1] != 4 || a.shape[2] != 4 {
        return Err(bad(format!("shape {:?}, expected (N, 4, 4) target poses", a.shape)));
    }
    a.data
        .chunks_exact(16)
        .enumerate()
        .map(|(i, m)| {
            if let Some(k) = m.iter().position(|x| !x.is_finite()) {
                return Err(bad(format!("target {i}: entry ({}, {}) is {}, not finite", k / 4, k % 4, m[k])));
            }
            let h = nalgebra::Matrix4::from_row_slice(m);
            let r = h.fixed_view::<3, 3>(0, 0).into_owned();
            let last = [m[12], m[13], m[14], m[15]];
            if !screwbatch::lie::so3::is_rotation(&r, 1e-6) {
                return Err(bad(format!(
                    "target {i}: the rotation block is not a rotation (RᵀR ≠ 1 or det R ≠ 1)"
                )));
            }
            if last.iter().zip([0.0, 0.0, 0.0, 1.0]).any(|(a, b)| (a - b).abs() > 1e-9) {
                return Err(bad(format!("target {i}: the last row is {last:?}, not [0, 0, 0, 1]")));
            }
            Ok(Pose::from_matrix(&h))
        })
        .collect::<Result<Vec<Pose>>>()
        .map(|t| (t, a.dtype))
}

pub fn run(args: IkArgs) -> Result<()> {
    let chain = args.robot.load()?;
    if args.seeds == 0 {
        return Err(Error::Unsupported("--seeds 0: give at least one seed per target".into()));
    }
    let (targets, dtype) = read_targets(&args.targets)?;
    let f64_asked = args.gpu.precision_for(dtype) == Precision::F64;
    let found: Vec<IkSolution> = match args.backend {
        // f64 on the CPU is the reference on every core: never the f32 fast path.
        Backend::CpuRef => solve_batch(&chain, &targets, args.seeds, args.seed, &IkOptions::f64())?,
        Backend::Cpu if f64_asked => solve_batch(&chain, &targets, args.seeds, args.seed, &IkOptions::f64())?,
        Backend::Cpu => {
            screwbatch::fast::ik::solve_batch(&chain, &targets, args.seeds, args.seed, &IkOptions::f32())?
        }
        Backend::Gpu => {
            let ctx = args.gpu.context()?;
            let precision = args.gpu.gpu_precision(&ctx, dtype);
            let gc = GpuChain::new(&ctx, &chain, precision)?;
            gpu_solve(&ctx, &gc, &targets, args.seeds, args.seed, &GpuIkOptions::for_precision(precision))?
        }
    };
    let solutions: Vec<IkSolution> = if args.refine && args.backend != Backend::CpuRef {
        use rayon::prelude::*;
        found
            .par_iter()
            .zip(&targets)
            .map(|(s, t)| {
                let polished = solve(&chain, t, &s.q, &IkOptions::f64());
                better(s, &polished).clone()
            })
            .collect()
    } else {
        found
    };
    let dof = chain.dof();
    let n = targets.len();
    let q: Vec<f64> = solutions.iter().flat_map(|s| s.q.iter().copied()).collect();
    npy::write(&args.out, &[n, dof], &q)?;
    if let Some(path) = &args.status_out {
        let status: Vec<f64> = solutions
            .iter()
            .flat_map(|s| [if s.converged { 1.0 } else { 0.0 }, s.position_error, s.orientation_error])
            .collect();
        npy::write(path, &[n, 3], &status)?;
    }
    let converged = solutions.iter().filter(|s| s.converged).count();
    println!("{converged}/{n} targets reached with {} seeds each", args.seeds);
    Ok(())
}
