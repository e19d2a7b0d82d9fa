//! Counter-based samplers: each sample is a pure function of `(seed, index, dimension)`, so
//! that the CPU and the GPU (`shaders/common/rng.wgsl`) draw the same numbers without sharing
//! state, and a chunk of a stream can start anywhere. The bottom layer: the studies, the IK
//! seeds and the random rigid bodies all draw from here (`model::configurations` turns the
//! numbers into configurations of a chain).
//!
//! ```
//! use screwbatch::sampling::{random_bits, seed_word, unit};
//! let u = unit(random_bits(seed_word(7), 0, 0));
//! assert!((0.0..1.0).contains(&u));
//! assert_eq!(u, unit(random_bits(seed_word(7), 0, 0)), "a pure function of (seed, index, dim)");
//! ```

/// The 32-bit word that the samplers take from a 64-bit seed: `seed ^ (seed >> 32)`, truncated.
pub fn seed_word(seed: u64) -> u32 {
    (seed ^ (seed >> 32)) as u32
}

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

/// Which sequence a study samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampler {
    /// Independent uniform samples from the counter-based hash.
    Random,
    /// Sobol's sequence (Joe–Kuo direction numbers), Owen-scrambled per dimension by Burley's
    /// hash (2020), so that every seed gives a different, equally stratified net.
    Sobol,
}

impl Sampler {
    pub const ALL: [Sampler; 2] = [Sampler::Random, Sampler::Sobol];

    /// As the command line, Python and the summaries spell it.
    ///
    /// ```
    /// use screwbatch::sampling::Sampler;
    /// assert_eq!(Sampler::ALL.map(Sampler::name), ["random", "sobol"]);
    /// assert_eq!("sobol".parse::<Sampler>()?, Sampler::Sobol);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Sampler::Random => "random",
            Sampler::Sobol => "sobol",
        }
    }

    pub fn code(self) -> u32 {
        match self {
            Sampler::Random => 0,
            Sampler::Sobol => 1,
        }
    }
}

crate::names::named!(Sampler, "samplers", "sampler");

/// Joe and Kuo's primitive polynomials and initial direction numbers (new-joe-kuo-6.21201) for
/// dimensions 2 to 16: `(s, a, m_1 … m_s)`. Dimension 1 is the van der Corput sequence.
const JOE_KUO: [(u32, u32, &[u32]); 15] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
];

/// The most dimensions (joints) the Sobol sampler has direction numbers for.
pub const SOBOL_MAX_DIMS: usize = JOE_KUO.len() + 1;

/// The 32 direction numbers `V_k = m_k 2^(32−k)` of each dimension, for `dims` dimensions.
pub fn sobol_directions(dims: usize) -> Vec<[u32; 32]> {
    assert!(dims <= SOBOL_MAX_DIMS, "Sobol directions exist for {SOBOL_MAX_DIMS} dimensions");
    (0..dims)
        .map(|d| {
            let mut v = [0u32; 32];
            if d == 0 {
                for (k, vk) in v.iter_mut().enumerate() {
                    *vk = 1 << (31 - k);
                }
                return v;
            }
            let (s, a, m) = JOE_KUO[d - 1];
            let s = s as usize;
            for k in 0..32 {
                v[k] = if k < s {
                    m[k] << (31 - k)
                } else {
                    // V_k = V_{k−s} ⊕ (V_{k−s} >> s) ⊕ ⊕_{i=1}^{s−1} a_i V_{k−i}.
                    let mut x = v[k - s] ^ (v[k - s] >> s);
                    for i in 1..s {
                        if (a >> (s - 1 - i)) & 1 == 1 {
                            x ^= v[k - i];
                        }
                    }
                    x
                };
            }
            v
        })
        .collect()
}

/// The `index`-th Sobol point's coordinate in one dimension, as 32 bits.
pub fn sobol_bits(directions: &[u32; 32], index: u32) -> u32 {
    (0..32).filter(|k| (index >> k) & 1 == 1).fold(0, |x, k| x ^ directions[k])
}

/// Burley's hash-based Owen scrambling (2020): a nested uniform scramble of the bits, keyed by
/// `seed`. The WGSL twin is `owen_scramble` in `rng.wgsl`.
pub fn owen_scramble(bits: u32, seed: u32) -> u32 {
    let mut x = bits.reverse_bits();
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x.reverse_bits()
}

/// 32 bits of sample `index` in dimension `dim`, by the chosen sampler.
pub fn sample_bits(sampler: Sampler, directions: &[[u32; 32]], seed: u32, index: u32, dim: u32) -> u32 {
    match sampler {
        Sampler::Random => random_bits(seed, index, dim),
        Sampler::Sobol => {
            owen_scramble(sobol_bits(&directions[dim as usize], index), pcg_hash(seed ^ pcg_hash(dim)))
        }
    }
}

/// A uniform number in [0, 1) with 24 bits, exact in f32 as in f64.
pub fn unit(bits: u32) -> f64 {
    f64::from(bits >> 8) * (1.0 / 16_777_216.0)
}

#[cfg(test)]
mod tests {
    use super::{JOE_KUO, SOBOL_MAX_DIMS, sobol_directions};

    /// The direction numbers in Bratley and Fox's form (ACM TOMS 14, 1988), `V_k = m_k 2^(32−k)`
    /// with `m_k = 2 a_1 m_{k−1} ⊕ 2² a_2 m_{k−2} ⊕ … ⊕ 2^(s−1) a_(s−1) m_(k−s+1) ⊕ 2^s m_(k−s)
    /// ⊕ m_(k−s)`, `a`'s binary digits `a_1 … a_(s−1)` from the most significant. By hand:
    /// dimension 3 (`s = 2, a = 1, m = 1, 3`) goes on 3, 9, 29; dimension 6 (`s = 4, a = 1, m
    /// = 1, 1, 3, 3`: `a_3 = 1`) has `m_5 = 8·1 ⊕ 16 ⊕ 1 = 25`, and dimension 7 (`s = 4, a = 4,
    /// m = 1, 3, 5, 13`: `a_1 = 1`) `m_5 = 2·13 ⊕ 16 ⊕ 1 = 11`.
    #[test]
    fn direction_numbers_follow_bratley_and_fox() {
        let directions = sobol_directions(SOBOL_MAX_DIMS);
        let m_of =
            |d: usize| -> Vec<u64> { (0..32).map(|k| u64::from(directions[d][k] >> (31 - k))).collect() };
        assert_eq!(m_of(0), vec![1; 32], "van der Corput: V_k = 2^(32−k)");
        assert_eq!(m_of(2)[..5], [1, 3, 3, 9, 29]);
        assert_eq!((m_of(5)[4], m_of(6)[4]), (25, 11));
        for (d, &(s, a, initial)) in JOE_KUO.iter().enumerate() {
            let s = s as usize;
            let mut m: Vec<u64> = initial.iter().map(|&x| u64::from(x)).collect();
            for k in s..32 {
                let mut x = (m[k - s] << s) ^ m[k - s];
                for i in (1..s).filter(|i| (a >> (s - 1 - i)) & 1 == 1) {
                    x ^= m[k - i] << i;
                }
                m.push(x);
            }
            assert_eq!(m_of(d + 1), m, "dimension {}", d + 2);
        }
    }
}
