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

// The tip pose at q (2.3) and its world-aligned Jacobian in jac (rows ω, then the velocity of
// the tip point): the space columns (2.7) first, then v + ω × p once p is known.
fn tip_and_world_jacobian(q: ptr<function, array<real, MAX_DOF>>, n: u32, jac: ptr<function, Rows>) -> Pose {
    var prefix = pose_identity();
    for (var j = 0u; j < n; j++) {
        let s = chain_screw(j);
        let c = ad_act(prefix, s);
        for (var a = 0u; a < 3u; a++) {
            (*jac)[a][j] = c.w[a];
            (*jac)[3u + a][j] = c.v[a];
        }
        prefix = pose_mul(prefix, se3_exp(twist_scale(s, (*q)[j])));
    }
    let h = pose_mul(prefix, chain_home());
    for (var j = 0u; j < n; j++) {
        let v = vec3<real>((*jac)[3][j], (*jac)[4][j], (*jac)[5][j]) + cross(vec3<real>((*jac)[0][j], (*jac)[1][j], (*jac)[2][j]), h.p);
        (*jac)[3][j] = v.x;
        (*jac)[4][j] = v.y;
        (*jac)[5][j] = v.z;
    }
    return h;
}
