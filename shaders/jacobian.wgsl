// The tip pose and the Jacobian in one pass: q (dof) → pose (12), then 6 dof, column by column.
// Space columns, eq. (2.7): Ad_{exp(S_1 q_1)···exp(S_{j−1} q_{j−1})} S_j, from the factored
// product of common/chain.wgsl (joint_column). The other frames are
// changes of coordinates of those columns once the tip pose H is known:
//   body:          Ad_{H⁻¹}
//   world-aligned: Ad_{(1, −p)}, i.e. v ← v + ω × p (world_aligned in chain.wgsl).
// One entry point per frame: llvmpipe runs every branch of an if, masked, so a frame chosen at run
// time cost every column all the changes of frame.

// The chain's constants alone (common/chain.wgsl).
struct KernelConstants {
    chain: ChainConstants,
}

const SPACE: u32 = 0u;
const BODY: u32 = 1u;
const WORLD_ALIGNED: u32 = 2u;

@compute @workgroup_size(WORKGROUP)
fn jacobian_space(@builtin(global_invocation_id) gid: vec3<u32>) { jacobian_in(gid, SPACE); }

@compute @workgroup_size(WORKGROUP)
fn jacobian_body(@builtin(global_invocation_id) gid: vec3<u32>) { jacobian_in(gid, BODY); }

@compute @workgroup_size(WORKGROUP)
fn jacobian_world_aligned(@builtin(global_invocation_id) gid: vec3<u32>) { jacobian_in(gid, WORLD_ALIGNED); }

// The frame is a constant of each entry point, so that the compiler drops the other changes.
fn jacobian_in(gid: vec3<u32>, frame: u32) {
    let i = batch_item(gid);
    var q = load_configuration(i);
    var columns: array<Twist, DOF>;
    let h = tip_and_space_columns(&q, &columns);
    var to_body = pose_identity();
    if (frame == BODY) { to_body = pose_inverse(h); }
    if (!in_batch(gid)) { return; }
    // The row in vec4s (the host pads it to a multiple of 4): the pose, then the columns two by
    // two, three vec4s a pair, and an odd last column in two.
    let at = JACOBIAN_ROW4 * i;
    store_pose4(at, h);
    var first = columns[0];
    for (var j = 0u; j < DOF; j++) {
        var c = columns[j];
        if (frame == BODY) { c = ad_act(to_body, c); }
        if (frame == WORLD_ALIGNED) { c = world_aligned(c, h.p); }
        if (j % 2u == 0u) {
            first = c;
        } else {
            let k = at + 3u + 3u * (j / 2u);
            store4(k, vec4<real>(first.w, first.v.x));
            store4(k + 1u, vec4<real>(first.v.yz, c.w.xy));
            store4(k + 2u, vec4<real>(c.w.z, c.v));
        }
    }
    if (DOF % 2u == 1u) {
        let k = at + 3u + 3u * (DOF / 2u);
        store4(k, vec4<real>(first.w, first.v.x));
        store4(k + 1u, vec4<real>(first.v.yz, real(0.0), real(0.0)));
    }
}

// The vec4s of a row: 12 + 6 DOF scalars, padded to a multiple of 4.
const JACOBIAN_ROW4: u32 = (12u + 6u * DOF + 3u) / 4u;
