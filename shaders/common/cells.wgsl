// The capability map's orientation cell in f32 (src/kinematics/capability/orientations.rs is its
// f64 definition): the HEALPix pixel of the tool's z, and the roll of its x about it. Shared by
// the capability kernel (workspace.wgsl) and the placement kernel (placement.wgsl), and twinned
// operation for operation by src/fast/capability.rs.

const TAU: f32 = 6.283185307179586;

fn modulo(a: i32, m: i32) -> i32 {
    return ((a % m) + m) % m;
}

// ang2pix_ring of the HEALPix library (Górski et al. 2005).
fn ang2pix_ring(nside: u32, z: f32, phi: f32) -> u32 {
    let n = i32(nside);
    let za = min(abs(z), 1.0);
    var p = phi % TAU;
    if (p < 0.0) { p += TAU; }
    let tt = p / (0.25 * TAU);
    if (za <= 2.0 / 3.0) {
        let t1 = f32(n) * (0.5 + tt);
        let t2 = f32(n) * z * 0.75;
        let jp = i32(floor(t1 - t2));
        let jm = i32(floor(t1 + t2));
        let ir = n + 1 + jp - jm;
        let kshift = 1 - (ir & 1);
        let ip = modulo((jp + jm - n + kshift + 1) >> 1u, 4 * n);
        return u32(2 * n * (n - 1) + (ir - 1) * 4 * n + ip);
    }
    let tp = tt - floor(tt);
    let tmp = f32(n) * sqrt(3.0 * (1.0 - za));
    let jp = i32(floor(tp * tmp));
    let jm = i32(floor((1.0 - tp) * tmp));
    let ir = min(jp + jm + 1, n);
    let ip = modulo(i32(floor(tt * f32(ir))), 4 * ir);
    if (z > 0.0) { return u32(2 * ir * (ir - 1) + ip); }
    return u32(12 * n * n - 2 * ir * (ir + 1) + ip);
}

// a · b, summed x first.
fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

// The roll of the tool's x about its unit z `d`, from the pixel's frame (e_θ, e_φ, centre)
// carried onto d by the shortest rotation; every sum written out, the arctangent ours
// (common/trig.wgsl).
fn roll_about(x: vec3<f32>, d: vec3<f32>, e_theta: vec3<f32>, e_phi: vec3<f32>, centre: vec3<f32>) -> f32 {
    let k = dot3(x, centre) / (1.0 + dot3(centre, d));
    return atan2_f32(dot3(x, e_phi) - k * dot3(e_phi, d), dot3(x, e_theta) - k * dot3(e_theta, d));
}
