//! `screwbatch capability`: the orientation-resolved reachability map of an arm, and
//! `screwbatch reach`: the query of a map for a batch of poses.

use std::path::{Path, PathBuf};

use clap::Args;

use super::RobotArgs;
use screwbatch::Result;
use screwbatch::io::{npy, plots, write_whole};
use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
use screwbatch::studies::capability::{self, Options};
use screwbatch::studies::shards::Part;

#[derive(Args)]
pub struct CapabilityArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Samples of the first pass, 4 to 4294967295; D is read at a quarter, half and all of them,
    /// then the study doubles them until D converges (--tolerance) or --max-samples is spent.
    #[arg(long, allow_negative_numbers = true, default_value_t = Options::default().samples, value_parser = super::values::any_whole)]
    samples: u64,
    /// The most samples of the study: --samples to 4294967295 (default: 16 times --samples).
    #[arg(long, allow_negative_numbers = true, value_parser = super::values::any_whole)]
    max_samples: Option<u64>,
    /// Converged when the mean |ΔD| over the reached voxels is below this as the samples double:
    /// above 0, below 1.
    #[arg(long, allow_negative_numbers = true, default_value_t = capability::DEFAULT_TOLERANCE)]
    tolerance: f64,
    /// Voxel edge, metres: above 0, at most 1000 (and a grid that fits in memory).
    #[arg(long, allow_negative_numbers = true, default_value_t = capability::DEFAULT_VOXEL)]
    voxel: f64,
    /// Orientation cells per voxel, DIRSxROLLS: HEALPix approach directions (12 nside², 12 to
    /// 49152) times rolls (1 to 360).
    #[arg(long, default_value = capability::DEFAULT_ORIENTATIONS)]
    orientations: String,
    /// The samples' seed: any whole number from 0 to 2^64 − 1.
    #[arg(long, allow_negative_numbers = true, default_value_t = Options::default().seed, value_parser = super::values::any_whole)]
    seed: u64,
    /// Run the K-th (1 to N) of N equal ranges of the --samples alone, without doubling, for
    /// `screwbatch merge` to join: the samples are pure functions of the seed and the index.
    #[arg(long)]
    shard: Option<String>,
    /// gpu: the fused kernel (bitsets OR-ed on the device); cpu: f32 forward kinematics on the
    /// fast path (SIMD, every core); cpu-ref: the f64 reference. Without it, gpu where an
    /// adapter opens, else cpu.
    #[arg(long, value_parser = super::values::named::<super::Backend>())]
    backend: Option<super::Backend>,
    /// Output folder (default capability-<robot>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    gpu: super::GpuArgs,
    #[command(flatten)]
    split: super::SplitArgs,
}

pub fn run(args: CapabilityArgs) -> Result<()> {
    let chain = args.robot.load()?;
    let out =
        args.out.clone().unwrap_or_else(|| PathBuf::from(format!("capability-{}", args.robot.robot_stem())));
    let options = Options {
        max_samples: args.max_samples.unwrap_or(Options::new(args.samples).max_samples),
        tolerance: args.tolerance,
        voxel: args.voxel,
        orientations: Orientations::parse(&args.orientations)?,
        seed: args.seed,
        shard: args.shard.as_deref().map(capability::Shard::parse).transpose()?,
        ..Options::new(args.samples)
    };
    let folder = screwbatch::io::folder::StudyFolder::create(&out)?;
    let bar = super::workspace::progress_bar(options.max_samples, args.quiet);
    let (name, precision) = (args.backend, args.gpu.asked());
    let context = || args.gpu.context().map(std::sync::Arc::new);
    let tick = |done| {
        bar.set_position(done);
        Ok(())
    };
    let (map, note) = match args.split.contexts(args.backend, &args.gpu)? {
        Some(contexts) => (capability::run_gpus(&contexts, &chain, &options, tick)?, None),
        None => capability::run(&chain, &options, name, precision, context, tick)?,
    };
    if let Some(note) = note {
        bar.suspend(|| tell!("warning: {note}"));
    }
    bar.finish_and_clear();
    let s = map.summary(&chain, &options);
    write_outputs(folder.path(), chain.name(), serde_json::to_value(&s).expect("serialisable"), &map.map)?;
    folder.commit()?;
    say!(
        "{}: {} samples in {:.2} s ({:.3e}/s) on {} ({})",
        chain.name(),
        s.study.samples,
        s.run.wall_s,
        s.run.throughput_per_s,
        s.run.backend,
        s.run.adapter
    );
    let last = s.convergence.last().expect("a study has checkpoints");
    let state = match (&s.shard, s.converged) {
        (Some(r), _) => format!(
            "shard {}/{}: samples {}..{} of {}; merge the shards' folders with `screwbatch merge`",
            r.index, r.count, r.first, r.end, r.of_samples
        ),
        (None, true) => {
            format!(
                "converged: mean |ΔD| {:.4} < {} at the last doubling",
                last.mean_change, options.tolerance
            )
        }
        (None, false) => format!(
            "not converged: mean |ΔD| {:.4} at the last doubling, --max-samples {} spent",
            last.mean_change, options.max_samples
        ),
    };
    print_map(&s.measures, &s.orientations, options.voxel, &state, &out);
    Ok(())
}

fn print_map(
    m: &capability::MapMeasures,
    o: &capability::OrientationCells,
    voxel: f64,
    state: &str,
    out: &Path,
) {
    say!(
        "{} voxels of {voxel} m reached ({:.4} m³); mean D {:.4} over {} cells ({}x{}), direction coverage {:.4}; {state}\nwrote {}",
        m.reached_voxels,
        m.reachable_volume_m3,
        m.mean_index,
        o.cells,
        o.directions,
        o.rolls,
        m.mean_direction_coverage,
        out.display()
    );
}

/// The map's files, each whole or not at all: the voxel table, the bitsets, the slices of D
/// and `summary` (with the files' columns added).
fn write_outputs(out: &Path, robot: &str, mut json: serde_json::Value, m: &CapabilityMap) -> Result<()> {
    json["columns"] = serde_json::json!(CapabilityMap::COLUMNS);
    json["files"] = serde_json::json!({
        "reachability.npy": "float64 (V, 10): one row per reached voxel, in grid order (columns)",
        "bitsets.npy": "uint32 (V, words_per_voxel): row k is the orientation cells reached in row k's voxel",
    });
    let table = m.table();
    let cols = CapabilityMap::COLUMNS.len();
    npy::write(&out.join("reachability.npy"), &[table.len() / cols, cols], &table)?;
    npy::write_u32(&out.join("bitsets.npy"), &[m.len(), m.orientations.words()], &m.bitsets())?;
    // Slices of D through the base (the voxel layer that holds the base's origin), one per plane.
    let g = &m.grid;
    let axes = ["x", "y", "z"];
    for (a, b, c) in [(0, 2, 1), (1, 2, 0), (0, 1, 2)] {
        // (A grid without the base in it has an empty slice.)
        let base = g.layer(c, 0.0);
        let (na, nb) = (g.dims[a], g.dims[b]);
        let (mut index, mut reached) = (vec![0.0; na * nb], vec![false; na * nb]);
        for v in m.voxels() {
            let (k, layer) = g.in_plane(v as usize, (a, b));
            if Some(layer) == base {
                index[k] = m.index(v);
                reached[k] = true;
            }
        }
        let crop = plots::Crop::around(na, nb, &reached);
        let values = crop.cells(&reached, &index);
        let plane = format!("{}{}", axes[a], axes[b]);
        plots::heatmap(
            &out.join(format!("index_{plane}.png")),
            &plots::Heatmap {
                title: &format!(
                    "{robot}: reachability index D, {} = 0 slice ({} cells)",
                    axes[c],
                    m.orientations.cells()
                ),
                x_label: &format!("{} (m)", axes[a]),
                y_label: &format!("{} (m)", axes[b]),
                colorbar_label: "D",
                extent: crop.extent((g.origin[a], g.origin[b]), g.voxel),
                nx: crop.nx,
                ny: crop.ny,
                values: &values,
            },
        )?;
    }
    let text = serde_json::to_string_pretty(&json).expect("serialisable");
    write_whole(&out.join("summary.json"), |w| w.write_all(text.as_bytes()))
}

#[derive(Args)]
pub struct MergeArgs {
    /// The merged study's folder.
    #[arg(long)]
    out: PathBuf,
    /// The shards' folders, as `screwbatch capability --shard K/N` or `screwbatch workspace
    /// --shard K/N` wrote them: every K of one N, once each (a workspace study's shards all
    /// refined, or all `--no-refine`).
    #[arg(required = true)]
    maps: Vec<PathBuf>,
}

/// Merges the shards of one study by the library's one merge of its kind: a capability map's
/// ([`capability::merge`]: counts add, bitsets are OR-ed, and the summary's measures are
/// recomputed from the merged map), or a workspace study's ([`super::workspace::run_merge`]),
/// as the first folder's summary says.
pub fn run_merge(args: MergeArgs) -> Result<()> {
    let inputs: Vec<_> = args.maps.iter().map(|m| ("the shards", m.as_path())).collect();
    screwbatch::io::output::distinct(&[("--out", &args.out)], &inputs)?;
    let first = super::read_text(&args.maps[0].join("summary.json"), super::MAX_SUMMARY).unwrap_or_default();
    if serde_json::from_str::<serde_json::Value>(&first).is_ok_and(|j| j.get("voxel_sums").is_some()) {
        return super::workspace::run_merge(&args.out, &args.maps);
    }
    let folder = screwbatch::io::folder::StudyFolder::create(&args.out)?;
    let parts = args.maps.iter().map(|dir| read_shard(dir)).collect::<Result<Vec<_>>>()?;
    let (map, summary) = capability::merge(parts).map_err(|e| super::in_summary(e, &args.maps))?;
    let (voxel, robot, measures) = (map.grid.voxel, summary.study.robot.clone(), summary.measures);
    let count = summary.merged_from.len();
    write_outputs(folder.path(), &robot, serde_json::to_value(&summary).expect("serialisable"), &map)?;
    folder.commit()?;
    print_map(
        &measures,
        &capability::OrientationCells::of(&map.orientations),
        voxel,
        &format!("merged from {count} shards"),
        &args.out,
    );
    Ok(())
}

/// Reads a map's shard back from its folder, as a merge takes it ([`capability::merge`]): what
/// its summary says of the study, its range and its run, and its map ([`screwbatch::io::maps::read_capability`]).
fn read_shard(dir: &Path) -> Result<Part<capability::ShardMap>> {
    let (map, file) = screwbatch::io::maps::read_capability(dir)?;
    if file.json.get("shard").is_none() {
        return Err(file.bad("not a shard: merge the folders of `screwbatch capability --shard K/N`".into()));
    }
    let name = dir.display().to_string();
    Ok(Part {
        study: file.study_of(map.grid)?,
        range: file.shard_range()?,
        run: file.run()?,
        data: capability::ShardMap {
            tolerance: file.number(&["tolerance"])?,
            max_samples: file.whole(&["max_samples"])?,
            map,
        },
        folder: Some(name.clone()),
        name,
    })
}

#[derive(Args)]
pub struct ReachArgs {
    /// A map's folder, as `screwbatch capability` writes it.
    #[arg(long)]
    map: PathBuf,
    /// Tool poses, (N, 4, 4), float64 or float32.
    #[arg(long)]
    poses: PathBuf,
    /// Per pose, float64 (N, 2): whether its orientation cell was reached (0 or 1), and D of its
    /// voxel (0 outside the map).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    block: super::stream::BlockArgs,
}

pub fn run_reach(args: ReachArgs) -> Result<()> {
    let inputs = [("--poses", args.poses.as_path()), ("--map", args.map.as_path())];
    screwbatch::io::output::distinct(&[("--out", &args.out)], &inputs)?;
    let (map, _) = screwbatch::io::maps::read_capability(&args.map)?;
    // The poses are streamed a block at a time ([`super::stream`]), as `fk` streams its input.
    let mut input = npy::RowReader::open(&args.poses)?;
    let n = input.expect_items("poses", &[4, 4])?;
    let name = args.poses.display().to_string();
    let mut out = npy::Writer::<f64>::create(&args.out, &[n, 2])?;
    let block = args.block.rows(16 + 2);
    let mut reached = 0;
    super::stream::blocks(
        n,
        block,
        |first| {
            let poses = screwbatch::batch::Poses::new(input.read(block)?)?;
            poses.check_rigid_from(&name, first)?;
            Ok(capability::query(&map, &poses.iter().collect::<Vec<_>>()))
        },
        |answers| {
            reached += answers.iter().filter(|a| a[0] == 1.0).count();
            out.write(&answers.concat())
        },
    )?;
    out.finish()?;
    say!("{reached}/{n} poses in a reached orientation cell; wrote {}", args.out.display());
    Ok(())
}
