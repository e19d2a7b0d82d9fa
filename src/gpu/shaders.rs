//! WGSL sources: each kernel file is built from the precision prelude, the shared functions of
//! `shaders/common/`, and itself. WGSL has no `#include`; this concatenation is the only one.

use super::Precision;

const PRELUDE_F32: &str = include_str!("../../shaders/common/prelude_f32.wgsl");
const PRELUDE_F64: &str = include_str!("../../shaders/common/prelude_f64.wgsl");
/// The shared functions, in dependency order.
const COMMON: [&str; 7] = [
    include_str!("../../shaders/common/trig.wgsl"),
    include_str!("../../shaders/common/lie.wgsl"),
    include_str!("../../shaders/common/io.wgsl"),
    include_str!("../../shaders/common/chain.wgsl"),
    include_str!("../../shaders/common/rng.wgsl"),
    include_str!("../../shaders/common/linalg.wgsl"),
    include_str!("../../shaders/common/dynamics.wgsl"),
];

/// A kernel source file under `shaders/`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShaderFile {
    Se3,
    Fk,
    Jacobian,
    /// The sine/cosine measurement kernel.
    Trig,
    /// The fused workspace kernel (f32 only; it binds a second group).
    Workspace,
    /// RNEA, CRBA and ABA.
    Dynamics,
    /// Free rigid bodies, K steps per dispatch.
    Bodies,
    /// Inverse kinematics, one invocation per (target, seed).
    Ik,
}

impl ShaderFile {
    pub const ALL: [ShaderFile; 8] = [
        ShaderFile::Se3,
        ShaderFile::Fk,
        ShaderFile::Jacobian,
        ShaderFile::Trig,
        ShaderFile::Workspace,
        ShaderFile::Dynamics,
        ShaderFile::Bodies,
        ShaderFile::Ik,
    ];

    /// Whether [`GpuContext::run`](super::GpuContext) builds it per chain size
    /// ([`source_for_dof`]): kernels with per-link private arrays.
    pub fn specialised(self) -> bool {
        matches!(self, ShaderFile::Dynamics | ShaderFile::Ik)
    }

    fn body(self) -> &'static str {
        match self {
            ShaderFile::Se3 => include_str!("../../shaders/se3.wgsl"),
            ShaderFile::Fk => include_str!("../../shaders/fk.wgsl"),
            ShaderFile::Jacobian => include_str!("../../shaders/jacobian.wgsl"),
            ShaderFile::Trig => include_str!("../../shaders/trig.wgsl"),
            ShaderFile::Workspace => include_str!("../../shaders/workspace.wgsl"),
            ShaderFile::Dynamics => include_str!("../../shaders/dynamics.wgsl"),
            ShaderFile::Bodies => include_str!("../../shaders/bodies.wgsl"),
            ShaderFile::Ik => include_str!("../../shaders/ik.wgsl"),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ShaderFile::Se3 => "se3.wgsl",
            ShaderFile::Fk => "fk.wgsl",
            ShaderFile::Jacobian => "jacobian.wgsl",
            ShaderFile::Trig => "trig.wgsl",
            ShaderFile::Workspace => "workspace.wgsl",
            ShaderFile::Dynamics => "dynamics.wgsl",
            ShaderFile::Bodies => "bodies.wgsl",
            ShaderFile::Ik => "ik.wgsl",
        }
    }
}

/// The precisions a kernel file is built in.
pub fn precisions(file: ShaderFile) -> &'static [Precision] {
    match file {
        ShaderFile::Workspace => &[Precision::F32],
        _ => &[Precision::F32, Precision::F64],
    }
}

/// The line of `linalg.wgsl` that sizes its private matrices.
const MAX_DOF_LINE: &str = "const MAX_DOF: u32 = 32u;";

/// The source specialised to chains of `dof` joints: private matrices sized to the chain, so
/// that a 7-joint arm does not pay for 32 columns. `dof = 0` keeps the general size.
pub fn source_for_dof(file: ShaderFile, precision: Precision, dof: u32) -> String {
    let s = source(file, precision);
    if dof == 0 { s } else { s.replacen(MAX_DOF_LINE, &format!("const MAX_DOF: u32 = {dof}u;"), 1) }
}

/// The full WGSL source of a kernel file in a precision.
pub fn source(file: ShaderFile, precision: Precision) -> String {
    let prelude = match precision {
        Precision::F32 => PRELUDE_F32,
        Precision::F64 => PRELUDE_F64,
    };
    let mut s = String::from(prelude);
    for part in COMMON.iter().chain([&file.body()]) {
        s.push('\n');
        s.push_str(part);
    }
    s
}
