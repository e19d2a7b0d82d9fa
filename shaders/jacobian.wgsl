// The tip pose and the Jacobian in one pass: q (dof) → pose (12), then 6 dof, column by column.
// Space columns, eq. (2.7): Ad_{exp(S_1 q_1)···exp(S_{j−1} q_{j−1})} S_j, from the factored
// product of common/chain.wgsl (joint_column). The other frames are
// changes of coordinates of those columns once the tip pose H is known:
//   body (params.frame 1):          Ad_{H⁻¹}
//   world-aligned (params.frame 2): Ad_{(1, −p)}, i.e. v ← v + ω × p.

@compute @workgroup_size(64)
fn jacobian(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = batch_item(gid);
    var q = load_configuration(i);
    let m = joint_motions(&q);
    var columns: array<Twist, DOF>;
    var h = chain_factor(0u);
    for (var j = 0u; j < DOF; j++) {
        columns[j] = joint_column(h, j);
        h = pose_mul(then_joint(h, m[j]), chain_factor(j + 1u));
    }
    var change = pose_inverse(h);
    if (params.frame == 2u) {
        change = Pose(pose_identity().r, -h.p);
    }
    if (!in_batch(gid)) { return; }
    // The row in vec4s (the host pads it to a multiple of 4): the pose, then the columns two by
    // two, three vec4s a pair, and an odd last column in two.
    let at = JACOBIAN_ROW4 * i;
    store_pose4(at, h);
    var first = columns[0];
    for (var j = 0u; j < DOF; j++) {
        var c = columns[j];
        if (params.frame != 0u) { c = ad_act(change, c); }
        if (j % 2u == 0u) {
            first = c;
        } else {
            let k = at + 3u + 3u * (j / 2u);
            output4[k] = vec4<real>(first.w, first.v.x);
            output4[k + 1u] = vec4<real>(first.v.yz, c.w.xy);
            output4[k + 2u] = vec4<real>(c.w.z, c.v);
        }
    }
    if (DOF % 2u == 1u) {
        let k = at + 3u + 3u * (DOF / 2u);
        output4[k] = vec4<real>(first.w, first.v.x);
        output4[k + 1u] = vec4<real>(first.v.yz, real(0.0), real(0.0));
    }
}

// The vec4s of a row: 12 + 6 DOF scalars, padded to a multiple of 4.
const JACOBIAN_ROW4: u32 = (12u + 6u * DOF + 3u) / 4u;
