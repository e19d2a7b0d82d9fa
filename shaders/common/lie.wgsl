// The WGSL twin of src/lie: poses, twists, exp and log, the Adjoint. Orders as CONVENTIONS.md:
// twists (ω, v); poses H = [[R, p], [0, 1]].

struct Pose {
    r: mat3x3<real>,
    p: vec3<real>,
}

struct Twist {
    w: vec3<real>,
    v: vec3<real>,
}

fn mat3_identity() -> mat3x3<real> {
    return mat3x3<real>(vec3<real>(1.0, 0.0, 0.0), vec3<real>(0.0, 1.0, 0.0), vec3<real>(0.0, 0.0, 1.0));
}

fn pose_identity() -> Pose {
    return Pose(mat3_identity(), vec3<real>(0.0));
}

// The skew matrix x̃ of eq. (1.1), x̃ y = x × y (column-major constructor).
fn skew(x: vec3<real>) -> mat3x3<real> {
    return mat3x3<real>(vec3<real>(0.0, x.z, -x.y), vec3<real>(-x.z, 0.0, x.x), vec3<real>(x.y, -x.x, 0.0));
}

// R x with its sums written out in one order, x's last term first: the order in which lavapipe
// sums its own matrix products (and as fast there), and that of the fast CPU path
// (src/fast/lanes/poses.rs), so that the two agree to the bit where the driver rounds each
// operation as written.
fn rotate(r: mat3x3<real>, x: vec3<real>) -> vec3<real> {
    return (r[2] * x.z + r[1] * x.y) + r[0] * x.x;
}

// H_a H_b, the chain rule (1.11): (R_a R_b, R_a p_b + p_a), summed as `rotate`.
fn pose_mul(a: Pose, b: Pose) -> Pose {
    let r = mat3x3<real>(rotate(a.r, b.r[0]), rotate(a.r, b.r[1]), rotate(a.r, b.r[2]));
    return Pose(r, rotate(a.r, b.p) + a.p);
}

fn pose_inverse(h: Pose) -> Pose {
    let rt = transpose(h.r);
    return Pose(rt, -(rt * h.p));
}

fn twist_scale(t: Twist, s: real) -> Twist {
    return Twist(t.w * s, t.v * s);
}

// Ad_H T (1.30): ω' = R ω, v' = p × R ω + R v.
fn ad_act(h: Pose, t: Twist) -> Twist {
    let w = h.r * t.w;
    return Twist(w, cross(h.p, w) + h.r * t.v);
}

// A = sin θ/θ, B = (1 − cos θ)/θ², C = (θ − sin θ)/θ³ for θ² = t2, from one sincos of θ/2
// (B = 2 sin²(θ/2)/θ² has no cancellation); Taylor series below TAYLOR_THETA_SQ.
fn exp_coefficients(t2: real) -> vec3<real> {
    if (t2 < TAYLOR_THETA_SQ) {
        return vec3<real>(
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0);
    }
    let theta = sqrt(t2);
    let half = sincos(0.5 * theta);
    let s = 2.0 * half.x * half.y;
    let sh = half.x / theta;
    return vec3<real>(s / theta, 2.0 * sh * sh, (theta - s) / (t2 * theta));
}

// exp of a twist (1.51): R = 1 + A ω̃ + B ω̃², p = v + B ω × v + C ω × (ω × v).
fn se3_exp(t: Twist) -> Pose {
    let k = exp_coefficients(dot(t.w, t.w));
    let w = skew(t.w);
    let id = pose_identity().r;
    let wxv = cross(t.w, t.v);
    return Pose(id + w * k.x + (w * w) * k.y, t.v + wxv * k.y + cross(t.w, wxv) * k.z);
}

// The rotation vector of R, θ ∈ [0, π]. Near π the axis comes from the symmetric part
// cos θ 1 + (1 − cos θ) ω̂ω̂ᵀ, read at its largest diagonal term; the sign from the skew part.
fn so3_log(r: mat3x3<real>) -> vec3<real> {
    let axis_sin = 0.5 * vec3<real>(r[1].z - r[2].y, r[2].x - r[0].z, r[0].y - r[1].x);
    let s = length(axis_sin);
    let c = clamp(0.5 * (r[0].x + r[1].y + r[2].z - 1.0), -1.0, 1.0);
    let theta = atan2_real(s, c);
    if (c > -0.9) {
        let t2 = theta * theta;
        var scale = 1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0;
        if (t2 >= TAYLOR_THETA_SQ) {
            scale = theta / s;
        }
        return axis_sin * scale;
    }
    let k = 1.0 / (1.0 - c);
    // Columns of ω̂ω̂ᵀ = ((R + Rᵀ)/2 − c 1)/(1 − c).
    let o0 = (0.5 * (r[0] + vec3<real>(r[0].x, r[1].x, r[2].x)) - vec3<real>(c, 0.0, 0.0)) * k;
    let o1 = (0.5 * (r[1] + vec3<real>(r[0].y, r[1].y, r[2].y)) - vec3<real>(0.0, c, 0.0)) * k;
    let o2 = (0.5 * (r[2] + vec3<real>(r[0].z, r[1].z, r[2].z)) - vec3<real>(0.0, 0.0, c)) * k;
    var col = o0;
    var d = o0.x;
    if (o1.y > d) { col = o1; d = o1.y; }
    if (o2.z > d) { col = o2; d = o2.z; }
    var axis = normalize(col / sqrt(max(d, 0.0)));
    if (dot(axis, axis_sin) < 0.0) {
        axis = -axis;
    }
    return axis * theta;
}

// log of a pose: v = V⁻¹ p, V⁻¹ = 1 − ½ ω̃ + D ω̃², D = (1 − (θ/2) cot(θ/2))/θ².
fn se3_log(h: Pose) -> Twist {
    let w = so3_log(h.r);
    let t2 = dot(w, w);
    var d = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
    if (t2 >= TAYLOR_THETA_SQ) {
        let half = 0.5 * sqrt(t2);
        let sc = sincos(half);
        d = (1.0 - half * sc.y / sc.x) / t2;
    }
    let wxp = cross(w, h.p);
    return Twist(w, h.p - 0.5 * wxp + cross(w, wxp) * d);
}
