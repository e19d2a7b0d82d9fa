// The chain in storage (layout in io.wgsl) and the product-of-exponentials loop.

fn chain_home() -> Pose {
    return load_pose_chain(0u);
}

fn chain_screw(j: u32) -> Twist {
    let at = 12u + 6u * j;
    return Twist(vec3<real>(chain[at], chain[at + 1u], chain[at + 2u]),
                 vec3<real>(chain[at + 3u], chain[at + 4u], chain[at + 5u]));
}

fn chain_joint_home(j: u32) -> Pose {
    return load_pose_chain(12u + 6u * params.dof + 12u * j);
}

// One factor of eq. (2.3): exp(S_j q_j), with q read from the input at `q_at`.
fn joint_exp(j: u32, q_at: u32) -> Pose {
    return se3_exp(twist_scale(chain_screw(j), input[q_at + j]));
}
