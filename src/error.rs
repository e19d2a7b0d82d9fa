//! One error type for the library: each variant names the input and what is wrong with it.

use std::path::PathBuf;

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    // --- robot models -------------------------------------------------------------------------
    #[error("{source_name}: malformed URDF: {message}")]
    Urdf { source_name: String, message: String },
    #[error("unknown built-in robot '{name}': the built-ins are {known}")]
    UnknownBuiltin { name: String, known: String },
    #[error("unknown robot '{name}': not a built-in ({known}) and no such file")]
    UnknownRobot { name: String, known: String },
    #[error(
        "{source_name}: joint '{joint}' is of type {kind}, which screwbatch does not support (only revolute, continuous, prismatic and fixed joints)"
    )]
    UnsupportedJoint { source_name: String, joint: String, kind: String },
    #[error("{source_name}: joint '{joint}' names {role} link '{link}', which does not exist")]
    MissingLink { source_name: String, joint: String, role: &'static str, link: String },
    #[error("{source_name}: link '{link}' is the child of both '{first}' and '{second}'")]
    TwoParents { source_name: String, link: String, first: String, second: String },
    #[error("{source_name}: the joints form a cycle through link '{link}'")]
    Cycle { source_name: String, link: String },
    #[error("{source_name}: no tip link '{tip}'; links are: {links}")]
    UnknownTip { source_name: String, tip: String, links: String },
    #[error("{source_name}: the tree has several leaves, choose one as the tip: {leaves}")]
    AmbiguousTip { source_name: String, leaves: String },
    #[error("{source_name}: joint '{joint}': {message}")]
    BadJoint { source_name: String, joint: String, message: String },
    #[error("{source_name}: link '{link}': {problem}{}", if *strict { " (a non-physical inertia, refused by the strict inertia check)" } else { ": the dynamics cannot use this inertia" })]
    Inertia { source_name: String, link: String, problem: String, strict: bool },
    #[error(
        "'{chain}': {what} does not take a coordinate that drives several joints, or one scaled ({mimics})"
    )]
    Coupled { what: String, chain: String, mimics: String },
    #[error(
        "joint '{joint}' is prismatic without limits: there is no range to sample it in; give it a <limit>"
    )]
    Unsampleable { joint: String },
    #[error("{source_name}: the chain from '{base}' to '{tip}' has no moving joint")]
    NoJoints { source_name: String, base: String, tip: String },

    // --- batch inputs -------------------------------------------------------------------------
    #[error("{input}: {message}")]
    Shape { input: String, message: String },
    #[error("{input}: row {row}, joint '{joint}': value is {value}, not finite")]
    NonFinite { input: String, row: usize, joint: String, value: f64 },
    #[error("{input}: row {row}, joint '{joint}': {} is outside the limits [{}, {}]", short(*.value), short(*.lower), short(*.upper))]
    OutOfLimits { input: String, row: usize, joint: String, value: f64, lower: f64, upper: f64 },

    #[error(
        "{input}: row {row}, joint '{joint}': {} is beyond what the f32 kernels reduce exactly (|x| ≤ {bound:e}): reduce angles modulo 2π first, or compute in f64",
        short(*.value)
    )]
    BeyondF32 { input: String, row: usize, joint: String, value: f64, bound: f64 },
    /// A batch value finite in f64 but beyond what f32 holds, where the kernels compute in f32.
    #[error(
        "{input}: row {row}, joint '{joint}': {value:e} is beyond what f32 holds (|x| ≤ {:e}): compute in f64",
        f32::MAX
    )]
    BeyondF32Range { input: String, row: usize, joint: String, value: f64 },
    /// A number of the robot that the f32 kernels would hold as infinite: `item` names the joint
    /// or link and the URDF element it comes from.
    #[error(
        "'{chain}': {item} is {value:e}, beyond what f32 holds (|x| ≤ {:e}), in which these kernels take the robot: compute in f64",
        f32::MAX
    )]
    ModelBeyondF32 { chain: String, item: String, value: f64 },

    // --- files --------------------------------------------------------------------------------
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Format { path: PathBuf, message: String },

    // --- GPU ----------------------------------------------------------------------------------
    #[error(
        "no GPU adapter found{detail}. Install a Vulkan driver (on Debian: apt-get install mesa-vulkan-drivers, for the lavapipe software adapter), or check WGPU_BACKEND / WGPU_ADAPTER_NAME"
    )]
    NoAdapter { detail: String },
    #[error("the adapter '{adapter}' lacks {feature}{hint}")]
    MissingFeature { adapter: String, feature: &'static str, hint: &'static str },
    #[error(
        "the GPU device was lost: {0}. Rerun; if it persists, choose another adapter with --adapter or WGPU_ADAPTER_NAME"
    )]
    DeviceLost(String),
    #[error("GPU error: {0}")]
    Gpu(String),
    /// A parameter out of its range, named as the library's argument (`voxel`, `dt`, `samples`):
    /// the command line shows its flag instead (`--voxel`).
    #[error("{name} = {value}: {message}")]
    Parameter { name: &'static str, value: String, message: String },

    // --- what a computation cannot do ---------------------------------------------------------
    /// A kernel's own limit (its joints, its constants, its precision), named with the kernel.
    #[error("{kernel}: {message}")]
    KernelLimit { kernel: &'static str, message: String },
    /// A backend that this build of the crate lacks.
    #[error("the {backend} backend: screwbatch was built without its `{feature}` feature")]
    NotBuilt { backend: &'static str, feature: &'static str },
    /// Forward dynamics where nothing with mass moves with the last joints: `M` is singular.
    #[error(
        "'{chain}': forward dynamics needs mass beyond every joint, but nothing with mass moves with joint(s) {joints}: give the URDF links <inertial> elements"
    )]
    Massless { chain: String, joints: String },
    /// Forward dynamics of a tree whose mass matrix is singular at a configuration.
    #[error(
        "'{model}': row {row}: the mass matrix is singular here: some joint moves nothing with mass (on a free base, a massless root link leaves the base's turn about the first joint's axis without inertia of its own); give the URDF links <inertial> elements"
    )]
    SingularMass { model: String, row: usize },
    /// An ideal contact that cannot be solved at one row of a batch (`input` names the contact's
    /// wrench bases): dependent wrenches, or a singular arm.
    #[error("{input}: row {row}: {message}")]
    Constraint { input: String, row: usize, message: String },
    /// An exact generalised inverse where `J Jᵀ` (or `J M⁻¹ Jᵀ`) is singular.
    #[error("{input}: row {row}: J Jᵀ is singular here; resolve with damping")]
    Singular { input: String, row: usize },
    /// A study of self-motion on a chain without redundancy.
    #[error("'{chain}' has {dof} joints: a self-motion needs more than 6")]
    NotRedundant { chain: String, dof: usize },
    /// No inverse-kinematics solve reached the target.
    #[error("no IK solution reached the target from {seeds} seeds: is it within reach (and the limits)?")]
    Unreached { seeds: usize },
    /// A command-line argument that cannot be used: the command line's own checks, in its words.
    #[error("{0}")]
    Usage(String),
    /// A long call stopped because its caller asked it to: its progress callback said so (the
    /// Python package's, on Ctrl-C).
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// A [`Error::Parameter`].
    pub fn parameter(name: &'static str, value: impl std::fmt::Display, message: impl Into<String>) -> Self {
        // A number past what 24 digits write (1e300 as Rust writes an f64: 301 of them) is
        // written short; a whole number of 64 bits is written whole.
        let value = value.to_string();
        let value = match value.parse::<f64>() {
            Ok(x) if value.len() > 24 => short(x),
            _ => value,
        };
        Error::Parameter { name, value, message: message.into() }
    }

    /// An error about a row of a block that starts at row `first` of a larger batch, named as
    /// the batch's row (`first + row`); any other error as it is.
    ///
    /// ```
    /// use screwbatch::Error;
    /// let e = Error::NonFinite { input: "q.npy".into(), row: 2, joint: "j1".into(), value: f64::NAN };
    /// assert!(e.in_batch_from(1000).to_string().starts_with("q.npy: row 1002, joint 'j1'"));
    /// ```
    pub fn in_batch_from(self, first: usize) -> Self {
        self.in_file(first, &[])
    }

    /// [`Error::in_batch_from`], with the batch's inputs named by the files they were read
    /// from: `files` pairs an input's name in the library (`"q"`, `"qd"`, `"qdd"`, `"tau"`)
    /// with its file's.
    ///
    /// ```
    /// use screwbatch::Error;
    /// let e = Error::BeyondF32 { input: "q".into(), row: 2, joint: "j1".into(), value: 2e5, bound: 1e5 };
    /// let e = e.in_file(1000, &[("q", "far.npy")]);
    /// assert!(e.to_string().starts_with("far.npy: row 1002, joint 'j1': 200000 is beyond"));
    /// ```
    pub fn in_file(self, first: usize, files: &[(&str, &str)]) -> Self {
        let file =
            |input: String| files.iter().find(|(name, _)| *name == input).map_or(input, |f| f.1.into());
        match self {
            Error::NonFinite { input, row, joint, value } => {
                Error::NonFinite { input: file(input), row: first + row, joint, value }
            }
            Error::OutOfLimits { input, row, joint, value, lower, upper } => {
                Error::OutOfLimits { input: file(input), row: first + row, joint, value, lower, upper }
            }
            Error::BeyondF32 { input, row, joint, value, bound } => {
                Error::BeyondF32 { input: file(input), row: first + row, joint, value, bound }
            }
            Error::BeyondF32Range { input, row, joint, value } => {
                Error::BeyondF32Range { input: file(input), row: first + row, joint, value }
            }
            Error::Constraint { input, row, message } => {
                Error::Constraint { input: file(input), row: first + row, message }
            }
            other => other,
        }
    }

    /// The same error, a parameter's under the name `name`: what a front end calls the value
    /// that the library's call names otherwise (the contacts' links, which `Tree::frames_named`
    /// calls frames, are `--tool` and `tool=`).
    ///
    /// ```
    /// let e = screwbatch::Error::parameter("frames", "lid", "no such link").renamed("tool");
    /// assert!(matches!(e, screwbatch::Error::Parameter { name: "tool", .. }));
    /// ```
    pub fn renamed(self, name: &'static str) -> Self {
        match self {
            Error::Parameter { value, message, .. } => Error::Parameter { name, value, message },
            other => other,
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}

/// A number as messages print it: as Rust writes it where that is short (`0.025`, `-3.0718`,
/// `100000`), in scientific notation where it would be long (`1e300`, `2.5e-9`), so that a
/// hostile value is never printed in hundreds of digits.
///
/// ```
/// use screwbatch::error::short;
/// assert_eq!([short(0.0), short(-3.0718), short(1e5), short(1e300), short(2.5e-9)], ["0", "-3.0718", "100000", "1e300", "2.5e-9"]);
/// assert_eq!(short(f64::NAN), "NaN");
/// ```
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
