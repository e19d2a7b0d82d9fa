//! `screwbatch workspace`: sample the arm's configurations, map reach and dexterity, write the
//! summary, the voxels and the pictures.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;

use super::{GpuArgs, RobotArgs};
use screwbatch::io::{npy, plots, write_whole};
use screwbatch::sampling::Sampler;
use screwbatch::studies::refine::Refine;
use screwbatch::studies::shards::Part;
use screwbatch::studies::workspace::{self, Options, ShardReduction, Workspace};
use screwbatch::{Chain, Error, Result};

#[derive(Args)]
pub struct WorkspaceArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Uniform samples, 1 to 4294967295 (2^32 − 1: sample indices are 32-bit); 1e6 is 1000000.
    #[arg(long, allow_negative_numbers = true, default_value_t = Options::default().samples, value_parser = super::values::any_whole)]
    samples: u64,
    /// Voxel edge, metres: above 0, at most 1000 (and a grid that fits in memory).
    #[arg(long, allow_negative_numbers = true, default_value_t = Options::default().voxel)]
    voxel: f64,
    /// The samples' seed: any whole number from 0 to 2^64 − 1.
    #[arg(long, allow_negative_numbers = true, default_value_t = Options::default().seed, value_parser = super::values::any_whole)]
    seed: u64,
    #[arg(long, value_parser = super::values::named::<Sampler>(), default_value_t = Options::default().sampler)]
    sampler: Sampler,
    /// gpu: the fused kernel; cpu: the fast f32 path (SIMD, every core); cpu-ref: the f64
    /// reference on every core. Without it, gpu where an adapter opens, else cpu.
    #[arg(long, value_parser = super::values::named::<super::Backend>())]
    backend: Option<super::Backend>,
    /// Output folder (default workspace-<robot>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write samples.npy: q, tip position, quaternion (w, x, y, z) and the measures.
    #[arg(long)]
    save_samples: bool,
    /// Near-singular means σ_min(J) below this: a finite number, 0 or more.
    #[arg(long, allow_negative_numbers = true, default_value_t = Options::default().sigma_threshold)]
    sigma_threshold: f64,
    /// The uniform study alone: no boundary refinement after it.
    #[arg(long)]
    no_refine: bool,
    /// Refine the boundary in rounds until the volume changes by less than this fraction from
    /// one round to the next: above 0, below 1.
    #[arg(long, allow_negative_numbers = true, default_value_t = screwbatch::studies::refine::DEFAULT_TOLERANCE)]
    tolerance: f64,
    /// The most samples of the study, uniform and refinement together: --samples to 4294967295
    /// (default: twice --samples).
    #[arg(long, allow_negative_numbers = true, value_parser = super::values::any_whole)]
    max_samples: Option<u64>,
    /// Run the K-th of N equal ranges of the --samples indices (1-based), for `screwbatch merge`
    /// to join: the samples are pure functions of the seed and the index. A refined shard refines
    /// its own samples' boundary within its share of --max-samples.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    gpu: GpuArgs,
    #[command(flatten)]
    split: super::SplitArgs,
}

pub fn run(args: WorkspaceArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let out =
        args.out.clone().unwrap_or_else(|| PathBuf::from(format!("workspace-{}", args.robot.robot_stem())));
    let folder = screwbatch::io::folder::StudyFolder::create(&out)?;
    let options = Options {
        voxel: args.voxel,
        seed: args.seed,
        sampler: args.sampler,
        save_samples: args.save_samples,
        sigma_threshold: args.sigma_threshold,
        refine: (!args.no_refine).then(|| Refine {
            tolerance: args.tolerance,
            max_samples: args.max_samples.unwrap_or(Options::default_refine(args.samples).max_samples),
        }),
        shard: args.shard.as_deref().map(screwbatch::studies::Shard::parse).transpose()?,
        ..Options::new(args.samples)
    };
    let (first, end) = options.range();
    let bar = progress_bar(
        options.refinement().map_or(end, |r| first + r.max_samples.max(end - first)),
        args.quiet,
    );
    bar.set_position(first);
    let tick = |done: u64| {
        bar.set_position(done);
        Ok(())
    };
    let (name, precision) = (args.backend, args.gpu.asked());
    let context = || args.gpu.context().map(std::sync::Arc::new);
    let (ws, note) = match args.split.contexts(args.backend, &args.gpu)? {
        Some(contexts) => (workspace::run_gpus(&contexts, &chain, &options, tick)?, None),
        None => workspace::run(&chain, &options, name, precision, context, tick)?,
    };
    if let Some(note) = note {
        bar.suspend(|| tell!("warning: {note}"));
    }
    bar.finish_and_clear();
    write_outputs(folder.path(), &chain, &options, &ws)?;
    folder.commit()?;
    let s = ws.summary(&chain, &options);
    if let Some(r) = &s.shard {
        say!(
            "shard {}/{}: samples {}..{} of {}; merge the shards' folders with `screwbatch merge`",
            r.index,
            r.count,
            r.first,
            r.end,
            r.of_samples
        );
    }
    let samples = end - first + s.refinement.as_ref().map_or(0, |r| r.refinement_samples);
    say!(
        "{}: {} samples in {:.2} s ({:.3e}/s) on {} ({})",
        chain.name(),
        samples,
        s.run.wall_s,
        samples as f64 / s.run.wall_s.max(1e-9),
        s.run.backend,
        s.run.adapter
    );
    match &s.refinement {
        Some(r) => say!(
            "reachable volume {:.4} m³ ({} voxels of {} m), refined in {} round{} ({}; uniform samples alone: {:.4} m³)",
            s.measures.reachable_volume_m3,
            s.measures.occupied_voxels,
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
        None => say!(
            "reachable volume {:.4} m³ ({} voxels of {} m), uniform samples alone (--no-refine)",
            s.measures.reachable_volume_m3,
            s.measures.occupied_voxels,
            options.voxel
        ),
    }
    say!(
        "reach {:.3}–{:.3} m; median manipulability {:.4}; near-singular {:.2}%\nwrote {}",
        s.measures.reach_min_m,
        s.measures.reach_max_m,
        s.measures.manipulability.p50,
        100.0 * s.measures.near_singular.fraction,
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
    if options.save_samples {
        let mut columns: Vec<String> = chain.joints().iter().map(|j| j.name.clone()).collect();
        columns.extend(workspace::SAMPLE_TAIL.iter().map(|s| s.to_string()));
        json["sample_columns"] = serde_json::json!(columns);
    }
    if let Some(samples) = &ws.samples {
        let cols = chain.dof() + workspace::SAMPLE_TAIL.len();
        npy::write(&out.join("samples.npy"), &[samples.len() / cols, cols], samples)?;
    }
    let (first, end) = options.range();
    write_study(out, chain.name(), json, ws, end - first)
}

/// Reads a study's shard back from its folder, as a merge takes it ([`workspace::merge`]): what
/// its summary says of the study, its range of the samples and its run (`summary.json`), and
/// its reduction: the voxels from `voxels.npy` and `voxel_sums.npy`, the histogram from
/// `histogram.npy`, the histogram's range and the extremes from the summary.
fn read_shard(dir: &Path) -> Result<Part<ShardReduction>> {
    let file = super::SummaryFile::read(dir, "a workspace study's")?;
    if file.json.get("shard").is_none() {
        return Err(file.bad("not a shard: merge the folders of `screwbatch workspace --shard K/N`".into()));
    }
    let (number, three) = (|keys: &[&str]| file.number(keys), |keys: &[&str]| file.three(keys));
    let bad = |path: &Path, message: String| Error::Format { path: path.into(), message };
    let grid = file.grid()?;
    let (_, histogram) = npy::read_u64(&dir.join("histogram.npy"))?;
    let table_path = dir.join("voxels.npy");
    let cols = Workspace::VOXEL_COLUMNS.len();
    let table = npy::read_checked(&table_path, |shape| {
        npy::expect_2d(shape, &table_path, "a voxel table", Some(cols)).map(drop)
    })?;
    let rows = table.shape[0];
    let sums_path = dir.join("voxel_sums.npy");
    let (shape, sums) = npy::read_u64(&sums_path)?;
    if shape != [rows] {
        return Err(bad(
            &sums_path,
            format!("shape {shape:?}, expected ({rows},): one sum per row of voxels.npy"),
        ));
    }
    let hist_max = number(&["manipulability", "histogram_max"])?;
    let what = table_path.display().to_string();
    // The grid it describes is allocated here, once it is known to fit.
    let mut r = Workspace::reduction_from_table(&grid, &table.data, &sums, histogram, hist_max, &what)?;
    (r.bbox_min, r.bbox_max) = (three(&["bounding_box", "min"])?, three(&["bounding_box", "max"])?);
    (r.reach_min, r.reach_max) = (number(&["reach_min_m"])?, number(&["reach_max_m"])?);
    r.near_singular = file.count(&["near_singular", "count"], 1 << 53)?;
    r.outside = file.count(&["samples_outside_grid"], 1 << 53)?;
    let refinement = match file.json.get("refinement") {
        None => None,
        Some(r) => Some(serde_json::from_value(r.clone()).map_err(|e| file.bad(format!("refinement: {e}")))?),
    };
    let name = dir.display().to_string();
    Ok(Part {
        study: file.study_of(grid)?,
        range: file.shard_range()?,
        run: file.run()?,
        data: ShardReduction {
            reduction: r,
            sigma_threshold: number(&["near_singular", "sigma_min_below"])?,
            refinement,
        },
        folder: Some(name.clone()),
        name,
    })
}

/// Merges the shards of one study (`--shard K/N`), by the library's one merge
/// ([`workspace::merge`], Python's too): counts, fixed-point sums and the histogram add, maxima
/// and the bounding box take the extremes, and the measures are read again from the merged
/// reduction, so that the shards of a uniform study (`--no-refine`) merge into the single run,
/// bit for bit. Refined shards' occupancy is the union of theirs, and the summary's
/// `refinement` lists each shard's rounds. The volume is read after each shard, in order.
pub fn run_merge(out: &Path, dirs: &[PathBuf]) -> Result<()> {
    let folder = screwbatch::io::folder::StudyFolder::create(out)?;
    let parts = dirs.iter().map(|dir| read_shard(dir)).collect::<Result<Vec<_>>>()?;
    let (ws, summary) = workspace::merge(parts).map_err(|e| super::in_summary(e, dirs))?;
    let (robot, samples, count) =
        (summary.study.robot.clone(), summary.study.samples, summary.merged_from.len());
    let refined = summary.refinement.as_ref().map_or(String::new(), |r| {
        format!(
            ", refined ({} samples more; uniform samples alone: {:.4} m³; {})",
            r.refinement_samples,
            r.uniform_volume_m3,
            if r.converged { "every shard converged" } else { "not every shard converged" }
        )
    });
    let (volume, voxels) = (summary.measures.reachable_volume_m3, summary.measures.occupied_voxels);
    write_study(folder.path(), &robot, serde_json::to_value(&summary).expect("serialisable"), &ws, samples)?;
    folder.commit()?;
    say!(
        "merged {count} shards of {samples} samples: reachable volume {volume:.4} m³ ({voxels} voxels){refined}; wrote {}",
        out.display()
    );
    Ok(())
}

/// The study's files but its samples: `summary.json` (with the voxel table's columns),
/// `voxels.npy`, `voxel_sums.npy` (each voxel's manipulability summed in fixed point, uint64,
/// for `screwbatch merge`), `histogram.npy` (uint64 counts of the manipulability histogram) and
/// the pictures.
fn write_study(
    out: &Path,
    robot: &str,
    mut json: serde_json::Value,
    ws: &Workspace,
    samples: u64,
) -> Result<()> {
    json["voxel_columns"] = serde_json::json!(Workspace::VOXEL_COLUMNS);
    json["voxel_sums"] = serde_json::json!({
        "file": "voxel_sums.npy",
        "units_per_manipulability": ws.reduction.sum_scale,
    });
    let text = serde_json::to_string_pretty(&json).expect("serialisable");
    write_whole(&out.join("summary.json"), |w| w.write_all(text.as_bytes()))?;
    let table = ws.voxel_table();
    let cols = Workspace::VOXEL_COLUMNS.len();
    npy::write(&out.join("voxels.npy"), &[table.len() / cols, cols], &table)?;
    let r = &ws.reduction;
    let sums: Vec<u64> = (0..r.counts.len()).filter(|&v| r.is_occupied(v)).map(|v| r.sum_fixed[v]).collect();
    npy::write_u64(&out.join("voxel_sums.npy"), &[sums.len()], &sums)?;
    npy::write_u64(&out.join("histogram.npy"), &[r.histogram.len()], &r.histogram)?;

    let g = &ws.grid;
    let axes = ["x", "y", "z"];
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        // Project along the third axis onto the (a, b) plane: counts (the uniform samples') add,
        // maxima (the refinement's too) take the max.
        let (na, nb) = (g.dims[a], g.dims[b]);
        let mut density = vec![0.0; na * nb];
        let mut best = vec![0.0f64; na * nb];
        let mut reached = vec![false; na * nb];
        for v in (0..r.counts.len()).filter(|&v| r.is_occupied(v)) {
            let (k, _) = g.in_plane(v, (a, b));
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
                title: &format!("{robot}: reach density, projected on {plane}"),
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
                title: &format!("{robot}: max manipulability, projected on {plane}"),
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
        &format!("{robot}: manipulability over {samples} samples"),
        "sqrt(det(J Jᵀ))",
        &r.histogram,
        r.hist_max,
    )
}
