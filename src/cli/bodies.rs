//! `screwbatch bodies`: many free rigid bodies stepped by each integrator, their energy and
//! momentum drift, and pictures; `--demo dzhanibekov` for the intermediate-axis flip.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use nalgebra::Vector3;
use serde::Serialize;

use super::{GpuArgs, parse_gravity};
use screwbatch::dynamics::rigid::{self, BodyState, Integrator, Steps};
use screwbatch::io::plots::{self, LinePlot, Series};
use screwbatch::io::write_whole;
use screwbatch::lie::{Pose, SpatialInertia, Twist};
use screwbatch::{Error, Result};

#[derive(Args)]
pub struct BodiesArgs {
    /// Number of random bodies: 1 to 4294967296 (2^32: their indices are 32-bit).
    #[arg(long, allow_negative_numbers = true, default_value_t = 100_000, value_parser = super::values::whole_usize(1, 1 << 32))]
    bodies: usize,
    /// Bodies from a file instead, float64 (N, 28): mass, centre of mass (3), J_com (xx, yy, zz,
    /// xy, xz, yz), R row-major (9), p (3), body twist ω (3), v (3).
    #[arg(long, conflicts_with = "bodies")]
    input: Option<PathBuf>,
    /// Steps per body, 1 to 16777216 (default 1000; 20,000 for the demo).
    #[arg(long, allow_negative_numbers = true, value_parser = super::values::whole_usize(0, u64::MAX))]
    steps: Option<usize>,
    /// Time step, seconds: positive and finite (in f32 too, on an f32 backend).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-3)]
    dt: f64,
    /// lie-euler, rkmk4, midpoint, or all.
    #[arg(long, default_value = "all")]
    integrator: String,
    /// gpu; cpu, the fast f32 SIMD path (with --precision f64, the reference on every core);
    /// cpu-ref, the f64 reference.
    #[arg(long, value_parser = super::values::named::<super::Backend>(), default_value = "gpu")]
    backend: super::Backend,
    /// Gravity in the inertial frame, m/s², as "gx gy gz": three finite numbers, within f32's
    /// range (3.4e38) on an f32 backend (default none: torque-free bodies).
    #[arg(long, default_value = "0 0 0", allow_hyphen_values = true)]
    gravity: String,
    /// The random bodies' seed: any whole number from 0 to 2^64 − 1.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0, value_parser = super::values::any_whole)]
    seed: u64,
    /// Output folder (default bodies/, or dzhanibekov/ for the demo).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Tie each body to the inertial frame by chapter 3's spatial spring, "K_ROT K_TRANS"
    /// (N·m/rad, N/m, each ≥ 0): K_o = K_ROT·1, K_t = K_TRANS·1, at rest where the body's frame
    /// is the inertial frame. The bodies then run as networks on the f64 reference, and report
    /// their energy balance.
    #[arg(long, allow_hyphen_values = true)]
    spring: Option<String>,
    /// A damper on each body, "C_ROT C_TRANS" (N·m·s/rad, N·s/m, each ≥ 0), against the inertial
    /// frame; as --spring, the bodies run as networks.
    #[arg(long, allow_hyphen_values = true)]
    damper: Option<String>,
    /// Networks of chapter 3's elements from a JSON file (one, or an array of them: a batch):
    /// bodies, springs between bodies, fixed frames and the supervisor, dampers, gravity
    /// (docs/interaction.md gives the format). They run on the f64 reference, as --spring's.
    #[arg(long, conflicts_with_all = ["spring", "damper", "input", "demo", "bodies", "gravity", "seed", "integrator", "backend"])]
    network: Option<PathBuf>,
    /// A torque-free body spinning near its intermediate axis: it flips over and back.
    #[arg(long, value_enum)]
    demo: Option<Demo>,
    #[command(flatten)]
    gpu: GpuArgs,
}

#[derive(ValueEnum, Clone, Copy, PartialEq, Eq)]
enum Demo {
    Dzhanibekov,
}

/// Bodies whose trajectories are recorded for the energy plot.
const TRACED: usize = 256;
/// Points per trajectory in the plots.
const POINTS: usize = 200;

#[derive(Serialize)]
struct IntegratorSummary {
    integrator: &'static str,
    wall_s: f64,
    body_steps_per_s: f64,
    energy_drift_median: f64,
    energy_drift_max: f64,
    momentum_drift_median: f64,
    momentum_drift_max: f64,
}

#[derive(Serialize)]
struct Summary {
    bodies: usize,
    steps: usize,
    dt: f64,
    gravity: [f64; 3],
    seed: u64,
    backend: &'static str,
    adapter: String,
    precision: &'static str,
    /// Relative drifts, `|E_K − E_0| / |E_0|` and `|N_K − N_0| / |N_0|` (N: the momentum in the
    /// inertial frame, conserved only without gravity), over every body.
    integrators: Vec<IntegratorSummary>,
}

/// The middle value (0 for none).
pub(super) fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    if x.is_empty() { 0.0 } else { x[x.len() / 2] }
}

pub fn run(args: BodiesArgs) -> Result<()> {
    if let Some(path) = &args.network {
        let run = super::network::Run {
            spring: None,
            damper: None,
            network: Some(path),
            dt: args.dt,
            steps: args.steps.unwrap_or(1000),
            out: args.out.clone().unwrap_or_else(|| PathBuf::from("bodies")),
        };
        return super::network::run_file(&run);
    }
    let integrators = match args.integrator.as_str() {
        "all" => Integrator::ALL.to_vec(),
        s => vec![Integrator::parse(s)?],
    };
    let gravity = parse_gravity(&args.gravity)?;
    // No input file has a dtype here: f32 unless --precision f64 (on `cpu`, the reference).
    let backend = super::open(args.backend, &args.gpu, screwbatch::io::npy::Dtype::F32)?;
    let (adapter, precision, backend_name) = (backend.describe(), backend.precision().name(), backend.name());
    if args.demo == Some(Demo::Dzhanibekov) {
        let out = args.out.clone().unwrap_or_else(|| PathBuf::from("dzhanibekov"));
        return dzhanibekov(&out, &backend, &args);
    }
    let (bodies, states) = match &args.input {
        Some(path) => read_bodies(path)?,
        None => rigid::random_bodies(args.bodies, args.seed)?,
    };
    if bodies.is_empty() {
        return Err(Error::Usage("no bodies: give --bodies 1 or more, or a non-empty --input".into()));
    }
    if args.spring.is_some() || args.damper.is_some() {
        let run = super::network::Run {
            spring: args.spring.as_deref(),
            damper: args.damper.as_deref(),
            network: None,
            dt: args.dt,
            steps: args.steps.unwrap_or(1000),
            out: args.out.clone().unwrap_or_else(|| PathBuf::from("bodies")),
        };
        return super::network::run(&run, &bodies, &states, &gravity);
    }
    let n_bodies = bodies.len();
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("bodies"));
    let n_steps = args.steps.unwrap_or(1000);
    let folder = screwbatch::io::folder::StudyFolder::create(&out)?;
    let mut summaries = Vec::new();
    let mut energy_series = Vec::new();
    for (k, &integrator) in integrators.iter().enumerate() {
        let steps = Steps { integrator, dt: args.dt, steps: n_steps, record_every: 0 };
        steps.check()?;
        // One body, one step first: on the GPU the integrator's pipeline is compiled at its first
        // call (on lavapipe a tenth of a second), which the wall time and rate are not to include.
        let warm_up = Steps { steps: 1, ..steps };
        backend.simulate(&bodies[..1], &states[..1], &[], &gravity, &warm_up)?;
        let start = Instant::now();
        let (finals, _) = backend.simulate(&bodies, &states, &[], &gravity, &steps)?;
        let wall_s = start.elapsed().as_secs_f64();
        let drifts: Vec<(f64, f64)> = bodies
            .iter()
            .zip(&states)
            .zip(&finals)
            .map(|((b, s0), s1)| rigid::drift(b, s0, s1, &gravity))
            .collect();
        let (e, n): (Vec<f64>, Vec<f64>) = drifts.into_iter().unzip();
        let s = IntegratorSummary {
            integrator: integrator.name(),
            wall_s,
            body_steps_per_s: (n_bodies * n_steps) as f64 / wall_s.max(1e-9),
            energy_drift_median: median(e.clone()),
            energy_drift_max: e.iter().copied().fold(0.0, f64::max),
            momentum_drift_median: median(n.clone()),
            momentum_drift_max: n.iter().copied().fold(0.0, f64::max),
        };
        say!(
            "{:<10} {} bodies × {} steps in {:.3} s ({:.3e} body-steps/s); energy drift median {:.2e}, max {:.2e}; momentum drift max {:.2e}",
            s.integrator,
            n_bodies,
            n_steps,
            wall_s,
            s.body_steps_per_s,
            s.energy_drift_median,
            s.energy_drift_max,
            s.momentum_drift_max
        );
        summaries.push(s);
        // The energy error against time, the worst of the first bodies at each record.
        let traced = n_bodies.min(TRACED);
        let every = (n_steps / POINTS).max(1);
        let steps = Steps { record_every: every, ..steps };
        let (_, records) = backend.simulate(&bodies[..traced], &states[..traced], &[], &gravity, &steps)?;
        let points: Vec<(f64, f64)> = (0..steps.records())
            .map(|r| {
                let worst = (0..traced)
                    .map(|i| rigid::drift(&bodies[i], &states[i], &records[i][r], &gravity).0)
                    .fold(0.0, f64::max);
                ((r + 1) as f64 * every as f64 * args.dt, worst.max(1e-17))
            })
            .collect();
        energy_series.push(Series::new(integrator.name(), points, k));
    }
    let summary = Summary {
        bodies: n_bodies,
        steps: n_steps,
        dt: args.dt,
        gravity: [gravity.x, gravity.y, gravity.z],
        seed: args.seed,
        backend: backend_name,
        adapter,
        precision,
        integrators: summaries,
    };
    write_json(&folder.path().join("summary.json"), &summary)?;
    let title = format!("relative energy error, worst of {} bodies ({precision})", n_bodies.min(TRACED));
    plots::lines(
        &folder.path().join("energy_error.png"),
        &LinePlot {
            title: &title,
            x_label: "time (s)",
            y_label: "|E(t) − E(0)| / |E(0)|",
            log_x: false,
            log_y: true,
            series: &energy_series,
        },
    )?;
    folder.commit()?;
    say!("wrote {}", out.display());
    Ok(())
}

/// Reads `--input`: each row a body's inertia, pose and body twist, checked
/// ([`rigid::bodies_from_rows`], the library's one reader of the format).
fn read_bodies(path: &Path) -> Result<(Vec<SpatialInertia>, Vec<BodyState>)> {
    let a = screwbatch::io::npy::read(path)?;
    a.expect_2d(path, "bodies", Some(rigid::BODY_COLUMNS.len()))?;
    rigid::bodies_from_rows(&a.data, &path.display().to_string())
}

fn write_json(path: &Path, value: &impl Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value).expect("serialisable");
    write_whole(path, |w| w.write_all(text.as_bytes()))
}

/// J = diag(1, 2, 3) kg m², spinning at 5 rad/s about the intermediate axis, nudged by 0.01 rad/s
/// about the others.
fn dzhanibekov(out: &Path, backend: &screwbatch::Backend, args: &BodiesArgs) -> Result<()> {
    let folder = screwbatch::io::folder::StudyFolder::create(out)?;
    let body = SpatialInertia::new(
        1.0,
        Vector3::zeros(),
        nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
    )
    .expect("physical");
    let state = BodyState {
        pose: Pose::identity(),
        twist: Twist::new(Vector3::new(0.01, 5.0, 0.01), Vector3::zeros()),
    };
    let integrator =
        if args.integrator == "all" { Integrator::Midpoint } else { Integrator::parse(&args.integrator)? };
    let steps = args.steps.unwrap_or(20_000);
    let run = Steps { integrator, dt: args.dt, steps, record_every: (steps / 2000).max(1) };
    run.check()?;
    let (_, records) = backend.simulate(&[body], &[state], &[], &Vector3::zeros(), &run)?;
    let t = |r: usize| (r + 1) as f64 * run.record_every as f64 * run.dt;
    let series: Vec<Series> = ["ω1", "ω2 (intermediate)", "ω3"]
        .iter()
        .enumerate()
        .map(|(a, name)| {
            Series::new(*name, records[0].iter().enumerate().map(|(r, s)| (t(r), s.twist.w[a])).collect(), a)
        })
        .collect();
    let flips = records[0].windows(2).filter(|w| (w[0].twist.w.y > 0.0) != (w[1].twist.w.y > 0.0)).count();
    let (energy_drift, momentum_drift) =
        rigid::drift(&body, &state, records[0].last().expect("records"), &Vector3::zeros());
    plots::lines(
        &folder.path().join("dzhanibekov.png"),
        &LinePlot {
            title: &format!("Dzhanibekov: J = diag(1, 2, 3), {} , Δt = {} s", integrator.name(), run.dt),
            x_label: "time (s)",
            y_label: "body angular velocity (rad/s)",
            log_x: false,
            log_y: false,
            series: &series,
        },
    )?;
    write_json(
        &folder.path().join("summary.json"),
        &serde_json::json!({
            "demo": "dzhanibekov",
            "moments": [1.0, 2.0, 3.0],
            "omega0": [0.01, 5.0, 0.01],
            "integrator": integrator.name(),
            "dt": run.dt,
            "steps": steps,
            "sign_changes_of_omega2": flips,
            "energy_drift": energy_drift,
            "momentum_drift": momentum_drift,
        }),
    )?;
    folder.commit()?;
    say!(
        "dzhanibekov: ω2 changed sign {flips} times in {:.1} s; energy drift {energy_drift:.2e}, momentum drift {momentum_drift:.2e}\nwrote {}",
        steps as f64 * run.dt,
        out.display()
    );
    Ok(())
}
