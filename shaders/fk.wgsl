// Forward kinematics by the product of exponentials, eq. (2.3), in the factored form of
// common/chain.wgsl. fk_tip: q (dof) → tip pose (12). fk_links: q → every joint frame, then the
// tip (12 (joints + 1)).

// The chain's constants alone (common/chain.wgsl).
struct KernelConstants {
    chain: ChainConstants,
}

@compute @workgroup_size(WORKGROUP)
fn fk_tip(@builtin(global_invocation_id) gid: vec3<u32>) {
    var q = load_configuration(batch_item(gid));
    var m = joint_motions(&q);
    let h = tip(&m);
    if (in_batch(gid)) { store_pose4(3u * batch_item(gid), h); }
}

@compute @workgroup_size(WORKGROUP)
fn fk_links(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = batch_item(gid);
    let live = in_batch(gid);
    let out_at = 3u * (JOINTS + 1u) * i;
    var q = load_configuration(i);
    let m = joint_motions(&q);
    var h = chain_factor(0u);
    for (var j = 0u; j < JOINTS; j++) {
        let turned = then_joint(h, m[j]);
        let link = pose_mul(turned, chain_link_offset(j));
        if (live) { store_pose4(out_at + 3u * j, link); }
        h = pose_mul(turned, chain_factor(j + 1u));
    }
    if (live) { store_pose4(out_at + 3u * JOINTS, h); }
}
