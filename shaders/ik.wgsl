// Inverse kinematics, one invocation per (goal, seed): the twin of src/kinematics/ik.rs.
// Damped least squares with adaptive damping on the world-aligned error
// e = (log(R_t Rᵀ), p_t − p): Δq = Jᵀ (J Jᵀ + λ 1)⁻¹ e, joints held at a limit that the step
// would push past locked for the step, steps capped at MAX_STEP per joint, then clamped.
//
// Input per target (12): its pose, read by its params.per_row consecutive pairs (its seeds).
// The constants (KernelConstants), kept on the device with the chain (GpuChain::extended): the
// chain's, the tolerances, then per coordinate the limits kept and those the seeds are drawn in.
// Output (dof + 4): q, converged (0 or 1), the iterations, the position error (m), the
// orientation error (rad). params.seed: the seed the seeds are drawn from. params.iterations:
// the most iterations. params.group: 0, or the seeds per target (consecutive pairs), which then
// stop once one of them in the workgroup has converged.

const MAX_STEP: real = 0.3;

struct IkTolerances {
    position: real,     // m
    orientation: real,  // rad
    pad0: real,
    pad1: real,
}

struct IkLimits {
    lower: real,
    upper: real,
    // The interval the seeds are drawn in.
    sample_lower: real,
    sample_upper: real,
}

// The host's twin is gpu::ik::ik_constants.
struct KernelConstants {
    chain: ChainConstants,
    tolerances: IkTolerances,
    limits: array<IkLimits, DOF>,
}

// Seed `index` (the batch index of the pair, target × seeds + k), joint j: uniform in the joint's
// sampling limits, the twin of kinematics::ik::seeds.
fn seed_joint(index: u32, j: u32) -> real {
    let seed = params.seed;
    let limits = constants.limits[j];
    let lo = limits.sample_lower;
    return lo + (limits.sample_upper - lo) * real(unit_of(random_bits(seed, index, j)));
}

fn ik_error(h: Pose, goal: Pose) -> array<real, 6> {
    let w = so3_log(goal.r * transpose(h.r));
    let v = goal.p - h.p;
    return array<real, 6>(w.x, w.y, w.z, v.x, v.y, v.z);
}

fn error_norm(e: array<real, 6>) -> real {
    let w = vec3<real>(e[0], e[1], e[2]);
    let v = vec3<real>(e[3], e[4], e[5]);
    return sqrt(dot(w, w) + dot(v, v));
}

fn position_error(e: array<real, 6>) -> real {
    return length(vec3<real>(e[3], e[4], e[5]));
}

fn orientation_error(e: array<real, 6>) -> real {
    return length(vec3<real>(e[0], e[1], e[2]));
}

fn inverse3(m: mat3x3<real>) -> mat3x3<real> {
    let c = transpose(mat3x3<real>(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])));
    return (1.0 / dot(m[0], cross(m[1], m[2]))) * c;
}

// Δq = Jᵀ (J Jᵀ + λ 1)⁻¹ e, the 6x6 solve by its 3x3 blocks: G = [[A, B], [Bᵀ, C]], the Schur
// complement S = C − Bᵀ A⁻¹ B. Loops run over the joints only: llvmpipe ends an invocation
// after 65535 loop iterations, nested ones included (a 6x6 Cholesky in loops ran out of them).
fn dls_step(jac: ptr<function, Rows>, e: array<real, 6>, damping: real) -> array<real, DOF> {
    let one = mat3_identity();
    var a = damping * one;
    var b = mat3x3<real>(vec3<real>(0.0), vec3<real>(0.0), vec3<real>(0.0));
    var c = damping * one;
    for (var k = 0u; k < DOF; k++) {
        let w = vec3<real>((*jac)[0][k], (*jac)[1][k], (*jac)[2][k]);
        let v = vec3<real>((*jac)[3][k], (*jac)[4][k], (*jac)[5][k]);
        a += outer(w, w);
        b += outer(w, v);
        c += outer(v, v);
    }
    let ew = vec3<real>(e[0], e[1], e[2]);
    let ev = vec3<real>(e[3], e[4], e[5]);
    let ai = inverse3(a);
    let yv = inverse3(c - transpose(b) * ai * b) * (ev - transpose(b) * (ai * ew));
    let yw = ai * (ew - b * yv);
    var dq: array<real, DOF>;
    for (var k = 0u; k < DOF; k++) {
        dq[k] = dot(vec3<real>((*jac)[0][k], (*jac)[1][k], (*jac)[2][k]), yw)
            + dot(vec3<real>((*jac)[3][k], (*jac)[4][k], (*jac)[5][k]), yv);
    }
    return dq;
}

// A slot per target of the workgroup (its WORKGROUP pairs touch at most WORKGROUP + 1 targets):
// the bitwise complement of the fewest iterations after which one of its seeds converged; 0, as
// workgroup memory starts, for none yet. A seed stops at as many iterations as that one took, so
// which seeds converge does not depend on the order in which the device runs the pairs.
var<workgroup> first_converged: array<atomic<u32>, WORKGROUP + 1u>;

@compute @workgroup_size(WORKGROUP)
fn ik(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(workgroup_id) group: vec3<u32>) {
    let item = batch_item(gid);
    let live = in_batch(gid);
    let seeds = max(params.group, 1u);
    let stop_at_first = params.group > 0u;
    let slot = item / seeds - (WORKGROUP * group.x) / seeds;
    // The target's row, wherever the chunk starts: the chunk's rows begin at the first item's.
    let per_row = max(params.per_row, 1u);
    let goal = load_pose_input(12u * ((params.first + item) / per_row - params.first / per_row));
    let tol_p = constants.tolerances.position;
    let tol_r = constants.tolerances.orientation;
    // The limits from the uniform constants, at offsets the same for every lane: lavapipe loads
    // them once for all lanes.
    var lower: array<real, DOF>;
    var upper: array<real, DOF>;
    var q: array<real, DOF>;
    for (var j = 0u; j < DOF; j++) {
        lower[j] = constants.limits[j].lower;
        upper[j] = constants.limits[j].upper;
        q[j] = clamp(seed_joint(params.first + item, j), lower[j], upper[j]);
    }
    var jac: Rows;
    var e = ik_error(tip_and_world_jacobian(&q, &jac), goal);
    var damping = real(1e-3);
    var it = 0u;
    loop {
        let converged = position_error(e) <= tol_p && orientation_error(e) <= tol_r;
        if (stop_at_first && converged) { atomicMax(&first_converged[slot], ~it); }
        if (converged || it >= params.iterations || (stop_at_first && ~atomicLoad(&first_converged[slot]) <= it)) { break; }
        it++;
        var dq = dls_step(&jac, e, damping);
        var held = jac;
        var locked = false;
        for (var k = 0u; k < DOF; k++) {
            if ((q[k] <= lower[k] && dq[k] < 0.0) || (q[k] >= upper[k] && dq[k] > 0.0)) {
                held[0][k] = 0.0;
                held[1][k] = 0.0;
                held[2][k] = 0.0;
                held[3][k] = 0.0;
                held[4][k] = 0.0;
                held[5][k] = 0.0;
                locked = true;
            }
        }
        if (locked) { dq = dls_step(&held, e, damping); }
        var largest = real(0.0);
        for (var k = 0u; k < DOF; k++) { largest = max(largest, abs(dq[k])); }
        let scale = select(real(1.0), MAX_STEP / largest, largest > MAX_STEP);
        var trial: array<real, DOF>;
        for (var k = 0u; k < DOF; k++) { trial[k] = clamp(q[k] + scale * dq[k], lower[k], upper[k]); }
        var jt: Rows;
        let et = ik_error(tip_and_world_jacobian(&trial, &jt), goal);
        if (error_norm(et) < error_norm(e)) {
            q = trial;
            e = et;
            jac = jt;
            damping = max(damping / 3.0, real(1e-12));
        } else {
            damping = min(damping * 4.0, real(1e6));
        }
    }
    if (!live) { return; }
    let out = (DOF + 4u) * item;
    for (var j = 0u; j < DOF; j++) { output[out + j] = q[j]; }
    output[out + DOF] = select(real(0.0), real(1.0), position_error(e) <= tol_p && orientation_error(e) <= tol_r);
    output[out + DOF + 1u] = real(it);
    output[out + DOF + 2u] = position_error(e);
    output[out + DOF + 3u] = orientation_error(e);
}
