// Base placement: one invocation per candidate base (12 f32 of the input: R row-major, p), which
// looks every task up in the capability map at B⁻¹ T and writes its tally: the tasks in a
// reached orientation cell, the sum of their voxels' reached cells (two u32, low first), and the
// fewest. The twin of src/fast/placement.rs, operation for operation; f32 only.

struct Placement {
    origin: vec3<f32>,
    voxel: f32,
    dims: vec3<u32>,
    tasks: u32,
    nside: u32,
    rolls: u32,
    words: u32,
    bits_at: u32,     // where the slots' bitsets start in `tables` (after a slot per grid voxel)
    reached_at: u32,  // where the slots' reached cells start in `tables`
    tasks_at: u32,    // where the tasks start in `floats` (after the pixel frames)
    pad0: u32,
    pad1: u32,
}

@group(1) @binding(0) var<uniform> place: Placement;
@group(1) @binding(1) var<storage, read> tables: array<u32>;
@group(1) @binding(2) var<storage, read> floats: array<f32>;
@group(1) @binding(3) var<storage, read_write> tallies: array<u32>;

// Vector k (e_θ, e_φ, the centre) of a pixel's frame.
fn pixel_frame(pixel: u32, k: u32) -> vec3<f32> {
    let at = 9u * pixel + 3u * k;
    return vec3<f32>(floats[at], floats[at + 1u], floats[at + 2u]);
}

fn task(t: u32, k: u32) -> f32 {
    return floats[place.tasks_at + 12u * t + k];
}

@compute @workgroup_size(WORKGROUP)
fn placement(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!in_batch(gid)) { return; }
    let i = gid.x;
    var b: array<f32, 12>;
    for (var k = 0u; k < 12u; k++) {
        b[k] = input[12u * i + k];
    }
    var reached = 0u;
    var low = 0u;
    var high = 0u;
    var fewest = 0xffffffffu;
    for (var t = 0u; t < place.tasks; t++) {
        // h = B⁻¹ T: R = Bᵀ R_T, p = Bᵀ (p_T − p_B), each entry summed over B's rows in order.
        var h: array<f32, 12>;
        let d = vec3<f32>(task(t, 9u) - b[9], task(t, 10u) - b[10], task(t, 11u) - b[11]);
        for (var r = 0u; r < 3u; r++) {
            for (var c = 0u; c < 3u; c++) {
                h[3u * r + c] = b[r] * task(t, c) + b[3u + r] * task(t, 3u + c) + b[6u + r] * task(t, 6u + c);
            }
            h[9u + r] = b[r] * d.x + b[3u + r] * d.y + b[6u + r] * d.z;
        }
        var cells = 0u;
        let cell = floor((vec3<f32>(h[9], h[10], h[11]) - place.origin) / place.voxel);
        if (all(cell >= vec3<f32>(0.0)) && all(cell < vec3<f32>(place.dims))) {
            let c = vec3<u32>(cell);
            let slot = tables[c.x + place.dims.x * (c.y + place.dims.y * c.z)];
            if (slot != 0xffffffffu) {
                let zt = vec3<f32>(h[2], h[5], h[8]);
                let norm = sqrt(dot3(zt, zt));
                let pixel = ang2pix_ring(place.nside, zt.z / norm, atan2_f32(zt.y, zt.x));
                let x = vec3<f32>(h[0], h[3], h[6]);
                let roll = roll_about(x, zt / norm, pixel_frame(pixel, 0u), pixel_frame(pixel, 1u), pixel_frame(pixel, 2u));
                let rolls = i32(place.rolls);
                let bin = u32(modulo(i32(floor((roll + 0.5 * TAU) / TAU * f32(rolls))), rolls));
                let bit = pixel * place.rolls + bin;
                let word = tables[place.bits_at + slot * place.words + bit / 32u];
                reached += (word >> (bit % 32u)) & 1u;
                cells = tables[place.reached_at + slot];
            }
        }
        let sum = low + cells;
        high += u32(sum < low);
        low = sum;
        fewest = min(fewest, cells);
    }
    let o = 4u * i;
    tallies[o] = reached;
    tallies[o + 1u] = low;
    tallies[o + 2u] = high;
    tallies[o + 3u] = fewest;
}
