//! Throughput measurements, every backend on the same work in the same run: what
//! `screwbatch bench` prints and what `BENCHMARKS.md` records.
//!
//! Each figure is the median of repeated runs after a warm-up. Throughput is configurations per
//! second. For the GPU, the end-to-end time (upload, dispatch, read-back) stands beside the
//! kernel-only time on a resident batch (timestamp queries where the adapter has them, else the
//! wall time of submit-and-wait).

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::Serialize;

use super::Backend;

use screwbatch::batch::{
    FrameJacobians, FramePoses, IkRequest, Jacobians, Joints, Matrices, Operation, Poses, Resident, Robot,
    Timer, TreeRobot,
};
use screwbatch::error::{Error, Result};
use screwbatch::gpu::{GpuContext, Precision};
use screwbatch::kinematics::Frame;
use screwbatch::model::{Chain, Tree};

/// What a benchmark measures: an operation of the batched API, a study, free bodies or IK, as
/// `--kernels` names them (and the records' `kernel` field).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Workload {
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
pub fn measures_size(kernel: Workload, size: usize) -> bool {
    kernel != Workload::Ik || size <= IK_MAX_BATCH
}

impl Workload {
    pub const ALL: [Workload; 8] = [
        Workload::Fk,
        Workload::Jacobian,
        Workload::Workspace,
        Workload::Rnea,
        Workload::Crba,
        Workload::Aba,
        Workload::Bodies,
        Workload::Ik,
    ];

    /// What a whole tree has: its frames' poses, its leaves' Jacobians and its dynamics
    /// ([`run_tree`]). The workspace study, the free bodies and IK are a chain's.
    pub const TREE: [Workload; 5] =
        [Workload::Fk, Workload::Jacobian, Workload::Rnea, Workload::Crba, Workload::Aba];

    /// Whether a whole tree has it ([`Workload::TREE`]).
    pub fn on_trees(self) -> bool {
        Self::TREE.contains(&self)
    }

    pub fn name(self) -> &'static str {
        match self {
            Workload::Fk => "fk",
            Workload::Jacobian => "jacobian",
            Workload::Workspace => "workspace",
            Workload::Rnea => "rnea",
            Workload::Crba => "crba",
            Workload::Aba => "aba",
            Workload::Bodies => "bodies",
            Workload::Ik => "ik",
        }
    }

    /// What a rate counts per item of the batch: a body's [`BODY_STEPS`] steps for `bodies`, one
    /// configuration (or target, or sample) for the rest.
    fn work_per_item(self) -> usize {
        if self == Workload::Bodies { BODY_STEPS } else { 1 }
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

/// Who a record measures: one of our backends (the command line's one [`Backend`] enum), or
/// Pinocchio's C++ beside them, one thread, per call (`bench --compare-pinocchio`,
/// benches/pinocchio), which is not ours to run, only to measure beside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Ours(Backend),
    Pinocchio,
}

impl Source {
    /// "cpu-ref", "cpu", "gpu" or "pinocchio".
    pub fn name(self) -> &'static str {
        match self {
            Source::Ours(b) => b.name(),
            Source::Pinocchio => "pinocchio",
        }
    }
}

impl Serialize for Source {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// One measurement.
#[derive(Clone, Debug, Serialize)]
pub struct Record {
    /// The CPU model and core count of the machine that ran it.
    pub machine: String,
    pub kernel: Workload,
    pub backend: Source,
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
    /// On the GPU, the resident batch's median submission and wait, whatever `kernel_timer` is:
    /// the kernel-only figure with the launch's fixed cost in it. On a software adapter the two
    /// timers run on the same cores as everything else, and they have disagreed (lavapipe at 1e6).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub submit_wait_median_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub submit_wait_throughput_per_s: Option<f64>,
    /// Median end-to-end seconds into an output batch reused from call to call
    /// (`Robot::fk_into`, `jacobian_into`, `rnea_into`, `crba_into`, `aba_into`): no allocation,
    /// no fresh pages to fault in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reused_median_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reused_throughput_per_s: Option<f64>,
    /// Seeds per target, for `ik`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seeds: Option<usize>,
}

/// What to measure.
pub struct Plan {
    pub kernels: Vec<Workload>,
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

/// One backend of the plan: the batched API on it ([`Robot`], the same calls a Rust program or
/// the Python package makes); its kernel-only times are [`Robot::resident`]'s.
struct Subject {
    backend: Backend,
    library: screwbatch::Backend,
    robot: Robot,
    /// The reference's pool of one thread: it runs one call after another, as Pinocchio's figures
    /// are taken (but IK and the workspace study, on every core).
    one_thread: Option<rayon::ThreadPool>,
}

impl Subject {
    fn new(
        chain: &Chain,
        backend: Backend,
        ctx: Option<&Arc<GpuContext>>,
        precision: Precision,
    ) -> Result<Self> {
        let library = library_backend(backend, ctx, precision)?;
        Ok(Self { backend, robot: Robot::new(chain, &library)?, library, one_thread: one_thread(backend) })
    }

    /// `f` where `kernel` runs on this backend: the reference's on one thread, but IK's and the
    /// workspace study's.
    fn call<T: Send>(&self, kernel: Workload, f: impl FnOnce() -> T + Send) -> T {
        on(&self.one_thread, kernel, f)
    }

    fn record(&self, kernel: Workload, n: usize, timing: Timing) -> Record {
        let adapter = self.call(kernel, || self.library.describe());
        let precision = self.robot.precision().name();
        let source = Source::Ours(self.backend);
        let kernel_time = timing.kernel.map(|k| (k.median, k.timer));
        let mut r = record(kernel, source, adapter, precision, n, timing.repeats, timing.median, kernel_time);
        let per_s = |d: Duration| throughput(n * kernel.work_per_item(), d);
        r.reused_median_s = timing.reused.map(|d| d.as_secs_f64());
        r.reused_throughput_per_s = timing.reused.map(per_s);
        let wait = timing.kernel.and_then(|k| k.submit_wait);
        r.submit_wait_median_s = wait.map(|d| d.as_secs_f64());
        r.submit_wait_throughput_per_s = wait.map(per_s);
        r
    }
}

/// The reference's pool of one thread; none for the other backends.
fn one_thread(backend: Backend) -> Option<rayon::ThreadPool> {
    (backend == Backend::Reference)
        .then(|| rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool of one thread"))
}

/// `f` in `pool` where there is one, but IK's and the workspace study's, which take every core.
fn on<T: Send>(pool: &Option<rayon::ThreadPool>, kernel: Workload, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(pool) if !matches!(kernel, Workload::Ik | Workload::Workspace) => pool.install(f),
        _ => f(),
    }
}

/// A measurement: the end-to-end median and its repeats, and the kernel-only median where the
/// backend has one.
struct Timing {
    median: Duration,
    repeats: usize,
    kernel: Option<KernelOnly>,
    /// End to end into a reused output batch.
    reused: Option<Duration>,
}

/// A kernel-only median, how it was taken, and on the GPU the same runs' submit-and-wait median.
#[derive(Clone, Copy)]
struct KernelOnly {
    median: Duration,
    timer: &'static str,
    submit_wait: Option<Duration>,
}

/// Runs the plan; `progress` hears of each record as it is made. Sizes that
/// [`measures_size`] refuses are left out.
pub fn run(
    chain: &Chain,
    plan: &Plan,
    ctx: Option<&Arc<GpuContext>>,
    mut progress: impl FnMut(&Record),
) -> Result<Vec<Record>> {
    chain.require_uncoupled("the bench")?;
    let subjects = (plan.backends.iter())
        .map(|&b| Subject::new(chain, b, ctx, plan.precision))
        .collect::<Result<Vec<_>>>()?;
    let reference = Robot::new(chain, &screwbatch::Backend::Reference)?;
    let mut records = Vec::new();
    let mut rng = screwbatch::model::configurations::Counter::new(plan.seed);
    for &size in &plan.sizes {
        let q = Joints::new(rng.configurations(chain, size)?, chain.dof())?;
        let state = State::random(&q, plan.seed);
        for &kernel in plan.kernels.iter().filter(|&&k| measures_size(k, size)) {
            for s in &subjects {
                let record = match kernel {
                    Workload::Fk | Workload::Jacobian => kinematics(s, kernel, &q, plan)?,
                    Workload::Rnea | Workload::Crba | Workload::Aba => dynamics(s, kernel, &state, plan)?,
                    Workload::Workspace => workspace(s, chain, size, plan)?,
                    Workload::Bodies => bodies(s, size, plan)?,
                    Workload::Ik => ik(s, &reference.fk(&q)?, plan)?,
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
    Ok((middle(&mut times), times.len()))
}

/// Items a second: `n` items in `d` (a zero duration counted as a picosecond).
fn throughput(n: usize, d: Duration) -> f64 {
    n as f64 / d.as_secs_f64().max(1e-12)
}

/// The median (the upper one of an even count) of at least one time.
fn middle(times: &mut [Duration]) -> Duration {
    times.sort();
    times[times.len() / 2]
}

/// [`median_of`] the time of calls to `f`, each result kept from the optimiser and dropped.
fn median_of_calls<T>(budget: Duration, mut f: impl FnMut() -> Result<T>) -> Result<(Duration, usize)> {
    median_of(budget, || {
        let start = Instant::now();
        drop(std::hint::black_box(f()?));
        Ok(start.elapsed())
    })
}

/// The tip pose, or the tip pose and the world-aligned Jacobian. End to end is the batched API as
/// a Rust caller (and the Python package) calls it: f64 in, checked, the typed f64 batches (4x4
/// poses, 6 × dof Jacobians) allocated and written. Workload-only ([`Robot::resident`]): on the GPU a resident batch; on
/// the fast path a resident f32 batch into one reused buffer in the flat layout.
fn kinematics(s: &Subject, kernel: Workload, q: &Joints, plan: &Plan) -> Result<Record> {
    let frame = Frame::WorldAligned;
    let (median, repeats) = median_of_calls(plan.budget, || {
        s.call(kernel, || match kernel {
            Workload::Fk => s.robot.fk(q).map(drop),
            _ => s.robot.jacobian(q, frame).map(drop),
        })
    })?;
    // Into kept batches on the fast path and the GPU, which write them directly (the reference
    // computes and copies in: its figure would be the allocating one's and a copy).
    let reused = if s.backend != Backend::Reference {
        let jacobian_rows = if kernel == Workload::Fk { 0 } else { q.len() };
        let (mut poses, mut jacobians) = (Poses::zeros(q.len()), Jacobians::zeros(jacobian_rows, q.dof())?);
        let (t, _) = median_of_calls(plan.budget, || {
            s.call(kernel, || match kernel {
                Workload::Fk => s.robot.fk_into(q, &mut poses),
                _ => s.robot.jacobian_into(q, frame, &mut poses, &mut jacobians),
            })
        })?;
        Some(t)
    } else {
        None
    };
    let operation =
        if kernel == Workload::Fk { Operation::Fk { q } } else { Operation::Jacobian { q, frame } };
    let kernel_time = kernel_only(s.robot.resident(operation)?, plan)?;
    Ok(s.record(kernel, q.len(), Timing { median, repeats, kernel: kernel_time, reused }))
}

/// A random state of the dynamics: q from the batch, q̇ and q̈ or τ in ±1.
struct State {
    q: Joints<'static>,
    qd: Joints<'static>,
    x: Joints<'static>,
}

impl State {
    fn random(q: &Joints, seed: u64) -> Self {
        Self::random_of(q, q.dof(), seed)
    }

    /// q̇ and q̈ or τ `width` wide (a tree's `nv`).
    fn random_of(q: &Joints, width: usize, seed: u64) -> Self {
        use screwbatch::sampling::{random_bits, unit};
        let seed = (seed as u32) ^ 0x5eed;
        let draw = |dim: u32| -> Joints<'static> {
            let v =
                (0..q.len() * width).map(|k| 2.0 * unit(random_bits(seed, k as u32, dim)) - 1.0).collect();
            Joints::new(v, width).expect("whole rows")
        };
        Self { q: Joints::new(q.as_slice().to_vec(), q.dof()).expect("whole rows"), qd: draw(0), x: draw(1) }
    }
}

/// A dynamics kernel with gravity, through the batched API; kernel-only, on the GPU a resident
/// batch, on the fast path a resident f32 batch into one reused buffer.
fn dynamics(s: &Subject, kernel: Workload, state: &State, plan: &Plan) -> Result<Record> {
    use screwbatch::dynamics::{Algorithm, STANDARD_GRAVITY};
    let g = nalgebra::Vector3::from(STANDARD_GRAVITY);
    let State { q, qd, x } = state;
    let (median, repeats) = median_of_calls(plan.budget, || {
        s.call(kernel, || match kernel {
            Workload::Rnea => s.robot.rnea(q, qd, x, &g).map(drop),
            Workload::Crba => s.robot.crba(q).map(drop),
            _ => s.robot.aba(q, qd, x, &g).map(drop),
        })
    })?;
    // Into kept batches on the fast path and the GPU, as for the kinematics.
    let reused = if s.backend != Backend::Reference {
        let matrices = if kernel == Workload::Crba { q.len() } else { 0 };
        let (mut out, mut m) = (Joints::zeros(q.len(), q.dof()), Matrices::zeros(matrices, q.dof())?);
        let (t, _) = median_of_calls(plan.budget, || {
            s.call(kernel, || match kernel {
                Workload::Rnea => s.robot.rnea_into(q, qd, x, &g, &mut out),
                Workload::Crba => s.robot.crba_into(q, &mut m),
                _ => s.robot.aba_into(q, qd, x, &g, &mut out),
            })
        })?;
        Some(t)
    } else {
        None
    };
    let algo = match kernel {
        Workload::Rnea => Algorithm::Rnea,
        Workload::Crba => Algorithm::Crba,
        _ => Algorithm::Aba,
    };
    let operation = Operation::Dynamics { algo, q, qd, qdd_or_tau: x, gravity: g };
    let kernel_time = kernel_only(s.robot.resident(operation)?, plan)?;
    Ok(s.record(kernel, q.len(), Timing { median, repeats, kernel: kernel_time, reused }))
}

/// The workspace study of `n` samples (sampled in the kernel), end to end by the library's one
/// dispatch: only the reduction comes back, so the GPU's kernel-only time is its dispatches'
/// timestamps, summed per run.
fn workspace(s: &Subject, chain: &Chain, n: usize, plan: &Plan) -> Result<Record> {
    use screwbatch::studies::workspace as ws;
    let mut options = ws::Options::new(n as u64);
    options.seed = plan.seed;
    // The fused uniform study: its throughput is the kernel's (refinement is a study choice).
    options.refine = None;
    let name = s.backend;
    let context = || match &s.library {
        screwbatch::Backend::Gpu { context, .. } => Ok(context.clone()),
        _ => Err(Error::NoAdapter { detail: String::new() }),
    };
    let mut adapter = String::new();
    let mut kernel_s = Vec::new();
    let (median, repeats) = median_of(plan.budget, || {
        let start = Instant::now();
        let (w, _) = ws::run(chain, &options, Some(name), None, context, |_| Ok(()))?;
        adapter = w.adapter;
        kernel_s.extend(w.kernel_s.filter(|&t| t > 0.0));
        Ok(start.elapsed())
    })?;
    let precision = if s.backend == Backend::Reference { Precision::F64 } else { Precision::F32 }.name();
    kernel_s.sort_by(f64::total_cmp);
    let kernel_time =
        kernel_s.get(kernel_s.len() / 2).map(|&t| (Duration::from_secs_f64(t), "timestamp-query"));
    Ok(record(
        Workload::Workspace,
        Source::Ours(s.backend),
        adapter,
        precision,
        n,
        repeats,
        median,
        kernel_time,
    ))
}

/// `n` random bodies, [`BODY_STEPS`] midpoint steps each, by the backend's `simulate`; on the GPU
/// also resident. The "batch" is the number of bodies; throughput is body-steps/s.
fn bodies(s: &Subject, n: usize, plan: &Plan) -> Result<Record> {
    use screwbatch::dynamics::rigid::{self, Integrator};
    let (bodies, states) = rigid::random_bodies(n, plan.seed)?;
    let steps =
        rigid::Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: BODY_STEPS, record_every: 0 };
    let g = nalgebra::Vector3::zeros();
    let (median, repeats) = median_of_calls(plan.budget, || {
        s.call(Workload::Bodies, || s.library.simulate(&bodies, &states, &[], &g, &steps))
    })?;
    let kernel_time = kernel_only(s.library.resident_bodies(&bodies, &states, &g, &steps)?, plan)?;
    Ok(s.record(Workload::Bodies, n, Timing { median, repeats, kernel: kernel_time, reused: None }))
}

/// The targets, [`Plan::ik_seeds`] seeds each, by the batched API (the first seed that converges
/// per target: the reference stops there, the fast path and the GPU stop a target's seeds once
/// one converges); on the GPU also resident. Targets per second.
fn ik(s: &Subject, targets: &screwbatch::batch::Poses, plan: &Plan) -> Result<Record> {
    // The seeds must not be the configurations that made the targets (the same counter-based
    // draws at seed 0): with one seed per target every solve would start at its answer.
    let seed = plan.seed ^ 0x9e37_79b9_7f4a_7c15;
    let request = IkRequest { seeds: plan.ik_seeds, seed, options: None, polish: false };
    let (median, repeats) =
        median_of_calls(plan.budget, || s.call(Workload::Ik, || s.robot.ik(targets, &request)))?;
    let poses: Vec<_> = targets.iter().collect();
    let operation = Operation::Ik { targets: &poses, seeds: plan.ik_seeds, seed };
    let kernel_time = kernel_only(s.robot.resident(operation)?, plan)?;
    let mut r =
        s.record(Workload::Ik, targets.len(), Timing { median, repeats, kernel: kernel_time, reused: None });
    r.seeds = Some(plan.ik_seeds);
    Ok(r)
}

/// The median time of a resident batch's kernel, by the adapter's timestamps where it has
/// them, else by submit-and-wait; which of the two it was; and the same runs' submit-and-wait
/// median over the same measured runs (the warm-up left out).
fn kernel_only(resident: Option<Resident>, plan: &Plan) -> Result<Option<KernelOnly>> {
    let Some(mut resident) = resident else { return Ok(None) };
    let mut timers = Vec::new();
    let mut waits = Vec::new();
    let (median, measured) = median_of(plan.budget, || {
        let time = resident.run()?;
        timers.push(time.timer);
        waits.extend(time.submit_wait);
        Ok(time.elapsed)
    })?;
    // A timestamp-query figure only where every run had its timestamps.
    let timer = match timers.iter().find(|&&t| t != Timer::TimestampQuery) {
        Some(t) => t.name(),
        None => Timer::TimestampQuery.name(),
    };
    let warm_up = timers.len() - measured;
    let submit_wait = (!waits.is_empty()).then(|| middle(&mut waits[warm_up..]));
    Ok(Some(KernelOnly { median, timer, submit_wait }))
}

/// One backend of a tree's plan: [`TreeRobot`] on it, the calls a Rust program makes: end to end,
/// allocating and into kept batches (trees have no resident batches).
struct TreeSubject {
    backend: Backend,
    robot: TreeRobot,
    one_thread: Option<rayon::ThreadPool>,
}

impl TreeSubject {
    fn new(
        tree: &Tree,
        backend: Backend,
        ctx: Option<&Arc<GpuContext>>,
        precision: Precision,
    ) -> Result<Self> {
        let library = library_backend(backend, ctx, precision)?;
        Ok(Self { backend, robot: TreeRobot::new(tree, &library)?, one_thread: one_thread(backend) })
    }

    /// Where each of its kernels runs, as [`TreeRobot::describe`] says it (in the reference's
    /// pool of one thread, for the reference).
    fn describe(&self) -> String {
        on(&self.one_thread, Workload::Fk, || self.robot.describe())
    }
}

/// Where each kernel of `tree` runs on `backend` ([`TreeRobot::describe`]), as its records say.
pub fn describe_tree(
    tree: &Tree,
    backend: Backend,
    ctx: Option<&Arc<GpuContext>>,
    precision: Precision,
) -> Result<String> {
    Ok(TreeSubject::new(tree, backend, ctx, precision)?.describe())
}

/// The library's backend for a bench's: the GPU's in `precision` with `ctx`.
fn library_backend(
    backend: Backend,
    ctx: Option<&Arc<GpuContext>>,
    precision: Precision,
) -> Result<screwbatch::Backend> {
    Ok(match (backend, ctx) {
        (Backend::Reference, _) => screwbatch::Backend::Reference,
        (Backend::Cpu, _) => screwbatch::Backend::Fast,
        (Backend::Gpu, Some(ctx)) => screwbatch::Backend::Gpu { context: ctx.clone(), precision },
        (Backend::Gpu, None) => return Err(Error::NoAdapter { detail: " for the gpu backend".into() }),
    })
}

/// The precision of `kernel` on a tree's backend that `describe` describes
/// ([`TreeRobot::describe`]: the backend, then "; " and a part for each kernel that runs
/// elsewhere, which names it: "ABA (mimic joints: …) on cpu-ref (…)"): the part that names the
/// kernel, else the first; f64 where that part is the reference's or says f64.
fn tree_precision(describe: &str, kernel: Workload) -> &'static str {
    let own = kernel.name().to_uppercase();
    let mut parts = describe.split("; ");
    let first = parts.next().unwrap_or(describe);
    let part = parts.find(|p| p.contains(&own)).unwrap_or(first);
    if part.starts_with("cpu-ref") || part.contains("f64") { "f64" } else { "f32" }
}

/// The leaves of `tree` ([`Tree::leaves`]), as indices into [`Tree::frames`]: the frames whose
/// Jacobians the tree's `jacobian` workload computes.
pub fn leaf_frames(tree: &Tree) -> Vec<usize> {
    tree.leaves().iter().filter_map(|name| tree.frame_index(name)).collect()
}

/// Runs the plan on a whole tree, as [`run`] on a chain: `fk` the world poses of every frame,
/// `jacobian` the poses and world-aligned Jacobians of the leaves ([`leaf_frames`]), `rnea`,
/// `crba` and `aba` with gravity and no external wrenches; configurations by [`Tree::random`],
/// velocities and accelerations or torques in ±1. Every figure end to end, allocating: f64 in,
/// checked, the typed f64 batches out.
pub fn run_tree(
    tree: &Tree,
    plan: &Plan,
    ctx: Option<&Arc<GpuContext>>,
    mut progress: impl FnMut(&Record),
) -> Result<Vec<Record>> {
    use rayon::prelude::*;
    if let Some(k) = plan.kernels.iter().find(|k| !k.on_trees()) {
        return Err(Error::Usage(format!(
            "--kernels {}: a chain's workload, and '{}' is a whole tree",
            k.name(),
            tree.name()
        )));
    }
    let subjects = (plan.backends.iter())
        .map(|&b| TreeSubject::new(tree, b, ctx, plan.precision))
        .collect::<Result<Vec<_>>>()?;
    let frames = tree.select_frames("all")?;
    let leaves = leaf_frames(tree);
    let mut records = Vec::new();
    for &size in &plan.sizes {
        let index = |i: usize| {
            u32::try_from(i)
                .map_err(|_| Error::Usage(format!("--sizes {size}: at most {} configurations", u32::MAX)))
        };
        let rows = (0..size)
            .into_par_iter()
            .map(|i| tree.random(plan.seed, index(i)?))
            .collect::<Result<Vec<_>>>()?;
        let q = Joints::new(rows.concat(), tree.nq())?;
        drop(rows);
        let state = State::random_of(&q, tree.nv(), plan.seed);
        for &kernel in &plan.kernels {
            for s in &subjects {
                let record = tree_kernel(s, kernel, &state, &frames, &leaves, plan)?;
                progress(&record);
                records.push(record);
            }
        }
    }
    Ok(records)
}

/// One of a tree's workloads on one backend, through [`TreeRobot`]: the reference on one thread.
fn tree_kernel(
    s: &TreeSubject,
    kernel: Workload,
    state: &State,
    frames: &[usize],
    leaves: &[usize],
    plan: &Plan,
) -> Result<Record> {
    use screwbatch::dynamics::STANDARD_GRAVITY;
    let g = nalgebra::Vector3::from(STANDARD_GRAVITY);
    let State { q, qd, x } = state;
    let (median, repeats) = median_of_calls(plan.budget, || {
        on(&s.one_thread, kernel, || match kernel {
            Workload::Fk => s.robot.fk(q, frames).map(drop),
            Workload::Jacobian => s.robot.jacobian(q, leaves, Frame::WorldAligned).map(drop),
            Workload::Rnea => s.robot.rnea(q, qd, x, &g, None).map(drop),
            Workload::Crba => s.robot.crba(q).map(drop),
            Workload::Aba => s.robot.aba(q, qd, x, &g, None).map(drop),
            other => Err(Error::Usage(format!("--kernels {}: a chain's workload", other.name()))),
        })
    })?;
    // Into kept f64 batches on the fast path and the GPU: Pinocchio's calls reuse their `Data`.
    let reused = if s.backend != Backend::Reference {
        // Only the kernel's own batches are allocated.
        let (n, nv, budget) = (q.len(), s.robot.tree().nv(), plan.budget);
        let (t, _) = match kernel {
            Workload::Fk => {
                let mut poses = FramePoses::zeros(n, frames.len());
                median_of_calls(budget, || s.robot.fk_into(q, frames, &mut poses))?
            }
            Workload::Jacobian => {
                let (mut poses, mut j) =
                    (FramePoses::zeros(n, leaves.len()), FrameJacobians::zeros(n, leaves.len(), nv));
                median_of_calls(budget, || {
                    s.robot.jacobian_into(q, leaves, Frame::WorldAligned, &mut poses, &mut j)
                })?
            }
            Workload::Crba => {
                let mut m = Matrices::zeros(n, nv)?;
                median_of_calls(budget, || s.robot.crba_into(q, &mut m))?
            }
            Workload::Rnea => {
                let mut out = Joints::zeros(n, nv);
                median_of_calls(budget, || s.robot.rnea_into(q, qd, x, &g, None, &mut out))?
            }
            _ => {
                let mut out = Joints::zeros(n, nv);
                median_of_calls(budget, || s.robot.aba_into(q, qd, x, &g, None, &mut out))?
            }
        };
        Some(t)
    } else {
        None
    };
    let adapter = s.describe();
    let precision = tree_precision(&adapter, kernel);
    let mut r = record(kernel, Source::Ours(s.backend), adapter, precision, q.len(), repeats, median, None);
    r.reused_median_s = reused.map(|d| d.as_secs_f64());
    r.reused_throughput_per_s = reused.map(|d| throughput(q.len() * kernel.work_per_item(), d));
    Ok(r)
}

#[allow(clippy::too_many_arguments)]
pub fn record(
    kernel: Workload,
    backend: Source,
    adapter: String,
    precision: &'static str,
    batch: usize,
    repeats: usize,
    median: Duration,
    kernel_time: Option<(Duration, &'static str)>,
) -> Record {
    let per_s = |d: Duration| throughput(batch * kernel.work_per_item(), d);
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
        reused_median_s: None,
        reused_throughput_per_s: None,
        submit_wait_median_s: None,
        submit_wait_throughput_per_s: None,
        seeds: None,
    }
}

#[cfg(test)]
mod tests {
    use super::{Workload, tree_precision};

    #[test]
    fn a_trees_precision_is_that_of_the_part_that_names_the_kernel() {
        let fast = "cpu (f32 avx2, 2 threads); ABA (mimic joints): M v̇ = τ − h, M and h in f32 lanes, solved on the host";
        assert_eq!(tree_precision(fast, Workload::Aba), "f32");
        let elsewhere = "cpu (f32 avx2, 2 threads); ABA on cpu-ref (f64 reference, 2 threads)";
        assert_eq!(tree_precision(elsewhere, Workload::Aba), "f64");
        assert_eq!(tree_precision(elsewhere, Workload::Crba), "f32");
        let gpu = "gpu (f64, llvmpipe); ABA (mimic joints): M v̇ = τ − h, M and h on the GPU in f64, solved on the CPU";
        assert_eq!(tree_precision(gpu, Workload::Fk), "f64");
        assert_eq!(tree_precision("cpu-ref (f64 reference, 1 thread)", Workload::Rnea), "f64");
        assert_eq!(tree_precision("gpu (f32, llvmpipe)", Workload::Aba), "f32");
    }
}
