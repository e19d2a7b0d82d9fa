//! `screwbatch dynamics`: inverse dynamics, mass matrices or forward dynamics of a batch of
//! states read from NPY.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::{Backend, GpuArgs, InertiaArgs, RobotArgs, parse_gravity};
use screwbatch::batch::{Joints, Robot};
use screwbatch::dynamics::Algorithm;
use screwbatch::io::npy;
use screwbatch::{Error, Result};

#[derive(Args)]
pub struct DynamicsArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// rnea: τ from (q, q̇, q̈); crba: the mass matrix M(q); aba: q̈ from (q, q̇, τ).
    #[arg(long, value_enum)]
    algo: Algo,
    /// Configurations, (N, dof), float64 or float32, joints in `info` order.
    #[arg(long)]
    q: PathBuf,
    /// Joint velocities, (N, dof); zero without it.
    #[arg(long)]
    qd: Option<PathBuf>,
    /// Joint accelerations for rnea, (N, dof); zero without it.
    #[arg(long, conflicts_with = "tau")]
    qdd: Option<PathBuf>,
    /// Joint torques (forces for prismatic joints) for aba, (N, dof); zero without it.
    #[arg(long)]
    tau: Option<PathBuf>,
    /// Out, float64: τ (N, dof) for rnea, M (N, dof, dof) for crba, q̈ (N, dof) for aba.
    #[arg(long)]
    out: PathBuf,
    /// cpu: the fast f32 SIMD path on every core; cpu-ref: the f64 reference; gpu: the WGSL
    /// kernels.
    #[arg(long, value_enum, default_value = "cpu")]
    backend: Backend,
    /// Gravity in the base frame, m/s², as "gx gy gz".
    #[arg(long, default_value = "0 0 -9.81", allow_hyphen_values = true)]
    gravity: String,
    #[command(flatten)]
    gpu: GpuArgs,
    #[command(flatten)]
    inertia: InertiaArgs,
    /// Accept configurations outside the joint limits.
    #[arg(long)]
    ignore_limits: bool,
}

#[derive(ValueEnum, Clone, Copy)]
enum Algo {
    Rnea,
    Crba,
    Aba,
}

/// An (N, dof) input, or zeros when it is not given.
fn read_rows(path: Option<&Path>, what: &str, n: usize, dof: usize) -> Result<Vec<f64>> {
    let Some(path) = path else { return Ok(vec![0.0; n * dof]) };
    let a = npy::read(path)?;
    let (rows, _) = a.expect_2d(path, what, Some(dof))?;
    if rows != n {
        return Err(Error::Shape {
            input: path.display().to_string(),
            message: format!("{rows} rows of {what}, but the configurations have {n}"),
        });
    }
    Ok(a.data)
}

pub fn run(args: DynamicsArgs) -> Result<()> {
    let chain = args.robot.load()?;
    args.inertia.check(&chain)?;
    let gravity = parse_gravity(&args.gravity)?;
    let algo = match args.algo {
        Algo::Rnea => Algorithm::Rnea,
        Algo::Crba => Algorithm::Crba,
        Algo::Aba => Algorithm::Aba,
    };
    let misplaced = match algo {
        Algorithm::Rnea => args.tau.as_ref().map(|_| "--tau (rnea takes --qdd)"),
        Algorithm::Aba => args.qdd.as_ref().map(|_| "--qdd (aba takes --tau)"),
        Algorithm::Crba => [(&args.qd, "--qd"), (&args.qdd, "--qdd"), (&args.tau, "--tau")]
            .into_iter()
            .find_map(|(p, n)| p.as_ref().map(|_| n)),
    };
    if let Some(flag) = misplaced {
        return Err(Error::Unsupported(format!("--algo {}: {flag} does not apply", algo.name())));
    }
    let dof = chain.dof();
    let input = npy::read(&args.q)?;
    let what = format!("configurations ({dof} joints, in `info`'s order)");
    let (n, _) = input.expect_2d(&args.q, &what, Some(dof))?;
    let name = args.q.display().to_string();
    chain.check_rows(&input.data, &name, !args.ignore_limits)?;
    let qd = read_rows(args.qd.as_deref(), "joint velocities", n, dof)?;
    let x = match algo {
        Algorithm::Rnea => read_rows(args.qdd.as_deref(), "joint accelerations", n, dof)?,
        Algorithm::Aba => read_rows(args.tau.as_deref(), "joint torques", n, dof)?,
        Algorithm::Crba => Vec::new(),
    };
    // Name the files, not the quantities, in errors about rows.
    for (path, data) in [(&args.qd, &qd), (if algo == Algorithm::Aba { &args.tau } else { &args.qdd }, &x)] {
        if let Some(path) = path {
            chain.check_rows(data, &path.display().to_string(), false)?;
        }
    }
    let robot = Robot::new(&chain, &args.backend.open(&args.gpu, input.dtype)?)?;
    let (q, qd) = (Joints::new(input.data, dof)?, Joints::new(qd, dof)?);
    match algo {
        Algorithm::Rnea => write(&args.out, robot.rnea(&q, &qd, &Joints::new(x, dof)?, &gravity)?),
        Algorithm::Aba => write(&args.out, robot.aba(&q, &qd, &Joints::new(x, dof)?, &gravity)?),
        Algorithm::Crba => {
            let m = robot.crba(&q)?;
            npy::write(&args.out, &m.shape(), m.as_slice())
        }
    }
}

fn write(path: &Path, x: Joints) -> Result<()> {
    npy::write(path, &x.shape(), x.as_slice())
}
