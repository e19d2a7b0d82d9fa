//! Configurations of a chain from the counter-based samplers of [`crate::sampling`]: each a pure
//! function of `(seed, index)`, as on the GPU.

use super::Chain;
use crate::sampling::{Sampler, sample_bits, seed_word, unit};

/// The configuration of sample `index`: uniform within the joint limits (±π where there are
/// none), `q = lower + (upper − lower) u`. A prismatic joint without limits is an error.
pub fn configuration(chain: &Chain, seed: u32, index: u32, out: &mut [f64]) -> crate::Result<()> {
    configuration_with(Sampler::Random, &[], &chain.sampling_limits()?, seed, index, out);
    Ok(())
}

/// [`configuration`] by any sampler (`directions` from [`crate::sampling::sobol_directions`] for Sobol).
pub fn configuration_with(
    sampler: Sampler,
    directions: &[[u32; 32]],
    limits: &[crate::model::Limits],
    seed: u32,
    index: u32,
    out: &mut [f64],
) {
    for (j, (l, q)) in limits.iter().zip(out.iter_mut()).enumerate() {
        let u = unit(sample_bits(sampler, directions, seed, index, j as u32));
        *q = l.lower + (l.upper - l.lower) * u;
    }
}

/// A stream of configurations, sample after sample.
pub struct Counter {
    seed: u32,
    next: u32,
}

impl Counter {
    pub fn new(seed: u64) -> Self {
        Self { seed: seed_word(seed), next: 0 }
    }

    /// The next `n` configurations, `dof` values each. A prismatic joint without limits is an
    /// error.
    pub fn configurations(&mut self, chain: &Chain, n: usize) -> crate::Result<Vec<f64>> {
        let dof = chain.dof();
        let limits = chain.sampling_limits()?;
        let mut q = vec![0.0; n * dof];
        for (k, row) in q.chunks_exact_mut(dof.max(1)).enumerate() {
            configuration_with(
                Sampler::Random,
                &[],
                &limits,
                self.seed,
                self.next.wrapping_add(k as u32),
                row,
            );
        }
        self.next = self.next.wrapping_add(n as u32);
        Ok(q)
    }
}
