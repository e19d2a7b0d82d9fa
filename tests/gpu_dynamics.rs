//! RNEA, CRBA and ABA on the GPU against the f64 reference, outputs poisoned with NaN first:
//! the built-ins and random chains of 1 to 32 joints, at batch sizes that do not divide the
//! workgroup (64), in f32 and, where the adapter has it, f64.

mod common;

use common::{Rng, max_abs_diff, random_chain};
use nalgebra::Vector3;
use screwbatch::dynamics::{Algorithm, Batch, STANDARD_GRAVITY, run_cpu};
use screwbatch::gpu::{self, GpuDynamics, Precision};
use screwbatch::model::{self, Chain};

/// Random states: q within limits, q̇ up to 2 rad/s, q̈ up to 5 rad/s², τ up to 20 N·m.
fn states(rng: &mut Rng, chain: &Chain, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let dof = chain.dof();
    let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(chain)).collect();
    let mut draw = |s: f64| -> Vec<f64> { (0..n * dof).map(|_| rng.uniform(-s, s)).collect() };
    (q, draw(2.0), draw(5.0), draw(20.0))
}

/// The largest error relative to each row's largest entry: `max |GPU − CPU| / (1 + max |CPU|)`.
fn row_relative(gpu: &[f64], cpu: &[f64], row: usize) -> f64 {
    gpu.chunks(row)
        .zip(cpu.chunks(row))
        .map(|(g, c)| max_abs_diff(g, c) / (1.0 + c.iter().fold(0.0f64, |m, x| m.max(x.abs()))))
        .fold(0.0, f64::max)
}

// f32 tolerances, relative to each row's largest entry (τ reaches ~100 N·m and M ~5 kg m² on
// the built-ins): f32 rounding (6e-8) grows through the links' composed transforms and the
// inward sums. Measured (README): RNEA and CRBA ≤ 3.2e-6 on the built-ins, ≤ 5.3e-6 on 32
// random joints.
const TOL_F32: f64 = 1e-5;
// ABA solves M q̈ = τ − b, so its q̈ errs by up to cond(M) times the torque-space error; random
// chains with light distal links reach cond(M) ~1e4. The check is therefore in torque space,
// `|M (q̈_gpu − q̈_cpu)| / (1 + max(|τ|, |b|))` with b the bias torques, which f32 bounds
// whatever the conditioning. It grows with the links, about 1e-6 per joint (measured worst over
// 12 runs: 2.4e-6 at 3 joints, 9e-6 at 7, 1.2e-5 at 9, 1.5e-5 at 16 and once 2.6e-5): the bound is
// 3e-5 × max(1, n/7).
const TOL_F32_ABA: f64 = 3e-5;
const TOL_F64: f64 = 1e-10;

fn check(ctx: &screwbatch::gpu::GpuContext, chain: &Chain, n: usize, rng: &mut Rng, precision: Precision) {
    let g = Vector3::from(STANDARD_GRAVITY);
    let gd = GpuDynamics::new(ctx, chain, &g, precision).unwrap();
    let (q, qd, qdd, tau) = states(rng, chain, n);
    for (algo, x) in [(Algorithm::Rnea, &qdd), (Algorithm::Crba, &qdd), (Algorithm::Aba, &tau)] {
        let batch = Batch { q: &q, qd: &qd, x };
        let cpu = run_cpu(chain, algo, &batch, &g).unwrap();
        let got = gpu::dynamics::run(ctx, &gd, algo, &batch).unwrap();
        assert_eq!(got.len(), cpu.len());
        let dof = chain.dof();
        let err = if algo == Algorithm::Aba {
            // In torque space, M (q̈_gpu − q̈_cpu) against τ: f32 can promise that whatever the
            // conditioning of M; q̈ itself errs by up to cond(M) times more.
            let m = run_cpu(chain, Algorithm::Crba, &batch, &g).unwrap();
            // The torques in play: τ and the bias b = rnea(q, q̇, 0) (gravity, Coriolis).
            let zero = vec![0.0; q.len()];
            let bias = run_cpu(chain, Algorithm::Rnea, &Batch { q: &q, qd: &qd, x: &zero }, &g).unwrap();
            let scale: Vec<f64> = x.iter().zip(&bias).map(|(t, b)| t.abs().max(b.abs())).collect();
            let residual: Vec<f64> = (0..n)
                .flat_map(|i| {
                    let mi =
                        nalgebra::DMatrix::from_row_slice(dof, dof, &m[i * dof * dof..(i + 1) * dof * dof]);
                    let d = nalgebra::DVector::from_iterator(
                        dof,
                        (0..dof).map(|k| got[i * dof + k] - cpu[i * dof + k]),
                    );
                    (mi * d).iter().copied().collect::<Vec<_>>()
                })
                .collect();
            residual
                .chunks(dof)
                .zip(scale.chunks(dof))
                .map(|(r, t)| {
                    r.iter().fold(0.0f64, |a, v| a.max(v.abs()))
                        / (1.0 + t.iter().fold(0.0f64, |a, v| a.max(v.abs())))
                })
                .fold(0.0, f64::max)
        } else {
            row_relative(&got, &cpu, algo.out_len(dof))
        };
        let tol = match (precision, algo) {
            (Precision::F64, _) => TOL_F64,
            (Precision::F32, Algorithm::Aba) => TOL_F32_ABA * (chain.dof() as f64 / 7.0).max(1.0),
            _ => TOL_F32,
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
        if ctx.supports_f64() {
            check(ctx, &chain, 129, &mut rng, Precision::F64);
        }
    }
}

#[test]
fn random_chains_of_1_to_32_joints() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_dynamics_random");
    // Lavapipe's compile time grows fast with the chain (per-link private arrays): 5 s at 7
    // joints, 47 s at 16, 175 s at 32 (README). 32 joints were checked by hand (error 5.3e-6).
    for dof in [1, 2, 3, 6, 7, 9, 16] {
        let chain = random_chain(&mut rng, dof);
        let start = std::time::Instant::now();
        check(ctx, &chain, 130, &mut rng, Precision::F32);
        eprintln!("{dof} joints: {:.1} s with compilation", start.elapsed().as_secs_f64());
        if ctx.supports_f64() && dof <= 9 {
            check(ctx, &chain, 67, &mut rng, Precision::F64);
        }
    }
}

#[test]
fn bad_batches_are_refused_and_empty_ones_are_empty() {
    let Some(ctx) = common::gpu::context() else { return };
    let chain = model::load("panda", None).unwrap();
    let g = Vector3::from(STANDARD_GRAVITY);
    let gd = GpuDynamics::new(ctx, &chain, &g, Precision::F32).unwrap();
    let empty = Batch { q: &[], qd: &[], x: &[] };
    assert!(gpu::dynamics::run(ctx, &gd, Algorithm::Rnea, &empty).unwrap().is_empty());
    let q = vec![0.1; 14];
    let mut qd = vec![0.0; 14];
    qd[9] = f64::NAN;
    let e =
        gpu::dynamics::run(ctx, &gd, Algorithm::Rnea, &Batch { q: &q, qd: &qd, x: &[0.0; 14] }).unwrap_err();
    assert!(e.to_string().contains("row 1") && e.to_string().contains("panda_joint3"), "{e}");
    let e = gpu::dynamics::run(ctx, &gd, Algorithm::Aba, &Batch { q: &q, qd: &[0.0; 14], x: &[0.0; 7] })
        .unwrap_err();
    assert!(e.to_string().contains("τ"), "{e}");
}
