//! Argument parsing and one file per subcommand. No mathematics here.

mod bench;
mod bodies;
mod capability;
mod dynamics;
mod fk;
mod ik;
mod info;
mod info_tree;
mod ipc;
mod network;
mod place;
mod redundancy;
mod stream;
mod values;
mod view;
mod workspace;

use clap::{Args, Parser, Subcommand, ValueEnum};

use screwbatch::Result;
use screwbatch::io::npy::Dtype;
use screwbatch::layout::Precision;

#[derive(Parser)]
#[command(
    name = "screwbatch",
    version,
    about = "Batched screw-theory kernels on any GPU, checked against an f64 CPU reference"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Describe a robot (joints, limits, screw axes), the built-ins, or the GPU adapters.
    Info(info::InfoArgs),
    /// Forward kinematics (and optionally Jacobians) of a batch of configurations.
    Fk(fk::FkArgs),
    /// Throughput against batch size, CPU and GPU side by side.
    Bench(bench::BenchArgs),
    /// Sample configurations and map the reach and dexterity of the arm.
    Workspace(workspace::WorkspaceArgs),
    /// Inverse dynamics (RNEA), mass matrices (CRBA) or forward dynamics (ABA) of a batch.
    Dynamics(dynamics::DynamicsArgs),
    /// Step many free rigid bodies with each integrator; energy and momentum drift.
    Bodies(bodies::BodiesArgs),
    /// The intrinsically passive grasp controller on a robot, over a batch: energies, paths.
    Ipc(ipc::IpcArgs),
    /// Inverse kinematics of a batch of target poses, many seeds each.
    Ik(ik::IkArgs),
    /// The self-motion of a redundant arm at one target: branches, arm angle, dexterity.
    Redundancy(redundancy::RedundancyArgs),
    /// The capability map: per voxel, which tool orientations the arm reaches, and D.
    Capability(capability::CapabilityArgs),
    /// Query a capability map: whether each pose's orientation cell was reached, and D.
    Reach(capability::ReachArgs),
    /// Merge the shards of a capability map or a workspace study (`--shard K/N`) into one.
    Merge(capability::MergeArgs),
    /// Where to put the robot's base for a set of task poses, scored by its capability map.
    Place(place::PlaceArgs),
    /// A study's folder in 3D: one self-contained page, DIR/view.html.
    View(view::ViewArgs),
}

/// Which robot: a built-in name or a URDF path, cut at a tip link.
#[derive(Args, Clone)]
pub struct RobotArgs {
    /// A built-in robot (panda, ur5e, iiwa14) or a URDF file.
    #[arg(long, default_value = "panda")]
    pub robot: String,
    /// The tip link; by default the built-in's tool link, or the URDF's single leaf. A file
    /// with several leaves and no tip is the whole tree (`info`, `fk --frames`, `dynamics`).
    #[arg(long)]
    pub tip: Option<String>,
    /// What the root link stands on: fixed (the world), free (a free-flyer joint `root_joint`:
    /// q starts x y z qw qx qy qz, v starts wx wy wz vx vy vz, the root's body twist) or planar
    /// (x y theta, and wz vx vy).
    #[arg(long, value_parser = values::named::<screwbatch::model::Base>(), default_value = "fixed")]
    pub base: screwbatch::model::Base,
}

impl RobotArgs {
    /// A short name for default output folders: the built-in's name or the file's stem.
    pub fn robot_stem(&self) -> String {
        std::path::Path::new(&self.robot)
            .file_stem()
            .map_or(self.robot.clone(), |s| s.to_string_lossy().into_owned())
    }

    /// Loads the chain, and shows on stderr what the loader tolerated in the file. The
    /// commands that study one end effector stand it on a fixed base.
    pub fn load(&self) -> Result<screwbatch::Chain> {
        if self.base != screwbatch::model::Base::Fixed {
            return Err(screwbatch::Error::Usage(format!(
                "--base {}: this command studies one end effector of a chain on a fixed base",
                self.base
            )));
        }
        let chain = screwbatch::model::load(&self.robot, self.tip.as_deref())?;
        self.warn(chain.warnings());
        Ok(chain)
    }

    /// Loads the chain or the whole tree, by the library's rule ([`screwbatch::model::load_robot`]);
    /// `tree` asks for the tree whatever the rule says (`fk --frames`).
    pub fn load_model(&self, tree: bool) -> Result<screwbatch::model::Loaded> {
        use screwbatch::model::{Loaded, Tree, load_robot};
        let loaded = if tree {
            Loaded::Tree(Tree::load(&self.robot, self.base)?)
        } else {
            load_robot(&self.robot, self.tip.as_deref(), self.base)?
        };
        match &loaded {
            Loaded::Chain(c) => self.warn(c.warnings()),
            Loaded::Tree(t) => self.warn(t.warnings()),
        }
        Ok(loaded)
    }

    fn warn(&self, warnings: &[String]) {
        for w in warnings {
            tell!("warning: {}: {w}", self.robot);
        }
    }
}

/// How the commands that use inertias treat the file's.
#[derive(Args, Clone)]
pub struct InertiaArgs {
    /// Refuse non-physical link inertias (which are otherwise used as given, with a warning).
    #[arg(long)]
    pub strict_inertia: bool,
}

impl InertiaArgs {
    /// Checks the chain's inertias for the dynamics, printing each warning once on stderr.
    pub fn check(&self, chain: &screwbatch::Chain) -> Result<()> {
        for note in chain.check_inertias(self.strict_inertia)? {
            tell!("warning: {}: {note} (used as given; --strict-inertia refuses it)", chain.name());
        }
        Ok(())
    }
}

/// Which GPU adapter, and in which precision.
#[derive(Args, Clone)]
pub struct GpuArgs {
    /// Use the adapter whose name contains this (case-insensitive); also WGPU_ADAPTER_NAME.
    #[arg(long)]
    pub adapter: Option<String>,
    /// Use a software adapter (lavapipe) even where a real GPU is present.
    #[arg(long)]
    pub fallback: bool,
    /// The scalar type, on every backend: f32, or f64 (on `cpu` the f64 reference on every
    /// core; on `gpu` an adapter with SHADER_F64). By default the input file's dtype (fk,
    /// dynamics, ik), else f32. The bench takes it for the GPU alone.
    #[arg(long, value_parser = values::named::<Precision>())]
    pub precision: Option<Precision>,
}

impl GpuArgs {
    /// The precision `--precision` asks for, if it does.
    pub fn asked(&self) -> Option<Precision> {
        self.precision
    }

    /// The precision asked for, or f32 where a command has no input file to take it from.
    pub fn precision(&self) -> Precision {
        self.precision_for(Dtype::F32)
    }

    /// The precision asked for: the flag, else the input's dtype.
    pub fn precision_for(&self, input: Dtype) -> Precision {
        self.precision.unwrap_or(input.into())
    }

    /// Opens the chosen adapter and says which it is, on stderr.
    pub fn context(&self) -> Result<screwbatch::gpu::GpuContext> {
        let mut options = screwbatch::gpu::GpuOptions::from_env();
        if self.adapter.is_some() {
            options.adapter = self.adapter.clone();
        }
        options.fallback = self.fallback;
        let ctx = screwbatch::gpu::GpuContext::new(&options)?;
        tell!("adapter: {}", ctx.adapter().line());
        Ok(ctx)
    }
}

/// `--adapters all`: a study split over several adapters at once.
#[derive(Args)]
pub struct SplitArgs {
    /// Split the study over every adapter at once, in equal parts: the real GPUs, or where
    /// there are none every software adapter (lavapipe, GL's llvmpipe); `info --adapters` lists
    /// them. The GPU backend, f32.
    #[arg(long, value_enum, conflicts_with_all = ["adapter", "fallback"])]
    pub adapters: Option<AdaptersArg>,
}

#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum AdaptersArg {
    All,
}

impl SplitArgs {
    /// The adapters to split over, opened (each said on stderr), or `None` without
    /// `--adapters`. The split runs the GPU kernels in f32: another backend or f64 is refused.
    pub fn contexts(
        &self,
        backend: Option<Backend>,
        gpu: &GpuArgs,
    ) -> Result<Option<Vec<screwbatch::gpu::GpuContext>>> {
        if self.adapters.is_none() {
            return Ok(None);
        }
        if let Some(b) = backend.filter(|&b| b != Backend::Gpu) {
            return Err(screwbatch::Error::parameter(
                "adapters",
                "all",
                format!("splits the study over GPU adapters; it does not run on --backend {}", b.name()),
            ));
        }
        if gpu.asked() == Some(screwbatch::gpu::Precision::F64) {
            return Err(screwbatch::Error::parameter(
                "adapters",
                "all",
                "the GPU study kernels run in f32; use --backend cpu-ref for f64",
            ));
        }
        let contexts = screwbatch::gpu::GpuContext::open_all()?;
        for c in &contexts {
            tell!("adapter: {}", c.adapter().line());
        }
        Ok(Some(contexts))
    }
}

/// A merge's error about one of its shards, which the library names by its folder, as the
/// command line says it: at the folder's summary, which says what the shard is of.
pub fn in_summary(e: screwbatch::Error, dirs: &[std::path::PathBuf]) -> screwbatch::Error {
    match e {
        screwbatch::Error::Shape { input, message } => {
            match dirs.iter().find(|d| d.display().to_string() == input) {
                Some(dir) => screwbatch::Error::Format { path: dir.join("summary.json"), message },
                None => screwbatch::Error::Shape { input, message },
            }
        }
        e => e,
    }
}

/// `count` finite numbers from a flag's value, separated by spaces or commas ("gx gy gz").
pub fn parse_numbers(flag: &str, s: &str, count: usize) -> Result<Vec<f64>> {
    let parts: Vec<&str> = s.split([' ', ',']).filter(|p| !p.is_empty()).collect();
    let values: Vec<f64> =
        parts.iter().filter_map(|p| p.parse().ok()).filter(|x: &f64| x.is_finite()).collect();
    if parts.len() != count || values.len() != count {
        return Err(screwbatch::Error::Usage(format!("{flag} '{s}': give {count} finite numbers")));
    }
    Ok(values)
}

/// `--gravity "gx gy gz"`, m/s² in the base (or inertial) frame.
pub fn parse_gravity(s: &str) -> Result<nalgebra::Vector3<f64>> {
    let v = parse_numbers("--gravity", s, 3)?;
    Ok(nalgebra::Vector3::new(v[0], v[1], v[2]))
}

/// Where a batch runs: the library's name of a backend, as it spells them ("cpu-ref", "cpu",
/// "gpu"; [`values::named`] parses a flag of it). What each value means depends on the command
/// (f64 on `cpu` is the reference, but in the bench), so each `--backend` says it, and the
/// values carry no help of their own (clap would list it under every one of them).
pub use screwbatch::batch::BackendName as Backend;
pub use screwbatch::io::summary::{MAX_SUMMARY, SummaryFile, read_text};

/// The library's backend for `name`, by the library's one policy
/// ([`screwbatch::Backend::choose`]): f64 (asked for, or the input's dtype) on `cpu` is the
/// reference on every core; on `gpu`, f64 from the input on an adapter without it runs in f32,
/// and says so on stderr.
pub fn open(name: Backend, gpu: &GpuArgs, input: Dtype) -> Result<screwbatch::Backend> {
    let context = || gpu.context().map(std::sync::Arc::new);
    let (backend, note) = screwbatch::Backend::choose(name, gpu.asked(), input.into(), context)?;
    if let Some(note) = note {
        tell!("note: {note} (pass --precision f32 to silence this, or --backend cpu for f64)");
    }
    Ok(backend)
}

/// The backend asked for, or without one the GPU where an adapter opens, else the CPU, with a
/// warning that says why: the library's one policy ([`screwbatch::Backend::choose_or_fall_back`]).
pub fn open_or_fall_back(asked: Option<Backend>, gpu: &GpuArgs, input: Dtype) -> Result<screwbatch::Backend> {
    let context = || gpu.context().map(std::sync::Arc::new);
    let (backend, note) =
        screwbatch::Backend::choose_or_fall_back(asked, gpu.asked(), input.into(), context)?;
    if let Some(note) = note {
        tell!("warning: {note}");
    }
    Ok(backend)
}

/// The library's error as the command line says it: a parameter by its flag, and the flag that
/// would change the outcome.
pub fn explain(e: &screwbatch::Error) -> String {
    use screwbatch::Error;
    match e {
        Error::Parameter { name, value, message } => {
            let flag = name.replace('_', "-");
            if value == "true" {
                format!("--{flag}: {message}")
            } else {
                format!("--{flag} {value}: {message}")
            }
        }
        Error::OutOfLimits { .. } => format!("{e} (pass --ignore-limits to allow it)"),
        Error::AmbiguousTip { .. } => format!("{e} (--tip LINK)"),
        Error::MissingFeature { .. } => format!("{e} (--precision f32)"),
        Error::BeyondF32Range { .. } | Error::ModelBeyondF32 { .. } => format!("{e} (--precision f64)"),
        _ => e.to_string(),
    }
}

/// Writes one line of results to the standard output ([`say!`]).
pub fn say(line: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(line).and_then(|()| out.write_all(b"\n")) {
        closed_stdout(e);
    }
}

/// The standard output failed: a closed pipe ends the command as `SIGPIPE` ends a pipe's writer
/// (status 141), quietly; any other failure is said. The temporary files go first.
pub fn closed_stdout(e: std::io::Error) -> ! {
    let quiet = e.kind() == std::io::ErrorKind::BrokenPipe;
    if !quiet {
        tell!("error: the standard output: {e}");
    }
    crate::signals::end(if quiet { Some(libc::SIGPIPE) } else { None })
}

pub fn run() -> Result<()> {
    match Cli::parse().command {
        Command::Info(args) => info::run(args),
        Command::Fk(args) => fk::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Workspace(args) => workspace::run(args),
        Command::Dynamics(args) => dynamics::run(args),
        Command::Bodies(args) => bodies::run(args),
        Command::Ipc(args) => ipc::run(args),
        Command::Ik(args) => ik::run(args),
        Command::Redundancy(args) => redundancy::run(args),
        Command::Capability(args) => capability::run(args),
        Command::Reach(args) => capability::run_reach(args),
        Command::Merge(args) => capability::run_merge(args),
        Command::Place(args) => place::run(args),
        Command::View(args) => view::run(args),
    }
}
