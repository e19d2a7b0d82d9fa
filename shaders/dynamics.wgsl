// Chain dynamics, one invocation per configuration: RNEA (inverse dynamics), CRBA (the mass
// matrix), ABA (forward dynamics), the twins of src/dynamics/chain.rs. Every link works in its
// own joint frame; gravity is the base's acceleration (0, −g).
//
// Input rows: q, q̇, then q̈ (rnea) or τ (aba), dof each; crba reads q alone.

// Link i of the dynamics model (dynamics::Model), in its joint frame. The host's twin is
// gpu::dynamics::DynamicsLink.
struct DynamicsLink {
    // A_i = (ω, v): the joint's screw.
    axis_w: vec3<real>,
    pad0: real,
    axis_v: vec3<real>,
    pad1: real,
    // B_i = M_{i−1}⁻¹ M_i: link i's frame at q_i = 0 in its parent's (Model::parent_from_link).
    parent_from_link: PackedPose,
    com: vec3<real>,
    mass: real,
    // J about the centre of mass: (xx, yy, zz), then (xy, xz, yz).
    inertia_diagonal: vec3<real>,
    pad2: real,
    inertia_products: vec3<real>,
    pad3: real,
}

struct DynamicsConstants {
    gravity: vec3<real>,
    pad: real,
    links: array<DynamicsLink, DOF>,
}

@group(0) @binding(1) var<uniform> constants: DynamicsConstants;

fn dyn_gravity() -> vec3<real> {
    return constants.gravity;
}

// Link j's constants, as the uniform holds them. A pipeline built for one chain has this line
// replaced by a function that returns its numbers (src/gpu/shaders.rs, Shape::baked).
fn dyn_link(j: u32) -> DynamicsLink { return constants.links[j]; }

fn dyn_axis(j: u32) -> Twist {
    let l = dyn_link(j);
    return Twist(l.axis_w, l.axis_v);
}

fn dyn_inertia(j: u32) -> Inertia {
    let l = dyn_link(j);
    let d = l.inertia_diagonal;
    let o = l.inertia_products;
    let jc = mat3x3<real>(vec3<real>(d.x, o.x, o.y), vec3<real>(o.x, d.y, o.z), vec3<real>(o.y, o.z, d.z));
    return inertia_rigid(l.mass, l.com, jc);
}

// G_j = H_{j−1}^j(q_j) = (B_j exp(A_j q_j))⁻¹: link j − 1's frame in link j's. Ad_{G_j} takes
// twists from frame j − 1 to frame j.
fn dyn_parent_in_link(j: u32, qj: real) -> Pose {
    let b = unpack_pose(dyn_link(j).parent_from_link);
    return pose_inverse(pose_mul(b, se3_exp(twist_scale(dyn_axis(j), qj))));
}

fn base_acceleration() -> Twist {
    return Twist(vec3<real>(0.0), -dyn_gravity());
}

// τ = M q̈ + C q̇ + g: outward Ṫ_j = Ad_{G_j} Ṫ_{j−1} + A_j q̈_j + [T_j, A_j q̇_j], the link
// wrench W_j = I_j Ṫ_j − ad_{T_j}ᵀ I_j T_j (1.40); inward W_{j−1} += X_jᵀ W_j, τ_j = A_j·W_j.
@compute @workgroup_size(64)
fn rnea(@builtin(global_invocation_id) gid: vec3<u32>) {
    let item = batch_item(gid);
    let live = in_batch(gid);
    let at = 3u * DOF * item;
    var g: array<Pose, DOF>;
    var w: array<Wrench, DOF>;
    var t = Twist(vec3<real>(0.0), vec3<real>(0.0));
    var acc = base_acceleration();
    for (var j = 0u; j < DOF; j++) {
        g[j] = dyn_parent_in_link(j, input[at + j]);
        let a = dyn_axis(j);
        let qd = twist_scale(a, input[at + DOF + j]);
        t = twist_add(ad_act(g[j], t), qd);
        acc = twist_add(twist_add(ad_act(g[j], acc), twist_scale(a, input[at + 2u * DOF + j])), bracket(t, qd));
        let inertia = dyn_inertia(j);
        w[j] = wrench_add(inertia_apply(inertia, acc), wrench_scale(ad_dual(t, inertia_apply(inertia, t)), -1.0));
    }
    for (var k = 0u; k < DOF; k++) {
        let j = DOF - 1u - k;
        let tau = power(w[j], dyn_axis(j));
        if (live) { output[DOF * item + j] = tau; }
        // The joint before j. At j = 0 the branch is dead, but once the loop is unrolled its
        // index is a constant, and GLSL refuses a constant one out of range (0u - 1u).
        let before = max(j, 1u) - 1u;
        if (j > 0u) { w[before] = wrench_add(w[before], wrench_pull(g[j], w[j])); }
    }
}

// M(q) by composite inertias: I^c_{j−1} += X_jᵀ I^c_j X_j, then M_ij = A_jᵀ X_{j+1}ᵀ ··· X_iᵀ
// I^c_i A_i. Written row-major, n × n.
@compute @workgroup_size(64)
fn crba(@builtin(global_invocation_id) gid: vec3<u32>) {
    let item = batch_item(gid);
    let live = in_batch(gid);
    let at = DOF * item;
    var g: array<Pose, DOF>;
    var ic: array<Inertia, DOF>;
    for (var j = 0u; j < DOF; j++) {
        g[j] = dyn_parent_in_link(j, input[at + j]);
        ic[j] = dyn_inertia(j);
    }
    for (var k = 0u; k < DOF - 1u; k++) {
        let j = DOF - 1u - k;
        ic[j - 1u] = inertia_add(ic[j - 1u], inertia_pull(ic[j], g[j]));
    }
    let out = DOF * DOF * item;
    for (var i = 0u; i < DOF; i++) {
        var f = inertia_apply(ic[i], dyn_axis(i));
        let mii = power(f, dyn_axis(i));
        if (live) { output[out + DOF * i + i] = mii; }
        for (var k = 0u; k < i; k++) {
            let j = i - 1u - k;
            f = wrench_pull(g[j + 1u], f);
            let mij = power(f, dyn_axis(j));
            if (live) {
                output[out + DOF * i + j] = mij;
                output[out + DOF * j + i] = mij;
            }
        }
    }
}

// q̈ = M⁻¹ (τ − C q̇ − g) in O(n): inward the articulated inertias I^A_{j−1} += X_jᵀ P_j I^A_j X_j
// with the projector of (2.16)–(2.17), and the bias wrenches likewise (2.22–2.23); outward the
// accelerations.
@compute @workgroup_size(64)
fn aba(@builtin(global_invocation_id) gid: vec3<u32>) {
    let item = batch_item(gid);
    let live = in_batch(gid);
    let at = 3u * DOF * item;
    var g: array<Pose, DOF>;
    var c: array<Twist, DOF>;
    var ia: array<Inertia, DOF>;
    var bias: array<Wrench, DOF>;
    var u: array<Wrench, DOF>;
    var d: array<real, DOF>;
    var torque: array<real, DOF>;
    var t = Twist(vec3<real>(0.0), vec3<real>(0.0));
    for (var j = 0u; j < DOF; j++) {
        g[j] = dyn_parent_in_link(j, input[at + j]);
        let qd = twist_scale(dyn_axis(j), input[at + DOF + j]);
        t = twist_add(ad_act(g[j], t), qd);
        c[j] = bracket(t, qd);
        ia[j] = dyn_inertia(j);
        bias[j] = wrench_scale(ad_dual(t, inertia_apply(ia[j], t)), -1.0);
    }
    for (var k = 0u; k < DOF; k++) {
        let j = DOF - 1u - k;
        let a = dyn_axis(j);
        u[j] = inertia_apply(ia[j], a);
        d[j] = power(u[j], a);
        torque[j] = input[at + 2u * DOF + j] - power(bias[j], a);
        let before = max(j, 1u) - 1u; // as in rnea: a valid constant once unrolled
        if (j > 0u) {
            let projected = inertia_project(ia[j], u[j], d[j]);
            let wrench = wrench_add(wrench_add(bias[j], inertia_apply(projected, c[j])), wrench_scale(u[j], torque[j] / d[j]));
            ia[before] = inertia_add(ia[before], inertia_pull(projected, g[j]));
            bias[before] = wrench_add(bias[before], wrench_pull(g[j], wrench));
        }
    }
    var acc = base_acceleration();
    for (var j = 0u; j < DOF; j++) {
        acc = twist_add(ad_act(g[j], acc), c[j]);
        let qdd = (torque[j] - power(u[j], acc)) / d[j];
        if (live) { output[DOF * item + j] = qdd; }
        acc = twist_add(acc, twist_scale(dyn_axis(j), qdd));
    }
}
