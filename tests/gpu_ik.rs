//! Inverse kinematics on the GPU against the f64 reference: every converged solution is checked
//! by the reference's FK, outputs poisoned with NaN first.

mod common;

use common::Rng;
use screwbatch::gpu::ik::{GpuIkOptions, solve_all, solve_batch};
use screwbatch::gpu::{GpuChain, Precision};
use screwbatch::kinematics::fk_space;
use screwbatch::kinematics::ik::{IkOptions, first_converged, pose_error, seeds, solve};
use screwbatch::model;

#[test]
fn gpu_solutions_reach_their_targets() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_ik");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        let gc = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
        let n = 301;
        let targets: Vec<_> = (0..n).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
        let best =
            solve_batch(ctx, &gc, &targets, 32, rng.next_u64(), &GpuIkOptions::for_precision(Precision::F32))
                .unwrap();
        let (mut converged, mut unpolished) = (0, 0);
        for (s, t) in best.iter().zip(&targets) {
            for (x, j) in s.q.iter().zip(chain.joints()) {
                assert!(j.limits.unwrap().contains(*x), "{name}: {} = {x}", j.name);
            }
            if s.converged {
                converged += 1;
                // Checked in f64 by the reference: 1e-5 m and 1e-4 rad (the redundancy issue).
                let e = pose_error(&fk_space(&chain, &s.q), t);
                let (p, r) = (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm());
                assert!(p <= 1e-5 && r <= 1e-4, "{name}: {p:e} m, {r:e} rad");
                // Polished in f64 (--refine), it reaches the reference's 1e-10, but near a
                // singularity, where damped steps converge only linearly (once in ~2000 ur5e
                // solutions: 1.8e-8 m after 100 iterations); it never gets worse.
                let polished = solve(&chain, t, &s.q, &IkOptions::f64());
                let after = polished.position_error.hypot(polished.orientation_error);
                assert!(
                    after <= e.norm() + 1e-15,
                    "{name}: refine made it worse: {after:e} > {:e}",
                    e.norm()
                );
                if !polished.converged {
                    unpolished += 1;
                    eprintln!(
                        "{name}: refine stopped at {:e} m, {:e} rad",
                        polished.position_error, polished.orientation_error
                    );
                }
            }
        }
        assert!(unpolished * 100 <= converged, "{name}: {unpolished} of {converged} did not polish to 1e-10");
        let rate = converged as f64 / n as f64;
        eprintln!("{name}: GPU f32 reached {converged}/{n} targets with 32 seeds ({:.1}%)", 100.0 * rate);
        assert!(rate >= 0.99, "{name}: {rate}");
    }
}

/// `n` Panda targets from random configurations (drawn from the test's `name`), the seed of
/// their seeds, and the GPU's solution of every (target, seed) pair, 5 seeds each, in `precision`.
fn panda_pairs(
    ctx: &screwbatch::gpu::GpuContext,
    name: &str,
    precision: Precision,
    n: usize,
) -> (screwbatch::Chain, Vec<screwbatch::lie::Pose>, u64, Vec<screwbatch::kinematics::ik::IkSolution>) {
    let mut rng = Rng::fresh(name);
    let chain = model::load("panda", None).unwrap();
    let gc = GpuChain::new(ctx, &chain, precision).unwrap();
    let targets: Vec<_> = (0..n).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
    let seed = rng.next_u64();
    let all = solve_all(ctx, &gc, &targets, 5, seed, &GpuIkOptions::for_precision(precision)).unwrap();
    (chain, targets, seed, all)
}

#[test]
fn gpu_f64_follows_the_reference_seed_by_seed() {
    let Some(ctx) = common::gpu::context() else { return };
    if !common::gpu::has_f64(ctx) {
        return;
    }
    let (chain, targets, seed, all) = panda_pairs(ctx, "gpu_ik_f64", Precision::F64, 13);
    let (mut same, mut gpu_converged, mut cpu_converged) = (0, 0, 0);
    for (t, target) in targets.iter().enumerate() {
        for (k, s) in seeds(&chain, seed, t, 5).unwrap().iter().enumerate() {
            let cpu = solve(&chain, target, s, &IkOptions::f64());
            let gpu = &all[t * 5 + k];
            cpu_converged += cpu.converged as usize;
            gpu_converged += gpu.converged as usize;
            if gpu.converged {
                let e = pose_error(&fk_space(&chain, &gpu.q), target);
                assert!(e.norm() < 1e-9, "target {t} seed {k}: {e}");
            }
            let d = common::max_abs_diff(&gpu.q, &cpu.q);
            if gpu.iterations == cpu.iterations && d < 1e-8 {
                same += 1;
            }
        }
    }
    // The same algorithm in the same precision takes the same steps but where rounding tips an
    // accept/reject decision (the GPU solves its 6x6 system by 3x3 blocks, the reference by
    // Cholesky): measured 45 to 60 of 65 pairs step for step, and the seeds that then wander
    // apart converge about as often.
    eprintln!(
        "{same}/65 pairs identical to the reference (iterations and q to 1e-8); converged: GPU {gpu_converged}, CPU {cpu_converged}"
    );
    assert!(same >= 35, "{same}/65");
    assert!(gpu_converged.abs_diff(cpu_converged) <= 6, "GPU {gpu_converged} vs CPU {cpu_converged}");
}

/// The fast path and the GPU, both in f32, are one algorithm written twice: on the same pairs
/// they take the same steps but where rounding tips an accept/reject decision (the fast path's
/// lanes and the driver's code round the same operations in other orders), and in f32 that is
/// often: measured 102 to 120 of 205 pairs alike (nine seeds; lavapipe on Mesa 22.3 and 25.0,
/// GL's llvmpipe). A fast path without the locking of joints held at a limit gave 22, with the
/// damping divided by 2 instead of 3 on success 43: the bound, 80, tells those apart.
#[test]
fn gpu_f32_and_the_fast_path_step_alike() {
    let Some(ctx) = common::gpu::context() else { return };
    let (chain, targets, seed, gpu) = panda_pairs(ctx, "gpu_ik_fast", Precision::F32, 41);
    let fast = screwbatch::fast::ik::solve_all(&chain, &targets, 5, seed, &IkOptions::f32()).unwrap();
    let same = gpu
        .iter()
        .zip(&fast)
        .filter(|(g, f)| g.iterations == f.iterations && common::max_abs_diff(&g.q, &f.q) < 1e-4)
        .count();
    eprintln!("{same}/{} pairs step for step alike, GPU f32 and the fast path", gpu.len());
    assert!(same >= 80, "{same}/{}", gpu.len());
}

/// For the best per target, a target's seeds stop once one has converged. The choice must be the
/// one that `first_converged` makes when every seed runs on, to the bit: seeds that stop early
/// cannot change it, and seeds of other targets must not stop them. 16 seeds fill a workgroup of
/// 64 with four targets; 5 leave targets straddling workgroups; 100 span two. A second context
/// splits the batches into chunks of 999 pairs, which the launch rounds down to whole targets
/// for the best per target (for every pair, a chunk starts inside a target's seeds, which then
/// read its pose from the chunk's first row); a third into chunks of 50, less than 100 seeds, so
/// that one target's seeds run in two dispatches and are chosen from across two read-backs.
#[test]
fn seeds_that_stop_at_the_first_convergence_choose_as_if_all_ran_on() {
    let Some(shared) = common::gpu::context() else { return };
    let Some(mut chunked) = common::gpu::new_context() else { return };
    chunked.set_max_chunk_items(Some(999));
    let Some(mut split) = common::gpu::new_context() else { return };
    split.set_max_chunk_items(Some(50));
    let mut rng = Rng::fresh("gpu_ik_first");
    let chain = model::load("panda", None).unwrap();
    let options = GpuIkOptions::for_precision(Precision::F32);
    for ctx in [shared, &chunked, &split] {
        let gc = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
        for (n, count) in [(37, 16), (41, 5), (13, 100)] {
            let targets: Vec<_> = (0..n).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
            let seed = rng.next_u64();
            let all = solve_all(ctx, &gc, &targets, count, seed, &options).unwrap();
            let chosen = solve_batch(ctx, &gc, &targets, count, seed, &options).unwrap();
            assert_eq!(chosen.len(), n);
            for (t, (runs, s)) in all.chunks(count).zip(&chosen).enumerate() {
                let expected = first_converged(runs);
                assert_eq!(
                    (&s.q, s.converged, s.iterations, s.position_error, s.orientation_error),
                    (
                        &expected.q,
                        expected.converged,
                        expected.iterations,
                        expected.position_error,
                        expected.orientation_error
                    ),
                    "{count} seeds, target {t}"
                );
            }
        }
    }
}

/// With no iterations the kernel returns its seeds: they must be `seeds`, drawn on the device
/// from each pair's batch index, across chunks (999 pairs, so the second chunk starts inside a
/// target's seeds when they are not grouped), in f64 to rounding, in f32 to 1e-6 rad (a few ulp
/// of a 6 rad range).
#[test]
fn the_device_draws_the_seeds_of_the_reference() {
    let Some(mut ctx) = common::gpu::new_context() else { return };
    ctx.set_max_chunk_items(Some(999));
    let mut rng = Rng::fresh("gpu_ik_seeds");
    let chain = model::load("panda", None).unwrap();
    let targets: Vec<_> = (0..211).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
    let count = 7;
    let seed = rng.next_u64();
    for (precision, tolerance) in [(Precision::F32, 1e-6), (Precision::F64, 1e-14)] {
        if precision == Precision::F64 && !common::gpu::has_f64(&ctx) {
            continue;
        }
        let gc = GpuChain::new(&ctx, &chain, precision).unwrap();
        let options = GpuIkOptions { max_iterations: 0, ..GpuIkOptions::for_precision(precision) };
        let all = solve_all(&ctx, &gc, &targets, count, seed, &options).unwrap();
        assert_eq!(all.len(), targets.len() * count);
        for (t, runs) in all.chunks(count).enumerate() {
            for (k, (run, expected)) in runs.iter().zip(seeds(&chain, seed, t, count).unwrap()).enumerate() {
                assert_eq!(run.iterations, 0);
                let d = common::max_abs_diff(&run.q, &expected);
                assert!(d <= tolerance, "{precision:?} target {t} seed {k}: {d:e}");
            }
        }
        // 211 targets × 2^25 seeds: past the seeds' 32-bit index, an error before anything is
        // drawn or uploaded.
        let e = solve_all(&ctx, &gc, &targets, 1 << 25, seed, &options).unwrap_err();
        assert!(e.to_string().contains("211 targets × 33554432 seeds"), "{precision:?}: {e}");
        let e = solve_batch(&ctx, &gc, &targets, 1 << 25, seed, &options).unwrap_err();
        assert!(e.to_string().contains("would repeat"), "{precision:?}: {e}");
    }
}

/// A chain's IK constants hold the tolerances, and are kept per tolerance pair: one solve after
/// another on the same `GpuChain`, with the default orientation tolerance and then a tighter one
/// (the position's the same), gives what a fresh chain gives for each; zero seeds mean one, as
/// on the other backends.
#[test]
fn solves_with_other_tolerances_on_one_chain_use_their_own() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = Rng::fresh("gpu_ik_tolerances");
    let chain = model::load("panda", None).unwrap();
    let targets: Vec<_> = (0..37).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
    let seed = rng.next_u64();
    // The orientation converges faster than the position, so a looser orientation tolerance
    // than the default changes nothing; a tighter one (1e-6 rad, near f32's floor) binds.
    let loose = GpuIkOptions::for_precision(Precision::F32);
    let tight = GpuIkOptions { orientation_tolerance: 1e-6, ..loose };
    let key = |s: &screwbatch::kinematics::ik::IkSolution| (s.q.clone(), s.iterations, s.converged);
    let shared = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
    let mut iterations = Vec::new();
    for options in [loose, tight] {
        let fresh = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
        let got = solve_all(ctx, &shared, &targets, 3, seed, &options).unwrap();
        let want = solve_all(ctx, &fresh, &targets, 3, seed, &options).unwrap();
        assert_eq!(got.iter().map(key).collect::<Vec<_>>(), want.iter().map(key).collect::<Vec<_>>());
        iterations.push(got.iter().map(|s| s.iterations).sum::<usize>());
    }
    assert!(iterations[0] < iterations[1], "the loose tolerance stops sooner: {iterations:?}");

    let one = solve_batch(ctx, &shared, &targets, 1, seed, &tight).unwrap();
    let zero = solve_batch(ctx, &shared, &targets, 0, seed, &tight).unwrap();
    assert_eq!(zero.iter().map(key).collect::<Vec<_>>(), one.iter().map(key).collect::<Vec<_>>());
}
