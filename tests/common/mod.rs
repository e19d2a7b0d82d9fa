//! Shared test helpers: proptest strategies, a seeded generator, random chains. The crate's own
//! tests of its private kernels take them too (`crate::testing`, this folder).
#![allow(dead_code)]

pub mod bodies;
pub mod dynamics;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod npy;
pub mod strategies;
pub mod trees;
pub mod urdf_product;

use nalgebra::Vector3;
use screwbatch::lie::{Pose, SpatialInertia, Twist};
use screwbatch::model::{Chain, Joint, JointKind, Limits};

/// SplitMix64: a tiny seeded generator, so that every test prints the seed it drew.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// A generator with a fixed seed per test (the FNV-1a hash of its name), or
    /// `SCREWBATCH_TEST_SEED` to draw other batches; the seed is printed for replay. Fixed, so
    /// that a run that fails fails again, and CI is not a lottery.
    pub fn fresh(test: &str) -> Self {
        let named = test
            .bytes()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
        let seed = std::env::var("SCREWBATCH_TEST_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(named);
        eprintln!("{test}: seed {seed} (replay with SCREWBATCH_TEST_SEED={seed})");
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn vector(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(self.uniform(-scale, scale), self.uniform(-scale, scale), self.uniform(-scale, scale))
    }
    pub fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = self.vector(1.0);
            if v.norm() > 0.1 && v.norm() <= 1.0 {
                return v.normalize();
            }
        }
    }
    pub fn pose(&mut self, reach: f64) -> Pose {
        Pose::exp(&Twist::new(self.unit_vector() * self.uniform(0.0, 3.1), self.vector(reach)))
    }
    /// A physical inertia: 0.2–3 kg, centre of mass within 0.1 m, principal moments from
    /// second moments of a mass distribution (so the triangle inequality holds), rotated.
    pub fn inertia(&mut self) -> SpatialInertia {
        let m = self.uniform(0.2, 3.0);
        let [a, b, d] = [self.uniform(0.001, 0.02), self.uniform(0.001, 0.02), self.uniform(0.001, 0.02)];
        let r = self.pose(0.0).r;
        SpatialInertia::from_second_moments(m, self.vector(0.1), [a, b, d], &r).expect("physical")
    }
    /// A configuration uniformly within the chain's limits (±π where there are none).
    pub fn configuration(&mut self, chain: &Chain) -> Vec<f64> {
        chain.sampling_limits().unwrap().iter().map(|l| self.uniform(l.lower, l.upper)).collect()
    }
}

/// A random chain of `n` joints: random axes through points within 0.3 m, revolute and
/// prismatic mixed, random home poses, random physical link inertias. Its reach stays near 1 m
/// for the f32 tolerances.
pub fn random_chain(rng: &mut Rng, n: usize) -> Chain {
    let mut joints = Vec::new();
    let (mut screws, mut homes) = (Vec::new(), Vec::new());
    let step = 1.0 / n as f64;
    for i in 0..n {
        let prismatic = rng.below(4) == 0;
        let point = rng.vector(0.3) + Vector3::new(0.0, 0.0, i as f64 * step);
        let axis = rng.unit_vector();
        let (kind, screw, limits) = if prismatic {
            (JointKind::Prismatic, Twist::prismatic(&axis), Limits { lower: -step, upper: step })
        } else {
            (JointKind::Revolute, Twist::revolute(&axis, &point), Limits { lower: -3.1, upper: 3.1 })
        };
        joints.push(Joint::new(&format!("j{i}"), kind, Some(limits), &format!("l{i}")));
        screws.push(screw);
        homes.push(Pose::new(rng.pose(0.1).r, point));
    }
    let home = Pose::new(rng.pose(0.1).r, rng.vector(0.3) + Vector3::new(0.0, 0.0, 1.0));
    Chain::new(
        format!("random{n}"),
        "base".into(),
        "tip".into(),
        joints,
        screws,
        homes,
        home,
        (0..n).map(|_| rng.inertia()).collect(),
    )
}

/// `chain` with link `k` made massless (nothing of mass moves with joint `k` where `k` is the
/// last, and forward dynamics must refuse it).
pub fn without_mass(chain: &Chain, k: usize) -> Chain {
    let mut inertias = chain.link_inertias().to_vec();
    inertias[k] = SpatialInertia::zero();
    Chain::new(
        chain.name().into(),
        chain.base_link().into(),
        chain.tip_link().into(),
        chain.joints().to_vec(),
        chain.space_screws().to_vec(),
        chain.link_homes().to_vec(),
        *chain.home(),
        inertias,
    )
}

/// [`random_chain`] with every revolute joint made helical, of pitch up to ±0.1 m/rad (`v` gains
/// `h ω`): the kernels' factored form turns and slides at once there, which URDF chains never
/// ask of it.
pub fn helical_chain(rng: &mut Rng, n: usize) -> Chain {
    let base = random_chain(rng, n);
    let screws = base
        .space_screws()
        .iter()
        .map(|s| if s.w.norm() > 0.0 { Twist::new(s.w, s.v + s.w * rng.uniform(-0.1, 0.1)) } else { *s })
        .collect();
    Chain::new(
        format!("helical{n}"),
        "base".into(),
        "tip".into(),
        base.joints().to_vec(),
        screws,
        base.link_homes().to_vec(),
        *base.home(),
        base.link_inertias().to_vec(),
    )
}

/// `n` random contacts of `k` unit wrenches each, `(n, k, 6)`.
pub fn unit_wrench_bases(rng: &mut Rng, n: usize, k: usize) -> screwbatch::batch::WrenchBases {
    let data = (0..n * k)
        .flat_map(|_| {
            let w: Vec<f64> = (0..6).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            w.into_iter().map(move |x| x / norm)
        })
        .collect();
    screwbatch::batch::WrenchBases::new(data, k).unwrap()
}

/// The largest of some errors, NaN counted as infinite: `f64::max`, and nalgebra's `max` and
/// `amax` built on it, pass over NaN, so that a NaN result would pass every tolerance.
pub fn worst(errors: impl IntoIterator<Item = f64>) -> f64 {
    errors.into_iter().map(|d| if d.is_nan() { f64::INFINITY } else { d }).fold(0.0, f64::max)
}

/// `n` configurations: the zero configuration, every joint at its lower and at its upper limit,
/// then uniform within limits.
pub fn batch(rng: &mut Rng, chain: &Chain, n: usize) -> Vec<f64> {
    let limits = chain.sampling_limits().unwrap();
    let edges = [
        vec![0.0; chain.dof()],
        limits.iter().map(|l| l.lower).collect(),
        limits.iter().map(|l| l.upper).collect(),
    ];
    edges.into_iter().chain(std::iter::repeat_with(|| rng.configuration(chain))).take(n).flatten().collect()
}

/// The largest absolute entry of a matrix (a difference), NaN counted as infinite ([`worst`]).
pub fn amax<'a>(entries: impl IntoIterator<Item = &'a f64>) -> f64 {
    worst(entries.into_iter().map(|x| x.abs()))
}

/// The largest absolute entry of a difference. NaN (an unwritten, poisoned entry) counts as
/// infinite, so that it fails every tolerance.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    worst(a.iter().zip(b).map(|(x, y)| (x - y).abs()))
}

/// A test data file under `tests/data/` (the shared robots, copied there).
pub fn shared(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(path)
}
