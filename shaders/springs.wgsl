// A geometric spring's energy and wrench at each relative pose H_i^j: the twin of
// src/fast/springs.rs, in its form of eq. (3.15) (A = G_o R, C = G_c R, q = Rᵀ p, s = 2 as(C)):
//   V = ¼ (pᵀ K_t p + qᵀ K_t q) + ½ tr K_o − tr A + s·q
//   m = −2 as(A) + ½ q × K_t q + Cᵀ q − tr(C) q
//   f = −½ (Rᵀ K_t p + K_t q) − s
// Input per item (16): the pose, a row-major 4x4. Output per item (7): V, then the wrench (m, f)
// that the spring applies to body i, in frame i.

// The spring (gpu::springs::SpringConstants): G_o, G_c and K_t by rows (w unused), and ½ tr K_o.
struct SpringConstants {
    g_o: array<vec4<real>, 3>,
    g_c: array<vec4<real>, 3>,
    k_t: array<vec4<real>, 3>,
    half_trace_k_o: vec4<real>,
}

@group(0) @binding(1) var<uniform> constants: SpringConstants;

fn by_rows(m: array<vec4<real>, 3>) -> mat3x3<real> {
    return transpose(mat3x3<real>(m[0].xyz, m[1].xyz, m[2].xyz));
}

// 2 as(m) as a vector; m[c][r] is row r, column c.
fn twice_skew_part(m: mat3x3<real>) -> vec3<real> {
    return vec3<real>(m[1][2] - m[2][1], m[2][0] - m[0][2], m[0][1] - m[1][0]);
}

fn trace3(m: mat3x3<real>) -> real {
    return m[0][0] + m[1][1] + m[2][2];
}

@compute @workgroup_size(WORKGROUP)
fn spring_kernel(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) { return; }
    let at = 16u * i;
    let r = transpose(mat3x3<real>(
        vec3<real>(input[at], input[at + 1u], input[at + 2u]),
        vec3<real>(input[at + 4u], input[at + 5u], input[at + 6u]),
        vec3<real>(input[at + 8u], input[at + 9u], input[at + 10u])));
    let p = vec3<real>(input[at + 3u], input[at + 7u], input[at + 11u]);
    let k_t = by_rows(constants.k_t);
    let a = by_rows(constants.g_o) * r;
    let c = by_rows(constants.g_c) * r;
    let q = transpose(r) * p;
    let kp = k_t * p;
    let kq = k_t * q;
    let s = twice_skew_part(c);
    let energy = 0.25 * (dot(p, kp) + dot(q, kq)) + constants.half_trace_k_o.x - trace3(a) + dot(s, q);
    let m = 0.5 * cross(q, kq) - twice_skew_part(a) + transpose(c) * q - trace3(c) * q;
    let f = -0.5 * (transpose(r) * kp + kq) - s;
    let o = 7u * i;
    output[o] = energy;
    output[o + 1u] = m.x;
    output[o + 2u] = m.y;
    output[o + 3u] = m.z;
    output[o + 4u] = f.x;
    output[o + 5u] = f.y;
    output[o + 6u] = f.z;
}
