//! `screwbatch dynamics`: inverse dynamics, mass matrices or forward dynamics of a batch of
//! states read from NPY.

use std::path::{Path, PathBuf};

use clap::Args;

use super::stream::{self, BlockArgs};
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
    #[arg(long, value_parser = super::values::named::<Algorithm>())]
    algo: Algorithm,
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
    /// cpu: the fast f32 SIMD path on every core (in f64, the reference on every core);
    /// cpu-ref: the f64 reference; gpu: the WGSL kernels.
    #[arg(long, value_parser = super::values::named::<Backend>(), default_value = "cpu")]
    backend: Backend,
    /// Gravity in the base frame, m/s², as "gx gy gz": three finite numbers, within f32's range
    /// (3.4e38) on an f32 backend.
    #[arg(long, default_value = "0 0 -9.81", allow_hyphen_values = true)]
    gravity: String,
    #[command(flatten)]
    gpu: GpuArgs,
    #[command(flatten)]
    inertia: InertiaArgs,
    /// Accept configurations outside the joint limits.
    #[arg(long)]
    ignore_limits: bool,
    #[command(flatten)]
    block: BlockArgs,
}

/// An (N, dof) input file, checked against the configurations' N, or none when it is not given
/// (zeros).
fn open_rows(path: Option<&Path>, what: &str, n: usize, dof: usize) -> Result<Option<npy::RowReader>> {
    let Some(path) = path else { return Ok(None) };
    let reader = npy::RowReader::open(path)?;
    let (rows, _) = reader.expect_2d(what, Some(dof))?;
    if rows != n {
        return Err(Error::Shape {
            input: path.display().to_string(),
            message: format!("{rows} rows of {what}, but the configurations have {n}"),
        });
    }
    Ok(Some(reader))
}

/// The next `rows` rows of `input` (zeros without a file), checked finite and named by its file.
fn next_rows(
    input: &mut Option<npy::RowReader>,
    path: Option<&Path>,
    chain: &screwbatch::Chain,
    rows: usize,
) -> Result<Vec<f64>> {
    match (input, path) {
        (Some(input), Some(path)) => {
            let data = input.read(rows)?;
            chain.check_rows(&data, &path.display().to_string(), false)?;
            Ok(data)
        }
        _ => Ok(vec![0.0; rows * chain.dof()]),
    }
}

pub fn run(args: DynamicsArgs) -> Result<()> {
    let inputs = [
        ("--q", Some(&args.q)),
        ("--qd", args.qd.as_ref()),
        ("--qdd", args.qdd.as_ref()),
        ("--tau", args.tau.as_ref()),
    ];
    let inputs: Vec<_> = inputs.iter().filter_map(|(f, p)| Some((*f, p.as_ref()?.as_path()))).collect();
    screwbatch::io::output::distinct(&[("--out", &args.out)], &inputs)?;
    let chain = args.robot.load()?;
    args.inertia.check(&chain)?;
    let gravity = parse_gravity(&args.gravity)?;
    let algo = args.algo;
    let misplaced = match algo {
        Algorithm::Rnea => args.tau.as_ref().map(|_| "--tau (rnea takes --qdd)"),
        Algorithm::Aba => args.qdd.as_ref().map(|_| "--qdd (aba takes --tau)"),
        Algorithm::Crba => [(&args.qd, "--qd"), (&args.qdd, "--qdd"), (&args.tau, "--tau")]
            .into_iter()
            .find_map(|(p, n)| p.as_ref().map(|_| n)),
    };
    if let Some(flag) = misplaced {
        return Err(Error::Usage(format!("--algo {}: {flag} does not apply", algo.name())));
    }
    let dof = chain.dof();
    let mut input = npy::RowReader::open(&args.q)?;
    let what = format!("configurations ({dof} joints, in `info`'s order)");
    let (n, _) = input.expect_2d(&what, Some(dof))?;
    let name = args.q.display().to_string();
    let x_path = match algo {
        Algorithm::Rnea => args.qdd.as_deref(),
        Algorithm::Aba => args.tau.as_deref(),
        Algorithm::Crba => None,
    };
    let x_what = if algo == Algorithm::Aba { "joint torques" } else { "joint accelerations" };
    let mut qd_in = open_rows(args.qd.as_deref(), "joint velocities", n, dof)?;
    let mut x_in = open_rows(x_path, x_what, n, dof)?;
    let robot = Robot::new(&chain, &super::open(args.backend, &args.gpu, input.dtype())?)?;
    let out_shape = match algo {
        Algorithm::Crba => vec![n, dof, dof],
        _ => vec![n, dof],
    };
    let mut out = npy::Writer::<f64>::create(&args.out, &out_shape)?;
    // The library names its inputs q, qd, qdd and tau; errors name the files.
    let x_input = if algo == Algorithm::Aba { "tau" } else { "qdd" };
    let (qd_name, x_name) =
        (args.qd.as_ref().map(|p| p.display().to_string()), x_path.map(|p| p.display().to_string()));
    let mut files = vec![("q", name.as_str())];
    files.extend(qd_name.as_deref().map(|f| ("qd", f)));
    files.extend(x_name.as_deref().map(|f| (x_input, f)));
    let per_row = 3 * dof + algo.out_len(dof);
    let block = args.block.rows(per_row);
    stream::blocks(
        n,
        block,
        |first| {
            let at = |e: Error| e.in_file(first, &files);
            let q = input.read(block)?;
            chain.check_rows(&q, &name, !args.ignore_limits).map_err(at)?;
            let rows = q.len() / dof;
            let q = Joints::new(q, dof)?;
            if algo == Algorithm::Crba {
                return Ok(robot.crba(&q).map_err(at)?.into_vec());
            }
            // Rows of the other files are named by their files, not the quantities.
            let qd = next_rows(&mut qd_in, args.qd.as_deref(), &chain, rows).map_err(at)?;
            let x = next_rows(&mut x_in, x_path, &chain, rows).map_err(at)?;
            let (qd, x) = (Joints::new(qd, dof)?, Joints::new(x, dof)?);
            let result = match algo {
                Algorithm::Rnea => robot.rnea(&q, &qd, &x, &gravity),
                _ => robot.aba(&q, &qd, &x, &gravity),
            };
            Ok(result.map_err(at)?.into_vec())
        },
        |block| out.write(&block),
    )?;
    out.finish()
}
