// Counter-based sampling, the WGSL twin of src/studies/sampling.rs: each sample is a pure
// function of (seed, index, dimension).

// The PCG output hash (Jarzynski & Olano 2020).
fn pcg_hash(x: u32) -> u32 {
    let state = x * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn random_bits(seed: u32, index: u32, dim: u32) -> u32 {
    return pcg_hash(pcg_hash(pcg_hash(seed ^ 0x9E3779B9u) + index) ^ (dim * 0x85EBCA6Bu));
}

// Burley's hash-based Owen scrambling (2020).
fn owen_scramble(bits: u32, seed: u32) -> u32 {
    var x = reverseBits(bits);
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return reverseBits(x);
}

// A uniform number in [0, 1) from the top 24 bits: exact in f32.
fn unit_of(bits: u32) -> f32 {
    return f32(bits >> 8u) * (1.0 / 16777216.0);
}
