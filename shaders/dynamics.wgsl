// Chain dynamics, one invocation per configuration: RNEA (inverse dynamics), CRBA (the mass
// matrix), ABA (forward dynamics), the twins of src/fast/dynamics/, in the frames of the
// chain's modified Denavit–Hartenberg steps (src/kinematics/steps.rs): link j sits in link j − 1
// at Trans(p_j) Rot(x, β_j) Rot(z, turn θ_j + δ_j) Trans(z, slide θ_j), so that its joint's twist
// is the constant Z_j = (turn ẑ, slide ẑ) and a vector goes between neighbours by two plane
// turns. Gravity is the base's acceleration (0, −g).
//
// Input rows: q, q̇, then q̈ (rnea) or τ (aba), dof each; crba reads q alone. Output rows: τ
// (rnea), q̈ (aba), M row-major (crba), each of M's rows padded to DOF4 vec4s as τ's is, the
// host stripping the padding (gpu::dynamics::launch). They are written in whole vec4s:
// lavapipe stores lane by lane, one loop over the lanes per instruction, so a vec4 costs it one
// loop where four scalars cost four (io.wgsl). The inputs stay scalars, in rows as the host
// holds them: read as vec4s they cost a padded row's bytes on the way up, and ABA ran up to a
// fifth slower on Mesa 22.3 with its row held through the kernel (BENCHMARKS.md).

// Link j's step and body (kinematics::steps::Step). The host's twin is gpu::dynamics::DynamicsLink.
struct DynamicsLink {
    // p_j: frame j's origin in frame j − 1 at θ_j = 0; δ_j, the offset of the turn.
    p: vec3<real>,
    offset: real,
    // cos β_j, sin β_j, cos 2β_j, sin 2β_j of the constant turn about x.
    beta: vec4<real>,
    turn: real,
    slide: real,
    mass: real,
    pad0: real,
    // m c, the body's first moment in frame j.
    mc: vec3<real>,
    pad1: real,
    // J_o, its rotational inertia about frame j's origin: (xx, yy, zz), then (xy, xz, yz).
    j_diagonal: vec3<real>,
    pad2: real,
    j_products: vec3<real>,
    pad3: real,
}

struct DynamicsConstants {
    // g in the base frame of the steps.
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

// A symmetric 3x3 matrix: (xx, yy, zz), then (xy, xz, yz).
struct Symmetric {
    d: vec3<real>,
    o: vec3<real>,
}

// A rigid or composite body in a link's frame, in ten numbers: mass, m c, and J_o (section
// 1.6), the spatial inertia [[J_o, m c̃], [m c̃ᵀ, m 1]].
struct Rigid {
    m: real,
    mc: vec3<real>,
    j: Symmetric,
}

// sin and cos of joint j's turn, and frame j's origin in frame j − 1.
struct Placement {
    s: real,
    c: real,
    p: vec3<real>,
}

fn dyn_rigid(j: u32) -> Rigid {
    let l = dyn_link(j);
    return Rigid(l.mass, l.mc, Symmetric(l.j_diagonal, l.j_products));
}

// Frame j in frame j − 1 at θ: the turn, and p_j plus the slide along Rot(x, β) ẑ = (0, −sin β, cos β).
fn placement(j: u32, theta: real) -> Placement {
    let l = dyn_link(j);
    let sc = sincos(theta * l.turn + l.offset);
    let d = theta * l.slide;
    return Placement(sc.x, sc.y, vec3<real>(l.p.x, l.p.y - d * l.beta.y, l.p.z + d * l.beta.x));
}

// R_jᵀ x with R_j = Rot(x, β_j) Rot(z, φ): Rot(z, −φ) (Rot(x, −β_j) x).
fn to_child(j: u32, at: Placement, x: vec3<real>) -> vec3<real> {
    let b = dyn_link(j).beta;
    let u = vec3<real>(x.x, x.y * b.x + x.z * b.y, x.z * b.x - x.y * b.y);
    return vec3<real>(u.x * at.c + u.y * at.s, u.y * at.c - u.x * at.s, u.z);
}

// R_j x: Rot(x, β_j) (Rot(z, φ) x).
fn to_parent(j: u32, at: Placement, x: vec3<real>) -> vec3<real> {
    let b = dyn_link(j).beta;
    let u = vec3<real>(x.x * at.c - x.y * at.s, x.x * at.s + x.y * at.c, x.z);
    return vec3<real>(u.x, u.y * b.x - u.z * b.y, u.y * b.y + u.z * b.x);
}

// A twist of frame j − 1 in frame j: Ad_{H⁻¹} (ω, v) = (Rᵀ ω, Rᵀ (v − p × ω)), eq. (1.30).
fn twist_to_child(j: u32, at: Placement, t: Twist) -> Twist {
    return Twist(to_child(j, at, t.w), to_child(j, at, t.v - cross(at.p, t.w)));
}

// A wrench of frame j in frame j − 1: Ad_{H⁻¹}ᵀ (m, f) = (R m + p × R f, R f).
fn wrench_to_parent(j: u32, at: Placement, w: Wrench) -> Wrench {
    let rf = to_parent(j, at, w.f);
    return Wrench(to_parent(j, at, w.m) + cross(at.p, rf), rf);
}

// Z_jᵀ W: the joint's share of a wrench.
fn project(j: u32, w: Wrench) -> real {
    let l = dyn_link(j);
    return w.m.z * l.turn + w.f.z * l.slide;
}

// T + Z_j x.
fn plus_joint(j: u32, t: Twist, x: real) -> Twist {
    let l = dyn_link(j);
    return Twist(vec3<real>(t.w.xy, t.w.z + x * l.turn), vec3<real>(t.v.xy, t.v.z + x * l.slide));
}

// c_j = ad_T Z_j q̇_j = (ω × ẑ t q̇, v × ẑ t q̇ + ω × ẑ s q̇), x × ẑ = (x_y, −x_x, 0) (eq. 1.31).
fn bias_acceleration(j: u32, t: Twist, qd: real) -> Twist {
    let l = dyn_link(j);
    let qt = qd * l.turn;
    let qs = qd * l.slide;
    return Twist(vec3<real>(t.w.y * qt, -(t.w.x * qt), 0.0),
                 vec3<real>(t.v.y * qt + t.w.y * qs, -(t.v.x * qt) - t.w.x * qs, 0.0));
}

// −ad_Tᵀ I T = (ω × L + v × P, ω × P), from the momentum (L, P) = I T (eq. 1.40).
fn gyroscopic(momentum: Wrench, t: Twist) -> Wrench {
    return Wrench(cross(t.w, momentum.m) + cross(t.v, momentum.f), cross(t.w, momentum.f));
}

fn base_acceleration() -> Twist {
    return Twist(vec3<real>(0.0), -dyn_gravity());
}

// I T = (J_o ω + m c × v, m v − m c × ω).
fn rigid_apply(b: Rigid, t: Twist) -> Wrench {
    let d = b.j.d;
    let o = b.j.o;
    let jw = vec3<real>(d.x * t.w.x + o.x * t.w.y + o.y * t.w.z,
                        o.x * t.w.x + d.y * t.w.y + o.z * t.w.z,
                        o.y * t.w.x + o.z * t.w.y + d.z * t.w.z);
    return Wrench(jw + cross(b.mc, t.v), b.m * t.v - cross(b.mc, t.w));
}

// I Z_j = (turn J_o ẑ + slide m c × ẑ, slide m ẑ − turn m c × ẑ), m c × ẑ = (m c_y, −m c_x, 0).
fn rigid_apply_z(b: Rigid, j: u32) -> Wrench {
    let l = dyn_link(j);
    return Wrench(vec3<real>(b.j.o.y * l.turn + b.mc.y * l.slide, b.j.o.z * l.turn - b.mc.x * l.slide, b.j.d.z * l.turn),
                  vec3<real>(-(b.mc.y * l.turn), b.mc.x * l.turn, b.m * l.slide));
}

fn rigid_add(x: Rigid, y: Rigid) -> Rigid {
    return Rigid(x.m + y.m, x.mc + y.mc, Symmetric(x.j.d + y.j.d, x.j.o + y.j.o));
}

// A symmetric matrix's (xx, yy, xy) turned in their plane, from the cos and sin of twice the
// angle: h ± t and sin 2φ k + cos 2φ xy, with h, k = (xx ± yy) / 2 and t = cos 2φ k − sin 2φ xy.
fn plane_turn(c2: real, s2: real, xx: real, yy: real, xy: real) -> vec3<real> {
    let h = (xx + yy) * 0.5;
    let k = (xx - yy) * 0.5;
    let t = c2 * k - s2 * xy;
    return vec3<real>(h + t, h - t, s2 * k + c2 * xy);
}

// R_j J R_jᵀ, one plane turn at a time: by φ in the (x, y) plane (turning (xz, yz) as a vector
// and keeping zz), then by β_j in the (y, z) plane.
fn conjugate_symmetric(j: u32, at: Placement, x: Symmetric) -> Symmetric {
    let b = dyn_link(j).beta;
    let turned = plane_turn(at.c * at.c - at.s * at.s, (at.c + at.c) * at.s, x.d.x, x.d.y, x.o.x);
    let xz = x.o.y * at.c - x.o.z * at.s;
    let yz = x.o.y * at.s + x.o.z * at.c;
    let tilted = plane_turn(b.z, b.w, turned.y, x.d.z, yz);
    return Symmetric(vec3<real>(turned.x, tilted.x, tilted.y),
                     vec3<real>(turned.z * b.x - xz * b.y, turned.z * b.y + xz * b.x, tilted.z));
}

// The same body in frame j − 1 (x' = R x + p): m c' = R m c + m p and
// J_o' = R J_o Rᵀ + m (|p|² 1 − p pᵀ) + 2 (d · p) 1 − (p dᵀ + d pᵀ), d = R m c.
fn rigid_to_parent(j: u32, at: Placement, b: Rigid) -> Rigid {
    let p = at.p;
    let d = to_parent(j, at, b.mc);
    let r = conjugate_symmetric(j, at, b.j);
    let pp = dot(p, p);
    let dp = dot(d, p);
    let diagonal = r.d + vec3<real>(b.m * pp + dp + dp) - b.m * p * p - (p * d + d * p);
    let products = r.o - b.m * vec3<real>(p.x * p.y, p.x * p.z, p.y * p.z)
        - (vec3<real>(p.x * d.y, p.x * d.z, p.y * d.z) + vec3<real>(d.x * p.y, d.x * p.z, d.y * p.z));
    return Rigid(b.m, d + b.m * p, Symmetric(diagonal, products));
}

// The general form [[J_o, m c̃], [m c̃ᵀ, m 1]] (ABA's articulated inertias start from it).
fn rigid_spatial(b: Rigid) -> Inertia {
    let d = b.j.d;
    let o = b.j.o;
    let jo = mat3x3<real>(vec3<real>(d.x, o.x, o.y), vec3<real>(o.x, d.y, o.z), vec3<real>(o.y, o.z, d.z));
    return Inertia(jo, skew(b.mc), b.m * mat3_identity());
}

// I Z_j = (turn A ẑ + slide B ẑ, turn Bᵀ ẑ + slide C ẑ).
fn inertia_apply_z(i: Inertia, j: u32) -> Wrench {
    let l = dyn_link(j);
    let bt = transpose(i.b);
    return Wrench(i.a[2] * l.turn + i.b[2] * l.slide, bt[2] * l.turn + i.c[2] * l.slide);
}

// R X Rᵀ: R applied to X's columns, then to the rows of R X.
fn conjugated(j: u32, at: Placement, x: mat3x3<real>) -> mat3x3<real> {
    let y = transpose(mat3x3<real>(to_parent(j, at, x[0]), to_parent(j, at, x[1]), to_parent(j, at, x[2])));
    return transpose(mat3x3<real>(to_parent(j, at, y[0]), to_parent(j, at, y[1]), to_parent(j, at, y[2])));
}

// X_jᵀ I X_j with X_j = Ad_{H⁻¹} (section 1.6.2's change of frame): the blocks rotated, R · Rᵀ,
// then moved by p: A' = A − B p̃ + p̃ Bᵀ − p̃ C p̃, B' = B + p̃ C, C' = C.
fn inertia_to_parent(j: u32, at: Placement, i: Inertia) -> Inertia {
    let a = conjugated(j, at, i.a);
    let b = conjugated(j, at, i.b);
    let c = conjugated(j, at, i.c);
    let px = skew(at.p);
    let pc = px * c;
    return Inertia(a - b * px + px * transpose(b) - pc * px, b + pc, c);
}

// DOF values (τ, q̈, or a row of M) as DOF4 vec4s from vec4 `at` of the output.
fn store_values(at: u32, v: array<real, 4u * DOF4>) {
    for (var k = 0u; k < DOF4; k++) {
        store4(at + k, vec4<real>(v[4u * k], v[4u * k + 1u], v[4u * k + 2u], v[4u * k + 3u]));
    }
}

// τ = M q̈ + C q̇ + g: outward T_j = X_j T_{j−1} + Z_j q̇_j, Ṫ_j = X_j Ṫ_{j−1} + c_j + Z_j q̈_j and
// the link wrench W_j = I_j Ṫ_j − ad_{T_j}ᵀ I_j T_j (1.40); inward W_{j−1} += X_jᵀ W_j, τ_j = Z_jᵀ W_j.
@compute @workgroup_size(WORKGROUP)
fn rnea(@builtin(global_invocation_id) gid: vec3<u32>) {
    let item = batch_item(gid);
    let at = 3u * DOF * item;
    var q = load_scalars(at);
    var qd = load_scalars(at + DOF);
    var qdd = load_scalars(at + 2u * DOF);
    var place: array<Placement, DOF>;
    var w: array<Wrench, DOF>;
    var t = Twist(vec3<real>(0.0), vec3<real>(0.0));
    var acc = base_acceleration();
    for (var j = 0u; j < DOF; j++) {
        place[j] = placement(j, q[j]);
        t = plus_joint(j, twist_to_child(j, place[j], t), qd[j]);
        let c = bias_acceleration(j, t, qd[j]);
        acc = plus_joint(j, twist_add(twist_to_child(j, place[j], acc), c), qdd[j]);
        let body = dyn_rigid(j);
        w[j] = wrench_add(rigid_apply(body, acc), gyroscopic(rigid_apply(body, t), t));
    }
    var tau: array<real, 4u * DOF4>;
    for (var k = 0u; k < DOF; k++) {
        let j = DOF - 1u - k;
        tau[j] = project(j, w[j]);
        // The joint before j. At j = 0 the branch is dead, but once the loop is unrolled its
        // index is a constant, and GLSL refuses a constant one out of range (0u - 1u).
        let before = max(j, 1u) - 1u;
        if (j > 0u) { w[before] = wrench_add(w[before], wrench_to_parent(j, place[j], w[j])); }
    }
    if (!in_batch(gid)) { return; }
    store_values(DOF4 * item, tau);
}

// M(q) by composite inertias: I^c_{j−1} += X_jᵀ I^c_j X_j, then M_ij = Z_jᵀ X_{j+1}ᵀ ··· X_iᵀ
// I^c_i Z_i. Written row-major, n × n.
@compute @workgroup_size(WORKGROUP)
fn crba(@builtin(global_invocation_id) gid: vec3<u32>) {
    let item = batch_item(gid);
    var q = load_scalars(DOF * item);
    var place: array<Placement, DOF>;
    var ic: array<Rigid, DOF>;
    for (var j = 0u; j < DOF; j++) {
        place[j] = placement(j, q[j]);
        ic[j] = dyn_rigid(j);
    }
    for (var k = 0u; k < DOF - 1u; k++) {
        let j = DOF - 1u - k;
        ic[j - 1u] = rigid_add(ic[j - 1u], rigid_to_parent(j, place[j], ic[j]));
    }
    // M by rows, each padded to DOF4 vec4s (loops of up to 32 trips are unrolled, so every index
    // here is a constant and M stays in registers).
    var m: array<array<real, 4u * DOF4>, DOF>;
    for (var i = 0u; i < DOF; i++) {
        var f = rigid_apply_z(ic[i], i);
        m[i][i] = project(i, f);
        for (var k = 0u; k < i; k++) {
            let j = i - 1u - k;
            f = wrench_to_parent(j + 1u, place[j + 1u], f);
            let mij = project(j, f);
            m[i][j] = mij;
            m[j][i] = mij;
        }
    }
    if (!in_batch(gid)) { return; }
    for (var i = 0u; i < DOF; i++) { store_values(DOF4 * (DOF * item + i), m[i]); }
}

// q̈ = M⁻¹ (τ − C q̇ − g) in O(n): inward the articulated inertias I^A_{j−1} += X_jᵀ P_j I^A_j X_j
// with the projector of (2.16)–(2.17), and the bias wrenches likewise (2.22–2.23); outward the
// accelerations.
@compute @workgroup_size(WORKGROUP)
fn aba(@builtin(global_invocation_id) gid: vec3<u32>) {
    let item = batch_item(gid);
    let at = 3u * DOF * item;
    var q = load_scalars(at);
    var qd = load_scalars(at + DOF);
    var tau = load_scalars(at + 2u * DOF);
    var place: array<Placement, DOF>;
    var c: array<Twist, DOF>;
    var ia: array<Inertia, DOF>;
    var bias: array<Wrench, DOF>;
    var u: array<Wrench, DOF>;
    var d: array<real, DOF>;
    var torque: array<real, DOF>;
    var t = Twist(vec3<real>(0.0), vec3<real>(0.0));
    for (var j = 0u; j < DOF; j++) {
        place[j] = placement(j, q[j]);
        t = plus_joint(j, twist_to_child(j, place[j], t), qd[j]);
        c[j] = bias_acceleration(j, t, qd[j]);
        let body = dyn_rigid(j);
        ia[j] = rigid_spatial(body);
        bias[j] = gyroscopic(rigid_apply(body, t), t);
    }
    for (var k = 0u; k < DOF; k++) {
        let j = DOF - 1u - k;
        u[j] = inertia_apply_z(ia[j], j);
        d[j] = project(j, u[j]);
        torque[j] = tau[j] - project(j, bias[j]);
        let before = max(j, 1u) - 1u; // as in rnea: a valid constant once unrolled
        if (j > 0u) {
            // I^a = I^A − U Uᵀ / D, and the wrench it shows its parent: p^A + I^a c + U u / D.
            let projected = inertia_project(ia[j], u[j], d[j]);
            let wrench = wrench_add(wrench_add(bias[j], inertia_apply(projected, c[j])), wrench_scale(u[j], torque[j] / d[j]));
            ia[before] = inertia_add(ia[before], inertia_to_parent(j, place[j], projected));
            bias[before] = wrench_add(bias[before], wrench_to_parent(j, place[j], wrench));
        }
    }
    var acc = base_acceleration();
    var qdd: array<real, 4u * DOF4>;
    for (var j = 0u; j < DOF; j++) {
        acc = twist_add(twist_to_child(j, place[j], acc), c[j]);
        qdd[j] = (torque[j] - power(u[j], acc)) / d[j];
        acc = plus_joint(j, acc, qdd[j]);
    }
    if (!in_batch(gid)) { return; }
    store_values(DOF4 * item, qdd);
}
