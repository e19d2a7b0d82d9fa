// The WGSL twin of src/dynamics: wrenches (m, f), spatial inertias and the operations the
// chain algorithms use, in the orders of CONVENTIONS.md. An inertia is the symmetric 6x6
// [[a, b], [bᵀ, c]] in (ω, v) order: a rigid body's, a composite one, or an articulated one.

struct Wrench {
    m: vec3<real>,
    f: vec3<real>,
}

struct Inertia {
    a: mat3x3<real>,
    b: mat3x3<real>,
    c: mat3x3<real>,
}

fn twist_add(x: Twist, y: Twist) -> Twist {
    return Twist(x.w + y.w, x.v + y.v);
}

fn wrench_add(x: Wrench, y: Wrench) -> Wrench {
    return Wrench(x.m + y.m, x.f + y.f);
}

fn wrench_scale(x: Wrench, s: real) -> Wrench {
    return Wrench(x.m * s, x.f * s);
}

// The power pairing W·T = m·ω + f·v.
fn power(w: Wrench, t: Twist) -> real {
    return dot(w.m, t.w) + dot(w.f, t.v);
}

// The Lie bracket [T1, T2] = ad_{T1} T2 (1.31).
fn bracket(x: Twist, y: Twist) -> Twist {
    return Twist(cross(x.w, y.w), cross(x.v, y.w) + cross(x.w, y.v));
}

// ad_Tᵀ W, with ad_T = [[ω̃, 0], [ṽ, ω̃]]: (−ω × m − v × f, −ω × f). Eq. (1.40) is Ṅ = ad_Tᵀ N + W.
fn ad_dual(t: Twist, w: Wrench) -> Wrench {
    return Wrench(-cross(t.w, w.m) - cross(t.v, w.f), -cross(t.w, w.f));
}

// X_Gᵀ W with X_G = Ad_G, G = (R, p): (Rᵀ (m − p × f), Rᵀ f). For G = H_{i−1}^i it takes a
// wrench in frame i to frame i − 1.
fn wrench_pull(g: Pose, w: Wrench) -> Wrench {
    let rt = transpose(g.r);
    return Wrench(rt * (w.m - cross(g.p, w.f)), rt * w.f);
}

// [[J_o, m c̃], [m c̃ᵀ, m 1]] with J_o = J_c + m c̃ᵀ c̃ (CONVENTIONS.md).
fn inertia_rigid(mass: real, com: vec3<real>, j_com: mat3x3<real>) -> Inertia {
    let cx = skew(com);
    let one = mat3_identity();
    return Inertia(j_com + mass * (transpose(cx) * cx), mass * cx, mass * one);
}

// I T, a momentum: (a ω + b v, bᵀ ω + c v).
fn inertia_apply(i: Inertia, t: Twist) -> Wrench {
    return Wrench(i.a * t.w + i.b * t.v, transpose(i.b) * t.w + i.c * t.v);
}

fn inertia_add(x: Inertia, y: Inertia) -> Inertia {
    return Inertia(x.a + y.a, x.b + y.b, x.c + y.c);
}

// X_Gᵀ I X_G with X_G = Ad_G = [[R, 0], [S, R]], S = p̃ R (section 1.6.2's change of frame).
fn inertia_pull(i: Inertia, g: Pose) -> Inertia {
    let r = g.r;
    let s = skew(g.p) * r;
    let rt = transpose(r);
    let st = transpose(s);
    let ar = i.a * r + i.b * s;
    let cr = transpose(i.b) * r + i.c * s;
    return Inertia(rt * ar + st * cr, rt * (i.b * r) + st * (i.c * r), rt * (i.c * r));
}

// x yᵀ.
fn outer(x: vec3<real>, y: vec3<real>) -> mat3x3<real> {
    return mat3x3<real>(x * y.x, x * y.y, x * y.z);
}

// I − U Uᵀ / d: the projector of (2.17) applied, P I = I − I Z (Zᵀ I Z)⁻¹ Zᵀ I with U = I Z and
// d = Zᵀ I Z for a one-freedom joint Z (2.16, 2.19).
fn inertia_project(i: Inertia, u: Wrench, d: real) -> Inertia {
    let k = 1.0 / d;
    return Inertia(i.a - k * outer(u.m, u.m), i.b - k * outer(u.m, u.f), i.c - k * outer(u.f, u.f));
}
