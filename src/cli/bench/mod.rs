//! `screwbatch bench`: throughput against batch size, every backend side by side.

pub mod measure;
mod pinocchio;

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;

use super::Backend;
use super::{GpuArgs, RobotArgs};
use measure::{self as bench, Machine, Plan, Record, Source, Workload};
use screwbatch::Result;

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Comma-separated kernels: fk, jacobian, workspace, rnea, crba, aba, bodies, ik.
    #[arg(long, default_value = "fk,jacobian,workspace,rnea,crba,aba,bodies,ik", value_delimiter = ',')]
    kernels: Vec<String>,
    /// Comma-separated batch sizes, each 1 to 100000000 (1e8).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', value_parser = super::values::whole_usize(1, 100_000_000))]
    sizes: Option<Vec<usize>>,
    /// Comma-separated backends: cpu-ref (the f64 reference, on one thread but for ik and
    /// workspace), cpu (the fast f32 SIMD path, every core), gpu (the WGSL kernels, in
    /// --precision). Without it, gpu is skipped where no adapter is.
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
    /// and the plot.
    #[arg(long, value_name = "BIN")]
    compare_pinocchio: Option<PathBuf>,
    #[command(flatten)]
    gpu: GpuArgs,
}

pub fn run(args: BenchArgs) -> Result<()> {
    let outputs = [("--json", args.json.as_deref()), ("--plot", args.plot.as_deref())];
    let outputs: Vec<_> = outputs.into_iter().filter_map(|(f, p)| Some((f, p?))).collect();
    screwbatch::io::output::distinct(&outputs, &[])?;
    let chain = args.robot.load()?;
    let kernels = args.kernels.iter().map(|k| Workload::parse(k)).collect::<Result<Vec<_>>>()?;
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
    let ctx = if backends.contains(&Backend::Gpu) {
        match args.gpu.context() {
            Ok(ctx) => Some(std::sync::Arc::new(ctx)),
            Err(e) if !asked => {
                tell!("warning: {e}\nwarning: measuring the CPU only");
                backends.retain(|b| *b != Backend::Gpu);
                None
            }
            Err(e) => return Err(e),
        }
    } else {
        None
    };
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
    let mut reference: Vec<Record> = Vec::new();
    let records = bench::run(&chain, &plan, ctx.as_ref(), |r| {
        let base = reference
            .iter()
            .find(|b| {
                b.kernel == r.kernel && b.batch == r.batch && b.backend == Source::Ours(Backend::Reference)
            })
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
    })?;
    let mut records = records;
    if let Some(bin) = &args.compare_pinocchio {
        let seconds = budget.as_secs_f64().max(0.2);
        let figures = pinocchio::run(bin, &args.robot.robot, &chain, seconds)?;
        compare(&figures, &records);
        records.extend(pinocchio::records(&figures, &plan.kernels, &plan.sizes));
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&records).expect("serialisable");
        screwbatch::io::write_whole(path, |w| w.write_all(text.as_bytes()))?;
        say!("\nwrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        plot(path, &chain, &records)?;
        say!("wrote {}", path.display());
    }
    Ok(())
}

/// Pinocchio's per-call figures, and the fast path's and the GPU's best throughput beside them:
/// end to end, and for the fast path also into kept batches (`reused/s`), the form Pinocchio's
/// own figures take (its `Data` reused from call to call).
fn compare(figures: &[pinocchio::Figure], records: &[Record]) {
    let build = figures.first().map_or("", |f| f.build.as_str());
    say!("\n{build} (C++, one thread, per call) beside our best batch:");
    say!(
        "{:<9} {:>12} {:>12} {:>22} {:>22} {:>22}",
        "kernel",
        "ns/call",
        "calls/s",
        "cpu: best/s (x)",
        "cpu kept: best/s (x)",
        "gpu: best/s (x)"
    );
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
        say!(
            "{:<9} {:>12.1} {:>12.3e} {:>22} {:>22} {:>22}",
            f.kernel.name(),
            f.ns_per_call,
            theirs,
            best(Backend::Cpu, |r| Some(r.throughput_per_s)),
            best(Backend::Cpu, |r| r.reused_throughput_per_s),
            best(Backend::Gpu, |r| Some(r.throughput_per_s))
        );
    }
}

/// Throughput against batch size: one colour per backend, one mark per kernel; solid end to
/// end, dashed the GPU's kernel-only time.
fn plot(path: &std::path::Path, chain: &screwbatch::model::Chain, records: &[Record]) -> Result<()> {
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
    let title = format!("{}: throughput against batch size", chain.name());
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
