// Free rigid bodies, K steps per dispatch: the twin of src/dynamics/rigid.rs. Each invocation
// integrates one body in its principal frame at the centre of mass, where Euler's equation
// (1.40) reads J ω̇ = (J ω) × ω + τ, m v̇ = (m v) × ω + f.
//
// The chain binding holds the segment's constants: dt, gravity (3), steps, record_every, the
// steps done before this segment, and the records this segment writes. A run is cut into
// segments (src/gpu/bodies.rs) because llvmpipe stops any invocation after 65535 loop
// iterations, nested ones included.
// Input per body (28): R row-major (9), centre of mass (3), ω (3), v (3), J (3), m, τ (3), f (3),
// all principal. Output per body: 18 per record (pose 12, twist 6), then the final state.
// One entry point per integrator (bodies_lie_euler, bodies_rkmk4, bodies_midpoint): llvmpipe
// runs every branch of an if or a switch, masked, so a switch over the integrators had every
// step pay for all three.

// The most fixed-point iterations of the midpoint step (rigid.rs: MIDPOINT_ITERATIONS).
const MIDPOINT_ITERATIONS: u32 = 20u;

struct Body {
    j: vec3<real>,
    m: real,
    tau: vec3<real>,
    f: vec3<real>,
    // 1/J and 1/m: a division costs a dozen multiplications (as src/fast/bodies.rs).
    inv_j: vec3<real>,
    inv_m: real,
}

struct State {
    h: Pose,
    t: Twist,
}

// A segment of steps (gpu::bodies::segment): counts as reals, exact up to 2^24 in f32.
// The host's twin is gpu::bodies::BodiesConstants.
struct BodiesConstants {
    gravity: vec3<real>,
    dt: real,
    // The steps of this segment, the steps between records, the steps done before it, and the
    // records it writes.
    steps: real,
    record_every: real,
    done: real,
    records: real,
}

@group(0) @binding(1) var<uniform> constants: BodiesConstants;

fn gravity() -> vec3<real> {
    return constants.gravity;
}

// Ṫ of (1.40) in the principal frame, gravity turned into body coordinates.
fn body_acceleration(b: Body, h: Pose, t: Twist) -> Twist {
    let jw = b.j * t.w;
    return Twist((cross(jw, t.w) + b.tau) * b.inv_j, cross(t.v, t.w) + b.f * b.inv_m + transpose(h.r) * gravity());
}

// (1 − x̃/2)⁻¹ (1 + x̃/2) = 1 + 4/(4 + |x|²) (x̃ + x̃²/2).
fn cayley(x: vec3<real>) -> mat3x3<real> {
    let h = skew(x);
    let one = mat3_identity();
    return one + (4.0 / (4.0 + dot(x, x))) * (h + 0.5 * (h * h));
}

// One Newton step towards the nearest rotation, R (3 − RᵀR)/2 (see rigid.rs: reorthonormalise).
fn reorthonormalise(r: mat3x3<real>) -> mat3x3<real> {
    let one = mat3_identity();
    return 0.5 * (r * (3.0 * one - transpose(r) * r));
}

fn step_lie_euler(b: Body, s: State, dt: real) -> State {
    return State(pose_mul(s.h, se3_exp(twist_scale(s.t, dt))), twist_add(s.t, twist_scale(body_acceleration(b, s.h, s.t), dt)));
}

// u̇ = T + ½[u, T] + 1/12 [u, [u, T]] for H = H_k exp(u).
fn dexpinv(u: Twist, t: Twist) -> Twist {
    let c = bracket(u, t);
    return twist_add(twist_add(t, twist_scale(c, 0.5)), twist_scale(bracket(u, c), 1.0 / 12.0));
}

fn step_rkmk4(b: Body, s: State, dt: real) -> State {
    let half = 0.5 * dt;
    let du1 = s.t;
    let dt1 = body_acceleration(b, s.h, s.t);
    let u2 = twist_scale(du1, half);
    let t2 = twist_add(s.t, twist_scale(dt1, half));
    let du2 = dexpinv(u2, t2);
    let dt2 = body_acceleration(b, pose_mul(s.h, se3_exp(u2)), t2);
    let u3 = twist_scale(du2, half);
    let t3 = twist_add(s.t, twist_scale(dt2, half));
    let du3 = dexpinv(u3, t3);
    let dt3 = body_acceleration(b, pose_mul(s.h, se3_exp(u3)), t3);
    let u4 = twist_scale(du3, dt);
    let t4 = twist_add(s.t, twist_scale(dt3, dt));
    let du4 = dexpinv(u4, t4);
    let dt4 = body_acceleration(b, pose_mul(s.h, se3_exp(u4)), t4);
    let u = twist_scale(twist_add(twist_add(du1, twist_scale(twist_add(du2, du3), 2.0)), du4), dt / 6.0);
    let dtw = twist_scale(twist_add(twist_add(dt1, twist_scale(twist_add(dt2, dt3), 2.0)), dt4), dt / 6.0);
    return State(pose_mul(s.h, se3_exp(u)), twist_add(s.t, dtw));
}

// The midpoint step on a state whose v is the centre's inertial velocity R v (rigid.rs).
fn step_midpoint(b: Body, s: State, dt: real) -> State {
    let m0 = b.j * s.t.w;
    var m1 = m0;
    for (var k = 0u; k < MIDPOINT_ITERATIONS; k++) {
        let mbar = 0.5 * (m0 + m1);
        let next = m0 + dt * (cross(mbar, mbar * b.inv_j) + b.tau);
        // |m1' − m1| ≤ 4 ε |m1'|, squared.
        let d = next - m1;
        m1 = next;
        if (dot(d, d) <= (4.0 * EPSILON) * (4.0 * EPSILON) * dot(m1, m1)) { break; }
    }
    let wbar = (0.5 * (m0 + m1)) * b.inv_j;
    let r1 = reorthonormalise(s.h.r * cayley(dt * wbar));
    let rhalf = s.h.r * cayley((0.5 * dt) * wbar);
    let vw1 = s.t.v + dt * (rhalf * b.f * b.inv_m + gravity());
    // ω = m1 / J divided, not multiplied by 1/J: the next step takes m back as J ω, and 1/J's
    // rounding, the same every step, would scale m by the same 1 + δ each time, a drift of up to
    // 2δ of the energy a step (1e-4 after 2000 steps in f32); divided, the roundings do not add
    // up (5e-6, tests/gpu_bodies.rs).
    return State(Pose(r1, s.h.p + (0.5 * dt) * (s.t.v + vw1)), Twist(m1 / b.j, vw1));
}

const LIE_EULER: u32 = 0u;
const RKMK4: u32 = 1u;
const MIDPOINT: u32 = 2u;

@compute @workgroup_size(WORKGROUP)
fn bodies_lie_euler(@builtin(global_invocation_id) gid: vec3<u32>) { integrate(gid, LIE_EULER); }

@compute @workgroup_size(WORKGROUP)
fn bodies_rkmk4(@builtin(global_invocation_id) gid: vec3<u32>) { integrate(gid, RKMK4); }

@compute @workgroup_size(WORKGROUP)
fn bodies_midpoint(@builtin(global_invocation_id) gid: vec3<u32>) { integrate(gid, MIDPOINT); }

// The integrator is a constant of each entry point, so that the compiler drops the other two.
fn integrate(gid: vec3<u32>, integrator: u32) {
    let item = batch_item(gid);
    let live = in_batch(gid);
    let at = 28u * item;
    let dt = constants.dt;
    let steps = u32(constants.steps);
    let every = u32(constants.record_every);
    let offset = u32(constants.done);
    let records = u32(constants.records);
    var s = State(load_pose_input(at), load_twist_input(at + 12u));
    let j = vec3<real>(input[at + 18u], input[at + 19u], input[at + 20u]);
    let mass = input[at + 21u];
    let b = Body(j, mass, vec3<real>(input[at + 22u], input[at + 23u], input[at + 24u]),
                 vec3<real>(input[at + 25u], input[at + 26u], input[at + 27u]), 1.0 / j, 1.0 / mass);
    let out = 18u * (records + 1u) * item;
    let midpoint = integrator == MIDPOINT;
    if (midpoint) { s.t.v = s.h.r * s.t.v; }
    // Steps without records in a loop of their own: masked or not, the stores inside the loop
    // below run their lane loops at every step on llvmpipe (a fifth of the time).
    if (every == 0u) {
        for (var k = 1u; k <= steps; k++) { s = integrator_step(integrator, b, s, dt); }
    } else {
        var written = 0u;
        for (var k = 1u; k <= steps; k++) {
            s = integrator_step(integrator, b, s, dt);
            if ((offset + k) % every == 0u) {
                if (live) {
                    store_pose(out + 18u * written, s.h);
                    store_twist(out + 18u * written + 12u, Twist(s.t.w, select(s.t.v, transpose(s.h.r) * s.t.v, midpoint)));
                }
                written++;
            }
        }
    }
    if (!live) { return; }
    store_pose(out + 18u * records, s.h);
    store_twist(out + 18u * records + 12u, Twist(s.t.w, select(s.t.v, transpose(s.h.r) * s.t.v, midpoint)));
}

fn integrator_step(integrator: u32, b: Body, s: State, dt: real) -> State {
    switch integrator {
        case LIE_EULER: { return step_lie_euler(b, s, dt); }
        case RKMK4: { return step_rkmk4(b, s, dt); }
        default: { return step_midpoint(b, s, dt); }
    }
}
