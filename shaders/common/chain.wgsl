// The chain's constants, in the factored product of exponentials of kinematics::ZFactors:
//   H(θ) = A_1 exp(Z_1 θ_1) A_2 exp(Z_2 θ_2) ··· A_n exp(Z_n θ_n) A_{n+1},
// each exp(Z_j θ) = Rot(z, turn_j θ) Trans(z, slide_j θ) (a revolute joint: turn 1, slide its
// pitch; a prismatic one: turn 0, slide 1). The host's twin is gpu::kernels::chain_constants.

// Joint j's exp(Z_j θ) per unit θ.
struct JointRates {
    turn: real,
    slide: real,
    pad0: real,
    pad1: real,
}

struct ChainConstants {
    // A_1 … A_{n+1}, A_{n+1} the tip's.
    factors: array<PackedPose, JOINTS + 1u>,
    rates: array<JointRates, JOINTS>,
    // G_j⁻¹ M_j: joint j's frame from the running product just after its factor.
    link_offsets: array<PackedPose, JOINTS>,
}

// Every file that includes this one defines KernelConstants: the chain's constants as its member
// `chain`, then its own (ik.wgsl). They are a uniform block, not storage: every invocation reads
// the same ones, and lavapipe loads a uniform at a constant offset once for all lanes, where
// storage read in a loop costs it a loop over the lanes (with the joint loops unrolled, every
// offset here is constant).
@group(0) @binding(1) var<uniform> constants: KernelConstants;

// Joint j's constants, as the uniform holds them. A pipeline built for one chain has these three
// lines replaced by functions that return its numbers (src/gpu/shaders.rs, Shape::baked), so that
// the compiler sees them.
fn chain_factor_at(j: u32) -> PackedPose { return constants.chain.factors[j]; }
fn chain_rates_at(j: u32) -> JointRates { return constants.chain.rates[j]; }
fn chain_link_offset_at(j: u32) -> PackedPose { return constants.chain.link_offsets[j]; }

// A_{j+1}, for j in 0..=n (A_{n+1} the tip's).
fn chain_factor(j: u32) -> Pose {
    return unpack_pose(chain_factor_at(j));
}

// G_j⁻¹ M_j.
fn chain_link_offset(j: u32) -> Pose {
    return unpack_pose(chain_link_offset_at(j));
}

// exp(Z_j θ) as (sin, cos) of the turn, then the slide.
fn joint_motion(j: u32, theta: real) -> vec3<real> {
    let r = chain_rates_at(j);
    return vec3<real>(sincos(r.turn * theta), r.slide * theta);
}

// The motions of every joint at the coordinates q: computed before the product, which is a
// chain of dependent steps, so that the sines of all joints are in flight together.
fn joint_motions(q: ptr<function, array<real, DOF>>) -> array<vec3<real>, JOINTS> {
    var m: array<vec3<real>, JOINTS>;
    for (var j = 0u; j < JOINTS; j++) { m[j] = joint_motion(j, (*q)[coordinate_of(j)]); }
    return m;
}

// h exp(Z_j θ), from the joint's motion m: the first two columns turn, and p slides along the
// third.
fn then_joint(h: Pose, m: vec3<real>) -> Pose {
    let x = h.r[0];
    let y = h.r[1];
    return Pose(mat3x3<real>(x * m.y + y * m.x, y * m.y - x * m.x, h.r[2]), h.p + h.r[2] * m.z);
}

// The product of common/chain.wgsl from the joints' motions, up to the tip.
fn tip(m: ptr<function, array<vec3<real>, JOINTS>>) -> Pose {
    var h = chain_factor(0u);
    for (var j = 0u; j < JOINTS; j++) { h = pose_mul(then_joint(h, (*m)[j]), chain_factor(j + 1u)); }
    return h;
}

// The space Jacobian's column j (2.7), Ad_h Z_j, from h = exp(S_1 θ_1)···exp(S_{j−1} θ_{j−1}) G_j:
// (turn z, turn p × z + slide z), z and p the z axis and origin of h.
fn joint_column(h: Pose, j: u32) -> Twist {
    let z = h.r[2];
    let r = chain_rates_at(j);
    return Twist(z * r.turn, cross(h.p, z) * r.turn + z * r.slide);
}

// The tip pose at q, and the space Jacobian's columns (2.7) in columns, one per coordinate: a
// coupled coordinate's gathers those of the joints it drives (each already times its a_j).
fn tip_and_space_columns(q: ptr<function, array<real, DOF>>, columns: ptr<function, array<Twist, DOF>>) -> Pose {
    let m = joint_motions(q);
    if (COUPLED) {
        for (var k = 0u; k < DOF; k++) { (*columns)[k] = Twist(vec3<real>(0.0), vec3<real>(0.0)); }
    }
    var h = chain_factor(0u);
    for (var j = 0u; j < JOINTS; j++) {
        let c = joint_column(h, j);
        let k = coordinate_of(j);
        if (COUPLED) {
            (*columns)[k] = Twist((*columns)[k].w + c.w, (*columns)[k].v + c.v);
        } else {
            (*columns)[k] = c;
        }
        h = pose_mul(then_joint(h, m[j]), chain_factor(j + 1u));
    }
    return h;
}

// The tip pose at q and its world-aligned Jacobian in jac (rows ω, then the velocity of the tip
// point): the space columns first, then v + ω × p once p is known.
fn tip_and_world_jacobian(q: ptr<function, array<real, DOF>>, jac: ptr<function, Rows>) -> Pose {
    var columns: array<Twist, DOF>;
    let h = tip_and_space_columns(q, &columns);
    for (var j = 0u; j < DOF; j++) {
        let c = world_aligned(columns[j], h.p);
        for (var a = 0u; a < 3u; a++) {
            (*jac)[a][j] = c.w[a];
            (*jac)[3u + a][j] = c.v[a];
        }
    }
    return h;
}

// A space Jacobian column in the world-aligned frame at the tip p: Ad_{(1, −p)}, v ← v + ω × p.
fn world_aligned(c: Twist, p: vec3<real>) -> Twist {
    return Twist(c.w, c.v + cross(c.w, p));
}
