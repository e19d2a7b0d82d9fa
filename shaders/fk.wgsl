// Forward kinematics by the product of exponentials, eq. (2.3), in the factored form of
// common/chain.wgsl. fk_tip: q (dof) → tip pose (12). fk_links: q → every joint frame, then the
// tip (12 (dof + 1)).

@compute @workgroup_size(64)
fn fk_tip(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = batch_item(gid);
    let q_at = i * params.dof;
    var h = chain_factor(0u);
    for (var j = 0u; j < params.dof; j++) {
        h = pose_mul(then_joint(h, j, input[q_at + j]), chain_factor(j + 1u));
    }
    if (in_batch(gid)) { store_pose(12u * i, h); }
}

@compute @workgroup_size(64)
fn fk_links(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = batch_item(gid);
    let live = in_batch(gid);
    let q_at = i * params.dof;
    let out_at = 12u * (params.dof + 1u) * i;
    var h = chain_factor(0u);
    for (var j = 0u; j < params.dof; j++) {
        let turned = then_joint(h, j, input[q_at + j]);
        let link = pose_mul(turned, chain_link_offset(j));
        if (live) { store_pose(out_at + 12u * j, link); }
        h = pose_mul(turned, chain_factor(j + 1u));
    }
    if (live) { store_pose(out_at + 12u * params.dof, h); }
}
