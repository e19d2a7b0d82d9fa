// se3_exp: twists (6) → poses (12). se3_log: poses (12) → twists (6).

@compute @workgroup_size(WORKGROUP)
fn exp_kernel(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) { return; }
    store_pose(12u * i, se3_exp(load_twist_input(6u * i)));
}

@compute @workgroup_size(WORKGROUP)
fn log_kernel(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) { return; }
    store_twist(6u * i, se3_log(load_pose_input(12u * i)));
}
