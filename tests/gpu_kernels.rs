//! Every GPU kernel against the f64 CPU reference, on fresh random inputs (the seed is printed),
//! awkward batch sizes, poisoned outputs, the built-in robots and random chains.
//!
//! Tolerances (metres and radians; the arms reach about 1 m):
//! - f32: poses 5e-6, Jacobians 1e-5. A 7-joint product accumulates about 7 × 2 roundings of
//!   ε_f32 = 6e-8 per entry on a ~1 m lever arm, ~1e-6, plus the inputs' own f32 rounding
//!   (|q| ≤ π: 2.4e-7 rad × 1 m).
//! - f64: 1e-12.

mod common;

use common::gpu::{context, new_context};
use common::{Rng, max_abs_diff, random_chain};
use nalgebra::Vector3;
use screwbatch::gpu::{self, GpuChain, GpuContext, Precision};
use screwbatch::kinematics::{Frame, fk_links, fk_space, jacobian};
use screwbatch::layout::{pose_to_flat, split_pose_jacobian};
use screwbatch::lie::{Pose, Twist};
use screwbatch::{Chain, model};
use std::f64::consts::PI;

const POSE_TOL_F32: f64 = 5e-6;
const JAC_TOL_F32: f64 = 1e-5;
const TOL_F64: f64 = 1e-12;

fn precisions() -> Vec<(Precision, f64, f64)> {
    let mut p = vec![(Precision::F32, POSE_TOL_F32, JAC_TOL_F32)];
    if context().is_some_and(common::gpu::has_f64) {
        p.push((Precision::F64, TOL_F64, TOL_F64));
    }
    p
}

/// `n` configurations: the zero configuration, every joint at its lower and at its upper limit,
/// then uniform within limits.
fn batch(rng: &mut Rng, chain: &Chain, n: usize) -> Vec<f64> {
    let limits = chain.sampling_limits().unwrap();
    let edges = [
        vec![0.0; chain.dof()],
        limits.iter().map(|l| l.lower).collect(),
        limits.iter().map(|l| l.upper).collect(),
    ];
    edges.into_iter().chain(std::iter::repeat_with(|| rng.configuration(chain))).take(n).flatten().collect()
}

fn check_fk(chain: &Chain, q: &[f64], precision: Precision, tol: f64) -> f64 {
    let ctx = context().unwrap();
    let gc = GpuChain::new(ctx, chain, precision).unwrap();
    let got = gpu::fk(ctx, &gc, q).unwrap();
    let want: Vec<f64> =
        q.chunks_exact(chain.dof()).flat_map(|qi| pose_to_flat(&fk_space(chain, qi))).collect();
    let err = max_abs_diff(&got, &want);
    assert!(
        err <= tol,
        "{} fk ({}), {} configs: max |GPU − CPU| = {err:e} > {tol:e}",
        chain.name(),
        precision.name(),
        q.len() / chain.dof()
    );
    err
}

fn check_jacobian(chain: &Chain, q: &[f64], precision: Precision, pose_tol: f64, jac_tol: f64) {
    let ctx = context().unwrap();
    let gc = GpuChain::new(ctx, chain, precision).unwrap();
    let dof = chain.dof();
    for frame in Frame::ALL {
        let got = gpu::jacobian(ctx, &gc, q, frame).unwrap();
        let (mut pose_err, mut jac_err) = (0.0f64, 0.0f64);
        for (qi, out) in q.chunks_exact(dof).zip(got.chunks_exact(12 + 6 * dof)) {
            let (_, j) = split_pose_jacobian(out, dof);
            pose_err = pose_err.max(max_abs_diff(&out[..12], &pose_to_flat(&fk_space(chain, qi))));
            jac_err = jac_err.max(max_abs_diff(j.as_slice(), jacobian(chain, qi, frame).as_slice()));
        }
        let n = q.len() / dof;
        if n >= 100_000 {
            eprintln!(
                "{} jacobian {frame:?} {}: max |GPU − CPU| = {jac_err:e} over {n}",
                chain.name(),
                precision.name()
            );
        }
        assert!(
            pose_err <= pose_tol,
            "{} {frame:?} ({}) n={n}: pose error {pose_err:e}",
            chain.name(),
            precision.name()
        );
        assert!(
            jac_err <= jac_tol,
            "{} {frame:?} ({}) n={n}: Jacobian error {jac_err:e}",
            chain.name(),
            precision.name()
        );
    }
}

#[test]
fn fk_and_jacobians_on_builtins_at_awkward_sizes() {
    if context().is_none() {
        return;
    }
    let mut rng = Rng::fresh("gpu_builtins");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        for (precision, pose_tol, jac_tol) in precisions() {
            for n in [1, 63, 64, 65, 1000] {
                let q = batch(&mut rng, &chain, n);
                check_fk(&chain, &q, precision, pose_tol);
                check_jacobian(&chain, &q, precision, pose_tol, jac_tol);
            }
        }
    }
}

/// The accuracy figures of the README: 100,003 random configurations within limits.
#[test]
fn fk_accuracy_over_100003_configurations() {
    if context().is_none() {
        return;
    }
    let mut rng = Rng::fresh("gpu_100003");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        for (precision, pose_tol, jac_tol) in precisions() {
            let q = batch(&mut rng, &chain, 100_003);
            let err = check_fk(&chain, &q, precision, pose_tol);
            eprintln!("{name} fk {}: max |GPU − CPU| = {err:e} over 100003", precision.name());
            check_jacobian(&chain, &q, precision, pose_tol, jac_tol);
        }
    }
}

/// On random chains the f32 error grows with the number of factors in the product: the bounds
/// (stated for 7-joint, 1 m arms) scale by max(1, n/7). 32 joints at their limits measured
/// 1.5e-5 on Jacobian entries, against 4.6e-5 allowed here.
#[test]
fn random_chains_of_1_to_40_joints() {
    if context().is_none() {
        return;
    }
    let mut rng = Rng::fresh("gpu_random_chains");
    // Up to UNROLL_MAX_DOF (32) the kernels' loops are unrolled; 40 joints run them as loops.
    let chains: Vec<_> = [1, 2, 3, 5, 8, 13, 21, 32, 40]
        .map(|n| random_chain(&mut rng, n))
        .into_iter()
        .chain([3, 7].map(|n| common::helical_chain(&mut rng, n)))
        .collect();
    for chain in chains {
        let n = chain.dof();
        for (precision, pose_tol, jac_tol) in precisions() {
            let batch_size = 65 + rng.below(100);
            let q = batch(&mut rng, &chain, batch_size);
            let scale = if precision == Precision::F32 { (n as f64 / 7.0).max(1.0) } else { 1.0 };
            check_fk(&chain, &q, precision, pose_tol * scale);
            check_jacobian(&chain, &q, precision, pose_tol * scale, jac_tol * scale);
        }
    }
}

#[test]
fn all_link_poses() {
    if context().is_none() {
        return;
    }
    let ctx = context().unwrap();
    let mut rng = Rng::fresh("gpu_links");
    for chain in [model::load("panda", None).unwrap(), random_chain(&mut rng, 11)] {
        for (precision, tol, _) in precisions() {
            let gc = GpuChain::new(ctx, &chain, precision).unwrap();
            let q = batch(&mut rng, &chain, if chain.dof() == 7 { 100_003 } else { 129 });
            let got = gpu::fk_links(ctx, &gc, &q).unwrap();
            let want: Vec<f64> = q
                .chunks_exact(chain.dof())
                .flat_map(|qi| fk_links(&chain, qi).iter().flat_map(pose_to_flat).collect::<Vec<_>>())
                .collect();
            let err = max_abs_diff(&got, &want);
            assert!(err <= tol, "{} links ({}): {err:e}", chain.name(), precision.name());
        }
    }
}

/// Twists of every kind: random, θ = 0, 1e-8, 1e-4, at and just below the series' switches
/// (θ² = 1e-4 in f64, 1e-2 in f32), near and at π, pure translations.
fn edge_twists(rng: &mut Rng, n: usize) -> Vec<Twist> {
    let mut t = Vec::new();
    for theta in [0.0, 1e-8, 1e-4, 0.0099, 1e-2, 0.0999, 0.1, 1.0, PI - 1e-3, PI - 1e-6, PI] {
        t.push(Twist::new(rng.unit_vector() * theta, rng.vector(1.0)));
    }
    t.push(Twist::new(Vector3::zeros(), rng.vector(1.0)));
    while t.len() < n {
        t.push(Twist::new(rng.unit_vector() * rng.uniform(0.0, PI), rng.vector(1.0)));
    }
    t
}

#[test]
fn se3_exp_and_log_against_reference() {
    let Some(ctx) = context() else { return };
    let mut rng = Rng::fresh("gpu_se3");
    for n in [1, 63, 64, 65, 100_003] {
        let twists = edge_twists(&mut rng, n.max(10));
        let flat: Vec<f64> = twists.iter().flat_map(|t| t.to_vector().as_slice().to_vec()).collect();
        let poses: Vec<Pose> = twists.iter().map(Pose::exp).collect();
        let flat_poses: Vec<f64> = poses.iter().flat_map(pose_to_flat).collect();
        for (precision, tol, _) in precisions() {
            let got = gpu::se3_exp(ctx, precision, &flat).unwrap();
            let err = max_abs_diff(&got, &flat_poses);
            assert!(err <= tol, "se3_exp ({}): {err:e}", precision.name());
            // log: compared as exp(log(H)) = H, since at θ = π the axis sign is free.
            let logs = gpu::se3_log(ctx, precision, &flat_poses).unwrap();
            for (i, (l, h)) in logs.chunks_exact(6).zip(&poses).enumerate() {
                let back = Pose::exp(&screwbatch::layout::twist_from_flat(l));
                let err = max_abs_diff(&pose_to_flat(&back), &pose_to_flat(h));
                // log loses precision near π in f32 (the axis from a 1 − cos θ ≈ 2 division).
                let tol = if precision == Precision::F32 { 2e-5 } else { 1e-11 };
                assert!(
                    err <= tol,
                    "se3_log ({}) at item {i} θ = {}: {err:e}",
                    precision.name(),
                    twists[i].w.norm()
                );
                let reference = h.log();
                if twists[i].w.norm() < PI - 1e-3 {
                    let e = max_abs_diff(l, reference.to_vector().as_slice());
                    // f64: measured at most 9e-16 on lavapipe (a few ulp of v); 1e-13 leaves room
                    // for a driver's own sqrt and division, and is 40x below the θ⁴ term of θ/sin θ's
                    // series at its switch (θ = 0.0099 is drawn above; that term's sign flipped
                    // moves ω by 4e-12 there).
                    let tol = if precision == Precision::F32 { 5e-5 } else { 1e-13 };
                    assert!(e <= tol, "se3_log ({}) twist at item {i}: {e:e}", precision.name());
                }
            }
        }
    }
}

#[test]
fn batches_larger_than_a_chunk_are_streamed() {
    let Some(mut ctx) = new_context() else { return };
    ctx.set_max_chunk_items(Some(1000));
    let mut rng = Rng::fresh("gpu_chunks");
    let chain = model::load("iiwa14", None).unwrap();
    let q = batch(&mut rng, &chain, 4_321);
    let gc = GpuChain::new(&ctx, &chain, Precision::F32).unwrap();
    let got = gpu::fk(&ctx, &gc, &q).unwrap();
    let want: Vec<f64> = q.chunks_exact(7).flat_map(|qi| pose_to_flat(&fk_space(&chain, qi))).collect();
    assert!(max_abs_diff(&got, &want) <= POSE_TOL_F32);
    let got = gpu::jacobian(&ctx, &gc, &q, Frame::Body).unwrap();
    assert_eq!(got.len(), 4_321 * (12 + 42));
    // Every chunk's items in place: a chunk written at the wrong offset, or not at all (NaN
    // from the poison), fails here.
    let want: Vec<f64> = q
        .chunks_exact(7)
        .flat_map(|qi| {
            let mut item = pose_to_flat(&fk_space(&chain, qi)).to_vec();
            item.extend_from_slice(screwbatch::kinematics::jacobian(&chain, qi, Frame::Body).as_slice());
            item
        })
        .collect();
    assert!(max_abs_diff(&got, &want) <= JAC_TOL_F32, "{:e}", max_abs_diff(&got, &want));
}

/// A resident batch (the kernel-only timings of `screwbatch bench`) does the whole batch's
/// work, as a timed one must: what its run leaves on the device is, row for row (the device's
/// padding stripped), what a plain run of the same batch reads back, to the bit. 2,500 Panda
/// configurations, not a whole number of workgroups, in chunks of 999, so that one pass runs
/// three dispatches; FK and the Jacobian, in each precision the adapter has.
#[test]
fn a_resident_run_computes_what_a_plain_run_reads_back() {
    let Some(mut ctx) = new_context() else { return };
    ctx.set_max_chunk_items(Some(999));
    let mut rng = Rng::fresh("resident");
    let chain = model::load("panda", None).unwrap();
    let q = batch(&mut rng, &chain, 2_500);
    for (precision, _, _) in precisions() {
        let gc = GpuChain::new(&ctx, &chain, precision).unwrap();
        let cases = [
            ("fk", gpu::resident_fk(&ctx, &gc, &q).unwrap(), gpu::fk(&ctx, &gc, &q).unwrap(), 12usize),
            (
                "jacobian",
                gpu::resident_jacobian(&ctx, &gc, &q, Frame::Space).unwrap(),
                gpu::jacobian(&ctx, &gc, &q, Frame::Space).unwrap(),
                12 + 42,
            ),
        ];
        for (name, resident, plain, row) in cases {
            assert_eq!((resident.len(), resident.stride()), (2_500, row.next_multiple_of(4)), "{name}");
            resident.run(&ctx).unwrap();
            let out = resident.outputs(&ctx).unwrap();
            assert_eq!(out.len(), 2_500 * resident.stride(), "{name}");
            let rows: Vec<f64> =
                out.chunks_exact(resident.stride()).flat_map(|r| r[..row].to_vec()).collect();
            assert!(rows == plain, "{name} ({}): the resident rows differ", precision.name());
        }
    }
}

/// The input read as texels and the u64-paired loads and stores (on lavapipe) give the bits
/// that the vec4 loads and stores give, for FK and every Jacobian frame, at a size that leaves a
/// part-filled workgroup (`modes_give_the_plain_bits`).
#[test]
fn texels_and_u64_pairs_give_the_vec4s_bits() {
    let Some(mut ctx) = new_context() else { return };
    let mut rng = Rng::fresh("gpu_u64_pairs");
    let chain = model::load("panda", None).unwrap();
    let n = 1_000 + rng.below(64);
    let q = batch(&mut rng, &chain, n);
    common::gpu::modes_give_the_plain_bits(&mut ctx, |ctx: &GpuContext| {
        let gc = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
        let mut out = vec![gpu::fk(ctx, &gc, &q).unwrap()];
        for frame in Frame::ALL {
            out.push(gpu::jacobian(ctx, &gc, &q, frame).unwrap());
        }
        out
    });
}

#[test]
fn empty_and_bad_batches() {
    let Some(ctx) = context() else { return };
    let chain = model::load("panda", None).unwrap();
    let gc = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
    assert!(gpu::fk::<f64>(ctx, &gc, &[]).unwrap().is_empty());
    assert!(gpu::se3_exp(ctx, Precision::F32, &[]).unwrap().is_empty());
    let mut q = vec![0.1; 7 * 5];
    q[3 * 7 + 2] = f64::NAN;
    let err = gpu::fk(ctx, &gc, &q).unwrap_err().to_string();
    assert!(err.contains("row 3") && err.contains("panda_joint3"), "{err}");
    let err = gpu::fk(ctx, &gc, &q[..10]).unwrap_err().to_string();
    assert!(err.contains("7-joint"), "{err}");
    let err =
        gpu::se3_exp(ctx, Precision::F32, &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0]).unwrap_err().to_string();
    assert!(err.contains("row 0"), "{err}");
    // Seven numbers are not a whole number of twists, nor eleven of poses.
    let err = gpu::se3_exp(ctx, Precision::F32, &[0.0; 7]).unwrap_err().to_string();
    assert!(err.contains("twists") && err.contains("rows of 6"), "{err}");
    let err = gpu::se3_log(ctx, Precision::F32, &[0.0; 11]).unwrap_err().to_string();
    assert!(err.contains("poses") && err.contains("rows of 12"), "{err}");
}

/// The kernels map a coupled chain's joints to its coordinates in a table of 64 entries: a
/// coupled chain of 65 joints (one coordinate driving them all) is refused by name, not read
/// past its table; one of 64 runs, and agrees with the reference.
#[test]
fn a_coupled_chain_longer_than_the_kernels_map_is_refused() {
    let Some(ctx) = context() else { return };
    let coupled = |joints: usize| {
        let mut urdf = String::from(r#"<robot name="long"><link name="l0"/>"#);
        for j in 1..=joints {
            let mimic = if j > 1 { r#"<mimic joint="j1" multiplier="0.01"/>"# } else { "" };
            urdf += &format!(
                r#"<link name="l{j}"/><joint name="j{j}" type="revolute"><parent link="l{}"/><child link="l{j}"/>
                  <origin xyz="0 0 0.01"/><axis xyz="0 {} 1"/><limit lower="-9" upper="9" effort="1" velocity="1"/>{mimic}</joint>"#,
                j - 1,
                j % 2
            );
        }
        let chain = screwbatch::model::urdf::chain_from_str(&(urdf + "</robot>"), "long", None).unwrap();
        assert!(chain.is_coupled() && chain.dof() == 1 && chain.chain_joints().len() == joints);
        chain
    };
    let err = GpuChain::new(ctx, &coupled(65), Precision::F32).err().expect("65 joints refused").to_string();
    assert!(err.contains("'long'") && err.contains("65 joints") && err.contains("64 at most"), "{err}");
    let chain = coupled(64);
    let gc = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
    let q = [0.7, -1.3, 2.9];
    let poses = gpu::fk(ctx, &gc, &q).unwrap();
    for (i, &qi) in q.iter().enumerate() {
        let want = pose_to_flat(&fk_space(&chain, &[qi]));
        // f32 over 64 factors, each rounding by ~6e-8 of the 0.64 m reach: 4e-6 at worst if
        // every rounding adds (1e-6 measured).
        let err = max_abs_diff(&poses[12 * i..12 * i + 12], &want);
        assert!(err < 1e-5, "item {i}: {err:e}");
    }
}

/// Our sine and cosine against f64 `std`, beside the driver's own f32 builtins (measured and
/// printed, and held to the 2^-11 absolute that the WGSL spec promises on [−π, π]: a driver
/// past it breaks the spec, and a measurement past it measures something else). Beside the
/// angles of a joint with limits, those of a continuous joint that has turned many times, up to
/// ±1000 rad (k up to 637 quarter turns, each residue of k mod 4 on both sides of zero; the
/// reduction's products stay exact there in both precisions).
#[test]
fn our_sincos_is_accurate_whatever_the_driver() {
    let Some(ctx) = context() else { return };
    let mut rng = Rng::fresh("gpu_sincos");
    let mut x: Vec<f64> = (0..100_003).map(|_| rng.uniform(-4.0 * PI, 4.0 * PI)).collect();
    x.extend([0.0, 1e-8, PI / 4.0, PI / 2.0, PI, -PI, 2.0 * PI, 3.0 * PI / 4.0]);
    x.extend((0..4_000).map(|_| rng.uniform(-1000.0, 1000.0)));
    x.extend((-404..=404).filter(|k: &i32| k.abs() >= 400).map(|k| f64::from(k) * PI / 2.0 + 0.3));
    for (precision, tol, _) in precisions() {
        let out = gpu::kernels::sincos(ctx, precision, &x).unwrap();
        let (mut ours, mut driver) = (0.0f64, 0.0f64);
        for (xi, o) in x.iter().zip(out.chunks_exact(4)) {
            // The reference takes the angle as the kernel saw it (rounded to f32 in f32).
            let xr = if precision == Precision::F32 { *xi as f32 as f64 } else { *xi };
            let (s, c) = xr.sin_cos();
            ours = ours.max(max_abs_diff(&o[..2], &[s, c]));
            if xi.abs() <= PI {
                driver = driver.max(max_abs_diff(&o[2..], &[s, c]));
            }
        }
        eprintln!(
            "sincos {}: ours max error {ours:e}; driver f32 builtins on [−π, π] {driver:e}",
            precision.name()
        );
        let bound = if precision == Precision::F32 { 1.5e-7 } else { tol * 1e-3 };
        assert!(ours <= bound, "our sincos ({}) error {ours:e} > {bound:e}", precision.name());
        // The measurement measures the builtins it names: within the spec's bound.
        assert!(
            driver <= 2f64.powi(-11),
            "the driver's f32 sin and cos err by {driver:e}, past WGSL's 2^-11"
        );
    }
}

/// A chain whose constants do not fit the adapter's uniform binding is refused, with the sizes
/// named; it does not fail at dispatch.
#[test]
fn a_chain_too_long_for_a_uniform_buffer_is_an_error() {
    let Some(ctx) = context() else { return };
    let limit = ctx.adapter().max_uniform_buffer_binding_size as usize;
    // 26 scalars per joint (io.wgsl), 4 bytes each in f32.
    let dof = limit / (26 * 4) + 1;
    let chain = random_chain(&mut Rng::fresh("gpu_long_chain"), dof);
    let err = GpuChain::new(ctx, &chain, Precision::F32).err().expect("a chain over the uniform limit");
    let message = err.to_string();
    assert!(message.contains("uniform") && message.contains(&limit.to_string()), "{message}");
}
