//! `screwbatch bodies --spring ... --damper ...`: each body tied to the inertial frame by a
//! spatial spring and slowed by a damper; `bodies --network FILE.json`: the networks of a file
//! (`io::network`). Either runs as chapter 3's networks on the f64 reference, with each
//! network's energy balance (`dynamics::network`).

use std::path::PathBuf;
use std::time::Instant;

use nalgebra::Vector3;
use serde::Serialize;

use screwbatch::dynamics::network::{
    DamperLink, End, Network, NetworkSteps, SpringLink, Supervisor, simulate_batch,
};
use screwbatch::dynamics::rigid::BodyState;
use screwbatch::io::plots::{self, LinePlot, Series};
use screwbatch::io::write_whole;
use screwbatch::lie::{Damper, Pose, SpatialInertia, Spring};
use screwbatch::{Error, Result};

use super::bodies::median;

/// What the command line asked for: `--spring` and `--damper` on each body, or a `--network`
/// file.
pub struct Run<'a> {
    pub spring: Option<&'a str>,
    pub damper: Option<&'a str>,
    pub network: Option<&'a std::path::Path>,
    pub dt: f64,
    pub steps: usize,
    pub out: PathBuf,
}

/// Bodies whose balances are recorded over time for the plots.
const TRACED: usize = 256;
/// Records per traced body.
const POINTS: usize = 200;

#[derive(Serialize)]
struct Summary {
    /// The networks, and their bodies in all.
    networks: usize,
    bodies: usize,
    steps: usize,
    dt: f64,
    /// The flags' gravity (a file's networks carry their own).
    #[serde(skip_serializing_if = "Option::is_none")]
    gravity: Option<[f64; 3]>,
    /// The network file.
    #[serde(skip_serializing_if = "Option::is_none")]
    network: Option<String>,
    /// K_o and K_t of each body's spring to the inertial frame, as multiples of 1.
    spring: Option<[f64; 2]>,
    /// R's rotational and translational parts, as multiples of 1.
    damper: Option<[f64; 2]>,
    wall_s: f64,
    body_steps_per_s: f64,
    /// Per body `|H(T) − H(0) + dissipated − work| / (1 + |H(0)|)`: the integrator's error.
    balance_residual_median: f64,
    balance_residual_max: f64,
    /// Energy the dampers took, median over the networks (J).
    dissipated_median_j: f64,
    /// Work done on the networks through the supervisor's port, median (J): zero while it is
    /// still.
    work_median_j: f64,
    energy_start_median_j: f64,
    energy_end_median_j: f64,
}

/// "A B": two finite numbers, each ≥ 0, of `flag`.
fn pair(flag: &str, text: &str) -> Result<[f64; 2]> {
    let v = super::parse_numbers(flag, text, 2)?;
    if v.iter().any(|x| *x < 0.0) {
        return Err(Error::Usage(format!("{flag} \"{text}\": give two numbers, each ≥ 0")));
    }
    Ok([v[0], v[1]])
}

/// The networks of `--network`'s file.
pub fn run_file(run: &Run) -> Result<()> {
    let path = run.network.expect("a --network file");
    let networks = screwbatch::io::network::read_networks(path)?;
    // The study replaces its folder as a whole: never the one that holds the file it reads.
    if let (Ok(file), Ok(out)) = (std::fs::canonicalize(path), std::fs::canonicalize(&run.out))
        && file.starts_with(&out)
    {
        return Err(Error::Usage(format!(
            "--out {}: it holds the --network file {}, which the study's folder would replace: write elsewhere",
            run.out.display(),
            path.display()
        )));
    }
    tell!("note: the networks run on the f64 reference, every core");
    report(run, &networks, None, None, None)
}

pub fn run(run: &Run, bodies: &[SpatialInertia], states: &[BodyState], gravity: &Vector3<f64>) -> Result<()> {
    let spring = run.spring.map(|t| pair("--spring", t)).transpose()?;
    let damper = run.damper.map(|t| pair("--damper", t)).transpose()?;
    tell!("note: with --spring or --damper the bodies run as networks on the f64 reference, every core");
    let network = |(b, s): (&SpatialInertia, &BodyState)| Network {
        bodies: vec![*b],
        states: vec![*s],
        springs: spring
            .iter()
            .map(|k| SpringLink {
                spring: Spring::isotropic(k[0], k[1]),
                a: End::Body { body: 0, offset: Pose::identity() },
                b: End::Fixed(Pose::identity()),
            })
            .collect(),
        dampers: damper
            .iter()
            .map(|c| DamperLink { damper: Damper::isotropic(c[0], c[1]), body: 0 })
            .collect(),
        supervisor: Supervisor::still(Pose::identity()),
        gravity: *gravity,
    };
    let networks: Vec<Network> = bodies.iter().zip(states).map(network).collect();
    report(run, &networks, Some(gravity), spring, damper)
}

/// Runs `networks` and writes their energy balances: the summary, and the plots of the first
/// network's terms and of the worst residual over the first [`TRACED`] networks.
fn report(
    run: &Run,
    networks: &[Network],
    gravity: Option<&Vector3<f64>>,
    spring: Option<[f64; 2]>,
    damper: Option<[f64; 2]>,
) -> Result<()> {
    let folder = screwbatch::io::folder::StudyFolder::create(&run.out)?;
    let steps = NetworkSteps { dt: run.dt, steps: run.steps, record_every: 0 };
    let start = Instant::now();
    let runs = simulate_batch(networks, &steps)?;
    let wall_s = start.elapsed().as_secs_f64();
    let relative = |r: &screwbatch::dynamics::network::NetworkRun| {
        r.residual(r.balances.len() - 1).abs() / (1.0 + r.balances[0].total().abs())
    };
    let residuals: Vec<f64> = runs.iter().map(relative).collect();
    let first = |r: &screwbatch::dynamics::network::NetworkRun| r.balances[0];
    let last = |r: &screwbatch::dynamics::network::NetworkRun| *r.balances.last().expect("the end's balance");
    let bodies: usize = networks.iter().map(|n| n.bodies.len()).sum();
    let summary = Summary {
        networks: networks.len(),
        bodies,
        steps: run.steps,
        dt: run.dt,
        gravity: gravity.map(|g| [g.x, g.y, g.z]),
        network: run.network.map(|p| p.display().to_string()),
        spring,
        damper,
        wall_s,
        body_steps_per_s: (bodies * run.steps) as f64 / wall_s.max(1e-9),
        balance_residual_median: median(residuals.clone()),
        balance_residual_max: residuals.iter().copied().fold(0.0, f64::max),
        dissipated_median_j: median(runs.iter().map(|r| last(r).dissipated).collect()),
        work_median_j: median(runs.iter().map(|r| last(r).work).collect()),
        energy_start_median_j: median(runs.iter().map(|r| first(r).total()).collect()),
        energy_end_median_j: median(runs.iter().map(|r| last(r).total()).collect()),
    };
    say!(
        "networks: {} ({} bodies) × {} steps in {:.3} s ({:.3e} body-steps/s); energy {:.3e} → {:.3e} J (median), dissipated {:.3e} J, work {:.3e} J; balance residual median {:.2e}, max {:.2e} (relative)",
        summary.networks,
        summary.bodies,
        summary.steps,
        wall_s,
        summary.body_steps_per_s,
        summary.energy_start_median_j,
        summary.energy_end_median_j,
        summary.dissipated_median_j,
        summary.work_median_j,
        summary.balance_residual_median,
        summary.balance_residual_max
    );
    // The balance over time of the first bodies: the first body's terms, and the worst residual.
    let traced = networks.len().min(TRACED);
    let every = (run.steps / POINTS).max(1);
    let recorded = simulate_batch(&networks[..traced], &NetworkSteps { record_every: every, ..steps })?;
    let body0 = &recorded[0];
    let terms: Vec<Series> =
        [("H, kinetic + potential", 0), ("dissipated", 1), ("work", 2), ("H + dissipated − work", 3)]
            .iter()
            .map(|(name, c)| {
                let points = body0
                    .balances
                    .iter()
                    .map(|b| {
                        (b.time, [b.total(), b.dissipated, b.work, b.total() + b.dissipated - b.work][*c])
                    })
                    .collect();
                Series::new(*name, points, *c)
            })
            .collect();
    let item = if run.network.is_some() { "network 0" } else { "body 0" };
    plots::lines(
        &folder.path().join("energy_balance.png"),
        &LinePlot {
            title: &format!("{item}: energy, dissipation, work and their balance (J)"),
            x_label: "time (s)",
            y_label: "energy (J)",
            log_x: false,
            log_y: false,
            series: &terms,
        },
    )?;
    let worst: Vec<(f64, f64)> = (0..body0.balances.len())
        .map(|k| {
            let w = recorded
                .iter()
                .map(|r| r.residual(k).abs() / (1.0 + r.balances[0].total().abs()))
                .fold(0.0, f64::max);
            (body0.balances[k].time, w.max(1e-17))
        })
        .collect();
    plots::lines(
        &folder.path().join("balance_residual.png"),
        &LinePlot {
            title: &format!(
                "|H(t) − H(0) + dissipated(t) − work(t)| / (1 + |H(0)|), worst of {traced} {}",
                if run.network.is_some() { "networks" } else { "bodies" }
            ),
            x_label: "time (s)",
            y_label: "relative residual",
            log_x: false,
            log_y: true,
            series: &[Series::new("worst", worst, 0)],
        },
    )?;
    let text = serde_json::to_string_pretty(&summary).expect("serialisable");
    write_whole(&folder.path().join("summary.json"), |w| w.write_all(text.as_bytes()))?;
    folder.commit()?;
    say!("wrote {}", run.out.display());
    Ok(())
}
