// The one binding layout of every kernel, and typed loads and stores on it.
//
// Layouts (flat arrays of `real`, so no vec3 padding):
//   pose:  12 — R row-major (9), then p (3)
//   twist:  6 — (ω, v)
//   chain: per joint, A_j (pose, 12), turn_j, slide_j; then A_{n+1} (pose, 12); then the link
//          offsets G_j⁻¹ M_j (pose, 12 each). See chain.wgsl.

struct Params {
    count: u32,  // items in this chunk
    dof: u32,    // joints of the chain (0 for chainless kernels)
    frame: u32,  // Jacobian frame: 0 space, 1 body, 2 world-aligned
    flags: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> chain: array<real>;
@group(0) @binding(2) var<storage, read> input: array<real>;
@group(0) @binding(3) var<storage, read_write> output: array<real>;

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

fn load_pose_chain(at: u32) -> Pose {
    return Pose(
        transpose(mat3x3<real>(
            vec3<real>(chain[at], chain[at + 1u], chain[at + 2u]),
            vec3<real>(chain[at + 3u], chain[at + 4u], chain[at + 5u]),
            vec3<real>(chain[at + 6u], chain[at + 7u], chain[at + 8u]))),
        vec3<real>(chain[at + 9u], chain[at + 10u], chain[at + 11u]));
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

fn load_twist_output(at: u32) -> Twist {
    return Twist(vec3<real>(output[at], output[at + 1u], output[at + 2u]),
                 vec3<real>(output[at + 3u], output[at + 4u], output[at + 5u]));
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

fn store_twist(at: u32, t: Twist) {
    output[at] = t.w.x;
    output[at + 1u] = t.w.y;
    output[at + 2u] = t.w.z;
    output[at + 3u] = t.v.x;
    output[at + 4u] = t.v.y;
    output[at + 5u] = t.v.z;
}
