//! The chain-dynamics checks that every batched backend (GPU, fast CPU path) is held to against
//! the f64 reference.

use nalgebra::Vector3;
use screwbatch::dynamics::{Algorithm, Batch, STANDARD_GRAVITY, run_cpu};
use screwbatch::model::Chain;

use super::{Rng, max_abs_diff};

/// Random states: q within limits, q̇ up to 2 rad/s, q̈ up to 5 rad/s², τ up to 20 N·m.
pub fn states(rng: &mut Rng, chain: &Chain, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let dof = chain.dof();
    let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(chain)).collect();
    let mut draw = |s: f64| -> Vec<f64> { (0..n * dof).map(|_| rng.uniform(-s, s)).collect() };
    (q, draw(2.0), draw(5.0), draw(20.0))
}

/// The largest error relative to each row's largest entry: `max |got − CPU| / (1 + max |CPU|)`.
fn row_relative(got: &[f64], cpu: &[f64], row: usize) -> f64 {
    got.chunks(row)
        .zip(cpu.chunks(row))
        .map(|(g, c)| max_abs_diff(g, c) / (1.0 + c.iter().fold(0.0f64, |m, x| m.max(x.abs()))))
        .fold(0.0, f64::max)
}

// f32 tolerances, relative to each row's largest entry (τ reaches ~100 N·m and M ~5 kg m² on
// the built-ins): f32 rounding (6e-8) grows through the links' composed transforms and the
// inward sums. Measured (README): RNEA and CRBA ≤ 3.2e-6 on the built-ins, ≤ 5.3e-6 on 32
// random joints.
pub const TOL_F32: f64 = 1e-5;
// Forward dynamics solves M q̈ = τ − b, so its q̈ errs by up to cond(M) times the torque-space
// error; random chains with light distal links reach cond(M) ~1e4. The check is therefore in
// torque space, `|M (q̈_got − q̈_cpu)| / (1 + max(|τ|, |b|))` with b the bias torques, which f32
// bounds whatever the conditioning. It grows with the links, about 1e-6 per joint (measured
// worst over 12 GPU runs: 2.4e-6 at 3 joints, 9e-6 at 7, 1.2e-5 at 9, 1.5e-5 at 16 and once
// 2.6e-5): the bound is 3e-5 × max(1, n/7).
pub const TOL_F32_ABA: f64 = 3e-5;
pub const TOL_F64: f64 = 1e-10;

/// The f32 tolerance of `algo` on a chain of `dof` joints.
pub fn tolerance_f32(algo: Algorithm, dof: usize) -> f64 {
    if algo == Algorithm::Aba { TOL_F32_ABA * (dof as f64 / 7.0).max(1.0) } else { TOL_F32 }
}

/// Runs RNEA, CRBA and forward dynamics on random states through `run` and returns, per
/// algorithm, the error against the reference as the tolerances above measure it.
pub fn errors(
    chain: &Chain,
    n: usize,
    rng: &mut Rng,
    mut run: impl FnMut(Algorithm, &Batch) -> Vec<f64>,
) -> Vec<(Algorithm, f64)> {
    let g = Vector3::from(STANDARD_GRAVITY);
    let (q, qd, qdd, tau) = states(rng, chain, n);
    let dof = chain.dof();
    let mut out = Vec::new();
    for (algo, x) in [(Algorithm::Rnea, &qdd), (Algorithm::Crba, &qdd), (Algorithm::Aba, &tau)] {
        let batch = Batch { q: &q, qd: &qd, qdd_or_tau: x };
        let cpu = run_cpu(chain, algo, &batch, &g).unwrap();
        let got = run(algo, &batch);
        assert_eq!(got.len(), cpu.len());
        // The error measures below use f64::max, which passes over NaN: an element the kernel
        // left poisoned (or made NaN) must fail here.
        if let Some(k) = got.iter().position(|v| !v.is_finite()) {
            panic!(
                "{} row {}: element {} is {}",
                algo.name(),
                k / algo.out_len(dof),
                k % algo.out_len(dof),
                got[k]
            );
        }
        let err = if algo == Algorithm::Aba {
            // In torque space, M (q̈_got − q̈_cpu) against τ: f32 can promise that whatever the
            // conditioning of M; q̈ itself errs by up to cond(M) times more.
            let m = run_cpu(chain, Algorithm::Crba, &batch, &g).unwrap();
            // The torques in play: τ and the bias b = rnea(q, q̇, 0) (gravity, Coriolis).
            let zero = vec![0.0; q.len()];
            let bias =
                run_cpu(chain, Algorithm::Rnea, &Batch { q: &q, qd: &qd, qdd_or_tau: &zero }, &g).unwrap();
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
        out.push((algo, err));
    }
    out
}
