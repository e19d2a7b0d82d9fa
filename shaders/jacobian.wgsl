// The tip pose and the Jacobian in one pass: q (dof) → pose (12), then 6 dof, column by column.
// Space columns, eq. (2.7): Ad_{exp(S_1 q_1)···exp(S_{j−1} q_{j−1})} S_j, from the factored
// product of common/chain.wgsl (joint_column). The other frames are
// changes of coordinates of those columns once the tip pose H is known:
//   body (params.frame 1):          Ad_{H⁻¹}
//   world-aligned (params.frame 2): Ad_{(1, −p)}, i.e. v ← v + ω × p.

@compute @workgroup_size(64)
fn jacobian(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = batch_item(gid);
    let live = in_batch(gid);
    let n = params.dof;
    let q_at = i * n;
    let out_at = (12u + 6u * n) * i;
    var h = chain_factor(0u);
    for (var j = 0u; j < n; j++) {
        let column = joint_column(h, j);
        if (live) { store_twist(out_at + 12u + 6u * j, column); }
        h = pose_mul(then_joint(h, j, input[q_at + j]), chain_factor(j + 1u));
    }
    if (!live) { return; }
    store_pose(out_at, h);
    if (params.frame == 0u) { return; }
    var change = pose_inverse(h);
    if (params.frame == 2u) {
        change = Pose(pose_identity().r, -h.p);
    }
    for (var j = 0u; j < n; j++) {
        let at = out_at + 12u + 6u * j;
        store_twist(at, ad_act(change, load_twist_output(at)));
    }
}
