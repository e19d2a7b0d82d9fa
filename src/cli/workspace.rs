//! `screwbatch workspace`: sample the arm's configurations, map reach and dexterity, write the
//! summary, the voxels and the pictures.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::{GpuArgs, RobotArgs};
use screwbatch::batch::BackendName;
use screwbatch::io::{npy, plots, write_atomic};
use screwbatch::layout::Precision;
use screwbatch::sampling::Sampler;
use screwbatch::studies::refine::Refine;
use screwbatch::studies::workspace::{self, Options, Workspace};
use screwbatch::{Chain, Error, Result};

#[derive(Args)]
pub struct WorkspaceArgs {
    #[command(flatten)]
    robot: RobotArgs,
    #[arg(long, default_value_t = 1_000_000)]
    samples: u64,
    /// Voxel edge, metres.
    #[arg(long, default_value_t = 0.02)]
    voxel: f64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[arg(long, value_enum, default_value = "random")]
    sampler: SamplerArg,
    /// gpu: the fused kernel; cpu: the fast f32 path (SIMD, every core); cpu-ref: the f64
    /// reference on every core. Without it, gpu where an adapter opens, else cpu.
    #[arg(long, value_enum)]
    backend: Option<WsBackend>,
    /// Output folder (default workspace-<robot>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write samples.npy: q, tip position, quaternion (w, x, y, z) and the measures.
    #[arg(long)]
    save_samples: bool,
    /// Near-singular means σ_min(J) below this.
    #[arg(long, default_value_t = workspace::DEFAULT_SIGMA_THRESHOLD)]
    sigma_threshold: f64,
    /// The uniform study alone: no boundary refinement after it.
    #[arg(long)]
    no_refine: bool,
    /// Refine the boundary in rounds until the volume changes by less than this fraction from
    /// one round to the next.
    #[arg(long, default_value_t = screwbatch::studies::refine::DEFAULT_TOLERANCE)]
    tolerance: f64,
    /// The most samples of the study, uniform and refinement together (default: twice --samples).
    #[arg(long)]
    max_samples: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    gpu: GpuArgs,
}

#[derive(ValueEnum, Clone, Copy, PartialEq, Eq)]
enum SamplerArg {
    Random,
    Sobol,
}

#[derive(ValueEnum, Clone, Copy, PartialEq, Eq)]
enum WsBackend {
    Gpu,
    Cpu,
    #[value(name = "cpu-ref")]
    CpuRef,
}

pub fn run(args: WorkspaceArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let out =
        args.out.clone().unwrap_or_else(|| PathBuf::from(format!("workspace-{}", args.robot.robot_stem())));
    screwbatch::io::writable_folder(&out)?;
    let options = Options {
        samples: args.samples,
        voxel: args.voxel,
        seed: args.seed,
        sampler: match args.sampler {
            SamplerArg::Random => Sampler::Random,
            SamplerArg::Sobol => Sampler::Sobol,
        },
        save_samples: args.save_samples,
        sigma_threshold: args.sigma_threshold,
        hist_bins: 256,
        refine: (!args.no_refine).then(|| Refine {
            tolerance: args.tolerance,
            max_samples: args.max_samples.unwrap_or(Options::default_refine(args.samples).max_samples),
        }),
    };
    if options.samples == 0 {
        return Err(Error::Unsupported("--samples 0: a study needs at least one sample".into()));
    }
    let bar = progress_bar(
        options.refine.map_or(options.samples, |r| r.max_samples.max(options.samples)),
        args.quiet,
    );
    let tick = |done: u64| bar.set_position(done);
    let name = args.backend.map(|b| match b {
        WsBackend::Gpu => BackendName::Gpu,
        WsBackend::Cpu => BackendName::Cpu,
        WsBackend::CpuRef => BackendName::Reference,
    });
    let precision = args.gpu.precision.map(|p| match p {
        super::PrecisionArg::F32 => Precision::F32,
        super::PrecisionArg::F64 => Precision::F64,
    });
    let context = || args.gpu.context().map(std::sync::Arc::new);
    let (ws, note) = workspace::run(&chain, &options, name, precision, context, tick)?;
    if let Some(note) = note {
        bar.suspend(|| eprintln!("warning: {note}"));
    }
    bar.finish_and_clear();
    write_outputs(&out, &chain, &options, &ws)?;
    let s = ws.summary(&chain, &options);
    let samples = s.refinement.as_ref().map_or(options.samples, |r| options.samples + r.refinement_samples);
    println!(
        "{}: {} samples in {:.2} s ({:.3e}/s) on {} ({})",
        chain.name(),
        samples,
        s.run.wall_s,
        samples as f64 / s.run.wall_s.max(1e-9),
        s.run.backend,
        s.run.adapter
    );
    match &s.refinement {
        Some(r) => println!(
            "reachable volume {:.4} m³ ({} voxels of {} m), refined in {} round{} ({}; uniform samples alone: {:.4} m³)",
            s.reachable_volume_m3,
            s.occupied_voxels,
            options.voxel,
            r.rounds.len(),
            if r.rounds.len() == 1 { "" } else { "s" },
            if r.converged {
                format!("converged to {}%", 100.0 * r.tolerance)
            } else {
                format!("not converged within --max-samples {}", r.max_samples)
            },
            r.uniform_volume_m3
        ),
        None => println!(
            "reachable volume {:.4} m³ ({} voxels of {} m), uniform samples alone (--no-refine)",
            s.reachable_volume_m3, s.occupied_voxels, options.voxel
        ),
    }
    println!(
        "reach {:.3}–{:.3} m; median manipulability {:.4}; near-singular {:.2}%\nwrote {}",
        s.reach_min_m,
        s.reach_max_m,
        s.manipulability.p50,
        100.0 * s.near_singular.fraction,
        out.display()
    );
    Ok(())
}

pub(super) fn progress_bar(samples: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet || !std::io::stdout().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(samples);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {human_pos}/{human_len} samples, {per_sec}, eta {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}

fn write_outputs(out: &Path, chain: &Chain, options: &Options, ws: &Workspace) -> Result<()> {
    let summary = ws.summary(chain, options);
    let mut json = serde_json::to_value(&summary).expect("serialisable");
    json["voxel_columns"] = serde_json::json!(Workspace::VOXEL_COLUMNS);
    if options.save_samples {
        let mut columns: Vec<String> = chain.joints().iter().map(|j| j.name.clone()).collect();
        columns.extend(workspace::SAMPLE_TAIL.iter().map(|s| s.to_string()));
        json["sample_columns"] = serde_json::json!(columns);
    }
    let text = serde_json::to_string_pretty(&json).expect("serialisable");
    write_atomic(&out.join("summary.json"), |w| w.write_all(text.as_bytes()))?;

    let table = ws.voxel_table();
    let cols = Workspace::VOXEL_COLUMNS.len();
    npy::write(&out.join("voxels.npy"), &[table.len() / cols, cols], &table)?;
    if let Some(samples) = &ws.samples {
        let cols = chain.dof() + workspace::SAMPLE_TAIL.len();
        npy::write(&out.join("samples.npy"), &[samples.len() / cols, cols], samples)?;
    }

    let g = &ws.grid;
    let r = &ws.reduction;
    let axes = ["x", "y", "z"];
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        // Project along the third axis onto the (a, b) plane: counts (the uniform samples') add,
        // maxima (the refinement's too) take the max.
        let (na, nb) = (g.dims[a], g.dims[b]);
        let mut density = vec![0.0; na * nb];
        let mut best = vec![0.0f64; na * nb];
        let mut reached = vec![false; na * nb];
        for v in (0..r.counts.len()).filter(|&v| r.is_occupied(v)) {
            let (ix, _) = g.centre(v);
            let k = ix[a] + na * ix[b];
            density[k] += r.counts[v] as f64;
            best[k] = best[k].max(r.max_manipulability[v]);
            reached[k] = true;
        }
        // Crop to the occupied cells, one voxel of margin around them.
        let crop = plots::Crop::around(na, nb, &reached);
        let extent = crop.extent((g.origin[a], g.origin[b]), g.voxel);
        let plane = format!("{}{}", axes[a], axes[b]);
        let (density_cells, best_cells) = (crop.cells(&reached, &density), crop.cells(&reached, &best));
        let (na, nb) = (crop.nx, crop.ny);
        let (xl, yl) = (format!("{} (m)", axes[a]), format!("{} (m)", axes[b]));
        plots::heatmap(
            &out.join(format!("reach_{plane}.png")),
            &plots::Heatmap {
                title: &format!("{}: reach density, projected on {plane}", chain.name()),
                x_label: &xl,
                y_label: &yl,
                colorbar_label: "samples",
                extent,
                nx: na,
                ny: nb,
                values: &density_cells,
            },
        )?;
        plots::heatmap(
            &out.join(format!("manipulability_{plane}.png")),
            &plots::Heatmap {
                title: &format!("{}: max manipulability, projected on {plane}", chain.name()),
                x_label: &xl,
                y_label: &yl,
                colorbar_label: "sqrt(det(J Jᵀ))",
                extent,
                nx: na,
                ny: nb,
                values: &best_cells,
            },
        )?;
    }
    plots::histogram(
        &out.join("manipulability_hist.png"),
        &format!("{}: manipulability over {} samples", chain.name(), options.samples),
        "sqrt(det(J Jᵀ))",
        &r.histogram,
        r.hist_max,
    )
}
