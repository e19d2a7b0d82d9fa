//! `screwbatch bench`: throughput against batch size, every backend side by side.

pub mod measure;
mod pinocchio;

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;

use super::Backend;
use super::{GpuArgs, RobotArgs};
use measure::{self as bench, Machine, Plan, Record, Source, Workload};
use screwbatch::model::{Loaded, Tree};
use screwbatch::{Error, Result};

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Comma-separated kernels: fk, jacobian, workspace, rnea, crba, aba, bodies, ik; all of them
    /// by default. On a whole tree (`--base free` or `planar`, or a file with several leaves and no
    /// --tip) fk is every link's pose, jacobian the leaves' poses and Jacobians, and workspace,
    /// bodies and ik, a chain's, are refused (left out by default).
    #[arg(long, value_delimiter = ',')]
    kernels: Option<Vec<String>>,
    /// Comma-separated batch sizes, each 1 to 100000000 (1e8); by default 1e3 to 1e6, on a
    /// whole tree 1e3 to 1e5 (with --quick 1e3 and 1e4).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', value_parser = super::values::whole_usize(1, 100_000_000))]
    sizes: Option<Vec<usize>>,
    /// Comma-separated backends: cpu-ref (the f64 reference, on one thread but for ik and
    /// workspace), cpu (the fast f32 SIMD path, every core), gpu (the WGSL kernels, in
    /// --precision). Without it, gpu is skipped where no adapter is; a whole tree runs on each.
    #[arg(long, value_parser = super::values::named::<Backend>(), value_delimiter = ',')]
    backends: Option<Vec<Backend>>,
    /// Write every record as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Draw throughput against batch size, log-log, one line per kernel and backend (PNG).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Small sizes and short repeats: done within a minute on two cores.
    #[arg(long)]
    quick: bool,
    /// Seeds per target for the ik kernel: 1 to 4294967296 (2^32), and at most 2^32 in all.
    #[arg(long, allow_negative_numbers = true, default_value_t = bench::IK_SEEDS, value_parser = super::values::whole_usize(1, 1 << 32))]
    ik_seeds: usize,
    /// Seconds of repeats per measurement, after a warm-up: above 0, at most 3600.
    #[arg(long, allow_negative_numbers = true, value_parser = super::values::real_above(0.0, 3600.0))]
    seconds: Option<f64>,
    /// Run Pinocchio's benchmark on the same robot (BIN: benches/pinocchio's, built by its
    /// build.sh) and show its per-call figures, one thread, beside ours in the table, the JSON
    /// and the plot. On a whole tree, the default build (`build.sh --native` times chains only).
    #[arg(long, value_name = "BIN")]
    compare_pinocchio: Option<PathBuf>,
    #[command(flatten)]
    gpu: GpuArgs,
}

pub fn run(args: BenchArgs) -> Result<()> {
    let outputs = [("--json", args.json.as_deref()), ("--plot", args.plot.as_deref())];
    let outputs: Vec<_> = outputs.into_iter().filter_map(|(f, p)| Some((f, p?))).collect();
    screwbatch::io::output::distinct(&outputs, &[])?;
    let chain = match args.robot.load_model(false)? {
        Loaded::Chain(chain) => chain,
        Loaded::Tree(tree) => return run_tree(&args, &tree),
    };
    let kernels = match &args.kernels {
        Some(list) => list.iter().map(|k| Workload::parse(k)).collect::<Result<Vec<_>>>()?,
        None => Workload::ALL.to_vec(),
    };
    let sizes = args.sizes.clone().unwrap_or(if args.quick {
        vec![1_000, 10_000]
    } else {
        vec![1_000, 10_000, 100_000, 1_000_000]
    });
    let asked = args.backends.is_some();
    let mut backends = match &args.backends {
        Some(list) => list.clone(),
        None => vec![Backend::Reference, Backend::Cpu, Backend::Gpu],
    };
    for &k in &kernels {
        for &n in sizes.iter().filter(|&&n| !bench::measures_size(k, n)) {
            tell!("note: {} is measured up to {} targets; batch {n} left out", k.name(), bench::IK_MAX_BATCH);
        }
    }
    let ctx = open_gpu(&args, &mut backends, asked)?;
    let budget = Duration::from_secs_f64(args.seconds.unwrap_or(if args.quick { 0.05 } else { 0.5 }));
    let plan = Plan {
        kernels,
        sizes,
        backends,
        precision: args.gpu.precision(),
        budget,
        seed: 0,
        ik_seeds: args.ik_seeds,
    };

    let m = Machine::here();
    say!("robot {} ({} joints), machine: {} ({} cores, {})", chain.name(), chain.dof(), m.cpu, m.cores, m.os);
    if let Some(ctx) = &ctx {
        say!("adapter: {}", ctx.adapter().line());
    }
    table_header();
    let mut reference: Vec<Record> = Vec::new();
    let records = bench::run(&chain, &plan, ctx.as_ref(), |r| table_row(&mut reference, r))?;
    let mut records = records;
    if let Some(bin) = &args.compare_pinocchio {
        let seconds = budget.as_secs_f64().max(0.2);
        let figures = pinocchio::run(bin, &args.robot.robot, &chain, seconds)?;
        compare(&figures, &records, &CHAIN_COLUMNS);
        records.extend(pinocchio::records(&figures, &plan.kernels, &plan.sizes));
    }
    write_out(&args, chain.name(), &records)
}

/// The measurements' table: its header.
fn table_header() {
    say!(
        "\n{:<9} {:<8} {:>9} {:>12} {:>14} {:>9} {:>14} {:>14} {:>9} {:>14}",
        "kernel",
        "backend",
        "batch",
        "median",
        "configs/s",
        "vs ref",
        "reused/s",
        "kernel-only/s",
        "vs ref",
        "submit-wait/s"
    );
}

/// The table's row of `r`, its throughputs against the reference's on the same kernel and batch
/// (in `reference`, the records so far, to which it is added).
fn table_row(reference: &mut Vec<Record>, r: &Record) {
    let base = reference
        .iter()
        .find(|b| b.kernel == r.kernel && b.batch == r.batch && b.backend == Source::Ours(Backend::Reference))
        .map(|b| b.throughput_per_s);
    let ratio = |x: f64| base.map_or("-".to_string(), |b| format!("{:.1}x", x / b));
    let figure = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3e}"));
    say!(
        "{:<9} {:<8} {:>9} {:>10.3}ms {:>14.3e} {:>9} {:>14} {:>14} {:>9} {:>14}",
        r.kernel.name(),
        r.backend.name(),
        r.batch,
        r.median_s * 1e3,
        r.throughput_per_s,
        ratio(r.throughput_per_s),
        figure(r.reused_throughput_per_s),
        figure(r.kernel_throughput_per_s),
        r.kernel_throughput_per_s.map_or("-".to_string(), ratio),
        figure(r.submit_wait_throughput_per_s)
    );
    reference.push(r.clone());
}

/// `--json` and `--plot`, where asked for.
fn write_out(args: &BenchArgs, name: &str, records: &[Record]) -> Result<()> {
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(records).expect("serialisable");
        screwbatch::io::write_whole(path, |w| w.write_all(text.as_bytes()))?;
        say!("\nwrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        plot(path, name, records)?;
        say!("wrote {}", path.display());
    }
    Ok(())
}

/// The GPU where `backends` has it: opened, or where it was not asked for by name and opens
/// none, left out of `backends` with a warning.
fn open_gpu(
    args: &BenchArgs,
    backends: &mut Vec<Backend>,
    asked: bool,
) -> Result<Option<std::sync::Arc<screwbatch::gpu::GpuContext>>> {
    if !backends.contains(&Backend::Gpu) {
        return Ok(None);
    }
    match args.gpu.context() {
        Ok(ctx) => Ok(Some(std::sync::Arc::new(ctx))),
        Err(e) if !asked => {
            tell!("warning: {e}\nwarning: measuring the CPU only");
            backends.retain(|b| *b != Backend::Gpu);
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

/// The bench of a whole tree: fk (every link's pose), jacobian (the leaves' poses and
/// Jacobians), rnea, crba and aba, on each backend, end to end and (but the reference) into kept
/// batches; Pinocchio's whole-tree figures beside them.
fn run_tree(args: &BenchArgs, tree: &Tree) -> Result<()> {
    let why = if tree.base() == screwbatch::model::Base::Fixed {
        "several leaves and no --tip".to_string()
    } else {
        format!("--base {}", tree.base())
    };
    let kernels = match &args.kernels {
        Some(list) => {
            let kernels = list.iter().map(|k| Workload::parse(k)).collect::<Result<Vec<_>>>()?;
            if let Some(k) = kernels.iter().find(|k| !k.on_trees()) {
                return Err(Error::Usage(format!(
                    "--kernels {}: a chain's workload, and '{}' is a whole tree ({why}), whose bench has {}; \
                     name a --tip on a fixed base for workspace, bodies and ik",
                    k.name(),
                    tree.name(),
                    Workload::TREE.map(|k| k.name()).join(", ")
                )));
            }
            kernels
        }
        None => {
            tell!(
                "note: '{}' is a whole tree ({why}): the kernels {} (workspace, bodies and ik are a chain's: left out)",
                tree.name(),
                Workload::TREE.map(|k| k.name()).join(", ")
            );
            Workload::TREE.to_vec()
        }
    };
    let sizes = args.sizes.clone().unwrap_or(if args.quick {
        vec![1_000, 10_000]
    } else {
        vec![1_000, 10_000, 100_000]
    });
    let asked = args.backends.is_some();
    let mut backends = match &args.backends {
        Some(list) => list.clone(),
        None => vec![Backend::Reference, Backend::Cpu, Backend::Gpu],
    };
    let ctx = open_gpu(args, &mut backends, asked)?;
    if let Some(bin) = &args.compare_pinocchio {
        pinocchio::refuse_native(bin)?;
    }
    let budget = Duration::from_secs_f64(args.seconds.unwrap_or(if args.quick { 0.05 } else { 0.5 }));
    let plan = Plan {
        kernels,
        sizes,
        backends,
        precision: args.gpu.precision(),
        budget,
        seed: 0,
        ik_seeds: args.ik_seeds,
    };

    let m = Machine::here();
    let leaves = bench::leaf_frames(tree);
    say!(
        "robot {} (the whole tree on a {} base: nq {}, nv {}, {} links, {} leaves), machine: {} ({} cores, {})",
        tree.name(),
        tree.base(),
        tree.nq(),
        tree.nv(),
        tree.frames().len(),
        leaves.len(),
        m.cpu,
        m.cores,
        m.os
    );
    for &b in &plan.backends {
        say!("{}: {}", b.name(), bench::describe_tree(tree, b, ctx.as_ref(), plan.precision)?);
    }
    let names: Vec<&str> = leaves.iter().map(|&f| tree.frames()[f].name.as_str()).collect();
    say!(
        "fk: the world poses of all {} links; jacobian: the poses and world-aligned Jacobians (6 x {}) of the {} leaves ({}); end to end, allocating",
        tree.frames().len(),
        tree.nv(),
        leaves.len(),
        names.join(", ")
    );
    if let Some(ctx) = &ctx {
        say!("adapter: {}", ctx.adapter().line());
    }
    table_header();
    let mut reference: Vec<Record> = Vec::new();
    let mut records = bench::run_tree(tree, &plan, ctx.as_ref(), |r| table_row(&mut reference, r))?;
    if let Some(bin) = &args.compare_pinocchio {
        let seconds = budget.as_secs_f64().max(0.2);
        let figures = pinocchio::run_tree(bin, &args.robot.robot, tree, seconds)?;
        if let Some(f) = figures.first() {
            let mimic = pinocchio::mimic_joints(tree);
            let size = |x: Option<usize>| x.map_or("?".to_string(), |x| x.to_string());
            say!(
                "\nPinocchio's model: nq {}, nv {}{}, {} links, {} frames (its fk updates them all: links, joints, fixed joints), {} leaves",
                f.nq,
                size(f.nv),
                if mimic > 0 {
                    format!(" (its {mimic} mimic joints as joints of their own)")
                } else {
                    String::new()
                },
                size(f.bodies),
                size(f.frames),
                size(f.leaves)
            );
            if f.leaves != Some(leaves.len()) || f.bodies != Some(tree.frames().len()) {
                tell!(
                    "warning: Pinocchio's model has {} links and {} leaves, ours {} and {}",
                    size(f.bodies),
                    size(f.leaves),
                    tree.frames().len(),
                    leaves.len()
                );
            }
        }
        compare(&figures, &records, &TREE_COLUMNS);
        records.extend(pinocchio::records(&figures, &plan.kernels, &plan.sizes));
    }
    write_out(args, tree.name(), &records)
}

/// A column of the comparison with Pinocchio: its heading, and the best of which figure of
/// which backend.
type Column = (&'static str, Backend, fn(&Record) -> Option<f64>);

/// A chain's: the fast path end to end and into kept batches, and the GPU.
const CHAIN_COLUMNS: [Column; 3] = [
    ("cpu: best/s (x)", Backend::Cpu, |r| Some(r.throughput_per_s)),
    ("cpu kept: best/s (x)", Backend::Cpu, |r| r.reused_throughput_per_s),
    ("gpu: best/s (x)", Backend::Gpu, |r| Some(r.throughput_per_s)),
];

/// A tree's: the reference on one thread, the fast path end to end and into kept batches, and
/// the GPU.
const TREE_COLUMNS: [Column; 4] = [
    ("cpu-ref: best/s (x)", Backend::Reference, |r| Some(r.throughput_per_s)),
    ("cpu: best/s (x)", Backend::Cpu, |r| Some(r.throughput_per_s)),
    ("cpu kept: best/s (x)", Backend::Cpu, |r| r.reused_throughput_per_s),
    ("gpu: best/s (x)", Backend::Gpu, |r| Some(r.throughput_per_s)),
];

/// Pinocchio's per-call figures, and our best throughput beside them in each of `columns`: on a
/// chain the fast path's and the GPU's end to end, and the fast path's into kept batches
/// (`reused/s`), the form Pinocchio's own figures take (its `Data` reused from call to call).
fn compare(figures: &[pinocchio::Figure], records: &[Record], columns: &[Column]) {
    use std::fmt::Write;
    let build = figures.first().map_or("", |f| f.build.as_str());
    say!("\n{build} (C++, one thread, per call) beside our best batch:");
    let mut header = format!("{:<9} {:>12} {:>12}", "kernel", "ns/call", "calls/s");
    for (heading, _, _) in columns {
        let _ = write!(header, " {heading:>22}");
    }
    say!("{header}");
    for f in figures {
        let theirs = 1e9 / f.ns_per_call;
        let best = |b: Backend, figure: fn(&Record) -> Option<f64>| {
            records
                .iter()
                .filter(|r| r.kernel == f.kernel && r.backend == Source::Ours(b))
                .filter_map(figure)
                .max_by(f64::total_cmp)
                .map_or("-".to_string(), |x| format!("{x:.3e} ({:.1}x)", x / theirs))
        };
        let mut row = format!("{:<9} {:>12.1} {:>12.3e}", f.kernel.name(), f.ns_per_call, theirs);
        for &(_, backend, figure) in columns {
            let _ = write!(row, " {:>22}", best(backend, figure));
        }
        say!("{row}");
    }
}

/// Throughput against batch size: one colour per backend, one mark per kernel; solid end to
/// end, dashed the GPU's kernel-only time.
fn plot(path: &std::path::Path, name: &str, records: &[Record]) -> Result<()> {
    use screwbatch::io::plots::{self, LinePlot, Marker, Series};
    let mut series: Vec<Series> = Vec::new();
    let mut add = |name: String, colour: usize, marker: Marker, dashed: bool, point: (f64, f64)| match series
        .iter_mut()
        .find(|s| s.name == name)
    {
        Some(s) => s.points.push(point),
        None => series.push(Series { dashed, marker, ..Series::new(name, vec![point], colour) }),
    };
    let colour = |b: Source| match b {
        Source::Ours(Backend::Reference) => 6,
        Source::Ours(Backend::Cpu) => 0,
        Source::Ours(Backend::Gpu) => 1,
        Source::Pinocchio => 3,
    };
    // A mark of its own for every kernel.
    const _: () = assert!(Marker::SHAPES.len() >= Workload::ALL.len());
    for r in records {
        let x = r.batch as f64;
        let (c, m) = (colour(r.backend), Marker::SHAPES[r.kernel as usize]);
        add(format!("{} {}", r.kernel.name(), r.backend.name()), c, m, false, (x, r.throughput_per_s));
        if let (Source::Ours(Backend::Gpu), Some(k)) = (r.backend, r.kernel_throughput_per_s) {
            add(format!("{} gpu kernel-only", r.kernel.name()), c, m, true, (x, k));
        }
    }
    for s in &mut series {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let title = format!("{name}: throughput against batch size");
    plots::lines(
        path,
        &LinePlot {
            title: &title,
            x_label: "batch (configurations)",
            y_label: "configurations per second",
            log_x: true,
            log_y: true,
            series: &series,
        },
    )
}
