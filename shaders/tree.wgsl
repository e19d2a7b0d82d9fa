// A whole kinematic tree, one invocation per configuration: the poses and Jacobians of chosen
// frames (tree_fk, tree_jacobian), and the tree's dynamics on its base (tree_rnea, tree_crba,
// tree_aba), the twins of src/fast/tree/. Each joint works in its axis frame
// (src/kinematics/axes.rs): joint i's frame in its parent's is X_i = C_i M_i(q), a constant C_i
// times its motion, a turn about z, a slide along z, a free joint's pose from its quaternion, or
// a planar one's Trans(x, y, 0) Rot(z, θ). Its velocity columns are unit twists in that frame
// (joint_column). Parents come before their children.
//
// Input rows: q (NQ scalars) for the kinematics and CRBA; q, v, then v̇ (RNEA) or τ (ABA), NV
// each, then, where the host passes external wrenches, 6 per link of the tree, (m, f) in the
// link's frame. Output rows: for tree_fk, a row-major 4x4 per frame; for tree_jacobian, those,
// then a row-major 6 × NV per frame; τ or v̇ (NV); M row-major (NV × NV).
//
// The trees are irregular (their parents are read from the constants), so the arrays per joint
// are indexed at run time and live in private memory; an invocation past the batch returns at
// once.

// The tree's sizes. GpuContext builds the file for each tree (src/gpu/shaders.rs, Shape::tree)
// in place of this line: its joints, the frames in its constants, its coordinates and velocities.
const TREE_JOINTS: u32 = 1u; const TREE_FRAMES: u32 = 1u; const NQ: u32 = 1u; const NV: u32 = 1u;

// How a joint moves (kinematics::axes::AxisMotion).
const TURN: u32 = 0u;
const SLIDE: u32 = 1u;
const FREE: u32 = 2u;
const PLANAR: u32 = 3u;

// Joint i in its axis frame. The host's twin is gpu::tree::TreeJoint.
struct TreeJoint {
    // C_i, its axis frame in its parent's at zero.
    constant: PackedPose,
    // parent + 1 (0: the world), how it moves, where its coordinates start in q, where its
    // velocities start in v (its master's, for a mimic).
    indices: vec4<real>,
    // θ = a q + b: (a, b, 0, 0).
    mimic: vec4<real>,
    // m c in its axis frame, then m.
    mass: vec4<real>,
    // J_o about its origin: (xx, yy, zz, 0), then (xy, xz, yz, 0).
    j_diagonal: vec4<real>,
    j_products: vec4<real>,
}

// A frame: its pose in its joint's axis frame (in the world's, for none), then (joint + 1, 0, 0, 0).
struct TreeFrame {
    placement: PackedPose,
    indices: vec4<real>,
}

struct TreeConstants {
    // g in the world, then: for tree_jacobian the frame of its Jacobians (0 space, 1 body,
    // 2 world-aligned); for the dynamics 1 where the rows carry external wrenches.
    gravity: vec4<real>,
    joints: array<TreeJoint, TREE_JOINTS>,
    // The frames to write (the kinematics), or every link of the tree (the dynamics' wrenches).
    frames: array<TreeFrame, TREE_FRAMES>,
}

@group(0) @binding(1) var<uniform> constants: TreeConstants;

// Per joint: its frame (the kinematics: in the world; the dynamics: X_i in its parent's), its
// twist, the twist of its own velocities S v_i, its acceleration (ABA: c_i until the pass
// outward), its wrench (ABA: the bias p^A), and ABA's articulated inertia.
var<private> pose: array<Pose, TREE_JOINTS>;
var<private> twist: array<Twist, TREE_JOINTS>;
var<private> motion: array<Twist, TREE_JOINTS>;
var<private> acc: array<Twist, TREE_JOINTS>;
var<private> wrench: array<Wrench, TREE_JOINTS>;
var<private> articulated: array<Inertia, TREE_JOINTS>;
// Per velocity: τ or v̇; a Jacobian's columns; ABA's U = I^A S, its row of D⁻¹ and u.
var<private> values: array<real, NV>;
var<private> columns: array<Twist, NV>;
var<private> u_columns: array<Wrench, NV>;
var<private> d_inverse: array<array<real, 6>, NV>;
var<private> u_small: array<real, NV>;

fn parent_of(i: u32) -> i32 {
    return i32(constants.joints[i].indices.x) - 1;
}

fn kind_of(i: u32) -> u32 {
    return u32(constants.joints[i].indices.y);
}

fn v_of(i: u32) -> u32 {
    return u32(constants.joints[i].indices.w);
}

fn multiplier_of(i: u32) -> real {
    return constants.joints[i].mimic.x;
}

// The number of joint i's velocity columns.
fn column_count(i: u32) -> u32 {
    switch kind_of(i) {
        case 2u: { return 6u; }
        case 3u: { return 3u; }
        default: { return 1u; }
    }
}

// The unit twist whose entry `e` of (ω, v) is 1.
fn unit_twist(e: u32) -> Twist {
    let w = vec3<real>(select(real(0.0), real(1.0), e == 0u), select(real(0.0), real(1.0), e == 1u), select(real(0.0), real(1.0), e == 2u));
    let v = vec3<real>(select(real(0.0), real(1.0), e == 3u), select(real(0.0), real(1.0), e == 4u), select(real(0.0), real(1.0), e == 5u));
    return Twist(w, v);
}

// Joint i's velocity column k in its axis frame: ẑ turning, ẑ sliding, the body twist's six,
// or the planar (ω_z, v_x, v_y).
fn joint_column(i: u32, k: u32) -> Twist {
    switch kind_of(i) {
        case 0u: { return unit_twist(2u); }
        case 1u: { return unit_twist(5u); }
        case 2u: { return unit_twist(k); }
        default: { return unit_twist(2u + k); }
    }
}

// The entry of v (and of τ, M's rows) of joint i's column k: a mimic's is its master's.
fn column_index(i: u32, k: u32) -> u32 {
    return v_of(i) + k;
}

fn zero_twist() -> Twist {
    return Twist(vec3<real>(0.0), vec3<real>(0.0));
}

fn zero_wrench() -> Wrench {
    return Wrench(vec3<real>(0.0), vec3<real>(0.0));
}

// S x_i: joint i's columns times its entries of the row's vector from scalar `at` of the input
// (v, v̇ or τ), a mimic's times its multiplier.
fn joint_motion(i: u32, at: u32) -> Twist {
    var t = zero_twist();
    let a = multiplier_of(i);
    for (var k = 0u; k < column_count(i); k++) {
        t = twist_add(t, twist_scale(joint_column(i, k), a * input[at + column_index(i, k)]));
    }
    return t;
}

// A rotation's matrix from a unit quaternion (w, x, y, z).
fn quaternion_rotation(w: real, x: real, y: real, z: real) -> mat3x3<real> {
    return mat3x3<real>(
        vec3<real>(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)),
        vec3<real>(2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x)),
        vec3<real>(2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)));
}

// R Rot(z, φ) from (sin φ, cos φ).
fn turned(r: mat3x3<real>, sc: vec2<real>) -> mat3x3<real> {
    return mat3x3<real>(r[0] * sc.y + r[1] * sc.x, r[1] * sc.y - r[0] * sc.x, r[2]);
}

// X_i = C_i M_i(q), q's row from scalar `at` of the input.
fn joint_local(i: u32, at: u32) -> Pose {
    let j = constants.joints[i];
    let c = unpack_pose(j.constant);
    let q = at + u32(j.indices.z);
    switch kind_of(i) {
        case 0u: {
            return Pose(turned(c.r, sincos(j.mimic.x * input[q] + j.mimic.y)), c.p);
        }
        case 1u: {
            return Pose(c.r, c.p + c.r[2] * (j.mimic.x * input[q] + j.mimic.y));
        }
        case 2u: {
            let r = quaternion_rotation(input[q + 3u], input[q + 4u], input[q + 5u], input[q + 6u]);
            return pose_mul(c, Pose(r, vec3<real>(input[q], input[q + 1u], input[q + 2u])));
        }
        default: {
            let p = c.p + c.r * vec3<real>(input[q], input[q + 1u], 0.0);
            return Pose(turned(c.r, sincos(input[q + 2u])), p);
        }
    }
}

// Joint i's body in its axis frame, [[J_o, m c̃], [m c̃ᵀ, m 1]] (section 1.6).
fn body_inertia(i: u32) -> Inertia {
    let j = constants.joints[i];
    let d = j.j_diagonal;
    let o = j.j_products;
    let jo = mat3x3<real>(vec3<real>(d.x, o.x, o.y), vec3<real>(o.x, d.y, o.z), vec3<real>(o.y, o.z, d.z));
    return Inertia(jo, skew(j.mass.xyz), j.mass.w * mat3_identity());
}

// Ad_{X⁻¹} (ω, v) = (Rᵀ ω, Rᵀ (v − p × ω)): a parent's twist in the child's frame (1.30).
fn to_child(h: Pose, t: Twist) -> Twist {
    let rt = transpose(h.r);
    return Twist(rt * t.w, rt * (t.v - cross(h.p, t.w)));
}

// Ad_{X⁻¹}ᵀ (m, f) = (R m + p × R f, R f): a child's wrench in the parent's frame.
fn to_parent(h: Pose, w: Wrench) -> Wrench {
    let rf = h.r * w.f;
    return Wrench(h.r * w.m + cross(h.p, rf), rf);
}

// X⁻ᵀ I X⁻¹: a child's inertia in the parent's frame, the blocks turned (R · Rᵀ), then moved
// by p: A' = A − B p̃ + p̃ Bᵀ − p̃ C p̃, B' = B + p̃ C, C' = C.
fn inertia_to_parent(h: Pose, i: Inertia) -> Inertia {
    let rt = transpose(h.r);
    let a = h.r * i.a * rt;
    let b = h.r * i.b * rt;
    let c = h.r * i.c * rt;
    let px = skew(h.p);
    let pc = px * c;
    return Inertia(a - b * px + px * transpose(b) - pc * px, b + pc, c);
}

// −ad_Tᵀ I T = (ω × L + v × P, ω × P), from the momentum (L, P) = I T (eq. 1.40).
fn gyroscopic(i: Inertia, t: Twist) -> Wrench {
    let h = inertia_apply(i, t);
    return Wrench(cross(t.w, h.m) + cross(t.v, h.f), cross(t.w, h.f));
}

fn world_acceleration() -> Twist {
    return Twist(vec3<real>(0.0), -constants.gravity.xyz);
}

fn frame_joint(f: u32) -> i32 {
    return i32(constants.frames[f].indices.x) - 1;
}

// Every joint's frame in the world, Z_i = Z_parent X_i, into `pose`.
fn world_poses(at: u32) {
    for (var i = 0u; i < TREE_JOINTS; i++) {
        let local = joint_local(i, at);
        let p = parent_of(i);
        if (p < 0) { pose[i] = local; } else { pose[i] = pose_mul(pose[u32(p)], local); }
    }
}

// Frame f's world pose, from `pose` in the world.
fn frame_world(f: u32) -> Pose {
    let h = unpack_pose(constants.frames[f].placement);
    let b = frame_joint(f);
    if (b < 0) { return h; }
    return pose_mul(pose[u32(b)], h);
}

// A row-major 4x4 from scalar `at` of the output.
fn store_matrix(at: u32, h: Pose) {
    for (var r = 0u; r < 3u; r++) {
        output[at + 4u * r] = h.r[0][r];
        output[at + 4u * r + 1u] = h.r[1][r];
        output[at + 4u * r + 2u] = h.r[2][r];
        output[at + 4u * r + 3u] = h.p[r];
    }
    output[at + 12u] = 0.0;
    output[at + 13u] = 0.0;
    output[at + 14u] = 0.0;
    output[at + 15u] = 1.0;
}

@compute @workgroup_size(WORKGROUP)
fn tree_fk(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!in_batch(gid)) { return; }
    let item = gid.x;
    world_poses(NQ * item);
    for (var f = 0u; f < TREE_FRAMES; f++) {
        store_matrix(16u * (TREE_FRAMES * item + f), frame_world(f));
    }
}

// The poses of the frames, then their 6 × NV Jacobians: each velocity of a joint on a frame's
// path is its axis frame's unit twist in the world, Ad_{Z_j} S (a mimic's times its
// multiplier, added into its master's column), then moved to the frame's body coordinates
// (Ad_{H⁻¹}) or its origin (world-aligned: v + ω × p), as kinematics::tree::frame_jacobian.
@compute @workgroup_size(WORKGROUP)
fn tree_jacobian(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!in_batch(gid)) { return; }
    let item = gid.x;
    let kind = u32(constants.gravity.w);
    let row = TREE_FRAMES * (16u + 6u * NV);
    world_poses(NQ * item);
    for (var f = 0u; f < TREE_FRAMES; f++) {
        let h = frame_world(f);
        store_matrix(row * item + 16u * f, h);
        for (var c = 0u; c < NV; c++) { columns[c] = zero_twist(); }
        var j = frame_joint(f);
        while (j >= 0) {
            let i = u32(j);
            let a = multiplier_of(i);
            for (var k = 0u; k < column_count(i); k++) {
                let c = column_index(i, k);
                columns[c] = twist_add(columns[c], twist_scale(ad_act(pose[i], joint_column(i, k)), a));
            }
            j = parent_of(i);
        }
        let at = row * item + 16u * TREE_FRAMES + 6u * NV * f;
        for (var c = 0u; c < NV; c++) {
            var t = columns[c];
            if (kind == 1u) {
                t = to_child(h, t);
            } else if (kind == 2u) {
                t = Twist(t.w, t.v + cross(t.w, h.p));
            }
            output[at + c] = t.w.x;
            output[at + NV + c] = t.w.y;
            output[at + 2u * NV + c] = t.w.z;
            output[at + 3u * NV + c] = t.v.x;
            output[at + 4u * NV + c] = t.v.y;
            output[at + 5u * NV + c] = t.v.z;
        }
    }
}

// Scalars per dynamics row: q, v, v̇ or τ, then the external wrenches where there are some.
fn dynamics_stride() -> u32 {
    return NQ + 2u * NV + select(0u, 6u * TREE_FRAMES, constants.gravity.w > 0.5);
}

// The pass outward of RNEA and ABA: X_i, T_i = X_i⁻¹ T_parent + S v_i, and S v_i.
fn outward(at: u32) {
    for (var i = 0u; i < TREE_JOINTS; i++) {
        pose[i] = joint_local(i, at);
        motion[i] = joint_motion(i, at + NQ);
        let p = parent_of(i);
        var t = zero_twist();
        if (p >= 0) { t = to_child(pose[i], twist[u32(p)]); }
        twist[i] = twist_add(t, motion[i]);
    }
}

// − W_ext of each link, in its joint's axis frame, added to `wrench` (the sign of a load).
fn subtract_external(at: u32) {
    if (constants.gravity.w < 0.5) { return; }
    for (var f = 0u; f < TREE_FRAMES; f++) {
        let b = frame_joint(f);
        if (b < 0) { continue; }
        let k = at + 6u * f;
        let w = Wrench(vec3<real>(input[k], input[k + 1u], input[k + 2u]),
                       vec3<real>(input[k + 3u], input[k + 4u], input[k + 5u]));
        let moved = to_parent(unpack_pose(constants.frames[f].placement), w);
        wrench[u32(b)] = Wrench(wrench[u32(b)].m - moved.m, wrench[u32(b)].f - moved.f);
    }
}

// NV values from `values` into the output's row `item`.
fn store_values(item: u32) {
    for (var c = 0u; c < NV; c++) { output[NV * item + c] = values[c]; }
}

// τ = M v̇ + C v + g − Σ Jᵀ W_ext: outward the accelerations
// Ṫ_i = X_i⁻¹ Ṫ_parent + S v̇_i + ad_{T_i} S v_i and the link wrenches
// W_i = I_i Ṫ_i − ad_{T_i}ᵀ I_i T_i (1.40); inward W_parent += X_i⁻ᵀ W_i and τ_i = Sᵀ W_i
// (dynamics::tree::rnea).
@compute @workgroup_size(WORKGROUP)
fn tree_rnea(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!in_batch(gid)) { return; }
    let item = gid.x;
    let at = dynamics_stride() * item;
    outward(at);
    for (var i = 0u; i < TREE_JOINTS; i++) {
        let p = parent_of(i);
        var a = world_acceleration();
        if (p >= 0) { a = acc[u32(p)]; }
        let t = twist[i];
        acc[i] = twist_add(twist_add(to_child(pose[i], a), joint_motion(i, at + NQ + NV)), bracket(t, motion[i]));
        let body = body_inertia(i);
        wrench[i] = wrench_add(inertia_apply(body, acc[i]), gyroscopic(body, t));
    }
    subtract_external(at + NQ + 2u * NV);
    for (var c = 0u; c < NV; c++) { values[c] = 0.0; }
    for (var k = 0u; k < TREE_JOINTS; k++) {
        let i = TREE_JOINTS - 1u - k;
        let a = multiplier_of(i);
        for (var e = 0u; e < column_count(i); e++) {
            let c = column_index(i, e);
            values[c] = values[c] + a * power(wrench[i], joint_column(i, e));
        }
        let p = parent_of(i);
        if (p >= 0) { wrench[u32(p)] = wrench_add(wrench[u32(p)], to_parent(pose[i], wrench[i])); }
    }
    store_values(item);
}

// M(q) by composite inertias, I^c_parent += X_i⁻ᵀ I^c_i X_i⁻¹, then for each column of joint i
// the wrench F = I^c_i S carried up its path, M_jc = S_jᵀ F at each joint j above, by the
// branches' sparsity: entries of joints on different branches stay 0 (dynamics::tree::crba).
// Accumulated in the item's own output row.
@compute @workgroup_size(WORKGROUP)
fn tree_crba(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!in_batch(gid)) { return; }
    let item = gid.x;
    for (var i = 0u; i < TREE_JOINTS; i++) {
        pose[i] = joint_local(i, NQ * item);
        articulated[i] = body_inertia(i);
    }
    for (var k = 0u; k < TREE_JOINTS; k++) {
        let i = TREE_JOINTS - 1u - k;
        let p = parent_of(i);
        if (p >= 0) { articulated[u32(p)] = inertia_add(articulated[u32(p)], inertia_to_parent(pose[i], articulated[i])); }
    }
    let m = NV * NV * item;
    for (var c = 0u; c < NV * NV; c++) { output[m + c] = 0.0; }
    for (var i = 0u; i < TREE_JOINTS; i++) {
        let a = multiplier_of(i);
        for (var e = 0u; e < column_count(i); e++) {
            let c = column_index(i, e);
            var f = inertia_apply(articulated[i], twist_scale(joint_column(i, e), a));
            for (var e2 = 0u; e2 < column_count(i); e2++) {
                let c2 = column_index(i, e2);
                output[m + c2 * NV + c] = output[m + c2 * NV + c] + a * power(f, joint_column(i, e2));
            }
            var child = i;
            var up = parent_of(i);
            while (up >= 0) {
                let j = u32(up);
                f = to_parent(pose[child], f);
                let aj = multiplier_of(j);
                for (var e2 = 0u; e2 < column_count(j); e2++) {
                    let c2 = column_index(j, e2);
                    let value = aj * power(f, joint_column(j, e2));
                    output[m + c2 * NV + c] = output[m + c2 * NV + c] + value;
                    output[m + c * NV + c2] = output[m + c * NV + c2] + value;
                }
                child = j;
                up = parent_of(j);
            }
        }
    }
}

// v̇ = M⁻¹ (τ − C v − g + Σ Jᵀ W_ext) in O(n), on a tree without mimic joints: inward the
// articulated inertias and bias wrenches, I^a = I^A − U D⁻¹ Uᵀ with U = I^A S and D = Sᵀ U
// (2.16–2.17), p^a = p^A + I^a c + U D⁻¹ u, carried to the parent (2.22–2.23); outward the
// accelerations v̇_i = D⁻¹ (u − Uᵀ a'), a' = X_i⁻¹ Ṫ_parent + c_i (dynamics::tree::aba). A
// joint of k velocities inverts its k × k D by Cholesky; a singular one gives values that are
// not finite, which the host reports.
@compute @workgroup_size(WORKGROUP)
fn tree_aba(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!in_batch(gid)) { return; }
    let item = gid.x;
    let at = dynamics_stride() * item;
    outward(at);
    for (var i = 0u; i < TREE_JOINTS; i++) {
        let body = body_inertia(i);
        articulated[i] = body;
        wrench[i] = gyroscopic(body, twist[i]);
        acc[i] = bracket(twist[i], motion[i]);
    }
    subtract_external(at + NQ + 2u * NV);
    for (var k = 0u; k < TREE_JOINTS; k++) {
        let i = TREE_JOINTS - 1u - k;
        let n = column_count(i);
        let v = v_of(i);
        let ia = articulated[i];
        // U = I^A S and u = τ − Sᵀ p^A per column, in arrays of six whose constant indices
        // keep them in registers; the columns past n are zero, and D is padded with the
        // identity there, so that one unrolled 6 × 6 inverse serves every joint.
        var uc: array<Wrench, 6>;
        var us: array<real, 6>;
        for (var e = 0u; e < 6u; e++) {
            if (e < n) {
                let col = joint_column(i, e);
                uc[e] = inertia_apply(ia, col);
                us[e] = input[at + NQ + NV + v + e] - power(wrench[i], col);
            }
        }
        var d: array<array<real, 6>, 6>;
        for (var e = 0u; e < 6u; e++) {
            for (var e2 = 0u; e2 < 6u; e2++) {
                d[e][e2] = select(select(real(0.0), real(1.0), e == e2), power(uc[e2], joint_column(i, e)), e < n && e2 < n);
            }
        }
        let inverse = spd_inverse(d);
        for (var e = 0u; e < 6u; e++) {
            if (e < n) {
                u_columns[v + e] = uc[e];
                u_small[v + e] = us[e];
                d_inverse[v + e] = inverse[e];
            }
        }
        let p = parent_of(i);
        if (p < 0) { continue; }
        // I^a = I^A − Σ (U D⁻¹)_e U_eᵀ; U D⁻¹ u.
        var reduced = ia;
        var ud = zero_wrench();
        for (var e = 0u; e < 6u; e++) {
            var y = zero_wrench(); // (U D⁻¹)_e
            for (var e2 = 0u; e2 < 6u; e2++) { y = wrench_add(y, wrench_scale(uc[e2], inverse[e2][e])); }
            reduced = Inertia(reduced.a - outer(y.m, uc[e].m), reduced.b - outer(y.m, uc[e].f), reduced.c - outer(y.f, uc[e].f));
            ud = wrench_add(ud, wrench_scale(y, us[e]));
        }
        let pa = wrench_add(wrench_add(wrench[i], inertia_apply(reduced, acc[i])), ud);
        articulated[u32(p)] = inertia_add(articulated[u32(p)], inertia_to_parent(pose[i], reduced));
        wrench[u32(p)] = wrench_add(wrench[u32(p)], to_parent(pose[i], pa));
    }
    for (var i = 0u; i < TREE_JOINTS; i++) {
        let p = parent_of(i);
        var a = world_acceleration();
        if (p >= 0) { a = acc[u32(p)]; }
        let a_prime = twist_add(to_child(pose[i], a), acc[i]);
        let n = column_count(i);
        let v = v_of(i);
        var rhs: array<real, 6>;
        for (var e = 0u; e < n; e++) { rhs[e] = u_small[v + e] - power(u_columns[v + e], a_prime); }
        var t = a_prime;
        for (var e = 0u; e < n; e++) {
            var x: real = 0.0;
            for (var e2 = 0u; e2 < n; e2++) { x = x + d_inverse[v + e][e2] * rhs[e2]; }
            values[v + e] = x;
            t = twist_add(t, twist_scale(joint_column(i, e), x));
        }
        acc[i] = t;
    }
    store_values(item);
}

// The inverse of a symmetric positive-definite 6 × 6 d, by its Cholesky factor L:
// D⁻¹ = L⁻ᵀ L⁻¹, every loop constant, so that the unrolled code indexes registers. A singular d
// gives values that are not finite.
fn spd_inverse(d: array<array<real, 6>, 6>) -> array<array<real, 6>, 6> {
    var l: array<array<real, 6>, 6>;
    var r: array<real, 6>; // 1 / l_aa
    for (var a = 0u; a < 6u; a++) {
        for (var b = 0u; b < 6u; b++) {
            if (b <= a) {
                var sum = d[a][b];
                for (var c = 0u; c < 6u; c++) {
                    if (c < b) { sum = sum - l[a][c] * l[b][c]; }
                }
                if (a == b) {
                    l[a][a] = sqrt(sum);
                    r[a] = 1.0 / l[a][a];
                } else {
                    l[a][b] = sum * r[b];
                }
            }
        }
    }
    // L⁻¹, lower triangular, column by column.
    var li: array<array<real, 6>, 6>;
    for (var c = 0u; c < 6u; c++) {
        for (var a = 0u; a < 6u; a++) {
            if (a >= c) {
                var sum: real = select(real(0.0), real(1.0), a == c);
                for (var b = 0u; b < 6u; b++) {
                    if (b >= c && b < a) { sum = sum - l[a][b] * li[b][c]; }
                }
                li[a][c] = sum * r[a];
            }
        }
    }
    var out: array<array<real, 6>, 6>;
    for (var a = 0u; a < 6u; a++) {
        for (var b = 0u; b < 6u; b++) {
            var sum: real = 0.0;
            for (var c = 0u; c < 6u; c++) {
                if (c >= a && c >= b) { sum = sum + li[c][a] * li[c][b]; }
            }
            out[a][b] = sum;
        }
    }
    return out;
}
