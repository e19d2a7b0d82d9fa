//! `screwbatch dynamics`: inverse dynamics, mass matrices or forward dynamics of a batch of
//! states read from NPY.

use std::path::{Path, PathBuf};

use clap::Args;

mod constrained;

use super::stream::{self, BlockArgs};
use super::{Backend, GpuArgs, InertiaArgs, RobotArgs, parse_gravity};
use screwbatch::batch::{Joints, Robot, TreeRobot};
use screwbatch::dynamics::Algorithm;
use screwbatch::io::npy;
use screwbatch::model::{Loaded, Tree};
use screwbatch::{Error, Result};

#[derive(Args)]
pub struct DynamicsArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// rnea: τ from (q, q̇, q̈); crba: the mass matrix M(q); aba: q̈ from (q, q̇, τ);
    /// constrained-aba: q̈ from (q, q̇, τ) with the tool (or on a whole tree, each --tool link)
    /// held by the ideal contact of its --constraint.
    #[arg(long, value_parser = super::values::named::<DynamicsAlgo>())]
    algo: DynamicsAlgo,
    /// For constrained-aba: a contact's wrench bases Z, (N, k, 6), or (1, k, 6) for every
    /// configuration: k ≤ 6 wrenches (m, f), in world-aligned axes at the tool's origin, that
    /// span the contact's forces. The tool's twists T with Z T = 0 are the motions it allows.
    /// On a whole tree, one per --tool, in the same order.
    #[arg(long)]
    constraint: Vec<PathBuf>,
    /// For constrained-aba on a whole tree: the link a contact holds, one per --constraint (a
    /// quadruped's four feet are four of each).
    #[arg(long)]
    tool: Vec<String>,
    /// For constrained-aba: where to write λ, (N, Σk) float64, the contacts' in order; contact
    /// c pushes its link with the wrench Z_cᵀ λ_c.
    #[arg(long)]
    lambda_out: Option<PathBuf>,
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
    /// Out, float64: τ (N, dof) for rnea, M (N, dof, dof) for crba, q̈ (N, dof) for aba. On a
    /// whole tree, q is (N, nq) and the others (N, nv); with a free base, rnea's first six are
    /// the wrench the base needs, in the root frame, (m, f).
    #[arg(long)]
    out: PathBuf,
    /// External wrenches on the links of the whole tree for rnea and aba, (N, links, 6): one
    /// (m, f) per link of `info`'s frames, in that link's own frame, applied to it.
    #[arg(long, conflicts_with = "tip")]
    fext: Option<PathBuf>,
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

/// `--algo`: one of the chain's algorithms, or the forward dynamics under an ideal contact
/// (section 2.3.3), which runs on a chain alone.
#[derive(Clone, Copy, Debug, PartialEq)]
enum DynamicsAlgo {
    Plain(Algorithm),
    ConstrainedAba,
}

impl screwbatch::names::Named for DynamicsAlgo {
    const KIND: &'static str = "algorithms";
    const ARGUMENT: &'static str = "algorithm";
    fn all() -> &'static [Self] {
        &[
            DynamicsAlgo::Plain(Algorithm::Rnea),
            DynamicsAlgo::Plain(Algorithm::Crba),
            DynamicsAlgo::Plain(Algorithm::Aba),
            DynamicsAlgo::ConstrainedAba,
        ]
    }
    fn name(self) -> &'static str {
        match self {
            DynamicsAlgo::Plain(a) => a.name(),
            DynamicsAlgo::ConstrainedAba => "constrained-aba",
        }
    }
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
        ("--fext", args.fext.as_ref()),
    ];
    let inputs: Vec<_> = inputs.iter().filter_map(|(f, p)| Some((*f, p.as_ref()?.as_path()))).collect();
    let gravity = parse_gravity(&args.gravity)?;
    let algo = match args.algo {
        DynamicsAlgo::Plain(algo) => algo,
        DynamicsAlgo::ConstrainedAba => return constrained::run(&args, &gravity),
    };
    screwbatch::io::output::distinct(&[("--out", &args.out)], &inputs)?;
    misplaced(&args, algo)?;
    let chain = match args.robot.load_model(args.fext.is_some())? {
        Loaded::Chain(chain) => chain,
        Loaded::Tree(tree) => return run_tree(&args, &tree, &gravity),
    };
    args.inertia.check(&chain)?;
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

/// Refuses a flag that `--algo` does not take.
fn misplaced(args: &DynamicsArgs, algo: Algorithm) -> Result<()> {
    let contact = [
        (!args.constraint.is_empty(), "--constraint"),
        (!args.tool.is_empty(), "--tool"),
        (args.lambda_out.is_some(), "--lambda-out"),
    ]
    .into_iter()
    .find_map(|(given, n)| given.then_some(n));
    if let Some(flag) = contact {
        return Err(Error::Usage(format!(
            "--algo {}: {flag} applies to --algo constrained-aba",
            algo.name()
        )));
    }
    let misplaced = match algo {
        Algorithm::Rnea => args.tau.as_ref().map(|_| "--tau (rnea takes --qdd)"),
        Algorithm::Aba => args.qdd.as_ref().map(|_| "--qdd (aba takes --tau)"),
        Algorithm::Crba => [(&args.qd, "--qd"), (&args.qdd, "--qdd"), (&args.tau, "--tau")]
            .into_iter()
            .find_map(|(p, n)| p.as_ref().map(|_| n)),
    };
    let misplaced = misplaced.or(match (algo, &args.fext) {
        (Algorithm::Crba, Some(_)) => Some("--fext"),
        _ => None,
    });
    match misplaced {
        Some(flag) => Err(Error::Usage(format!("--algo {}: {flag} does not apply", algo.name()))),
        None => Ok(()),
    }
}

/// The next rows of `input` (zeros without a file), `width` each, checked finite and named by
/// its file and the row in it (the block's first is the file's row `first`); `column` names a
/// value of a row.
fn next_values(
    input: &mut Option<npy::RowReader>,
    path: Option<&Path>,
    (rows, first): (usize, usize),
    width: usize,
    column: &dyn Fn(usize) -> String,
) -> Result<Vec<f64>> {
    match (input, path) {
        (Some(input), Some(path)) => {
            let data = input.read(rows)?;
            if let Some(k) = data.iter().position(|x| !x.is_finite()) {
                return Err(Error::Shape {
                    input: path.display().to_string(),
                    message: format!(
                        "row {}, {}: {} is not finite",
                        first + k / width,
                        column(k % width),
                        data[k]
                    ),
                });
            }
            Ok(data)
        }
        _ => Ok(vec![0.0; rows * width]),
    }
}

/// `--strict-inertia` on a whole tree: its first inertia note refused; else its notes warned of.
fn check_tree_inertias(args: &DynamicsArgs, tree: &Tree) -> Result<()> {
    if args.inertia.strict_inertia
        && let Some(n) = tree.inertia_notes().first()
    {
        return Err(Error::Inertia {
            source_name: tree.name().into(),
            link: n.link.clone(),
            problem: n.problem.clone(),
            strict: true,
        });
    }
    for n in tree.inertia_notes().iter().filter(|n| !n.fatal) {
        tell!("warning: {}: {n} (used as given; --strict-inertia refuses it)", tree.name());
    }
    Ok(())
}

/// The dynamics of a whole tree on its base, streamed as [`run`] streams a chain's.
fn run_tree(args: &DynamicsArgs, tree: &Tree, gravity: &nalgebra::Vector3<f64>) -> Result<()> {
    let DynamicsAlgo::Plain(algo) = args.algo else {
        unreachable!("constrained-aba runs in constrained::run")
    };
    check_tree_inertias(args, tree)?;
    let (nq, nv, links) = (tree.nq(), tree.nv(), tree.frames().len());
    let mut input = npy::RowReader::open(&args.q)?;
    let (n, _) =
        input.expect_2d(&format!("configurations ({nq} coordinates, in `info`'s order)"), Some(nq))?;
    let name = args.q.display().to_string();
    let x_path = match algo {
        Algorithm::Rnea => args.qdd.as_deref(),
        Algorithm::Aba => args.tau.as_deref(),
        Algorithm::Crba => None,
    };
    let x_what = if algo == Algorithm::Aba { "forces" } else { "accelerations" };
    let mut qd_in = open_rows(args.qd.as_deref(), &format!("velocities ({nv})"), n, nv)?;
    let mut x_in = open_rows(x_path, &format!("{x_what} ({nv})"), n, nv)?;
    let mut fext_in = match args.fext.as_deref() {
        None => None,
        Some(path) => {
            let reader = npy::RowReader::open(path)?;
            let rows = reader.expect_items(
                &format!("external wrenches, (m, f) on each of the {links} links"),
                &[links, 6],
            )?;
            if rows != n {
                return Err(Error::Shape {
                    input: path.display().to_string(),
                    message: format!("{rows} rows of external wrenches, but the configurations have {n}"),
                });
            }
            Some(reader)
        }
    };
    let robot = TreeRobot::new(tree, &super::open(args.backend, &args.gpu, input.dtype())?)?;
    let out_shape = match algo {
        Algorithm::Crba => vec![n, nv, nv],
        _ => vec![n, nv],
    };
    let mut out = npy::Writer::<f64>::create(&args.out, &out_shape)?;
    let x_input = if algo == Algorithm::Aba { "tau" } else { "a" };
    let names: Vec<(&str, String)> = [
        ("q", Some(&args.q)),
        ("v", args.qd.as_ref()),
        (x_input, x_path.map(|p| p.to_path_buf()).as_ref()),
        ("fext", args.fext.as_ref()),
    ]
    .into_iter()
    .filter_map(|(k, p)| Some((k, p?.display().to_string())))
    .collect();
    let files: Vec<(&str, &str)> = names.iter().map(|(k, p)| (*k, p.as_str())).collect();
    let block = args.block.rows(nq + 2 * nv + 6 * links + algo.out_len(nv));
    // A value of v (or v̇, τ) by its joint, one of fext by its link and component (the model's
    // names, as the library's checks give them).
    let velocity = |c: usize| tree.velocity_name(c);
    let wrench = |c: usize| tree.wrench_name(c);
    stream::blocks(
        n,
        block,
        |first| {
            // Errors name the files' rows: the tree's own (a quaternion, a singular mass matrix,
            // a result that is not finite) as well as those [`Error::in_file`] places.
            let at = |e: Error| TreeRobot::rows_from(e.in_file(first, &files), first, &files);
            let q = input.read(block)?;
            tree.check_rows(&q, &name, !args.ignore_limits).map_err(at)?;
            let rows = q.len() / nq;
            let q = Joints::new(q, nq)?;
            if algo == Algorithm::Crba {
                return Ok(robot.crba(&q).map_err(at)?.into_vec());
            }
            let v = next_values(&mut qd_in, args.qd.as_deref(), (rows, first), nv, &velocity)?;
            let x = next_values(&mut x_in, x_path, (rows, first), nv, &velocity)?;
            let (v, x) = (Joints::new(v, nv)?, Joints::new(x, nv)?);
            let fext = match &mut fext_in {
                None => None,
                some => Some(Joints::new(
                    next_values(some, args.fext.as_deref(), (rows, first), 6 * links, &wrench)?,
                    6 * links,
                )?),
            };
            let result = match algo {
                Algorithm::Rnea => robot.rnea(&q, &v, &x, gravity, fext.as_ref()),
                _ => robot.aba(&q, &v, &x, gravity, fext.as_ref()),
            };
            Ok(result.map_err(at)?.into_vec())
        },
        |block| out.write(&block),
    )?;
    out.finish()
}
