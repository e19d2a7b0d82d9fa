// Forward kinematics by the space product of exponentials, eq. (2.3).
// fk_tip: q (dof) → tip pose (12). fk_links: q → every joint frame, then the tip (12 (dof + 1)).

@compute @workgroup_size(64)
fn fk_tip(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) { return; }
    let q_at = i * params.dof;
    var prefix = pose_identity();
    for (var j = 0u; j < params.dof; j++) {
        prefix = pose_mul(prefix, joint_exp(j, q_at));
    }
    store_pose(12u * i, pose_mul(prefix, chain_home()));
}

@compute @workgroup_size(64)
fn fk_links(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) { return; }
    let q_at = i * params.dof;
    let out_at = 12u * (params.dof + 1u) * i;
    var prefix = pose_identity();
    for (var j = 0u; j < params.dof; j++) {
        prefix = pose_mul(prefix, joint_exp(j, q_at));
        store_pose(out_at + 12u * j, pose_mul(prefix, chain_joint_home(j)));
    }
    store_pose(out_at + 12u * params.dof, pose_mul(prefix, chain_home()));
}
