//! `screwbatch place`: where to put the robot's base so that its capability map reaches a set of
//! task poses, every candidate scored (`studies::placement`), the best listed.

use std::path::PathBuf;

use clap::Args;

use screwbatch::batch::Poses;
use screwbatch::io::{npy, plots, write_whole};
use screwbatch::kinematics::capability::placement::CandidateGrid;
use screwbatch::studies::placement::{self as study, Candidates};
use screwbatch::{Error, Result};

#[derive(Args)]
pub struct PlaceArgs {
    /// A capability map's folder, as `screwbatch capability` writes it.
    #[arg(long)]
    map: PathBuf,
    /// Task poses of the tool in the world, (M, 4, 4), float64 or float32.
    #[arg(long)]
    tasks: PathBuf,
    /// A workspace study's folder of the same robot: each candidate also scored by the mean over
    /// the tasks of the largest manipulability in their voxels (a seventh column).
    #[arg(long)]
    workspace: Option<PathBuf>,
    /// Candidate bases on a grid in the world's xy plane, "x0 x1 y0 y1" in metres (default: the
    /// tasks' box widened by the map's reach on every side).
    #[arg(long, conflicts_with = "candidates", allow_hyphen_values = true)]
    area: Option<String>,
    /// The grid's step, metres (default: the map's voxel).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "candidates")]
    step: Option<f64>,
    /// Yaws per position, evenly from 0 (about the world's z).
    #[arg(long, default_value_t = 12, conflicts_with = "candidates")]
    yaws: u32,
    /// The bases' height, metres.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0, conflicts_with = "candidates")]
    z: f64,
    /// Candidate bases as poses in the world, (C, 4, 4), in place of the grid.
    #[arg(long)]
    candidates: Option<PathBuf>,
    /// How many of the best candidates summary.json lists.
    #[arg(long, default_value_t = 10)]
    best: usize,
    /// gpu: the placement kernel; cpu: its f32 twin on every core; cpu-ref: the f64
    /// reference. Without it, gpu where an adapter opens, else cpu.
    #[arg(long, value_parser = super::values::named::<super::Backend>())]
    backend: Option<super::Backend>,
    /// Verify the K best candidates by IK: every task from each, solved by the f64 reference
    /// from --seeds seeds; the summary gives IK's fraction beside the map's.
    #[arg(long, value_parser = super::values::whole_usize(1, 1 << 20))]
    verify: Option<usize>,
    /// The robot to verify with: a built-in or a URDF file (default: the map's robot, where it
    /// is built in); it must be the map's robot and tip.
    #[arg(long, requires = "verify")]
    robot: Option<String>,
    /// The tip link of --robot (default: the robot's own).
    #[arg(long, requires = "verify")]
    tip: Option<String>,
    /// Seeds per task of the verification's IK.
    #[arg(long, default_value_t = screwbatch::batch::IkRequest::default().seeds, value_parser = super::values::whole_usize(1, 1 << 16), requires = "verify")]
    seeds: usize,
    /// A task counts as solved where IK comes within "METRES RADIANS" of it.
    #[arg(long, requires = "verify")]
    tolerance: Option<String>,
    /// Output folder (default placement-<robot>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    gpu: super::GpuArgs,
}

pub fn run(args: PlaceArgs) -> Result<()> {
    let (map, file) = screwbatch::io::maps::read_capability(&args.map)?;
    let (robot, tip) = (file.text(&["robot"])?, file.text(&["tip"])?);
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("placement-{robot}")));
    let mut inputs = vec![("--map", args.map.as_path()), ("--tasks", args.tasks.as_path())];
    if let Some(c) = &args.candidates {
        inputs.push(("--candidates", c.as_path()));
    }
    if let Some(w) = &args.workspace {
        inputs.push(("--workspace", w.as_path()));
    }
    screwbatch::io::output::distinct(&[("--out", &out)], &inputs)?;
    let tasks: Vec<_> = npy::read_poses(&args.tasks, "task poses")?.iter().collect();
    let manipulability = match &args.workspace {
        None => None,
        Some(dir) => {
            let (m, file) = screwbatch::io::maps::read_manipulability(dir)?;
            let of = (file.text(&["robot"])?, file.text(&["tip"])?);
            study::check_study((&of.0, &of.1), (&robot, &tip), &dir.display().to_string())?;
            Some(m)
        }
    };
    let candidates = match &args.candidates {
        Some(path) => Candidates::Poses(npy::read_poses(path, "candidate bases")?.iter().collect()),
        None => {
            let area = args.area.as_deref().map(|t| super::parse_numbers("--area", t, 4)).transpose()?;
            let area = area.map(|a| [a[0], a[1], a[2], a[3]]);
            Candidates::Grid(CandidateGrid::over(area, &tasks, &map.grid, args.step, args.yaws, args.z)?)
        }
    };
    // The verification's robot and tolerance, checked before anything runs.
    let verifier = match args.verify {
        None => None,
        Some(_) => {
            let given = args.robot.as_deref().map(|name| screwbatch::model::load(name, args.tip.as_deref()));
            let chain = study::verifier(given.transpose()?, &robot, &tip)?;
            let tolerance = match &args.tolerance {
                None => study::TaskTolerance::default(),
                Some(t) => {
                    let v = super::parse_numbers("--tolerance", t, 2)?;
                    study::TaskTolerance::new(v[0], v[1])?
                }
            };
            Some((chain, tolerance))
        }
    };
    let folder = screwbatch::io::folder::StudyFolder::create(&out)?;
    let bar = super::workspace::progress_bar(candidates.len() as u64, args.quiet);
    let context = || args.gpu.context().map(std::sync::Arc::new);
    let tick = |done| {
        bar.set_position(done);
        Ok(())
    };
    let (mut placed, note) =
        study::run(&map, &candidates, &tasks, args.backend, args.gpu.asked(), context, tick)?;
    if let Some(m) = &manipulability {
        placed.add_manipulability(m, &candidates, &tasks);
    }
    if let Some(note) = note {
        bar.suspend(|| tell!("warning: {note}"));
    }
    bar.finish_and_clear();
    let mut summary = placed.summary(&candidates, &robot, &tip, args.best);
    let verified = match (&verifier, args.verify) {
        (Some((chain, tolerance)), Some(k)) => {
            let chosen = placed.best(k);
            let bar = super::workspace::progress_bar((chosen.len() * tasks.len()) as u64, args.quiet);
            let request = screwbatch::batch::IkRequest { seeds: args.seeds, ..Default::default() };
            let tick = |done| {
                bar.set_position(done);
                Ok(())
            };
            let v = study::verify(chain, &map, &candidates, &chosen, &tasks, &request, *tolerance, tick)?;
            bar.finish_and_clear();
            Some(v)
        }
        _ => None,
    };
    summary.verified = verified.as_ref().map(study::Verification::summary);
    write_outputs(folder.path(), &placed, &candidates, &tasks, &summary, verified.as_ref())?;
    folder.commit()?;
    say!(
        "{robot}: {} candidates × {} tasks in {:.2} s ({:.3e} lookups/s) on {} ({})",
        summary.candidates,
        summary.tasks,
        summary.wall_s,
        summary.lookups_per_s,
        summary.backend,
        summary.adapter
    );
    if let Some(b) = summary.best.first() {
        say!(
            "best: x {:.3}, y {:.3}, z {:.3}, yaw {:.3} rad: {}/{} tasks reached, mean D {:.4}, least D {:.4}\nwrote {}",
            b.x,
            b.y,
            b.z,
            b.yaw,
            b.tasks_reached,
            summary.tasks,
            b.mean_index,
            b.min_index,
            out.display()
        );
    }
    if let Some(v) = verified.map(|v| v.summary()) {
        say!(
            "verified by IK ({}, within {} m and {} rad): {} of the map's reached tasks solved, {} not; {} solved that the map missed; the largest difference of a candidate's fraction {:.4}",
            v.ik,
            v.tolerance.position_m,
            v.tolerance.orientation_rad,
            v.both,
            v.map_only,
            v.ik_only,
            v.largest_difference
        );
    }
    Ok(())
}

/// The placement's files, each whole or not at all: the scores, the candidates' and the tasks'
/// poses, the heat map (for a grid), and the summary.
fn write_outputs(
    out: &std::path::Path,
    placed: &study::Placement,
    candidates: &Candidates,
    tasks: &[screwbatch::Pose],
    summary: &study::Summary,
    verified: Option<&study::Verification>,
) -> Result<()> {
    let n = candidates.len();
    let cols = placed.columns().len();
    npy::write(&out.join("scores.npy"), &[n, cols], &placed.table(candidates))?;
    let bases: Vec<screwbatch::Pose> = (0..n).map(|k| candidates.base(k)).collect();
    npy::write(&out.join("candidates.npy"), &[n, 4, 4], Poses::from_poses(&bases).as_slice())?;
    npy::write(&out.join("tasks.npy"), &[tasks.len(), 4, 4], Poses::from_poses(tasks).as_slice())?;
    let mut json = serde_json::to_value(summary).map_err(|e| Error::Usage(e.to_string()))?;
    json["files"] = serde_json::json!({
        "scores.npy": "float64 (C, 6), or (C, 7) with a workspace study: per candidate x, y, yaw, then the fraction of the tasks reached, the mean D and the least D, then the mean manipulability (columns)",
        "candidates.npy": "float64 (C, 4, 4): each candidate base's pose in the world",
        "tasks.npy": "float64 (M, 4, 4): the task poses in the world",
    });
    if let Some(v) = verified {
        let (k, m) = (v.candidates.len(), v.tasks);
        npy::write(&out.join("ik_solutions.npy"), &[k, m, v.dof], &v.q)?;
        npy::write(&out.join("ik_solved.npy"), &[k, m], &v.solved_flags())?;
        json["files"]["ik_solutions.npy"] = serde_json::json!(
            "float64 (K, M, dof): IK's best joint solution of each task from each verified candidate (verified.candidates), solved or not"
        );
        json["files"]["ik_solved.npy"] =
            serde_json::json!("float64 (K, M): 1 where IK came within the tolerance of the task, else 0");
    }
    if let (Some(best), Candidates::Grid(g)) = (placed.best_over_yaw(candidates), candidates) {
        json["files"]["placement.png"] =
            serde_json::json!("the best fraction of the tasks reached over the yaws, per position");
        let (nx, ny) = g.dims();
        let values: Vec<Option<f64>> = best.into_iter().map(Some).collect();
        let half = g.step / 2.0;
        plots::heatmap(
            &out.join("placement.png"),
            &plots::Heatmap {
                title: &format!(
                    "{}: tasks reached, best of {} yaws ({} tasks)",
                    summary.robot, g.yaws, summary.tasks
                ),
                x_label: "base x (m)",
                y_label: "base y (m)",
                colorbar_label: "fraction of the tasks reached",
                extent: (
                    g.area[0] - half,
                    g.area[0] + (nx as f64 - 0.5) * g.step,
                    g.area[2] - half,
                    g.area[2] + (ny as f64 - 0.5) * g.step,
                ),
                nx,
                ny,
                values: &values,
            },
        )?;
    }
    let text = serde_json::to_string_pretty(&json).expect("serialisable");
    write_whole(&out.join("summary.json"), |w| w.write_all(text.as_bytes()))
}
