//! Throughput measurements, every backend on the same work in the same run: what
//! `screwbatch bench` prints and what `BENCHMARKS.md` records.
//!
//! Each figure is the median of repeated runs after a warm-up. Throughput is configurations per
//! second. For the GPU, the end-to-end time (upload, dispatch, read-back) stands beside the
//! kernel-only time on a resident batch (timestamp queries where the adapter has them, else the
//! wall time of submit-and-wait).

use std::time::{Duration, Instant};

use serde::Serialize;

use screwbatch::error::{Error, Result};
use screwbatch::gpu::{self, GpuChain, GpuContext, Precision};
use screwbatch::kinematics::{self, Frame};
use screwbatch::model::Chain;

/// A benchmarked kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kernel {
    /// Forward kinematics: the tip pose.
    Fk,
    /// The tip pose and the world-aligned Jacobian.
    Jacobian,
    /// The fused workspace study: sample, FK, Jacobian, singular values, voxel reduction.
    Workspace,
    /// Inverse dynamics with gravity.
    Rnea,
    /// The mass matrix.
    Crba,
    /// Forward dynamics.
    Aba,
    /// Free rigid bodies, [`BODY_STEPS`] midpoint steps each: throughput in body-steps per second.
    Bodies,
    /// Inverse kinematics of reachable targets, [`Plan::ik_seeds`] seeds each: targets per second.
    Ik,
}

/// Seeds per target in the `ik` kernel of the bench by default (cuRobo's figure is for 16).
pub const IK_SEEDS: usize = 16;

/// Steps per body in the `bodies` kernel of the bench.
pub const BODY_STEPS: usize = 100;

/// The largest IK batch measured: a target takes the reference about 0.3 ms (a thousand times a
/// configuration's FK), so 1e6 targets would take it minutes per repeat.
pub const IK_MAX_BATCH: usize = 10_000;

/// Whether `size` is measured for `kernel`: IK stops at [`IK_MAX_BATCH`].
pub fn measures_size(kernel: Kernel, size: usize) -> bool {
    kernel != Kernel::Ik || size <= IK_MAX_BATCH
}

impl Kernel {
    pub const ALL: [Kernel; 8] = [
        Kernel::Fk,
        Kernel::Jacobian,
        Kernel::Workspace,
        Kernel::Rnea,
        Kernel::Crba,
        Kernel::Aba,
        Kernel::Bodies,
        Kernel::Ik,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Fk => "fk",
            Kernel::Jacobian => "jacobian",
            Kernel::Workspace => "workspace",
            Kernel::Rnea => "rnea",
            Kernel::Crba => "crba",
            Kernel::Aba => "aba",
            Kernel::Bodies => "bodies",
            Kernel::Ik => "ik",
        }
    }

    /// The chain algorithm of a dynamics kernel.
    fn algorithm(self) -> Option<screwbatch::dynamics::Algorithm> {
        use screwbatch::dynamics::Algorithm;
        match self {
            Kernel::Rnea => Some(Algorithm::Rnea),
            Kernel::Crba => Some(Algorithm::Crba),
            Kernel::Aba => Some(Algorithm::Aba),
            _ => None,
        }
    }

    pub fn parse(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            Error::Usage(format!(
                "unknown kernel '{s}': the bench has {} so far",
                Self::ALL.map(|k| k.name()).join(", ")
            ))
        })
    }
}

/// A backend of the bench.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Backend {
    /// The f64 nalgebra reference, one thread.
    #[serde(rename = "cpu-ref")]
    CpuRef,
    /// The fast path: f32, SIMD across configurations, every core.
    #[serde(rename = "cpu")]
    Cpu,
    /// The GPU through wgpu.
    #[serde(rename = "gpu")]
    Gpu,
    /// Pinocchio's C++, one thread, per call (`bench --compare-pinocchio`, benches/pinocchio):
    /// not ours to run, only to measure beside.
    #[serde(rename = "pinocchio")]
    Pinocchio,
}

impl Backend {
    pub fn name(self) -> &'static str {
        match self {
            Backend::CpuRef => "cpu-ref",
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
            Backend::Pinocchio => "pinocchio",
        }
    }

    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "cpu-ref" => Ok(Backend::CpuRef),
            "cpu" => Ok(Backend::Cpu),
            "gpu" => Ok(Backend::Gpu),
            other => Err(Error::Usage(format!("unknown backend '{other}': use cpu-ref, cpu or gpu"))),
        }
    }
}

/// One measurement.
#[derive(Clone, Debug, Serialize)]
pub struct Record {
    /// The CPU model and core count of the machine that ran it.
    pub machine: String,
    pub kernel: Kernel,
    pub backend: Backend,
    pub adapter: String,
    pub precision: &'static str,
    pub batch: usize,
    pub repeats: usize,
    /// Median end-to-end seconds for the whole batch.
    pub median_s: f64,
    pub throughput_per_s: f64,
    /// Median seconds without the result's allocation and transfer: for the GPU a resident
    /// batch, for `cpu` a reused output buffer.
    pub kernel_median_s: Option<f64>,
    pub kernel_throughput_per_s: Option<f64>,
    /// How the kernel-only time was taken: "timestamp-query", "submit-wait" or "resident-f32".
    pub kernel_timer: Option<&'static str>,
    /// Seeds per target, for `ik`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seeds: Option<usize>,
}

/// What to measure.
pub struct Plan {
    pub kernels: Vec<Kernel>,
    pub sizes: Vec<usize>,
    pub backends: Vec<Backend>,
    pub precision: Precision,
    /// Time spent repeating each measurement, after the warm-up.
    pub budget: Duration,
    pub seed: u64,
    /// Seeds per target of the `ik` kernel.
    pub ik_seeds: usize,
}

/// The machine, for the records.
#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    pub cpu: String,
    pub cores: usize,
    pub os: String,
}

impl Machine {
    pub fn here() -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        Self {
            cpu,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            os: std::env::consts::OS.to_string(),
        }
    }
}

/// Runs the plan; `progress` hears of each record as it is made. Sizes that
/// [`measures_size`] refuses are left out.
pub fn run(
    chain: &Chain,
    plan: &Plan,
    ctx: Option<&GpuContext>,
    mut progress: impl FnMut(&Record),
) -> Result<Vec<Record>> {
    let mut records = Vec::new();
    let gpu_chain = match (ctx, plan.backends.contains(&Backend::Gpu)) {
        (Some(ctx), true) => Some(GpuChain::new(ctx, chain, plan.precision)?),
        (None, true) => return Err(Error::NoAdapter { detail: " for the gpu backend".into() }),
        _ => None,
    };
    chain.require_uncoupled("the bench")?;
    let fast_chain = screwbatch::fast::FastChain::new(chain);
    let fast_robot = screwbatch::batch::Robot::new(chain, &screwbatch::batch::Backend::Fast)?;
    let mut rng = screwbatch::model::configurations::Counter::new(plan.seed);
    for &size in &plan.sizes {
        let q = rng.configurations(chain, size)?;
        for &kernel in plan.kernels.iter().filter(|&&k| measures_size(k, size)) {
            for &backend in &plan.backends {
                let record = match backend {
                    // Its figures come from its own binary (`bench --compare-pinocchio`).
                    Backend::Pinocchio => continue,
                    _ if kernel == Kernel::Workspace => workspace(chain, backend, ctx, size, plan)?,
                    _ if kernel.algorithm().is_some() => dynamics(chain, kernel, backend, ctx, &q, plan)?,
                    _ if kernel == Kernel::Bodies => bodies(backend, ctx, size, plan)?,
                    _ if kernel == Kernel::Ik => ik(chain, backend, ctx, gpu_chain.as_ref(), &q, plan)?,
                    Backend::CpuRef => cpu_ref(chain, kernel, &q, size, plan.budget),
                    Backend::Cpu => cpu_fast(&fast_robot, &fast_chain, kernel, &q, size, plan.budget)?,
                    Backend::Gpu => {
                        on_gpu(ctx.unwrap(), gpu_chain.as_ref().unwrap(), kernel, &q, size, plan)?
                    }
                };
                progress(&record);
                records.push(record);
            }
        }
    }
    Ok(records)
}

/// Repeats `f` after one warm-up until `budget` is spent (at least 3 times, at most 50), and
/// returns the median of its measured durations.
fn median_of(budget: Duration, mut f: impl FnMut() -> Result<Duration>) -> Result<(Duration, usize)> {
    f()?;
    let start = Instant::now();
    let mut times = Vec::new();
    while times.len() < 3 || (start.elapsed() < budget && times.len() < 50) {
        times.push(f()?);
    }
    times.sort();
    Ok((times[times.len() / 2], times.len()))
}

/// [`median_of`] the time of calls to `f`, each result kept from the optimiser and dropped.
fn median_of_calls<T>(budget: Duration, mut f: impl FnMut() -> Result<T>) -> Result<(Duration, usize)> {
    median_of(budget, || {
        let start = Instant::now();
        drop(std::hint::black_box(f()?));
        Ok(start.elapsed())
    })
}

fn timed(f: impl FnOnce()) -> Duration {
    let start = Instant::now();
    f();
    start.elapsed()
}

fn cpu_ref(chain: &Chain, kernel: Kernel, q: &[f64], n: usize, budget: Duration) -> Record {
    let dof = chain.dof();
    let (median, repeats) = median_of(budget, || {
        Ok(timed(|| match kernel {
            Kernel::Fk => q.chunks_exact(dof).for_each(|qi| {
                std::hint::black_box(kinematics::fk_space(chain, qi));
            }),
            Kernel::Jacobian => q.chunks_exact(dof).for_each(|qi| {
                std::hint::black_box(kinematics::fk_space(chain, qi));
                std::hint::black_box(kinematics::jacobian(chain, qi, Frame::WorldAligned));
            }),
            _ => unreachable!("measured by workspace() or dynamics()"),
        }))
    })
    .expect("the CPU reference does not fail");
    record(kernel, Backend::CpuRef, "cpu (f64 reference, 1 thread)".into(), "f64", n, repeats, median, None)
}

/// The workspace study of `n` samples (sampled in the kernel, so `q` is not used), end to end:
/// only the reduction comes back, so there is no separate kernel-only time.
fn workspace(
    chain: &Chain,
    backend: Backend,
    ctx: Option<&GpuContext>,
    n: usize,
    plan: &Plan,
) -> Result<Record> {
    use screwbatch::studies::workspace as ws;
    let mut options = ws::Options::new(n as u64);
    options.seed = plan.seed;
    // The fused uniform study: its throughput is the kernel's (refinement is a study choice).
    options.refine = None;
    let mut adapter = String::new();
    // The GPU's kernel-only time: its dispatches' timestamps, summed per run.
    let mut kernel_s = Vec::new();
    let (median, repeats) = median_of(plan.budget, || {
        let start = Instant::now();
        let w = match (backend, ctx) {
            (Backend::Gpu, Some(ctx)) => ws::run_gpu(ctx, chain, &options, |_| {})?,
            (Backend::Cpu, _) => ws::run_fast(chain, &options, |_| {})?,
            _ => ws::run_cpu(chain, &options, |_| {})?,
        };
        adapter = w.adapter;
        kernel_s.extend(w.kernel_s.filter(|&s| s > 0.0));
        Ok(start.elapsed())
    })?;
    let precision = if backend == Backend::CpuRef { "f64" } else { "f32" };
    kernel_s.sort_by(f64::total_cmp);
    let kernel_time =
        kernel_s.get(kernel_s.len() / 2).map(|&s| (Duration::from_secs_f64(s), "timestamp-query"));
    Ok(record(Kernel::Workspace, backend, adapter, precision, n, repeats, median, kernel_time))
}

/// A dynamics kernel on random states (q within limits, q̇ and q̈ or τ in ±1): the reference
/// one call after another on one thread, as Pinocchio's figures are taken; the GPU end to end.
fn dynamics(
    chain: &Chain,
    kernel: Kernel,
    backend: Backend,
    ctx: Option<&GpuContext>,
    q: &[f64],
    plan: &Plan,
) -> Result<Record> {
    use screwbatch::dynamics::{self as dynamics, Algorithm, Batch};
    let algo = kernel.algorithm().expect("a dynamics kernel");
    let (n, dof) = (q.len() / chain.dof(), chain.dof());
    use screwbatch::sampling::{random_bits, unit};
    let seed = (plan.seed as u32) ^ 0x5eed;
    let draw = |dim: u32| -> Vec<f64> {
        (0..n * dof).map(|k| 2.0 * unit(random_bits(seed, k as u32, dim)) - 1.0).collect()
    };
    let (qd, x) = (draw(0), draw(1));
    let g = nalgebra::Vector3::from(dynamics::STANDARD_GRAVITY);
    let batch = Batch { q, qd: &qd, x: &x };
    let mut kernel_time = None;
    let (median, repeats, adapter, precision) = match (backend, ctx) {
        (Backend::Gpu, Some(ctx)) => {
            let gd = gpu::GpuDynamics::new(ctx, chain, &g, plan.precision)?;
            let (m, r) = median_of_calls(plan.budget, || gpu::dynamics::run(ctx, &gd, algo, &batch))?;
            kernel_time = Some(kernel_only(ctx, &gpu::dynamics::resident(ctx, &gd, algo, &batch)?, plan)?);
            (m, r, ctx.adapter().name.clone(), plan.precision.name())
        }
        (Backend::Cpu, _) => {
            let model = screwbatch::fast::dynamics::FastModel::new(chain, &g);
            let (m, r) = median_of(plan.budget, || {
                Ok(timed(|| {
                    drop(std::hint::black_box(screwbatch::fast::dynamics::run(&model, algo, &batch)))
                }))
            })?;
            (m, r, screwbatch::fast::describe(), "f32")
        }
        _ => {
            let model = dynamics::Model::new(chain);
            let (m, r) = median_of(plan.budget, || {
                Ok(timed(|| {
                    for i in 0..n {
                        let r = i * dof..(i + 1) * dof;
                        match algo {
                            Algorithm::Rnea => drop(std::hint::black_box(dynamics::rnea(
                                &model,
                                &q[r.clone()],
                                &qd[r.clone()],
                                &x[r],
                                &g,
                            ))),
                            Algorithm::Crba => drop(std::hint::black_box(dynamics::crba(&model, &q[r]))),
                            Algorithm::Aba => drop(std::hint::black_box(dynamics::aba(
                                &model,
                                &q[r.clone()],
                                &qd[r.clone()],
                                &x[r],
                                &g,
                            ))),
                        }
                    }
                }))
            })?;
            (m, r, "cpu (f64 reference, 1 thread)".to_string(), "f64")
        }
    };
    Ok(record(kernel, backend, adapter, precision, n, repeats, median, kernel_time))
}

/// `n` random bodies, [`BODY_STEPS`] midpoint steps each: the reference body after body on one
/// thread, the GPU in one run. The "batch" is the number of bodies; throughput is body-steps/s.
fn bodies(backend: Backend, ctx: Option<&GpuContext>, n: usize, plan: &Plan) -> Result<Record> {
    use screwbatch::dynamics::rigid::{self, Integrator, Loads};
    let (bodies, states) = rigid::random_bodies(n, plan.seed);
    let steps =
        rigid::Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: BODY_STEPS, record_every: 0 };
    let zero = vec![screwbatch::lie::Wrench::zero(); n];
    let g = nalgebra::Vector3::zeros();
    let mut kernel_time = None;
    let (median, repeats, adapter, precision) = match (backend, ctx) {
        (Backend::Gpu, Some(ctx)) => {
            let (m, r) = median_of_calls(plan.budget, || {
                gpu::bodies::simulate(ctx, plan.precision, &bodies, &states, &zero, &g, &steps)
            })?;
            let resident = gpu::bodies::resident(ctx, plan.precision, &bodies, &states, &zero, &g, &steps)?;
            kernel_time = Some(kernel_only(ctx, &resident, plan)?);
            (m, r, ctx.adapter().name.clone(), plan.precision.name())
        }
        (Backend::Cpu, _) => {
            let (m, r) = median_of_calls(plan.budget, || {
                screwbatch::fast::bodies::simulate(&bodies, &states, &zero, &g, &steps)
            })?;
            (m, r, screwbatch::fast::describe(), "f32")
        }
        _ => {
            let (m, r) = median_of(plan.budget, || {
                let start = Instant::now();
                for (b, s) in bodies.iter().zip(&states) {
                    std::hint::black_box(rigid::simulate(
                        b,
                        s,
                        &Loads::none(),
                        Integrator::Midpoint,
                        1e-3,
                        BODY_STEPS,
                        0,
                    )?);
                }
                Ok(start.elapsed())
            })?;
            (m, r, "cpu (f64 reference, 1 thread)".to_string(), "f64")
        }
    };
    let mut r = record(Kernel::Bodies, backend, adapter, precision, n, repeats, median, kernel_time);
    r.throughput_per_s *= BODY_STEPS as f64;
    r.kernel_throughput_per_s = r.kernel_throughput_per_s.map(|x| x * BODY_STEPS as f64);
    Ok(r)
}

/// Targets reached from the tip poses of `q`, `plan.ik_seeds` seeds each: the reference on every
/// core (it stops at the first seed that converges), the fast path and the GPU stopping a
/// target's seeds once one converges; for the GPU also kernel-only. Targets per second.
fn ik(
    chain: &Chain,
    backend: Backend,
    ctx: Option<&GpuContext>,
    gpu_chain: Option<&GpuChain>,
    q: &[f64],
    plan: &Plan,
) -> Result<Record> {
    use screwbatch::kinematics::ik::{self as ik, IkOptions};
    let targets: Vec<_> = q.chunks_exact(chain.dof()).map(|qi| kinematics::fk_space(chain, qi)).collect();
    let n = targets.len();
    // The seeds must not be the configurations that made the targets (the same counter-based
    // draws at seed 0): with one seed per target every solve would start at its answer.
    let seed = plan.seed ^ 0x9e37_79b9_7f4a_7c15;
    let mut kernel_time = None;
    let (median, repeats, adapter, precision) = match (backend, ctx, gpu_chain) {
        (Backend::Gpu, Some(ctx), Some(gc)) => {
            let options = gpu::ik::GpuIkOptions::for_precision(plan.precision);
            let (m, r) = median_of_calls(plan.budget, || {
                gpu::ik::solve_batch(ctx, gc, &targets, plan.ik_seeds, seed, &options)
            })?;
            let resident = gpu::ik::resident(ctx, gc, &targets, plan.ik_seeds, seed, &options)?;
            kernel_time = Some(kernel_only(ctx, &resident, plan)?);
            (m, r, ctx.adapter().name.clone(), plan.precision.name())
        }
        (Backend::Cpu, ..) => {
            let (m, r) = median_of_calls(plan.budget, || {
                screwbatch::fast::ik::solve_batch(chain, &targets, plan.ik_seeds, seed, &IkOptions::f32())
            })?;
            (m, r, screwbatch::fast::describe(), "f32")
        }
        _ => {
            let (m, r) = median_of(plan.budget, || {
                Ok(timed(|| {
                    std::hint::black_box(ik::solve_batch(
                        chain,
                        &targets,
                        plan.ik_seeds,
                        seed,
                        &IkOptions::f64(),
                    ))
                    .expect("the bench's built-in chains have limits");
                }))
            })?;
            (m, r, format!("cpu (f64 reference, {} threads)", rayon::current_num_threads()), "f64")
        }
    };
    let mut r = record(Kernel::Ik, backend, adapter, precision, n, repeats, median, kernel_time);
    r.seeds = Some(plan.ik_seeds);
    Ok(r)
}

fn cpu_fast(
    robot: &screwbatch::batch::Robot,
    chain: &screwbatch::fast::FastChain,
    kernel: Kernel,
    q: &[f64],
    n: usize,
    budget: Duration,
) -> Result<Record> {
    let stride = match kernel {
        Kernel::Fk => 12,
        Kernel::Jacobian => 12 + 6 * chain.dof(),
        _ => unreachable!("the fast path has only fk and jacobian"),
    };
    // End to end is the batched API as a Rust caller (and the Python package) calls it: f64
    // in, checked, the typed f64 batches (4x4 poses, 6 × dof Jacobians) allocated and written.
    // Kernel-only runs on a resident f32 batch into one reused buffer in the flat layout, as
    // the GPU's kernel-only time does.
    let resident: Vec<f32> = q.iter().map(|&x| x as f32).collect();
    let mut reused = vec![0.0f32; n * stride];
    let q = screwbatch::batch::Joints::borrowed(q, chain.dof())?;
    let end_to_end = || match kernel {
        Kernel::Fk => robot.fk(&q).map(drop),
        Kernel::Jacobian => robot.jacobian(&q, Frame::WorldAligned).map(drop),
        _ => unreachable!("the fast path has only fk and jacobian"),
    };
    let kernel_only = |out: &mut [f32]| match kernel {
        Kernel::Fk => screwbatch::fast::fk_into(chain, &resident, out),
        Kernel::Jacobian => screwbatch::fast::jacobian_into(chain, &resident, Frame::WorldAligned, out),
        _ => unreachable!("the fast path has only fk and jacobian"),
    };
    let (median, repeats) = median_of_calls(budget, end_to_end)?;
    let (kernel_time, _) =
        median_of(budget, || Ok(timed(|| kernel_only(&mut reused)))).expect("the CPU path does not fail");
    let kernel_time = Some((kernel_time, "resident-f32"));
    Ok(record(kernel, Backend::Cpu, screwbatch::fast::describe(), "f32", n, repeats, median, kernel_time))
}

fn on_gpu(
    ctx: &GpuContext,
    chain: &GpuChain,
    kernel: Kernel,
    q: &[f64],
    n: usize,
    plan: &Plan,
) -> Result<Record> {
    let (median, repeats) = median_of_calls(plan.budget, || match kernel {
        Kernel::Fk => gpu::fk(ctx, chain, q),
        Kernel::Jacobian => gpu::jacobian(ctx, chain, q, Frame::WorldAligned),
        _ => unreachable!("measured by workspace() or dynamics()"),
    })?;
    let resident = match kernel {
        Kernel::Fk => gpu::resident_fk(ctx, chain, q)?,
        Kernel::Jacobian => gpu::resident_jacobian(ctx, chain, q, Frame::WorldAligned)?,
        _ => unreachable!("measured by workspace() or dynamics()"),
    };
    let kernel_time = Some(kernel_only(ctx, &resident, plan)?);
    Ok(record(
        kernel,
        Backend::Gpu,
        ctx.adapter().name.clone(),
        plan.precision.name(),
        n,
        repeats,
        median,
        kernel_time,
    ))
}

/// The median time of a resident batch's kernel, by the adapter's timestamps where it has
/// them, else by submit-and-wait; and which of the two it was.
fn kernel_only(
    ctx: &GpuContext,
    resident: &gpu::ResidentKernel,
    plan: &Plan,
) -> Result<(Duration, &'static str)> {
    let mut used_timestamps = true;
    let (kernel_time, _) = median_of(plan.budget, || {
        let (wall, stamped) = resident.run(ctx)?;
        used_timestamps &= stamped.is_some_and(|d| d > Duration::ZERO);
        Ok(stamped.filter(|d| *d > Duration::ZERO).unwrap_or(wall))
    })?;
    Ok((kernel_time, if used_timestamps { "timestamp-query" } else { "submit-wait" }))
}

#[allow(clippy::too_many_arguments)]
pub fn record(
    kernel: Kernel,
    backend: Backend,
    adapter: String,
    precision: &'static str,
    batch: usize,
    repeats: usize,
    median: Duration,
    kernel_time: Option<(Duration, &'static str)>,
) -> Record {
    let per_s = |d: Duration| batch as f64 / d.as_secs_f64().max(1e-12);
    let m = Machine::here();
    Record {
        machine: format!("{} ({} cores, {})", m.cpu, m.cores, m.os),
        kernel,
        backend,
        adapter,
        precision,
        batch,
        repeats,
        median_s: median.as_secs_f64(),
        throughput_per_s: per_s(median),
        kernel_median_s: kernel_time.map(|(d, _)| d.as_secs_f64()),
        kernel_throughput_per_s: kernel_time.map(|(d, _)| per_s(d)),
        kernel_timer: kernel_time.map(|(_, timer)| timer),
        seeds: None,
    }
}
