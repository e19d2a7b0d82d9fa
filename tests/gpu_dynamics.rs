//! RNEA, CRBA and ABA on the GPU against the f64 reference, outputs poisoned with NaN first:
//! the built-ins and random chains of 1 to 32 joints, at batch sizes that do not divide the
//! workgroup (64), in f32 and, where the adapter has it, f64.

mod common;

use common::{Rng, dynamics, random_chain, without_mass};
use nalgebra::Vector3;
use screwbatch::dynamics::{Algorithm, Batch, STANDARD_GRAVITY};
use screwbatch::gpu::{self, GpuDynamics, Precision};
use screwbatch::model::{self, Chain};

fn check(ctx: &screwbatch::gpu::GpuContext, chain: &Chain, n: usize, rng: &mut Rng, precision: Precision) {
    let g = Vector3::from(STANDARD_GRAVITY);
    let gd = GpuDynamics::new(ctx, chain, &g, precision).unwrap();
    let errors =
        dynamics::errors(chain, n, rng, |algo, batch| gpu::dynamics::run(ctx, &gd, algo, batch).unwrap());
    for (algo, err) in errors {
        let tol = match precision {
            Precision::F64 => dynamics::TOL_F64,
            Precision::F32 => dynamics::tolerance_f32(algo, chain.dof()),
        };
        eprintln!(
            "{} {} {} × {n}: relative error {err:.2e} (tolerance {tol:.0e})",
            chain.name(),
            algo.name(),
            precision.name()
        );
        assert!(err <= tol, "{} {}: {err} > {tol}", chain.name(), algo.name());
    }
}

#[test]
fn builtins_at_awkward_sizes() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_dynamics_builtins");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        for n in [1, 63, 65, 1000] {
            check(ctx, &chain, n, &mut rng, Precision::F32);
        }
        if common::gpu::has_f64(ctx) {
            check(ctx, &chain, 129, &mut rng, Precision::F64);
        }
    }
}

/// In f64, the GPU's forward dynamics solves the GPU's own equation of motion, `M q̈ + b = τ`
/// with `M` from its CRBA and `b = rnea(q, q̇, 0)` from its RNEA, on every built-in: the residual
/// of each row against the terms it sums (`|τ| + |b| + Σ |M_jk q̈_k|`, whose rounding bounds both
/// the kernels' and this check's) within 1e-13, some 450 f64 roundings (2.2e-16) of them
/// (measured ≤ 1.9e-15; the unprojected inertia in place of I^a in the wrench a link shows its
/// parent gives 2.8e-2). Against the reference's `M` and `b` the same q̈ leaves 2.3e-12 of the
/// torques on the UR5e: the two `M`s differ by 5e-15 (rounding in two formulations), and random
/// torques on its light wrist drive q̈ to 2e5 rad/s², which multiplies that difference.
#[test]
fn f64_aba_solves_its_own_crba_and_rnea() {
    let Some(ctx) = common::gpu::context() else { return };
    if !common::gpu::has_f64(ctx) {
        return;
    }
    let mut rng = Rng::fresh("gpu_dynamics_own_equation");
    let g = Vector3::from(STANDARD_GRAVITY);
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        let (dof, n) = (chain.dof(), 129);
        let gd = GpuDynamics::new(ctx, &chain, &g, Precision::F64).unwrap();
        let (q, qd, _, tau) = dynamics::states(&mut rng, &chain, n);
        let zero = vec![0.0; q.len()];
        let run = |algo, x: &[f64]| {
            gpu::dynamics::run(ctx, &gd, algo, &Batch { q: &q, qd: &qd, qdd_or_tau: x }).unwrap()
        };
        let (qdd, m, bias) =
            (run(Algorithm::Aba, &tau), run(Algorithm::Crba, &zero), run(Algorithm::Rnea, &zero));
        let mut errors = Vec::with_capacity(n * dof);
        for i in 0..n {
            let (m, qdd) = (&m[i * dof * dof..(i + 1) * dof * dof], &qdd[i * dof..(i + 1) * dof]);
            for j in 0..dof {
                let terms = (0..dof).map(|k| m[j * dof + k] * qdd[k]);
                let (sum, size) = terms.fold((0.0, 0.0), |(s, a), x: f64| (s + x, a + x.abs()));
                let (t, b) = (tau[i * dof + j], bias[i * dof + j]);
                errors.push((sum + b - t).abs() / (1.0 + t.abs() + b.abs() + size));
            }
        }
        let worst = common::worst(errors);
        eprintln!("{name}: |M q̈ + b − τ| over the terms in play = {worst:.1e} in f64 (tolerance 1e-13)");
        assert!(worst <= 1e-13, "{name}: {worst:e}");
    }
}

#[test]
fn random_chains_of_1_to_32_joints() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_dynamics_random");
    // Lavapipe compiles the unrolled kernels in 0.4 s at 7 joints, 1.6 s at 16 and 42 s at 32
    // (in loops, 32 joints had taken 175 s).
    for dof in [1, 2, 3, 6, 7, 9, 16, 32] {
        let chain = random_chain(&mut rng, dof);
        let start = std::time::Instant::now();
        check(ctx, &chain, 130, &mut rng, Precision::F32);
        eprintln!("{dof} joints: {:.1} s with compilation", start.elapsed().as_secs_f64());
        if common::gpu::has_f64(ctx) && dof <= 9 {
            check(ctx, &chain, 67, &mut rng, Precision::F64);
        }
    }
}

/// q, q̇ and q̈ or τ are put side by side only on their way into the upload, by tasks of 4096
/// rows (`write_rows`, gpu/buffers/convert.rs) within chunks, here of 5000 items: a batch of
/// more than two tasks, whose chunk and task boundaries fall apart, against the reference.
#[test]
fn rows_put_side_by_side_across_tasks_and_chunks() {
    let Some(mut ctx) = common::gpu::new_context() else { return };
    ctx.set_max_chunk_items(Some(5_000));
    let mut rng = Rng::fresh("gpu_dynamics_side_by_side");
    let chain = model::load("panda", None).unwrap();
    check(&ctx, &chain, 2 * 4096 + 1 + rng.below(64), &mut rng, Precision::F32);
}

/// ABA divides by each joint's articulated inertia: with nothing of mass past the last joint it
/// is refused, naming that joint, while RNEA and CRBA, which divide by nothing, still run; a
/// massless first link, with mass beyond it, is solved as the reference solves it.
#[test]
fn aba_refuses_a_massless_tip_and_solves_a_massless_root() {
    let Some(ctx) = common::gpu::context() else { return };
    let g = Vector3::from(STANDARD_GRAVITY);
    let mut rng = Rng::fresh("gpu_dynamics_massless");
    let arm = random_chain(&mut rng, 3);
    let light_tip = without_mass(&arm, 2);
    let gd = GpuDynamics::new(ctx, &light_tip, &g, Precision::F32).unwrap();
    let q = rng.configuration(&light_tip);
    let batch = Batch { q: &q, qd: &[0.0; 3], qdd_or_tau: &[1.0; 3] };
    let e = gpu::dynamics::run(ctx, &gd, Algorithm::Aba, &batch).unwrap_err().to_string();
    assert!(e.contains("mass") && e.contains("j2"), "{e}");
    for algo in [Algorithm::Rnea, Algorithm::Crba] {
        let out = gpu::dynamics::run(ctx, &gd, algo, &batch).unwrap();
        assert!(out.iter().all(|x| x.is_finite()), "{}: {out:?}", algo.name());
    }
    check(ctx, &without_mass(&arm, 0), 65, &mut rng, Precision::F32);
}

#[test]
fn bad_batches_are_refused_and_empty_ones_are_empty() {
    let Some(ctx) = common::gpu::context() else { return };
    let chain = model::load("panda", None).unwrap();
    let g = Vector3::from(STANDARD_GRAVITY);
    let gd = GpuDynamics::new(ctx, &chain, &g, Precision::F32).unwrap();
    let empty: Batch = Batch { q: &[], qd: &[], qdd_or_tau: &[] };
    assert!(gpu::dynamics::run(ctx, &gd, Algorithm::Rnea, &empty).unwrap().is_empty());
    let q = vec![0.1; 14];
    let mut qd = vec![0.0; 14];
    qd[9] = f64::NAN;
    let e = gpu::dynamics::run(ctx, &gd, Algorithm::Rnea, &Batch { q: &q, qd: &qd, qdd_or_tau: &[0.0; 14] })
        .unwrap_err();
    assert!(e.to_string().contains("row 1") && e.to_string().contains("panda_joint3"), "{e}");
    let e =
        gpu::dynamics::run(ctx, &gd, Algorithm::Aba, &Batch { q: &q, qd: &[0.0; 14], qdd_or_tau: &[0.0; 7] })
            .unwrap_err();
    assert!(e.to_string().contains("τ"), "{e}");
}

/// The input read as texels and the u64-paired loads (on lavapipe) give the bits that the
/// scalar loads give, for RNEA, CRBA and ABA, over items whose rows start at odd and at even
/// scalars and a batch that ends on a part-filled workgroup (`modes_give_the_plain_bits`).
#[test]
fn texels_and_u64_pairs_give_the_scalar_loads_bits() {
    let Some(ctx) = common::gpu::new_context() else { return };
    let mut ctx = std::sync::Arc::new(ctx);
    let mut rng = Rng::fresh("gpu_dynamics_u64_pairs");
    let chain = model::load("panda", None).unwrap();
    let n = 1_000 + rng.below(64);
    let (q, qd, qdd, tau) = dynamics::states(&mut rng, &chain, n);
    let g = Vector3::from(STANDARD_GRAVITY);
    common::gpu::modes_give_the_plain_bits(&mut ctx, |ctx| {
        let gd = GpuDynamics::new(ctx, &chain, &g, Precision::F32).unwrap();
        [(Algorithm::Rnea, &qdd), (Algorithm::Crba, &qdd), (Algorithm::Aba, &tau)]
            .map(|(algo, x)| {
                gpu::dynamics::run(ctx, &gd, algo, &Batch { q: &q, qd: &qd, qdd_or_tau: x }).unwrap()
            })
            .to_vec()
    });
}
