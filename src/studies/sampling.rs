//! Counter-based sampling: each sample is a pure function of `(seed, index)`, so that the CPU
//! and the GPU (`shaders/common/rng.wgsl`) draw the same configurations without sharing state,
//! and a chunk of a stream can start anywhere.

use crate::model::Chain;

/// The PCG output hash of one 32-bit word (O'Neill; Jarzynski & Olano 2020, "Hash functions for
/// GPU rendering"). The WGSL twin is `pcg_hash` in `rng.wgsl`.
pub fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// 32 random bits for `(seed, index, dim)`: chained hashes of the three words.
pub fn random_bits(seed: u32, index: u32, dim: u32) -> u32 {
    pcg_hash(pcg_hash(pcg_hash(seed ^ 0x9E37_79B9).wrapping_add(index)) ^ dim.wrapping_mul(0x85EB_CA6B))
}

/// A uniform number in [0, 1) with 24 bits, exact in f32 as in f64.
pub fn unit(bits: u32) -> f64 {
    f64::from(bits >> 8) * (1.0 / 16_777_216.0)
}

/// The configuration of sample `index`: uniform within the joint limits (±π where there are
/// none).
pub fn configuration(chain: &Chain, seed: u32, index: u32, out: &mut [f64]) {
    for (j, (limits, q)) in chain.sampling_limits().iter().zip(out.iter_mut()).enumerate() {
        let u = unit(random_bits(seed, index, j as u32));
        *q = limits.lower + (limits.upper - limits.lower) * u;
    }
}

/// A stream of configurations, sample after sample.
pub struct Counter {
    seed: u32,
    next: u32,
}

impl Counter {
    pub fn new(seed: u64) -> Self {
        Self { seed: (seed ^ (seed >> 32)) as u32, next: 0 }
    }

    /// The next `n` configurations, `dof` values each.
    pub fn configurations(&mut self, chain: &Chain, n: usize) -> Vec<f64> {
        let dof = chain.dof();
        let mut q = vec![0.0; n * dof];
        for (k, row) in q.chunks_exact_mut(dof.max(1)).enumerate() {
            configuration(chain, self.seed, self.next.wrapping_add(k as u32), row);
        }
        self.next = self.next.wrapping_add(n as u32);
        q
    }
}
