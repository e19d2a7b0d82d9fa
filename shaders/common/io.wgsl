// The one binding layout of every kernel, and typed loads and stores on it.
//
// Layouts of the flat inputs and outputs (arrays of `real`, so no vec3 padding):
//   pose:  12 — R row-major (9), then p (3)
//   twist:  6 — (ω, v)
// A kernel's constants (binding 1) are a uniform struct of its own, matched member by member by
// a repr(C) struct of the host (gpu::buffers::layout_tests): the chain's in chain.wgsl, the
// dynamics' in dynamics.wgsl, the bodies' in bodies.wgsl.

struct Params {
    count: u32,  // items in this chunk
    first: u32,  // the batch index of the chunk's first item
    iterations: u32,  // the most iterations of an iterative kernel (IK); 0 for the others
    group: u32,       // consecutive items that form one group (IK: a target's seeds), or 0
    seed: u32,        // the seed of a kernel that draws its own random numbers (IK), or 0
    per_row: u32,     // consecutive items that read one input row (IK: a target's seeds); 1 for the others
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Invocations per workgroup: every entry point's @workgroup_size, and the host's
// gpu::WORKGROUP, by which it counts the workgroups it dispatches (tests/shaders.rs holds the two
// equal).
const WORKGROUP: u32 = 64u;
// The chain's joints. GpuContext builds every kernel with a chain for its chain's count, in place
// of this line (src/gpu/shaders.rs): it sizes the private arrays, and loops to it are unrolled
// (src/gpu/unroll.rs). Kernels without a chain keep this line.
const DOF: u32 = 32u;
// The vec4s that hold DOF scalars, fixed with it.
const DOF4: u32 = 8u;
// The aligned pairs of scalars that hold DOF scalars from any scalar on (load_scalars).
const DOF_PAIRS: u32 = DOF / 2u + 1u;
// DOF counts the chain's coordinates (the length of q); JOINTS its joints. They differ, and
// COUPLED is true, where mimic joints follow a coordinate (model::Chain::coupling): joint j then
// turns by θ_j = a_j q[coordinate_of(j)], a_j folded into its turn and slide. GpuContext builds
// such a chain's kernels with its own map in place of these three lines (src/gpu/shaders.rs).
const JOINTS: u32 = DOF;
const COUPLED: bool = false;
fn coordinate_of(j: u32) -> u32 { return j; }

@group(0) @binding(2) var<storage, read> input: array<real>;
@group(0) @binding(3) var<storage, read_write> output: array<real>;
// The same buffers as vec4s, for kernels whose rows are whole vec4s (the host pads input rows:
// Launch::vec4_rows). A kernel uses one view of a binding, never both. Lavapipe loads and stores
// lane by lane, one loop over the lanes per instruction: a vec4 costs it one loop where four
// scalars cost four.
@group(0) @binding(2) var<storage, read> input4: array<vec4<real>>;
@group(0) @binding(3) var<storage, read_write> output4: array<vec4<real>>;

// The item an invocation computes, and whether it is in the batch. Invocations past the batch
// (the last workgroup's tail) compute the last item again and store nothing: returning early
// instead would make the rest of the kernel divergent, and lavapipe then loads every chain
// constant lane by lane (forward kinematics ran at half speed).
fn batch_item(gid: vec3<u32>) -> u32 {
    return min(gid.x, params.count - 1u);
}

fn in_batch(gid: vec3<u32>) -> bool {
    return gid.x < params.count;
}

// A pose in three vec4s, as the host's PackedPose: R row-major, then p
// (r00 r01 r02 r10 | r11 r12 r20 r21 | r22 px py pz), so that a uniform holds it without padding.
struct PackedPose {
    rows: array<vec4<real>, 3>,
}

fn unpack_pose(k: PackedPose) -> Pose {
    let a = k.rows[0];
    let b = k.rows[1];
    let c = k.rows[2];
    return Pose(transpose(mat3x3<real>(a.xyz, vec3<real>(a.w, b.xy), vec3<real>(b.zw, c.x))), c.yzw);
}

// The vec4 at k of the input. The f32 build for a CPU adapter with 64-bit integers replaces this
// line with one that reads the vec4 as two u64, store4's twin, and the one for llvmpipe before
// Mesa 25 with a fetch of texel k of an rgba32float texture that holds the same bytes (its
// texel fetches are gathers; src/gpu/shaders.rs). A kernel that reads through load4 reads
// nothing through input4 itself.
fn load4(k: u32) -> vec4<real> { return input4[k]; }

// Scalars 2k and 2k + 1 of the input. The f32 build for a CPU adapter with 64-bit integers
// replaces this line with one that reads them as one u64, load4's twin, and the one for
// llvmpipe before Mesa 25 with a fetch of texel k of an rg32float texture (src/gpu/shaders.rs).
// A kernel that reads through load2 reads nothing through input itself.
fn load2(k: u32) -> vec2<real> { return vec2<real>(input[2u * k], input[2u * k + 1u]); }

// DOF scalars of the input from scalar `at` on, read as DOF_PAIRS aligned pairs (load2): the
// dynamics' rows (q, q̇, q̈ of DOF scalars each) start at an odd scalar for every other item,
// and each scalar is then the other half of a pair, chosen lane by lane. The last pair may lie
// past the row, and past the batch's last row by up to two scalars, which the host allocates
// (buffers::INPUT_SLACK).
fn load_scalars(at: u32) -> array<real, DOF> {
    let base = at / 2u;
    let odd = at % 2u == 1u;
    var pairs: array<vec2<real>, DOF_PAIRS>;
    for (var k = 0u; k < DOF_PAIRS; k++) { pairs[k] = load2(base + k); }
    var x: array<real, DOF>;
    for (var j = 0u; j < DOF; j++) {
        x[j] = select(pairs[j / 2u][j % 2u], pairs[(j + 1u) / 2u][(j + 1u) % 2u], odd);
    }
    return x;
}

// Item i's joint values, where the input is one configuration per item, in DOF4 vec4s.
fn load_configuration(i: u32) -> array<real, DOF> {
    var quads: array<vec4<real>, DOF4>;
    for (var k = 0u; k < DOF4; k++) { quads[k] = load4(DOF4 * i + k); }
    var q: array<real, DOF>;
    for (var j = 0u; j < DOF; j++) { q[j] = quads[j / 4u][j % 4u]; }
    return q;
}

fn load_pose_input(at: u32) -> Pose {
    return Pose(
        transpose(mat3x3<real>(
            vec3<real>(input[at], input[at + 1u], input[at + 2u]),
            vec3<real>(input[at + 3u], input[at + 4u], input[at + 5u]),
            vec3<real>(input[at + 6u], input[at + 7u], input[at + 8u]))),
        vec3<real>(input[at + 9u], input[at + 10u], input[at + 11u]));
}

fn load_twist_input(at: u32) -> Twist {
    return Twist(vec3<real>(input[at], input[at + 1u], input[at + 2u]),
                 vec3<real>(input[at + 3u], input[at + 4u], input[at + 5u]));
}

fn store_pose(at: u32, h: Pose) {
    for (var row = 0u; row < 3u; row++) {
        output[at + 3u * row] = h.r[0][row];
        output[at + 3u * row + 1u] = h.r[1][row];
        output[at + 3u * row + 2u] = h.r[2][row];
    }
    output[at + 9u] = h.p.x;
    output[at + 10u] = h.p.y;
    output[at + 11u] = h.p.z;
}

// x at vec4 k of the output. The f32 build for a CPU adapter with 64-bit integers replaces this
// line with one that writes the vec4 as two u64 (src/gpu/shaders.rs: lavapipe stores one
// component of one lane at a time, so that halves its stores). A kernel that writes through
// store4 writes nothing through output4 itself: one entry point binds one view.
fn store4(k: u32, x: vec4<real>) { output4[k] = x; }

// A pose at vec4 k of the output, as three vec4s: R row-major, then p.
fn store_pose4(k: u32, h: Pose) {
    let r = transpose(h.r);
    store4(k, vec4<real>(r[0], r[1].x));
    store4(k + 1u, vec4<real>(r[1].yz, r[2].xy));
    store4(k + 2u, vec4<real>(r[2].z, h.p));
}

fn store_twist(at: u32, t: Twist) {
    output[at] = t.w.x;
    output[at + 1u] = t.w.y;
    output[at + 2u] = t.w.z;
    output[at + 3u] = t.v.x;
    output[at + 4u] = t.v.y;
    output[at + 5u] = t.v.z;
}
