// The fused workspace kernel: (seed, index) → q → tip pose → world-aligned Jacobian → its
// singular values → dexterity measures → voxel grid and statistics, reduced on the device with
// atomics. Nothing per sample leaves the device unless ws.save_samples asks.
// f32 only.

// The chain's constants alone (common/chain.wgsl).
struct KernelConstants {
    chain: ChainConstants,
}

struct Workspace {
    origin: vec3<f32>,
    voxel: f32,
    dims: vec3<u32>,
    offset: u32,         // index of the chunk's first sample
    seed: u32,
    sampler: u32,        // 0 random, 1 Sobol
    hist_bins: u32,
    save_samples: u32,   // 1: write each sample's row (q, pose, measures)
    hist_max: f32,
    sigma_threshold: f32,
    sum_scale: f32,      // fixed-point scale of the manipulability sums
    pad: f32,
    // The capability map's (the `capability` entry point): HEALPix nside, roll bins, hash-table
    // slots, bitset words per voxel; the last joint's roll sweep (src/kinematics/capability/sweep.rs);
    // where the pixel frames start in `limits`.
    nside: u32,
    rolls: u32,
    capacity: u32,
    words: u32,
    sweep: u32,
    sweep_coordinate: u32,
    sweep_gain: f32,
    sweep_lower: f32,
    sweep_upper: f32,
    frames_at: u32,
    pad1: u32,
    pad2: u32,
}

@group(1) @binding(0) var<uniform> ws: Workspace;
@group(1) @binding(1) var<storage, read> directions: array<u32>;  // Sobol, 32 per joint
@group(1) @binding(2) var<storage, read> limits: array<f32>;      // lower, upper per joint; pixel frames
@group(1) @binding(3) var<storage, read_write> voxels: array<atomic<u32>>;
@group(1) @binding(4) var<storage, read_write> stats: array<atomic<u32>>;

// Voxel fields (5 u32 each): count, max manipulability (bits), sum lo, sum hi (fixed point),
// max inverse condition (bits).
const VOXEL_FIELDS: u32 = 5u;
// Stats layout: 0..3 min corner, 3..6 max corner (ordered bits), 6 min reach, 7 max reach,
// 8 near-singular count, 9 occupied voxels, 10 samples outside the grid, 16.. histogram.
const STAT_HIST: u32 = 16u;

// f32 bits ordered like the floats, for atomicMin/atomicMax.
fn ordered(f: f32) -> u32 {
    let b = bitcast<u32>(f);
    return select(b ^ 0x80000000u, ~b, (b & 0x80000000u) != 0u);
}

fn joint_value(index: u32, j: u32) -> f32 {
    var bits: u32;
    if (ws.sampler == 1u) {
        var x = 0u;
        for (var k = 0u; k < 32u; k++) {
            if (((index >> k) & 1u) == 1u) {
                x ^= directions[32u * j + k];
            }
        }
        bits = owen_scramble(x, pcg_hash(ws.seed ^ pcg_hash(j)));
    } else {
        bits = random_bits(ws.seed, index, j);
    }
    let lo = limits[2u * j];
    return lo + (limits[2u * j + 1u] - lo) * unit_of(bits);
}

// Quaternion (w, x, y, z) of a rotation, w ≥ 0 (Shepperd's method).
fn quaternion(r: mat3x3<f32>) -> vec4<f32> {
    let t = r[0].x + r[1].y + r[2].z;
    var q: vec4<f32>;
    if (t > 0.0) {
        let s = 2.0 * sqrt(1.0 + t);
        q = vec4<f32>(0.25 * s, (r[1].z - r[2].y) / s, (r[2].x - r[0].z) / s, (r[0].y - r[1].x) / s);
    } else if (r[0].x > r[1].y && r[0].x > r[2].z) {
        let s = 2.0 * sqrt(1.0 + r[0].x - r[1].y - r[2].z);
        q = vec4<f32>((r[1].z - r[2].y) / s, 0.25 * s, (r[1].x + r[0].y) / s, (r[2].x + r[0].z) / s);
    } else if (r[1].y > r[2].z) {
        let s = 2.0 * sqrt(1.0 + r[1].y - r[0].x - r[2].z);
        q = vec4<f32>((r[2].x - r[0].z) / s, (r[1].x + r[0].y) / s, 0.25 * s, (r[2].y + r[1].z) / s);
    } else {
        let s = 2.0 * sqrt(1.0 + r[2].z - r[0].x - r[1].y);
        q = vec4<f32>((r[0].y - r[1].x) / s, (r[2].x + r[0].z) / s, (r[2].y + r[1].z) / s, 0.25 * s);
    }
    return normalize(select(q, -q, q.x < 0.0));
}

// The measures of src/kinematics/measures.rs from singular values, largest first: the product
// of the top k, the smallest of them, and σ_min/σ_max.
fn product_min_ratio(sv: array<real, 6>, k: u32) -> vec3<f32> {
    var prod = 1.0;
    for (var i = 0u; i < k; i++) {
        prod *= sv[i];
    }
    let smin = sv[k - 1u];
    return vec3<f32>(prod, smin, select(0.0, smin / sv[0], sv[0] > 0.0));
}

@compute @workgroup_size(WORKGROUP)
fn workspace(@builtin(global_invocation_id) gid: vec3<u32>) {
    let local = batch_item(gid);
    let live = in_batch(gid);
    let index = ws.offset + local;

    let save = ws.save_samples != 0u;
    let stride = DOF + 14u;
    var q: array<real, DOF>;
    for (var j = 0u; j < DOF; j++) {
        q[j] = joint_value(index, j);
        if (save && live) { output[stride * local + j] = q[j]; }
    }
    var jac: Rows;
    let h = tip_and_world_jacobian(&q, &jac);
    // The blocks are solved on their own copy: the solve rotates the rows it works on.
    var blocks = jac;
    orthogonalise_rows(&blocks, true);
    orthogonalise_rows(&jac, false);
    let trans = product_min_ratio(largest_row_norms(&blocks, 3u, 3u), min(3u, DOF));
    let rotational = product_min_ratio(largest_row_norms(&blocks, 0u, 3u), min(3u, DOF));
    let full = product_min_ratio(largest_row_norms(&jac, 0u, 6u), min(6u, DOF));
    let w = full.x;
    if (!live) { return; }

    if (save) {
        let at = stride * local + DOF;
        output[at] = h.p.x;
        output[at + 1u] = h.p.y;
        output[at + 2u] = h.p.z;
        let quat = quaternion(h.r);
        output[at + 3u] = quat.x;
        output[at + 4u] = quat.y;
        output[at + 5u] = quat.z;
        output[at + 6u] = quat.w;
        let m = array<f32, 7>(w, trans.x, rotational.x, full.y, full.z, trans.y, trans.z);
        for (var k = 0u; k < 7u; k++) { output[at + 7u + k] = m[k]; }
    }

    // Statistics.
    for (var a = 0u; a < 3u; a++) {
        atomicMin(&stats[a], ordered(h.p[a]));
        atomicMax(&stats[3u + a], ordered(h.p[a]));
    }
    let reach = length(h.p);
    atomicMin(&stats[6], ordered(reach));
    atomicMax(&stats[7], ordered(reach));
    if (full.y < ws.sigma_threshold) { atomicAdd(&stats[8], 1u); }
    let bin = min(u32(max(w / ws.hist_max, 0.0) * f32(ws.hist_bins)), ws.hist_bins - 1u);
    atomicAdd(&stats[STAT_HIST + bin], 1u);

    // The voxel.
    let cell = floor((h.p - ws.origin) / ws.voxel);
    if (any(cell < vec3<f32>(0.0)) || any(cell >= vec3<f32>(ws.dims))) {
        atomicAdd(&stats[10], 1u);
        return;
    }
    let c = vec3<u32>(cell);
    let v = VOXEL_FIELDS * (c.x + ws.dims.x * (c.y + ws.dims.y * c.z));
    if (atomicAdd(&voxels[v], 1u) == 0u) { atomicAdd(&stats[9], 1u); }
    atomicMax(&voxels[v + 1u], bitcast<u32>(w));
    // 64-bit fixed-point sum from two u32: a wrapped low word carries into the high one.
    let add = u32(min(w * ws.sum_scale, 4294967040.0));
    let old = atomicAdd(&voxels[v + 2u], add);
    if (old + add < old) { atomicAdd(&voxels[v + 3u], 1u); }
    atomicMax(&voxels[v + 4u], bitcast<u32>(full.z));
}

// The capability map, the WGSL twin of src/kinematics/capability/: (seed, index) → q → tip
// pose → (voxel, HEALPix pixel of the tool's z, arc of roll bins) → bits of the voxel's bitset,
// OR-ed on the device. The voxels are sparse: `voxels` opens with an open-addressing hash table
// of `capacity` keys (voxel + 1; 0 is empty), then per slot its count and `words` bitset words.
// stats[0]: samples outside the grid; stats[1]: samples dropped because the table was full.

fn frame_vector(pixel: u32, k: u32) -> vec3<f32> {
    let at = ws.frames_at + 9u * pixel + 3u * k;
    return vec3<f32>(limits[at], limits[at + 1u], limits[at + 2u]);
}

// Linear probes before a voxel counts as not stored. At the loads the maps see (a fifth of the
// table for the Panda at 5 cm, 0.4 at 2.5 cm on a 128 MiB binding) a probe sequence is a few
// slots long; a full table must not make every later sample walk all of it.
const MAX_PROBES: u32 = 1024u;

// The slot of voxel v in the hash table, inserting it where it is new; 0xffffffff if full.
fn slot_of(v: u32) -> u32 {
    let key = v + 1u;
    var h = pcg_hash(v) % ws.capacity;
    for (var probe = 0u; probe < min(ws.capacity, MAX_PROBES); probe++) {
        loop {
            let r = atomicCompareExchangeWeak(&voxels[h], 0u, key);
            if (r.exchanged || r.old_value == key) { return h; }
            if (r.old_value != 0u) { break; }
            // A spurious failure on an empty key: try it again.
        }
        h = (h + 1u) % ws.capacity;
    }
    return 0xffffffffu;
}

@compute @workgroup_size(WORKGROUP)
fn capability(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!in_batch(gid)) { return; }
    let index = ws.offset + batch_item(gid);
    var q: array<real, DOF>;
    for (var j = 0u; j < DOF; j++) {
        q[j] = joint_value(index, j);
    }
    var m = joint_motions(&q);
    let h = tip(&m);
    let cell = floor((h.p - ws.origin) / ws.voxel);
    if (any(cell < vec3<f32>(0.0)) || any(cell >= vec3<f32>(ws.dims))) {
        atomicAdd(&stats[0], 1u);
        return;
    }
    let c = vec3<u32>(cell);
    let v = c.x + ws.dims.x * (c.y + ws.dims.y * c.z);

    // The pixel of the tool's z, and the roll of its x from the pixel's frame carried onto z.
    // Every sum is written out and every arctangent is ours (common/trig.wgsl), so that the
    // fast path's twin (src/fast/capability.rs) computes each operation alike.
    let zt = h.r[2];
    let norm = sqrt(dot3(zt, zt));
    let pixel = ang2pix_ring(ws.nside, zt.z / norm, atan2_f32(zt.y, zt.x));
    let roll = roll_about(h.r[0], zt / norm, frame_vector(pixel, 0u), frame_vector(pixel, 1u), frame_vector(pixel, 2u));
    var lo = roll;
    var hi = roll;
    if (ws.sweep == 1u) {
        let qc = q[ws.sweep_coordinate];
        let a = ws.sweep_gain * (ws.sweep_lower - qc);
        let b = ws.sweep_gain * (ws.sweep_upper - qc);
        lo = roll + min(min(a, b), 0.0);
        hi = roll + max(max(a, b), 0.0);
    }
    let rolls = i32(ws.rolls);
    let first = floor((lo + 0.5 * TAU) / TAU * f32(rolls));
    let last = floor((hi + 0.5 * TAU) / TAU * f32(rolls));
    let span = u32(clamp(i32(last - first) + 1, 1, rolls));
    let start = u32(modulo(i32(first), rolls));

    let slot = slot_of(v);
    if (slot == 0xffffffffu) {
        atomicAdd(&stats[1], 1u);
        return;
    }
    let at = ws.capacity + slot * (ws.words + 1u);
    atomicAdd(&voxels[at], 1u);
    for (var s = 0u; s < span; s++) {
        let bit = pixel * ws.rolls + (start + s) % ws.rolls;
        atomicOr(&voxels[at + 1u + bit / 32u], 1u << (bit % 32u));
    }
}
