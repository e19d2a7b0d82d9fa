//! WGSL sources: each kernel file is built from the precision prelude, the shared functions of
//! `shaders/common/`, and itself. WGSL has no `#include`; this concatenation is the only one.

use super::Precision;

const PRELUDE_F32: &str = include_str!("../../shaders/common/prelude_f32.wgsl");
const PRELUDE_F64: &str = include_str!("../../shaders/common/prelude_f64.wgsl");
/// The shared functions, in dependency order.
const COMMON: [&str; 6] = [
    include_str!("../../shaders/common/trig.wgsl"),
    include_str!("../../shaders/common/lie.wgsl"),
    include_str!("../../shaders/common/io.wgsl"),
    include_str!("../../shaders/common/rng.wgsl"),
    include_str!("../../shaders/common/linalg.wgsl"),
    include_str!("../../shaders/common/dynamics.wgsl"),
];
/// The chain's constants and product, for the files that take a chain ([`ShaderFile::has_chain`]):
/// they define its uniform's struct.
const CHAIN: &str = include_str!("../../shaders/common/chain.wgsl");
/// The capability map's orientation cell in f32, for the files that look cells up
/// ([`ShaderFile::has_cells`]).
const CELLS: &str = include_str!("../../shaders/common/cells.wgsl");

/// Invocations per workgroup, as every kernel's `@workgroup_size(WORKGROUP)` says (io.wgsl's
/// `const WORKGROUP`, which `tests/shaders.rs` holds equal to this): a batch of `n` items is
/// dispatched as `n.div_ceil(WORKGROUP)` workgroups, 157 for 10,000.
pub const WORKGROUP: usize = 64;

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
    /// A whole tree's frame poses, frame Jacobians and dynamics.
    Tree,
    /// A spatial spring's energy and wrench.
    Springs,
    /// Base placement's lookups in a capability map (f32 only; it binds a second group).
    Placement,
}

impl ShaderFile {
    pub const ALL: [ShaderFile; 11] = [
        ShaderFile::Se3,
        ShaderFile::Fk,
        ShaderFile::Jacobian,
        ShaderFile::Trig,
        ShaderFile::Workspace,
        ShaderFile::Dynamics,
        ShaderFile::Bodies,
        ShaderFile::Ik,
        ShaderFile::Tree,
        ShaderFile::Springs,
        ShaderFile::Placement,
    ];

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
            ShaderFile::Tree => include_str!("../../shaders/tree.wgsl"),
            ShaderFile::Springs => include_str!("../../shaders/springs.wgsl"),
            ShaderFile::Placement => include_str!("../../shaders/placement.wgsl"),
        }
    }

    /// Whether the kernel computes on a chain, and so takes common/chain.wgsl and defines its
    /// `KernelConstants`. The others bind their own constants.
    pub fn has_chain(self) -> bool {
        matches!(self, ShaderFile::Fk | ShaderFile::Jacobian | ShaderFile::Workspace | ShaderFile::Ik)
    }

    /// Whether the kernel finds capability-map cells, and so takes common/cells.wgsl.
    pub fn has_cells(self) -> bool {
        matches!(self, ShaderFile::Workspace | ShaderFile::Placement)
    }

    /// Whether the kernel binds the second group (the workspace layout: a uniform, two read
    /// and two read-write storage buffers).
    pub fn has_group1(self) -> bool {
        matches!(self, ShaderFile::Workspace | ShaderFile::Placement)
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
            ShaderFile::Tree => "tree.wgsl",
            ShaderFile::Springs => "springs.wgsl",
            ShaderFile::Placement => "placement.wgsl",
        }
    }
}

/// The precisions a kernel file is built in.
pub fn precisions(file: ShaderFile) -> &'static [Precision] {
    match file {
        ShaderFile::Workspace | ShaderFile::Placement => &[Precision::F32],
        _ => &[Precision::F32, Precision::F64],
    }
}

/// The lines of `io.wgsl` that fix the chain's joint count, and the vec4s that hold it.
const DOF_LINE: &str = "const DOF: u32 = 32u;";
const DOF4_LINE: &str = "const DOF4: u32 = 8u;";
/// Loops to `DOF` are unrolled for chains of up to this many joints; longer chains keep them, so
/// that the code and its compile time stay bounded.
pub const UNROLL_MAX_DOF: u32 = 32;
/// Loops of more iterations than this stay loops.
const UNROLL_MAX_TRIPS: u32 = 32;

/// The lines of `io.wgsl` that say the chain is not coupled.
const COUPLING_LINES: &str =
    "const JOINTS: u32 = DOF;\nconst COUPLED: bool = false;\nfn coordinate_of(j: u32) -> u32 { return j; }";

/// The most joints a coupled chain may have on the GPU.
pub const MAX_COUPLED_JOINTS: usize = 64;

/// Which coordinate drives each joint of a coupled chain (`model::Chain::coupling`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CouplingMap {
    pub joints: u32,
    pub coordinate_of: [u8; MAX_COUPLED_JOINTS],
}

/// What a pipeline is built for, beyond its file and precision.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct Shape {
    /// The chain's coordinates (0 for kernels without a chain).
    pub dof: u32,
    /// Where mimic joints are coupled: the map from joints to coordinates.
    pub coupling: Option<CouplingMap>,
    /// The chain's constants as WGSL functions in place of [`CHAIN_ACCESSORS`] (or the
    /// dynamics' [`DYNAMICS_ACCESSOR`]), where the pipeline is built for one chain: the compiler
    /// then folds its zeros and ones, which a uniform hides (a URDF's quarter turns make most of
    /// a factor's entries 0 or ±1). Lavapipe ran the Panda's Jacobian 1.5x as fast so at 1e5–1e6,
    /// and its dynamics 2–2.8x (BENCHMARKS.md).
    pub baked: Option<std::sync::Arc<str>>,
    /// A tree's sizes, for tree.wgsl ([`TREE_LINE`]).
    pub tree: Option<TreeSizes>,
}

/// What tree.wgsl is built for: the tree's joints, the frames in its constants, its
/// coordinates and its velocities.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TreeSizes {
    pub joints: u32,
    pub frames: u32,
    pub nq: u32,
    pub nv: u32,
}

/// The line of tree.wgsl that fixes the tree's sizes ([`TreeSizes`]).
const TREE_LINE: &str =
    "const TREE_JOINTS: u32 = 1u; const TREE_FRAMES: u32 = 1u; const NQ: u32 = 1u; const NV: u32 = 1u;";

/// Whether a chain of `joints` joints has its joint loops unrolled ([`UNROLL_MAX_DOF`]), and so
/// may be baked: every accessor call then has a literal `j`.
pub fn unrolls(joints: usize) -> bool {
    joints <= UNROLL_MAX_DOF as usize
}

/// The line of `io.wgsl` that reads a vec4 of the input, and its replacement that reads it as
/// two u64, the twin of [`STORE4_PAIRED`].
const LOAD4_LINE: &str = "fn load4(k: u32) -> vec4<real> { return input4[k]; }";
const LOAD4_PAIRED: &str = "@group(0) @binding(2) var<storage, read> input_pairs: array<vec2<u64>>;
fn load4(k: u32) -> vec4<real> {
    let b = input_pairs[k];
    return bitcast<vec4<f32>>(vec4<u32>(u32(b.x & 0xfffffffflu), u32(b.x >> 32u), u32(b.y & 0xfffffffflu), u32(b.y >> 32u)));
}";

/// The line of `io.wgsl` that reads an aligned pair of input scalars, and its replacement that
/// reads it as one u64.
const LOAD2_LINE: &str =
    "fn load2(k: u32) -> vec2<real> { return vec2<real>(input[2u * k], input[2u * k + 1u]); }";
const LOAD2_PAIRED: &str = "@group(0) @binding(2) var<storage, read> input_u64: array<u64>;
fn load2(k: u32) -> vec2<real> {
    let b = input_u64[k];
    return bitcast<vec2<f32>>(vec2<u32>(u32(b & 0xfffffffflu), u32(b >> 32u)));
}";

/// The width of an input texture, in texels: texel `k` lies at `(k % TEXELS_WIDE, k /
/// TEXELS_WIDE)`. Within every adapter's 2D limit (WebGPU's least is 8192), and its rows are
/// whole multiples of the 256 bytes that a copy from a buffer needs.
pub(crate) const TEXELS_WIDE: u32 = 4096;

/// `load4` (vec4 `k` of the input) and `load2` (aligned pair `k`) as texel fetches, for
/// adapters that fetch texels faster than they load storage (`context::texel_loads`): texel `k`
/// of an rgba32float texture holds vec4 `k`, of an rg32float one pair `k`; the host copies the
/// input buffer's bytes into the texture as they are, and chooses the format by which of the
/// two a file reads through (`GpuContext::input_texels`).
fn texel_loads() -> [(&'static str, String); 2] {
    let at = format!("vec2<u32>(k % {TEXELS_WIDE}u, k / {TEXELS_WIDE}u)");
    [
        (
            LOAD4_LINE,
            format!(
                "@group(0) @binding(2) var input_texels4: texture_2d<f32>;\nfn load4(k: u32) -> vec4<real> {{ return textureLoad(input_texels4, {at}, 0); }}"
            ),
        ),
        (
            LOAD2_LINE,
            format!(
                "@group(0) @binding(2) var input_texels2: texture_2d<f32>;\nfn load2(k: u32) -> vec2<real> {{ return textureLoad(input_texels2, {at}, 0).xy; }}"
            ),
        ),
    ]
}

/// The scalars per texel that a file's kernels read their input through where they read texels
/// (`texel_loads`): 4 for those that read whole vec4s (`load4`: FK, the Jacobian; the
/// texture rgba32float, bound as `input_texels4`), 2 for those that read aligned pairs (`load2`:
/// the dynamics; rg32float, `input_texels2`); `None` for the files that read storage only.
pub fn input_texel_scalars(file: ShaderFile) -> Option<u32> {
    match file {
        ShaderFile::Fk | ShaderFile::Jacobian => Some(4),
        ShaderFile::Dynamics => Some(2),
        _ => None,
    }
}

/// The line of `io.wgsl` that writes a vec4 of the output, and its replacement that writes it as
/// two u64, each holding two f32 bit for bit (the low half first, as a little-endian host reads
/// them back).
const STORE4_LINE: &str = "fn store4(k: u32, x: vec4<real>) { output4[k] = x; }";
const STORE4_PAIRED: &str = "@group(0) @binding(3) var<storage, read_write> output_pairs: array<vec2<u64>>;
fn store4(k: u32, x: vec4<real>) {
    let b = vec4<u64>(bitcast<vec4<u32>>(x));
    output_pairs[k] = vec2<u64>(b.x | (b.y << 32u), b.z | (b.w << 32u));
}";

/// The lines of `chain.wgsl` that read joint j's constants from the uniform, which a baked
/// chain's functions replace ([`Shape::baked`]).
pub const CHAIN_ACCESSORS: &str =
    "fn chain_factor_at(j: u32) -> PackedPose { return constants.chain.factors[j]; }
fn chain_rates_at(j: u32) -> JointRates { return constants.chain.rates[j]; }
fn chain_link_offset_at(j: u32) -> PackedPose { return constants.chain.link_offsets[j]; }";

/// The line of `dynamics.wgsl` that reads link j's constants from the uniform, which a baked
/// chain's function replaces.
pub const DYNAMICS_ACCESSOR: &str = "fn dyn_link(j: u32) -> DynamicsLink { return constants.links[j]; }";

/// A baked constant as a WGSL literal: [`snapped`](crate::kinematics::fk::snapped) to 0 or ±1
/// where it is within 1e-12 of one, then written in `precision`, as the uniform's f32 image
/// converts it (Rust's shortest round-trip form of a float is a WGSL literal that names it).
/// For example 6.1e-17 (`cos(π/2)`) is `0.0`, and 0.333 is `0.333` in either precision.
pub(crate) fn literal(x: f64, precision: Precision) -> String {
    let x = crate::kinematics::fk::snapped(x);
    match precision {
        Precision::F32 => format!("{:?}", x as f32),
        Precision::F64 => format!("{x:?}"),
    }
}

/// `ty(a, b, …)` of literals.
pub(crate) fn constructor(ty: &str, values: &[f64], precision: Precision) -> String {
    let values: Vec<String> = values.iter().map(|&x| literal(x, precision)).collect();
    format!("{ty}({})", values.join(", "))
}

/// A `PackedPose` (io.wgsl) of 12 scalars, as a literal.
pub(crate) fn packed_pose(p: &[f64], precision: Precision) -> String {
    let rows: Vec<String> = p.chunks_exact(4).map(|v| constructor("vec4<real>", v, precision)).collect();
    format!("PackedPose(array<vec4<real>, 3>({}))", rows.join(", "))
}

/// A baked accessor: `fn name(j: u32) -> ty` returning entry j of a private array initialised
/// with `entries`, which nothing writes. The joint loops are unrolled, so every call has a literal
/// `j` and the compiler sees one entry. (A `const` array instead was copied whole into a local
/// variable at every call, its index being the function's parameter: lavapipe compiled the
/// 12-joint CRBA in 4.4 s so, against 0.9 s now and 1.5 s with the uniform.)
pub(crate) fn baked_accessor(name: &str, ty: &str, entries: &[String]) -> String {
    if entries.is_empty() {
        return format!("fn {name}(j: u32) -> {ty} {{ return {ty}(); }}\n"); // a chain without joints
    }
    let values = name.to_uppercase() + "_VALUES";
    let (n, list) = (entries.len(), entries.join(", "));
    format!(
        "var<private> {values}: array<{ty}, {n}> = array<{ty}, {n}>({list});\nfn {name}(j: u32) -> {ty} {{ return {values}[j]; }}\n"
    )
}

/// The source built for `shape`: `DOF` (and with it the constants' arrays) fixed, the
/// constant loops unrolled (`unroll::unroll`), a baked chain's constants read from the source
/// instead of the uniform, and, where `paired` and in f32, the input's and the output's vec4s
/// read and written as two u64 and the input's aligned pairs of scalars read as one (it needs
/// `SHADER_INT64`; see `context::u64_pairs`). Where `texels`, in f32 and in a file that reads
/// its input through them ([`input_texel_scalars`]), the input's vec4s and pairs are read from a
/// texture instead (`texel_loads`; see `context::texel_loads`), whether or not the output is
/// paired.
pub fn source_for(
    file: ShaderFile,
    precision: Precision,
    shape: &Shape,
    paired: bool,
    texels: bool,
) -> String {
    let mut s = source(file, precision);
    if let Some(baked) = &shape.baked {
        s = s.replacen(CHAIN_ACCESSORS, baked, 1).replacen(DYNAMICS_ACCESSOR, baked, 1);
    }
    if texels && precision == Precision::F32 && input_texel_scalars(file).is_some() {
        for (line, fetch) in texel_loads() {
            s = s.replacen(line, &fetch, 1);
        }
    }
    if paired && precision == Precision::F32 {
        for (line, pairs) in
            [(LOAD4_LINE, LOAD4_PAIRED), (LOAD2_LINE, LOAD2_PAIRED), (STORE4_LINE, STORE4_PAIRED)]
        {
            s = s.replacen(line, pairs, 1);
        }
    }
    if let Some(t) = shape.tree {
        let line = format!(
            "const TREE_JOINTS: u32 = {}u; const TREE_FRAMES: u32 = {}u; const NQ: u32 = {}u; const NV: u32 = {}u;",
            t.joints, t.frames, t.nq, t.nv
        );
        s = s.replacen(TREE_LINE, &line, 1);
    }
    let (dof, dof4) = (shape.dof, shape.dof.div_ceil(4));
    if dof != 0 {
        s = s.replacen(DOF_LINE, &format!("const DOF: u32 = {dof}u;"), 1);
        s = s.replacen(DOF4_LINE, &format!("const DOF4: u32 = {dof4}u;"), 1);
    }
    let mut joints = dof;
    if let Some(c) = shape.coupling {
        joints = c.joints;
        let map: Vec<String> = c.coordinate_of[..joints as usize].iter().map(|k| format!("{k}u")).collect();
        let lines = format!(
            "const JOINTS: u32 = {joints}u;\nconst COUPLED: bool = true;\nconst COORDINATE_OF = array<u32, {joints}>({});\nfn coordinate_of(j: u32) -> u32 {{ return COORDINATE_OF[j]; }}",
            map.join(", ")
        );
        s = s.replacen(COUPLING_LINES, &lines, 1);
    }
    let constants: &[(&str, u32)] = if dof != 0 && unrolls(joints as usize) {
        &[("DOF", dof), ("DOF4", dof4), ("DOF_PAIRS", dof / 2 + 1), ("JOINTS", joints)]
    } else {
        &[]
    };
    super::unroll::unroll(&s, constants, UNROLL_MAX_TRIPS)
}

/// The full WGSL source of a kernel file in a precision.
pub fn source(file: ShaderFile, precision: Precision) -> String {
    let prelude = match precision {
        Precision::F32 => PRELUDE_F32,
        Precision::F64 => PRELUDE_F64,
    };
    let mut s = String::from(prelude);
    let chain: &[&str] = if file.has_chain() { &[CHAIN] } else { &[] };
    let cells: &[&str] = if file.has_cells() { &[CELLS] } else { &[] };
    for part in COMMON.iter().chain(chain).chain(cells).chain([&file.body()]) {
        s.push('\n');
        s.push_str(part);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::{Precision, constructor, literal};

    /// A baked constant is written snapped, so that a quarter turn's 6.1e-17 is a 0 the compiler
    /// folds, and otherwise as the shortest literal that names the precision's value.
    #[test]
    fn baked_literals_are_snapped_and_shortest() {
        let quarter = std::f64::consts::FRAC_PI_2.cos(); // 6.1e-17
        for p in [Precision::F32, Precision::F64] {
            assert_eq!(literal(quarter, p), "0.0");
            assert_eq!(literal(-1.0 + 1e-16, p), "-1.0");
            assert_eq!(literal(0.333, p), "0.333");
        }
        assert_eq!(literal(0.1 + 0.2, Precision::F32), "0.3", "f32(0.30000000000000004)");
        assert_eq!(literal(0.1 + 0.2, Precision::F64), "0.30000000000000004");
        assert_eq!(constructor("vec2<real>", &[quarter, 2.5], Precision::F32), "vec2<real>(0.0, 2.5)");
    }
}
