//! Every GPU kernel against the f64 CPU reference, through the batched API (`Robot` on
//! `Backend::Gpu`), on fresh random inputs (the seed is printed), awkward batch sizes, outputs
//! poisoned with NaN (on the device, and the caller's batches), the built-in robots and random
//! chains. The kernels' flat rows, the link poses, SE(3)'s exp and log and the resident batches
//! are checked beside them in the crate (`cargo test --lib gpu::`).
//!
//! Tolerances (metres and radians; the arms reach about 1 m):
//! - f32: poses 5e-6, Jacobians 1e-5. A 7-joint product accumulates about 7 × 2 roundings of
//!   ε_f32 = 6e-8 per entry on a ~1 m lever arm, ~1e-6, plus the inputs' own f32 rounding
//!   (|q| ≤ π: 2.4e-7 rad × 1 m).
//! - f64: 1e-12.

mod common;

use std::sync::Arc;

use common::gpu::{context, new_context, shared};
use common::{Rng, batch, max_abs_diff, random_chain};
use screwbatch::batch::{Backend, Jacobians, Joints, Operation, Poses, Robot, Timer};
use screwbatch::gpu::{GpuChain, GpuContext, Precision};
use screwbatch::kinematics::{Frame, fk_space, jacobian};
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

/// `chain` on the GPU of `context`, in `precision`.
fn on_gpu(context: &Arc<GpuContext>, chain: &Chain, precision: Precision) -> Robot {
    Robot::new(chain, &Backend::Gpu { context: context.clone(), precision }).unwrap()
}

/// Output batches of `n` items, every entry NaN: an entry the call leaves unwritten fails.
fn poisoned(n: usize, dof: usize) -> (Poses, Jacobians) {
    (Poses::new(vec![f64::NAN; 16 * n]).unwrap(), Jacobians::new(vec![f64::NAN; 6 * dof * n], dof).unwrap())
}

/// The reference's tip poses, laid out as `Poses` (row-major 4x4s).
fn reference_poses(chain: &Chain, q: &[f64]) -> Vec<f64> {
    let poses: Vec<_> = q.chunks_exact(chain.dof()).map(|qi| fk_space(chain, qi)).collect();
    Poses::from_poses(&poses).into_vec()
}

/// The reference's Jacobians in `frame`, laid out as `Jacobians` (row-major 6 × dof).
fn reference_jacobians(chain: &Chain, q: &[f64], frame: Frame) -> Vec<f64> {
    q.chunks_exact(chain.dof())
        .flat_map(|qi| jacobian(chain, qi, frame).transpose().as_slice().to_vec())
        .collect()
}

fn check_fk(chain: &Chain, q: &[f64], precision: Precision, tol: f64) -> f64 {
    let robot = on_gpu(shared().unwrap(), chain, precision);
    let n = q.len() / chain.dof();
    let (mut got, _) = poisoned(n, chain.dof());
    robot.fk_into(&Joints::borrowed(q, chain.dof()).unwrap(), &mut got).unwrap();
    let err = max_abs_diff(got.as_slice(), &reference_poses(chain, q));
    assert!(
        err <= tol,
        "{} fk ({}), {n} configs: max |GPU − CPU| = {err:e} > {tol:e}",
        chain.name(),
        precision.name(),
    );
    err
}

fn check_jacobian(chain: &Chain, q: &[f64], precision: Precision, pose_tol: f64, jac_tol: f64) {
    let robot = on_gpu(shared().unwrap(), chain, precision);
    let dof = chain.dof();
    let n = q.len() / dof;
    let want_poses = reference_poses(chain, q);
    for frame in Frame::ALL {
        let (mut poses, mut jacobians) = poisoned(n, dof);
        robot.jacobian_into(&Joints::borrowed(q, dof).unwrap(), frame, &mut poses, &mut jacobians).unwrap();
        let pose_err = max_abs_diff(poses.as_slice(), &want_poses);
        let jac_err = max_abs_diff(jacobians.as_slice(), &reference_jacobians(chain, q, frame));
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
fn batches_larger_than_a_chunk_are_streamed() {
    let Some(mut ctx) = new_context() else { return };
    ctx.set_max_chunk_items(Some(1000));
    let ctx = Arc::new(ctx);
    let mut rng = Rng::fresh("gpu_chunks");
    let chain = model::load("iiwa14", None).unwrap();
    let q = batch(&mut rng, &chain, 4_321);
    let robot = on_gpu(&ctx, &chain, Precision::F32);
    let joints = Joints::borrowed(&q, 7).unwrap();
    let (mut got, _) = poisoned(4_321, 7);
    robot.fk_into(&joints, &mut got).unwrap();
    assert!(max_abs_diff(got.as_slice(), &reference_poses(&chain, &q)) <= POSE_TOL_F32);
    let (mut poses, mut jacobians) = poisoned(4_321, 7);
    robot.jacobian_into(&joints, Frame::Body, &mut poses, &mut jacobians).unwrap();
    assert_eq!((poses.shape(), jacobians.shape()), ([4_321, 4, 4], [4_321, 6, 7]));
    // Every chunk's items in place: a chunk written at the wrong offset, or not at all (NaN
    // from the poison, on the device or in the batches), fails here.
    let err = max_abs_diff(poses.as_slice(), &reference_poses(&chain, &q))
        .max(max_abs_diff(jacobians.as_slice(), &reference_jacobians(&chain, &q, Frame::Body)));
    assert!(err <= JAC_TOL_F32, "{err:e}");
}

/// `Robot::resident`, which the bench's kernel-only figures time, runs on the GPU's resident
/// batches and says how it was timed: by the adapter's timestamps where it has them, else by
/// the submission and wait. (That a resident run does the whole batch's work, row for row, is
/// held in the crate: `gpu::resident::tests`.)
#[test]
fn a_resident_operation_runs_on_the_gpu_and_says_how_it_was_timed() {
    let Some(ctx) = shared() else { return };
    let chain = model::load("panda", None).unwrap();
    let q = Joints::new(batch(&mut Rng::fresh("gpu_resident_api"), &chain, 2_500), 7).unwrap();
    let robot = on_gpu(ctx, &chain, Precision::F32);
    for operation in [Operation::Fk { q: &q }, Operation::Jacobian { q: &q, frame: Frame::WorldAligned }] {
        let mut resident = robot.resident(operation).unwrap().expect("a GPU kernel alone");
        for _ in 0..2 {
            let time = resident.run().unwrap();
            let stamped = ctx.adapter().timestamp_query;
            assert!(
                matches!((time.timer, stamped), (Timer::TimestampQuery, true) | (Timer::SubmitWait, _)),
                "{:?} on an adapter with timestamps {stamped}",
                time.timer
            );
            assert!(time.submit_wait.is_some());
        }
    }
}

/// The input read as texels and the u64-paired loads and stores (on lavapipe) give the bits
/// that the vec4 loads and stores give, for FK and every Jacobian frame, at a size that leaves a
/// part-filled workgroup (`modes_give_the_plain_bits`).
#[test]
fn texels_and_u64_pairs_give_the_vec4s_bits() {
    let Some(ctx) = new_context() else { return };
    let mut ctx = Arc::new(ctx);
    let mut rng = Rng::fresh("gpu_u64_pairs");
    let chain = model::load("panda", None).unwrap();
    let n = 1_000 + rng.below(64);
    let q = batch(&mut rng, &chain, n);
    common::gpu::modes_give_the_plain_bits(&mut ctx, |ctx| {
        let robot = on_gpu(ctx, &chain, Precision::F32);
        let joints = Joints::borrowed(&q, 7).unwrap();
        let (mut poses, _) = poisoned(n, 7);
        robot.fk_into(&joints, &mut poses).unwrap();
        let mut out = vec![poses.into_vec()];
        for frame in Frame::ALL {
            let (mut poses, mut jacobians) = poisoned(n, 7);
            robot.jacobian_into(&joints, frame, &mut poses, &mut jacobians).unwrap();
            out.extend([poses.into_vec(), jacobians.into_vec()]);
        }
        out
    });
}

/// The batched API on the GPU takes an empty batch, and refuses a NaN joint by row and joint
/// name and a batch that is not whole rows. (The kernels' own checks, which these calls reach
/// only after the API's, and those of the chainless SE(3) kernels, are held in the crate:
/// `gpu::kernels::tests`.)
#[test]
fn empty_and_bad_batches() {
    let Some(ctx) = shared() else { return };
    let chain = model::load("panda", None).unwrap();
    let robot = on_gpu(ctx, &chain, Precision::F32);
    let empty = Joints::new(Vec::<f64>::new(), 7).unwrap();
    assert!(robot.fk(&empty).unwrap().is_empty());
    let (poses, jacobians) = robot.jacobian(&empty, Frame::Space).unwrap();
    assert!(poses.is_empty() && jacobians.is_empty());
    let mut q = vec![0.1; 7 * 5];
    q[3 * 7 + 2] = f64::NAN;
    let joints = Joints::borrowed(&q, 7).unwrap();
    let err = robot.fk(&joints).unwrap_err().to_string();
    assert!(err.contains("row 3") && err.contains("panda_joint3"), "{err}");
    let err = robot.jacobian(&joints, Frame::Body).unwrap_err().to_string();
    assert!(err.contains("row 3") && err.contains("panda_joint3"), "{err}");
    let err = Joints::borrowed(&q[..10], 7).unwrap_err().to_string();
    assert!(err.contains("10 values") && err.contains("rows of 7"), "{err}");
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
    let err = Robot::new(
        &coupled(65),
        &Backend::Gpu { context: shared().unwrap().clone(), precision: Precision::F32 },
    )
    .err()
    .expect("65 joints refused by the batched API")
    .to_string();
    assert!(err.contains("'long'") && err.contains("65 joints") && err.contains("64 at most"), "{err}");
    let chain = coupled(64);
    let robot = on_gpu(shared().unwrap(), &chain, Precision::F32);
    let q = [0.7, -1.3, 2.9];
    let (mut poses, _) = poisoned(3, 1);
    robot.fk_into(&Joints::borrowed(&q, 1).unwrap(), &mut poses).unwrap();
    for (i, &qi) in q.iter().enumerate() {
        let want = reference_poses(&chain, &[qi]);
        // f32 over 64 factors, each rounding by ~6e-8 of the 0.64 m reach: 4e-6 at worst if
        // every rounding adds (1e-6 measured).
        let err = max_abs_diff(&poses.as_slice()[16 * i..16 * i + 16], &want);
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
        let out = screwbatch::gpu::kernels::sincos(ctx, precision, &x).unwrap();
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
