//! What the crate's own tests of its private kernels share, as `tests/common/` does for the
//! integration tests (whose twins these are, drawing the same seeds): a seeded generator, random
//! chains, batches that start at the joints' edges, a difference that counts NaN as infinite,
//! and the test GPU context.

use nalgebra::Vector3;

use crate::lie::{Pose, SpatialInertia, Twist};
use crate::model::{Chain, Joint, JointKind, Limits};

/// SplitMix64, seeded per test as `tests/common`'s `Rng` is (the FNV-1a hash of its name, or
/// `SCREWBATCH_TEST_SEED`), the seed printed for replay.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn fresh(test: &str) -> Self {
        let named = test
            .bytes()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
        let seed = std::env::var("SCREWBATCH_TEST_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(named);
        eprintln!("{test}: seed {seed} (replay with SCREWBATCH_TEST_SEED={seed})");
        Self(seed)
    }
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    pub(crate) fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub(crate) fn vector(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(self.uniform(-scale, scale), self.uniform(-scale, scale), self.uniform(-scale, scale))
    }
    pub(crate) fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = self.vector(1.0);
            if v.norm() > 0.1 && v.norm() <= 1.0 {
                return v.normalize();
            }
        }
    }
    pub(crate) fn pose(&mut self, reach: f64) -> Pose {
        Pose::exp(&Twist::new(self.unit_vector() * self.uniform(0.0, 3.1), self.vector(reach)))
    }
    /// A physical inertia: 0.2–3 kg, centre of mass within 0.1 m, principal moments from
    /// second moments of a mass distribution, rotated.
    pub(crate) fn inertia(&mut self) -> SpatialInertia {
        let m = self.uniform(0.2, 3.0);
        let [a, b, d] = [self.uniform(0.001, 0.02), self.uniform(0.001, 0.02), self.uniform(0.001, 0.02)];
        let r = self.pose(0.0).r;
        SpatialInertia::from_second_moments(m, self.vector(0.1), [a, b, d], &r).expect("physical")
    }
    /// A configuration uniformly within the chain's limits (±π where there are none).
    pub(crate) fn configuration(&mut self, chain: &Chain) -> Vec<f64> {
        chain.sampling_limits().unwrap().iter().map(|l| self.uniform(l.lower, l.upper)).collect()
    }
}

/// A random chain of `n` joints, as `tests/common`'s `random_chain` draws it: random axes through
/// points within 0.3 m, revolute and prismatic mixed, random home poses and link inertias, a reach
/// near 1 m.
pub(crate) fn random_chain(rng: &mut Rng, n: usize) -> Chain {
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

/// [`random_chain`] with every revolute joint made helical, of pitch up to ±0.1 m/rad.
pub(crate) fn helical_chain(rng: &mut Rng, n: usize) -> Chain {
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

/// `n` configurations: the zero configuration, every joint at its lower and at its upper limit,
/// then uniform within limits.
pub(crate) fn batch(rng: &mut Rng, chain: &Chain, n: usize) -> Vec<f64> {
    let limits = chain.sampling_limits().unwrap();
    let edges = [
        vec![0.0; chain.dof()],
        limits.iter().map(|l| l.lower).collect(),
        limits.iter().map(|l| l.upper).collect(),
    ];
    edges.into_iter().chain(std::iter::repeat_with(|| rng.configuration(chain))).take(n).flatten().collect()
}

/// The largest absolute entry of a difference, NaN (an unwritten, poisoned entry) counted as
/// infinite, so that it fails every tolerance.
pub(crate) fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .map(|d| if d.is_nan() { f64::INFINITY } else { d })
        .fold(0.0, f64::max)
}

/// The test GPU context, as `tests/common/gpu.rs` opens it: the software adapter unless
/// `SCREWBATCH_TEST_ADAPTER` names another, outputs poisoned with NaN. A missing adapter fails
/// the test unless `SCREWBATCH_TEST_SKIP_GPU=1` (then it is skipped, and says so); with
/// `CI=true` it fails regardless.
#[cfg(feature = "gpu")]
pub(crate) mod gpu {
    use std::sync::OnceLock;

    use crate::gpu::{GpuContext, GpuOptions};

    /// A new context, for a test that changes its settings.
    pub(crate) fn new_context() -> Option<GpuContext> {
        let adapter = std::env::var("SCREWBATCH_TEST_ADAPTER").ok().filter(|s| !s.is_empty());
        match GpuContext::new(&GpuOptions { fallback: adapter.is_none(), adapter, power: None }) {
            Ok(mut ctx) => {
                ctx.set_poison_outputs(true);
                Some(ctx)
            }
            Err(e) => {
                let what = format!("no GPU adapter ({e})");
                if std::env::var("CI").as_deref() == Ok("true") {
                    panic!("CI=true and {what}: the GPU tests must run here");
                }
                if std::env::var("SCREWBATCH_TEST_SKIP_GPU").as_deref() != Ok("1") {
                    panic!(
                        "{what}: install mesa-vulkan-drivers for lavapipe, or set SCREWBATCH_TEST_SKIP_GPU=1 to skip the GPU tests"
                    );
                }
                eprintln!("SKIPPED (SCREWBATCH_TEST_SKIP_GPU=1): {what}");
                None
            }
        }
    }

    /// The context shared by the crate's tests.
    pub(crate) fn context() -> Option<&'static GpuContext> {
        static CTX: OnceLock<Option<GpuContext>> = OnceLock::new();
        CTX.get_or_init(|| {
            let ctx = new_context();
            if let Some(c) = &ctx {
                eprintln!("GPU tests on: {}", c.adapter().line());
            }
            ctx
        })
        .as_ref()
    }

    /// Whether `ctx` computes in f64; without `SHADER_F64` the test fails, unless
    /// `SCREWBATCH_TEST_F64_OPTIONAL=1` says that this adapter is known to lack it.
    pub(crate) fn has_f64(ctx: &GpuContext) -> bool {
        if ctx.supports_f64() {
            return true;
        }
        let name = &ctx.adapter().name;
        if std::env::var("SCREWBATCH_TEST_F64_OPTIONAL").as_deref() != Ok("1") {
            panic!(
                "the adapter '{name}' lacks SHADER_F64, so the f64 checks cannot run: use lavapipe (mesa-vulkan-drivers), or set SCREWBATCH_TEST_F64_OPTIONAL=1 to skip them"
            );
        }
        eprintln!("SKIPPED (f64, SCREWBATCH_TEST_F64_OPTIONAL=1): the adapter '{name}' lacks SHADER_F64");
        false
    }

    /// The precisions to check on `ctx`, each with its pose and Jacobian tolerances (those of
    /// `tests/gpu_kernels.rs`: f32 5e-6 and 1e-5, f64 1e-12).
    pub(crate) fn precisions(ctx: &GpuContext) -> Vec<(crate::layout::Precision, f64, f64)> {
        let mut p = vec![(crate::layout::Precision::F32, 5e-6, 1e-5)];
        if has_f64(ctx) {
            p.push((crate::layout::Precision::F64, 1e-12, 1e-12));
        }
        p
    }
}
