// The WGSL twin of src/dynamics: wrenches (m, f), spatial inertias and the operations the
// chain algorithms use, in the orders of CONVENTIONS.md. An Inertia is the symmetric 6x6
// [[a, b], [bᵀ, c]] in (ω, v) order (ABA's articulated ones); dynamics.wgsl keeps rigid and
// composite bodies in ten numbers (Rigid).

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

// I T, a momentum: (a ω + b v, bᵀ ω + c v).
fn inertia_apply(i: Inertia, t: Twist) -> Wrench {
    return Wrench(i.a * t.w + i.b * t.v, transpose(i.b) * t.w + i.c * t.v);
}

fn inertia_add(x: Inertia, y: Inertia) -> Inertia {
    return Inertia(x.a + y.a, x.b + y.b, x.c + y.c);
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
