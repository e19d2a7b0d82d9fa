//! `dynamics --algo constrained-aba`: the forward dynamics with ideal contacts (section 2.3.3),
//! on a chain's tool or on links of a whole tree (`--tool`, one per `--constraint`), streamed
//! block by block as the other algorithms: q̈ to `--out`, λ to `--lambda-out` where it is given.

use std::path::Path;

use super::{DynamicsArgs, check_tree_inertias, next_rows, next_values, open_rows};
use crate::cli::stream;
use screwbatch::batch::{Joints, Robot, TreeRobot, WrenchBases};
use screwbatch::io::npy;
use screwbatch::model::{Chain, Loaded, Tree};
use screwbatch::{Error, Result};

/// One contact's wrench bases from its file: `(N, k, 6)` read block by block, or `(1, k, 6)`
/// read once for every row.
struct ContactFile<'a> {
    path: &'a Path,
    k: usize,
    reader: Option<npy::RowReader>,
    one: Option<WrenchBases>,
}

impl<'a> ContactFile<'a> {
    /// The file at `path`, for `n` configurations.
    fn open(path: &'a Path, n: usize) -> Result<Self> {
        let reader = npy::RowReader::open(path)?;
        let shape = reader.shape().to_vec();
        let z_shape = |message: String| Error::Shape { input: path.display().to_string(), message };
        let k = match shape.as_slice() {
            [rows, k, 6] if (1..=6).contains(k) && (*rows == n || *rows == 1) => *k,
            [rows, _, 6] if *rows != n && *rows != 1 => {
                return Err(z_shape(format!(
                    "{rows} contacts, but the configurations have {n}: give one, or one per row"
                )));
            }
            _ => {
                return Err(z_shape(format!(
                    "shape {shape:?}, expected (N, k, 6): k from 1 to 6 wrench bases (m, f) per row"
                )));
            }
        };
        let mut file = Self { path, k, reader: Some(reader), one: None };
        if shape[0] == 1 && n != 1 {
            file.one = Some(file.read(1, 0)?);
        }
        Ok(file)
    }

    /// The bases of the block of `rows` rows from the file's row `first`.
    fn block(&mut self, rows: usize, first: usize) -> Result<WrenchBases> {
        match &self.one {
            Some(z) => Ok(z.clone()),
            None => self.read(rows, first),
        }
    }

    /// The next `rows` rows, each value checked finite and named by its wrench and entry.
    fn read(&mut self, rows: usize, first: usize) -> Result<WrenchBases> {
        let entry = |c: usize| format!("wrench {}, entry {}", c / 6, c % 6);
        WrenchBases::new(
            next_values(&mut self.reader, Some(self.path), (rows, first), 6 * self.k, &entry)?,
            self.k,
        )
    }
}

pub(super) fn run(args: &DynamicsArgs, gravity: &nalgebra::Vector3<f64>) -> Result<()> {
    let usage = |m: &str| Err(Error::Usage(format!("--algo constrained-aba: {m}")));
    if args.qdd.is_some() {
        return usage("--qdd does not apply (it takes --tau)");
    }
    if args.fext.is_some() {
        return usage("--fext does not apply (the contacts are --constraint)");
    }
    if args.constraint.is_empty() {
        return usage("give --constraint Z.npy, the contact's wrench bases, (N, k, 6)");
    }
    let mut outputs = vec![("--out", args.out.as_path())];
    outputs.extend(args.lambda_out.as_deref().map(|p| ("--lambda-out", p)));
    let inputs = [("--q", Some(&args.q)), ("--qd", args.qd.as_ref()), ("--tau", args.tau.as_ref())];
    let mut inputs: Vec<_> = inputs.iter().filter_map(|(f, p)| Some((*f, p.as_ref()?.as_path()))).collect();
    inputs.extend(args.constraint.iter().map(|p| ("--constraint", p.as_path())));
    screwbatch::io::output::distinct(&outputs, &inputs)?;
    match args.robot.load_model(false)? {
        Loaded::Chain(chain) => {
            if !args.tool.is_empty() {
                return usage(&format!(
                    "--tool names links of a whole tree; on the chain to '{}' the contact holds that tip",
                    chain.tip_link()
                ));
            }
            if args.constraint.len() != 1 {
                return usage(
                    "a chain's tool takes one --constraint (several contacts are for a whole tree's --tool links)",
                );
            }
            on_chain(args, &chain, gravity)
        }
        Loaded::Tree(tree) => {
            if args.tool.len() != args.constraint.len() {
                return usage(&format!(
                    "'{}' loads as a whole tree: give one --tool LINK per --constraint, the link each contact holds ({} --tool, {} --constraint)",
                    tree.name(),
                    args.tool.len(),
                    args.constraint.len()
                ));
            }
            on_tree(args, &tree, gravity)
        }
    }
}

/// The writers of q̈ (`width` per row) and, where it is asked for, of λ (`k` per row).
fn writers(
    args: &DynamicsArgs,
    n: usize,
    width: usize,
    k: usize,
) -> Result<(npy::Writer<f64>, Option<npy::Writer<f64>>)> {
    let out = npy::Writer::<f64>::create(&args.out, &[n, width])?;
    let lambda = match &args.lambda_out {
        Some(path) => Some(npy::Writer::<f64>::create(path, &[n, k])?),
        None => None,
    };
    Ok((out, lambda))
}

/// Streams `solve(first)`'s blocks of (q̈, λ) into the writers: both files, or (on an error,
/// when the writers are dropped) neither.
fn stream_out(
    n: usize,
    block: usize,
    (mut out, mut lambda_out): (npy::Writer<f64>, Option<npy::Writer<f64>>),
    solve: impl FnMut(usize) -> Result<(Vec<f64>, Vec<f64>)> + Send,
) -> Result<()> {
    stream::blocks(n, block, solve, |(qdd, lambda)| {
        if let Some(l) = &mut lambda_out {
            l.write(&lambda)?;
        }
        out.write(&qdd)
    })?;
    if let Some(l) = lambda_out {
        l.finish()?;
    }
    out.finish()
}

/// The contacts' files' names, joined, for the errors of their combination.
fn contact_names(args: &DynamicsArgs) -> String {
    args.constraint.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" + ")
}

/// A chain's tool against one contact.
fn on_chain(args: &DynamicsArgs, chain: &Chain, gravity: &nalgebra::Vector3<f64>) -> Result<()> {
    args.inertia.check(chain)?;
    let dof = chain.dof();
    let mut input = npy::RowReader::open(&args.q)?;
    let (n, _) = input.expect_2d(&format!("configurations ({dof} joints, in `info`'s order)"), Some(dof))?;
    let name = args.q.display().to_string();
    let mut qd_in = open_rows(args.qd.as_deref(), "joint velocities", n, dof)?;
    let mut tau_in = open_rows(args.tau.as_deref(), "joint torques", n, dof)?;
    let mut contact = ContactFile::open(&args.constraint[0], n)?;
    let k = contact.k;
    let robot = Robot::new(chain, &crate::cli::open(args.backend, &args.gpu, input.dtype())?)?;
    let writers = writers(args, n, dof, k)?;
    let (qd_name, tau_name, z_name) = (
        args.qd.as_ref().map(|p| p.display().to_string()),
        args.tau.as_ref().map(|p| p.display().to_string()),
        contact_names(args),
    );
    let mut files = vec![("q", name.as_str()), ("Z", z_name.as_str())];
    files.extend(qd_name.as_deref().map(|f| ("qd", f)));
    files.extend(tau_name.as_deref().map(|f| ("tau", f)));
    let block = args.block.rows(4 * dof + 6 * k + k);
    stream_out(n, block, writers, |first| {
        let at = |e: Error| e.in_file(first, &files);
        let q = input.read(block)?;
        chain.check_rows(&q, &name, !args.ignore_limits).map_err(at)?;
        let rows = q.len() / dof;
        let qd = next_rows(&mut qd_in, args.qd.as_deref(), chain, rows).map_err(at)?;
        let tau = next_rows(&mut tau_in, args.tau.as_deref(), chain, rows).map_err(at)?;
        let z = contact.block(rows, first)?;
        let (q, qd, tau) = (Joints::new(q, dof)?, Joints::new(qd, dof)?, Joints::new(tau, dof)?);
        let (qdd, lambda) = robot.constrained_aba(&q, &qd, &tau, &z, gravity).map_err(at)?;
        Ok((qdd.into_vec(), lambda.into_vec()))
    })
}

/// A whole tree's `--tool` links, each against its contact.
fn on_tree(args: &DynamicsArgs, tree: &Tree, gravity: &nalgebra::Vector3<f64>) -> Result<()> {
    check_tree_inertias(args, tree)?;
    let frames = tree.frames_named(&args.tool).map_err(|e| e.renamed("tool"))?;
    let (nq, nv) = (tree.nq(), tree.nv());
    let mut input = npy::RowReader::open(&args.q)?;
    let (n, _) =
        input.expect_2d(&format!("configurations ({nq} coordinates, in `info`'s order)"), Some(nq))?;
    let name = args.q.display().to_string();
    let mut v_in = open_rows(args.qd.as_deref(), &format!("velocities ({nv})"), n, nv)?;
    let mut tau_in = open_rows(args.tau.as_deref(), &format!("forces ({nv})"), n, nv)?;
    let mut contacts = args.constraint.iter().map(|p| ContactFile::open(p, n)).collect::<Result<Vec<_>>>()?;
    let k: usize = contacts.iter().map(|c| c.k).sum();
    let robot = TreeRobot::new(tree, &crate::cli::open(args.backend, &args.gpu, input.dtype())?)?;
    let writers = writers(args, n, nv, k)?;
    let (v_name, tau_name, z_name) = (
        args.qd.as_ref().map(|p| p.display().to_string()),
        args.tau.as_ref().map(|p| p.display().to_string()),
        contact_names(args),
    );
    let mut files = vec![("q", name.as_str()), ("Z", z_name.as_str())];
    files.extend(v_name.as_deref().map(|f| ("v", f)));
    files.extend(tau_name.as_deref().map(|f| ("tau", f)));
    let block = args.block.rows(nq + 3 * nv + (6 * nv + 16) * frames.len() + nv * nv + 7 * k);
    let velocity = |c: usize| tree.velocity_name(c);
    stream_out(n, block, writers, |first| {
        let at = |e: Error| TreeRobot::rows_from(e.in_file(first, &files), first, &files);
        let q = input.read(block)?;
        tree.check_rows(&q, &name, !args.ignore_limits).map_err(at)?;
        let rows = q.len() / nq;
        let v = next_values(&mut v_in, args.qd.as_deref(), (rows, first), nv, &velocity)?;
        let tau = next_values(&mut tau_in, args.tau.as_deref(), (rows, first), nv, &velocity)?;
        let held = frames
            .iter()
            .zip(contacts.iter_mut())
            .map(|(&f, c)| Ok((f, c.block(rows, first)?)))
            .collect::<Result<Vec<_>>>()?;
        let (q, v, tau) = (Joints::new(q, nq)?, Joints::new(v, nv)?, Joints::new(tau, nv)?);
        let (a, lambda) = robot.constrained_aba(&q, &v, &tau, &held, gravity).map_err(at)?;
        Ok((a.into_vec(), lambda.into_vec()))
    })
}
