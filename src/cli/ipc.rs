//! `screwbatch ipc`: the intrinsically passive controller of section 3.3.4 on a robot, over a
//! batch of items (`dynamics::ipc`): their energies over time as percentile bands, the
//! fingertips' paths, and a summary that says whether every item stayed passive.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use nalgebra::Vector3;
use serde::Serialize;

use screwbatch::dynamics::ipc::{Ipc, IpcGains, IpcItem, IpcRun, SETTLED};
use screwbatch::dynamics::network::{NetworkSteps, Supervisor};
use screwbatch::io::plots::{self, LinePlot, Series};
use screwbatch::io::{npy, write_whole};
use screwbatch::lie::Pose;
use screwbatch::model::{Base, Motion, Tree};
use screwbatch::{Error, Result};

#[derive(Args)]
pub struct IpcArgs {
    /// A built-in robot (panda, ur5e, iiwa14) or a URDF file, on a fixed base.
    #[arg(long, default_value = "panda")]
    robot: String,
    /// The fingertip links, separated by commas (default: a built-in's tool link, or the file's
    /// leaves: every fingertip of a hand).
    #[arg(long)]
    tips: Option<String>,
    /// Items, 1 to 1048576.
    #[arg(long, default_value_t = 16, value_parser = super::values::whole_usize(1, 1 << 20))]
    batch: usize,
    /// Steps, 1 to 16777216.
    #[arg(long, default_value_t = 2000, value_parser = super::values::whole_usize(1, 1 << 24))]
    steps: usize,
    /// Time step, seconds.
    #[arg(long, default_value_t = 1e-3)]
    dt: f64,
    /// The fingertip springs' stiffness, N/m, and rotational stiffness, N·m/rad.
    #[arg(long, default_value_t = 500.0)]
    k_tip: f64,
    #[arg(long, default_value_t = 20.0)]
    k_tip_rot: f64,
    /// The supervisor's spring, N/m and N·m/rad (the rotational one by default --k-tip-rot).
    #[arg(long, default_value_t = 200.0)]
    k_v: f64,
    #[arg(long)]
    k_v_rot: Option<f64>,
    /// The object's damper, N·s/m (its rotational part 0.01 of it, N·m·s/rad).
    #[arg(long, default_value_t = 10.0)]
    damping: f64,
    /// The object's mass, kg (its rotational inertia 0.01 of it, kg m²).
    #[arg(long, default_value_t = 1.0)]
    mass: f64,
    /// Friction on every joint, N·m·s/rad.
    #[arg(long, default_value_t = 0.5)]
    joint_damping: f64,
    /// How far each fingertip's spring rests towards the object's centre, 0 to below 1.
    #[arg(long, default_value_t = 0.0)]
    squeeze: f64,
    /// The supervisor's frame from the object's start, "x y z" in metres in the world's axes
    /// (default: where the object starts, the grasp held still).
    #[arg(long, default_value = "0 0 0", allow_hyphen_values = true)]
    offset: String,
    /// One parameter spread over the batch, "NAME=A..B" (linearly, A for the first item and B
    /// for the last): k_tip, k_tip_rot, k_v, k_v_rot, damping, mass or joint_damping.
    #[arg(long)]
    sweep: Option<String>,
    /// Initial configurations, (N, nq) or (1, nq) float64 in `info`'s order (default: each joint
    /// at the middle of its limits, or at 0 without them).
    #[arg(long)]
    q0: Option<PathBuf>,
    /// Output folder (default ipc-<robot>/).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Points per curve in the plots and the saved paths.
const POINTS: usize = 200;

#[derive(Serialize)]
struct ItemSummary {
    gains: [f64; 7],
    energy_start_j: f64,
    energy_end_j: f64,
    dissipated_j: f64,
    supervisor_work_j: f64,
    /// The total energy's largest rise between records, beyond the supervisor's work.
    largest_rise_j: f64,
    passive: bool,
    settled: bool,
    /// How far each fingertip ends from its spring's rest point, m.
    tip_errors_m: Vec<f64>,
}

#[derive(Serialize)]
struct Summary {
    robot: String,
    tips: Vec<String>,
    batch: usize,
    steps: usize,
    dt: f64,
    squeeze: f64,
    offset_m: [f64; 3],
    sweep: Option<String>,
    wall_s: f64,
    all_passive: bool,
    settled: usize,
    /// The gains' order in each item's `gains`.
    gain_names: [&'static str; 7],
    items: Vec<ItemSummary>,
}

const GAINS: [&str; 7] = ["k_tip", "k_tip_rot", "k_v", "k_v_rot", "damping", "mass", "joint_damping"];

/// "NAME=A..B": which gain, and its two ends.
fn sweep(text: &str) -> Result<(usize, f64, f64)> {
    let bad = || Error::Usage(format!("--sweep '{text}': give NAME=A..B, NAME one of {}", GAINS.join(", ")));
    let (name, range) = text.split_once('=').ok_or_else(bad)?;
    let k = GAINS.iter().position(|g| *g == name.trim()).ok_or_else(bad)?;
    let (a, b) = range.split_once("..").ok_or_else(bad)?;
    let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !a.is_finite() || !b.is_finite() {
        return Err(bad());
    }
    Ok((k, a, b))
}

/// Each joint at the middle of its limits (0 without them).
fn middle(tree: &Tree) -> Vec<f64> {
    let mut q = tree.neutral();
    for j in tree.joints().iter().filter(|j| j.mimic.is_none()) {
        if let (Motion::Revolute(_) | Motion::Prismatic(_), Some(l)) = (&j.motion, &j.limits) {
            q[j.q_index] = 0.5 * (l.lower + l.upper);
        }
    }
    q
}

fn quantile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// The items whose fingertip paths `tips.png` draws.
const TIP_PATHS_SHOWN: usize = 8;

pub fn run(args: IpcArgs) -> Result<()> {
    let tree = Tree::load(&args.robot, Base::Fixed)?;
    for w in tree.warnings() {
        tell!("warning: {}: {w}", tree.name());
    }
    let tips: Vec<String> = match &args.tips {
        Some(t) => t.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect(),
        None => match screwbatch::model::builtin::default_tip(&args.robot) {
            Some(tip) => vec![tip.to_string()],
            None => tree.leaves().into_iter().map(String::from).collect(),
        },
    };
    let tip_frames = tree.frames_named(&tips)?;
    let offset = super::parse_numbers("--offset", &args.offset, 3)?;
    let n = args.batch;
    let q0 = match &args.q0 {
        Some(path) => {
            let a = npy::read(path)?;
            let (rows, _) =
                a.expect_2d(path, &format!("configurations ({} coordinates)", tree.nq()), Some(tree.nq()))?;
            tree.check_rows(&a.data, &path.display().to_string(), false)?;
            match rows {
                1 => vec![a.data.clone(); n],
                r if r == n => a.data.chunks(tree.nq()).map(|c| c.to_vec()).collect(),
                r => {
                    return Err(Error::Shape {
                        input: path.display().to_string(),
                        message: format!("{r} rows for --batch {n}: give one, or one per item"),
                    });
                }
            }
        }
        None => vec![middle(&tree); n],
    };
    let base = [
        args.k_tip,
        args.k_tip_rot,
        args.k_v,
        args.k_v_rot.unwrap_or(args.k_tip_rot),
        args.damping,
        args.mass,
        args.joint_damping,
    ];
    let swept = args.sweep.as_deref().map(sweep).transpose()?;
    let gains: Vec<[f64; 7]> = (0..n)
        .map(|i| {
            let mut g = base;
            if let Some((k, a, b)) = swept {
                g[k] = if n == 1 { a } else { a + (b - a) * i as f64 / (n - 1) as f64 };
            }
            g
        })
        .collect();
    let ipc = Ipc { tree: &tree, tips: tip_frames, squeeze: args.squeeze };
    let shift = Pose::from_translation(Vector3::new(offset[0], offset[1], offset[2]));
    let items: Vec<IpcItem> = q0
        .iter()
        .zip(&gains)
        .map(|(q, g)| {
            let gains = IpcGains {
                k_tip: g[0],
                k_tip_rot: g[1],
                k_v: g[2],
                k_v_rot: g[3],
                damping: g[4],
                mass: g[5],
                joint_damping: g[6],
            };
            let start = ipc.object_start(q);
            IpcItem { q0: q.clone(), gains, supervisor: Some(Supervisor::still(shift * start)) }
        })
        .collect();
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("ipc-{}", stem(&args.robot))));
    let folder = screwbatch::io::folder::StudyFolder::create(&out)?;
    let steps = NetworkSteps { dt: args.dt, steps: args.steps, record_every: (args.steps / POINTS).max(1) };
    let started = Instant::now();
    let runs = ipc.simulate(&items, &steps)?;
    let wall_s = started.elapsed().as_secs_f64();
    let total = |r: &IpcRun, k: usize| r.robot_energy[k] + r.controller_energy[k];
    let summaries: Vec<ItemSummary> = runs
        .iter()
        .zip(&gains)
        .map(|(r, g)| {
            let last = r.time.len() - 1;
            ItemSummary {
                gains: *g,
                energy_start_j: total(r, 0),
                energy_end_j: total(r, last),
                dissipated_j: r.dissipated[last],
                supervisor_work_j: r.supervisor_work[last],
                largest_rise_j: r.largest_rise,
                passive: r.passive(),
                settled: r.settled(SETTLED),
                tip_errors_m: r.tips.iter().zip(&r.tip_targets).map(|(t, g)| (t.p - g.p).norm()).collect(),
            }
        })
        .collect();
    let all_passive = summaries.iter().all(|s| s.passive);
    let settled = summaries.iter().filter(|s| s.settled).count();
    say!(
        "ipc: {n} items × {} steps of {} s in {wall_s:.2} s; passive: {} ({} of {n}); settled: {settled} of {n}",
        args.steps,
        args.dt,
        if all_passive { "every item" } else { "NOT every item" },
        summaries.iter().filter(|s| s.passive).count()
    );
    // The energies over time, as bands over the items: the median and the 5% and 95% points.
    let records = runs[0].time.len();
    let band = |f: &dyn Fn(&IpcRun, usize) -> f64, name: &str, colour: usize| -> Vec<Series> {
        let mut lines = [Vec::new(), Vec::new(), Vec::new()];
        for k in 0..records {
            let mut x: Vec<f64> = runs.iter().map(|r| f(r, k)).collect();
            x.sort_by(f64::total_cmp);
            for (line, p) in lines.iter_mut().zip([0.05, 0.5, 0.95]) {
                line.push((runs[0].time[k], quantile(&x, p)));
            }
        }
        let [low, mid, high] = lines;
        vec![
            Series::new(format!("{name}, median"), mid, colour),
            Series { dashed: true, ..Series::new(format!("{name}, 5% and 95%"), low, colour) },
            Series { dashed: true, ..Series::new("", high, colour) },
        ]
    };
    let mut series = band(&|r, k| total(r, k), "total", 0);
    series.extend(band(&|r, k| r.robot_energy[k], "robot", 1));
    series.extend(band(&|r, k| r.controller_energy[k], "controller", 2));
    series.extend(band(&|r, k| r.dissipated[k], "dissipated", 3));
    plots::lines(
        &folder.path().join("energy.png"),
        &LinePlot {
            title: &format!("{}: energies over {n} items (J)", tree.name()),
            x_label: "time (s)",
            y_label: "energy (J)",
            log_x: false,
            log_y: false,
            series: &series,
        },
    )?;
    // The fingertips' paths, seen from above, for the first items (all of them in tips.npy): a
    // line per tip and item, coloured by tip, a marker where each starts.
    let shown = n.min(TIP_PATHS_SHOWN);
    let mut paths_xy = Vec::new();
    for (i, r) in runs.iter().take(shown).enumerate() {
        for (t, name) in tips.iter().enumerate() {
            let points: Vec<(f64, f64)> = r.tip_path.iter().map(|p| (p[t].x, p[t].y)).collect();
            let label = if i == 0 { name.clone() } else { String::new() };
            paths_xy.push(Series::new(label, points.clone(), t));
            let start =
                Series { marker: plots::Marker::Circle, line: false, ..Series::new("", vec![points[0]], t) };
            paths_xy.push(start);
        }
    }
    plots::lines(
        &folder.path().join("tips.png"),
        &LinePlot {
            title: &format!("{}: fingertip paths from above, {shown} of {n} items (m)", tree.name()),
            x_label: "x (m)",
            y_label: "y (m)",
            log_x: false,
            log_y: false,
            series: &paths_xy,
        },
    )?;
    // Per record and item, the total energy, the robot's, the controller's, the dissipated and the
    // supervisor's work; and each fingertip's path.
    let mut energy = Vec::with_capacity(records * n * 5);
    let mut paths = Vec::with_capacity(records * n * tips.len() * 3);
    for k in 0..records {
        for r in &runs {
            energy.extend([
                total(r, k),
                r.robot_energy[k],
                r.controller_energy[k],
                r.dissipated[k],
                r.supervisor_work[k],
            ]);
            paths.extend(r.tip_path[k].iter().flat_map(|p| [p.x, p.y, p.z]));
        }
    }
    npy::write(&folder.path().join("energy.npy"), &[records, n, 5], &energy)?;
    npy::write(&folder.path().join("tips.npy"), &[records, n, tips.len(), 3], &paths)?;
    npy::write(&folder.path().join("time.npy"), &[records], &runs[0].time)?;
    let summary = Summary {
        robot: tree.name().to_string(),
        tips,
        batch: n,
        steps: args.steps,
        dt: args.dt,
        squeeze: args.squeeze,
        offset_m: [offset[0], offset[1], offset[2]],
        sweep: args.sweep.clone(),
        wall_s,
        all_passive,
        settled,
        gain_names: GAINS,
        items: summaries,
    };
    let text = serde_json::to_string_pretty(&summary).expect("serialisable");
    write_whole(&folder.path().join("summary.json"), |w| w.write_all(text.as_bytes()))?;
    folder.commit()?;
    say!("wrote {}", out.display());
    Ok(())
}

fn stem(robot: &str) -> String {
    std::path::Path::new(robot).file_stem().map_or(robot.to_string(), |s| s.to_string_lossy().into_owned())
}
