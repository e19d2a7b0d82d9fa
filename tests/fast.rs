//! The fast f32 CPU path against the f64 reference, with the GPU's f32 tolerances: the
//! built-ins, random chains, and batch sizes that do not divide the block of 16 lanes or a task;
//! kinematics (through the batched API, `Robot` on `Backend::Fast`), workspace measures and chain
//! dynamics. The kernels' flat rows, and that the typed batches hold their values to the bit, are
//! checked in the crate (`cargo test --lib fast::`).

mod common;

use common::{Rng, batch, max_abs_diff, random_chain};
use screwbatch::batch::{Backend, Jacobians, Joints, Poses, Robot};
use screwbatch::fast::{self, FastChain};
use screwbatch::kinematics::{Frame, fk_space, jacobian};
use screwbatch::{Chain, model};

fn fast_robot(chain: &Chain) -> Robot {
    Robot::new(chain, &Backend::Fast).unwrap()
}

/// Output batches of `n` items, every entry NaN: an entry the call leaves unwritten fails.
fn poisoned(n: usize, dof: usize) -> (Poses, Jacobians) {
    (Poses::new(vec![f64::NAN; 16 * n]).unwrap(), Jacobians::new(vec![f64::NAN; 6 * dof * n], dof).unwrap())
}

fn check(chain: &Chain, q: &[f64], pose_tol: f64, jac_tol: f64) {
    let robot = fast_robot(chain);
    let dof = chain.dof();
    let n = q.len() / dof;
    let joints = Joints::borrowed(q, dof).unwrap();
    let reference: Vec<_> = q.chunks_exact(dof).map(|qi| fk_space(chain, qi)).collect();
    let want = Poses::from_poses(&reference).into_vec();
    let (mut got, _) = poisoned(n, dof);
    robot.fk_into(&joints, &mut got).unwrap();
    let err = max_abs_diff(got.as_slice(), &want);
    assert!(err <= pose_tol, "{} fk, n={n}: {err:e}", chain.name());
    for frame in Frame::ALL {
        let (mut poses, mut jacobians) = poisoned(n, dof);
        robot.jacobian_into(&joints, frame, &mut poses, &mut jacobians).unwrap();
        let want_j: Vec<f64> = q
            .chunks_exact(dof)
            .flat_map(|qi| jacobian(chain, qi, frame).transpose().as_slice().to_vec())
            .collect();
        let err = max_abs_diff(poses.as_slice(), &want).max(max_abs_diff(jacobians.as_slice(), &want_j));
        assert!(err <= jac_tol, "{} {frame:?}, n={n}: {err:e}", chain.name());
    }
}

/// The kernels run in the best instruction set this CPU has, capped by `SCREWBATCH_SIMD`: CI runs
/// this file a second time with `SCREWBATCH_SIMD=baseline`, the code that a CPU without AVX2
/// and FMA runs (and the plain loops off x86), so that every test here holds there too.
#[test]
fn the_instruction_set_is_the_best_found_or_the_one_asked_for() {
    let chosen = fast::Simd::chosen();
    let asked = std::env::var("SCREWBATCH_SIMD").ok();
    eprintln!("fast path: {} (SCREWBATCH_SIMD={asked:?})", fast::describe());
    assert!(fast::describe().contains(chosen.name()), "{}", fast::describe());
    match asked.as_deref() {
        Some("baseline") => assert_eq!(chosen, fast::Simd::Baseline),
        Some("avx2") => assert!(chosen <= fast::Simd::Avx2, "{chosen:?}"),
        _ => assert!(
            chosen >= fast::Simd::Avx2 || !has_avx2_and_fma(),
            "{chosen:?} on a CPU with AVX2 and FMA"
        ),
    }
}

/// Whether this CPU has AVX2 and FMA (which the fast path then uses, at least).
fn has_avx2_and_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
    #[allow(unreachable_code)]
    false
}

#[test]
fn builtins_at_awkward_sizes() {
    let mut rng = Rng::fresh("fast_builtins");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        for n in [1, 15, 16, 17, 1023, 1025, 100_003] {
            let q = batch(&mut rng, &chain, n);
            check(&chain, &q, 5e-6, 1e-5);
        }
    }
}

#[test]
fn random_chains() {
    let mut rng = Rng::fresh("fast_random");
    let chains = [1, 2, 3, 6, 9, 17, 32].map(|n| random_chain(&mut rng, n));
    let helical = [3, 7].map(|n| common::helical_chain(&mut rng, n));
    for chain in chains.iter().chain(&helical) {
        let n = chain.dof();
        let scale = (n as f64 / 7.0).max(1.0);
        let size = 33 + rng.below(200);
        let q = batch(&mut rng, chain, size);
        check(chain, &q, 5e-6 * scale, 1e-5 * scale);
    }
}

#[test]
fn empty_batch() {
    let robot = fast_robot(&model::load("panda", None).unwrap());
    for empty in [Joints::new(Vec::<f64>::new(), 7).unwrap(), Joints::borrowed(&[], 7).unwrap()] {
        assert!(robot.fk(&empty).unwrap().is_empty());
        let (poses, jacobians) = robot.jacobian(&empty, Frame::WorldAligned).unwrap();
        assert!(poses.is_empty() && jacobians.is_empty());
    }
    assert!(robot.fk(&Joints::new(Vec::<f32>::new(), 7).unwrap()).unwrap().is_empty());
}

/// The Jacobians of `q` in the world-aligned frame, column by column (as the measures read
/// them): each item's 6 × dof in nalgebra's column-major order.
fn world_aligned_columns(chain: &Chain, q: &[f64]) -> Vec<Vec<f64>> {
    let (_, j) =
        fast_robot(chain).jacobian(&Joints::borrowed(q, chain.dof()).unwrap(), Frame::WorldAligned).unwrap();
    (0..j.len()).map(|i| j.item(i).as_slice().to_vec()).collect()
}

#[test]
fn workspace_measures_do_not_depend_on_their_lane_group() {
    use screwbatch::fast::measures::{LANES, measures, measures_lanes};
    let mut rng = common::Rng::fresh("fast_measures_lanes");
    for dof in [1, 2, 3, 6, 7, 9] {
        let chain = common::random_chain(&mut rng, dof);
        for count in [1, 5, LANES] {
            let q: Vec<f64> = (0..count).flat_map(|_| rng.configuration(&chain)).collect();
            let out = world_aligned_columns(&chain, &q);
            let columns: Vec<&[f64]> = out.iter().map(Vec::as_slice).collect();
            let lanes = measures_lanes(&columns, dof);
            assert_eq!(lanes.len(), count);
            // Alone, or among others in a group of 8, a configuration gets the same measures to
            // the bit (lanes do not mix); and they match the reference's SVD to f32 accuracy.
            for ((c, m), qi) in columns.iter().zip(&lanes).zip(q.chunks_exact(dof)) {
                assert_eq!(m.to_array(), measures(c, dof).to_array(), "{dof} joints, {count} in the group");
                let j = screwbatch::kinematics::jacobian(&chain, qi, screwbatch::Frame::WorldAligned);
                let reference = screwbatch::kinematics::measures(&j).to_array();
                for (a, b) in m.to_array().iter().zip(reference) {
                    assert!((a - b).abs() <= 2e-5 * (1.0 + b.abs()), "{dof} joints: {a} vs {b}");
                }
            }
        }
    }
}

/// The study's fused pass against the Jacobian kernel and the measures of its output. The
/// Jacobian for users rounds its pose products into FMAs, the study as the shader does (its bits
/// are held to the GPU's in tests/capability.rs), so the two agree to f32 rounding, not to the
/// bit: each is within 2e-5 of the f64 reference (the test above), so within 4e-5 of the other.
#[test]
fn fused_workspace_measures_match_the_unfused_ones() {
    use screwbatch::fast::measures::{LANES, measures_lanes, tip_and_measures};
    let mut rng = common::Rng::fresh("fast_tip_and_measures");
    for dof in [1, 2, 6, 7, 9] {
        let chain = common::random_chain(&mut rng, dof);
        let fc = FastChain::new(&chain);
        // Sizes that leave a short last block, and one past a rayon task (64 blocks).
        for count in [1, LANES + 3, 64 * LANES + 5] {
            let q: Vec<f64> = (0..count).flat_map(|_| rng.configuration(&chain)).collect();
            let fused = tip_and_measures(&fc, &q);
            assert_eq!(fused.len(), count);
            let joints = Joints::borrowed(&q, dof).unwrap();
            let (poses, j) = fast_robot(&chain).jacobian(&joints, screwbatch::Frame::WorldAligned).unwrap();
            let out: Vec<Vec<f64>> = (0..j.len()).map(|i| j.item(i).as_slice().to_vec()).collect();
            let columns: Vec<&[f64]> = out.iter().map(Vec::as_slice).collect();
            let unfused = columns.chunks(LANES).flat_map(|group| measures_lanes(group, dof));
            for (k, ((pose, m), (tip, u))) in fused.iter().zip(poses.iter().zip(unfused)).enumerate() {
                // R and p, entry by entry (the last rows are [0, 0, 0, 1] in both).
                for (a, b) in pose.to_matrix().iter().zip(tip.to_matrix().iter()) {
                    assert!((a - b).abs() <= 4e-5 * (1.0 + b.abs()), "{dof} joints, configuration {k}: pose");
                }
                for (a, b) in m.to_array().iter().zip(u.to_array()) {
                    assert!(
                        (a - b).abs() <= 4e-5 * (1.0 + b.abs()),
                        "{dof} joints, configuration {k}: {a} vs {b}"
                    );
                }
            }
        }
    }
}

#[test]
fn f32_batches_match_f64_batches() {
    let chain = model::load("panda", None).unwrap();
    let robot = fast_robot(&chain);
    let q = batch(&mut Rng::fresh("fast_f32_io"), &chain, 37);
    let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
    let (wide, narrow) = (Joints::new(q, 7).unwrap(), Joints::new(q32, 7).unwrap());
    // The arithmetic is f32 either way, from the same f32 inputs: the same bits.
    let same = |a: &[f64], b: &[f32]| a.len() == b.len() && a.iter().zip(b).all(|(a, b)| *a == f64::from(*b));
    let ((wp, wj), (np, nj)) =
        (robot.jacobian(&wide, Frame::Body).unwrap(), robot.jacobian(&narrow, Frame::Body).unwrap());
    assert!(same(wp.as_slice(), np.as_slice()) && same(wj.as_slice(), nj.as_slice()), "jacobian");
    assert!(same(robot.fk(&wide).unwrap().as_slice(), robot.fk(&narrow).unwrap().as_slice()), "fk");
}

/// Outputs beyond the last-level cache go out by streaming stores (`fast::STREAM_ABOVE`): into
/// the caller's batches (poisoned first), the same bits as the same configurations in batches
/// small enough to be written plainly, in f64 and f32. (Into buffers that start off a 16-byte
/// boundary, and in the kernels' flat rows, in the crate: `fast::tests`.)
#[test]
fn streamed_outputs_equal_the_cached_ones() {
    let chain = model::load("panda", None).unwrap();
    let (robot, dof) = (fast_robot(&chain), chain.dof());
    // 5e5 matrices of 16 f64 (64 MB), Jacobians of 42 f32 (84 MB): both above the bound.
    let n = 500_003;
    assert!(n * 16 * 8 > fast::STREAM_ABOVE && n * 42 * 4 > fast::STREAM_ABOVE);
    let q = batch(&mut Rng::fresh("fast_streamed"), &chain, n);
    let small = 10_000;
    let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
    let bits =
        |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());

    let (mut big, _) = poisoned(n, dof);
    robot.fk_into(&Joints::borrowed(&q, dof).unwrap(), &mut big).unwrap();
    let mut want = Vec::with_capacity(16 * n);
    for qc in q.chunks(small * dof) {
        want.extend(robot.fk(&Joints::borrowed(qc, dof).unwrap()).unwrap().into_vec());
    }
    assert!(bits(big.as_slice(), &want), "fk");

    let mut poses = Poses::<f32>::new(vec![f32::NAN; 16 * n]).unwrap();
    let mut jacobians = Jacobians::<f32>::new(vec![f32::NAN; 6 * dof * n], dof).unwrap();
    robot
        .jacobian_into(&Joints::borrowed(&q32, dof).unwrap(), Frame::Body, &mut poses, &mut jacobians)
        .unwrap();
    let (mut want_poses, mut want_jac) = (Vec::with_capacity(16 * n), Vec::with_capacity(6 * dof * n));
    for qc in q32.chunks(small * dof) {
        let (p, j) = robot.jacobian(&Joints::borrowed(qc, dof).unwrap(), Frame::Body).unwrap();
        want_poses.extend(p.into_vec());
        want_jac.extend(j.into_vec());
    }
    let bits32 =
        |a: &[f32], b: &[f32]| a.len() == b.len() && a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
    assert!(bits32(poses.as_slice(), &want_poses), "jacobian poses");
    assert!(bits32(jacobians.as_slice(), &want_jac), "jacobian matrices");
}

fn check_dynamics(chain: &Chain, n: usize, rng: &mut Rng) {
    let g = nalgebra::Vector3::from(screwbatch::dynamics::STANDARD_GRAVITY);
    let model = fast::dynamics::FastModel::new(chain, &g);
    // Into a buffer poisoned with NaN, so that an element the kernel misses fails the comparison
    // (`run` itself hands out a zeroed buffer).
    let errors = common::dynamics::errors(chain, n, rng, |algo, batch| {
        let mut out = vec![f64::NAN; batch.q.len() / chain.dof() * algo.out_len(chain.dof())];
        fast::dynamics::run_into(&model, algo, batch, &mut out).unwrap();
        out
    });
    for (algo, err) in errors {
        let tol = common::dynamics::tolerance_f32(algo, chain.dof());
        eprintln!("{} {} × {n}: relative error {err:.2e} (tolerance {tol:.0e})", chain.name(), algo.name());
        assert!(err <= tol, "{} {} × {n}: {err:e} > {tol:e}", chain.name(), algo.name());
    }
}

#[test]
fn dynamics_on_builtins_at_awkward_sizes() {
    let mut rng = Rng::fresh("fast_dynamics_builtins");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        for n in [1, 15, 17, 1000, 16 * 16 + 3] {
            check_dynamics(&chain, n, &mut rng);
        }
    }
}

#[test]
fn dynamics_on_random_chains_of_1_to_32_joints() {
    let mut rng = Rng::fresh("fast_dynamics_random");
    for dof in [1, 2, 3, 6, 7, 9, 16, 32] {
        let chain = random_chain(&mut rng, dof);
        check_dynamics(&chain, 130, &mut rng);
    }
}

#[test]
fn dynamics_refuses_bad_batches_and_massless_chains() {
    use screwbatch::dynamics::{Algorithm, Batch};
    let g = nalgebra::Vector3::from(screwbatch::dynamics::STANDARD_GRAVITY);
    let chain = model::load("panda", None).unwrap();
    let model = fast::dynamics::FastModel::new(&chain, &g);
    let empty: Batch = Batch { q: &[], qd: &[], qdd_or_tau: &[] };
    assert!(fast::dynamics::run(&model, Algorithm::Rnea, &empty).unwrap().is_empty());
    let q = vec![0.1; 14];
    let mut qd = vec![0.0; 14];
    qd[9] = f64::INFINITY;
    let e = fast::dynamics::run(&model, Algorithm::Rnea, &Batch { q: &q, qd: &qd, qdd_or_tau: &[0.0; 14] })
        .unwrap_err();
    assert!(e.to_string().contains("row 1") && e.to_string().contains("panda_joint3"), "{e}");
    let e =
        fast::dynamics::run(&model, Algorithm::Aba, &Batch { q: &q, qd: &[0.0; 14], qdd_or_tau: &[0.0; 7] })
            .unwrap_err();
    assert!(e.to_string().contains("τ"), "{e}");
    // Nothing with mass beyond the last joint: M is singular, and forward dynamics says so.
    let mut rng = Rng::fresh("fast_dynamics_massless");
    let light = common::without_mass(&random_chain(&mut rng, 3), 2);
    let model = fast::dynamics::FastModel::new(&light, &g);
    let q = rng.configuration(&light);
    let e =
        fast::dynamics::run(&model, Algorithm::Aba, &Batch { q: &q, qd: &[0.0; 3], qdd_or_tau: &[1.0; 3] })
            .unwrap_err();
    assert!(e.to_string().contains("mass") && e.to_string().contains("j2"), "{e}");
}

#[test]
fn rigid_bodies_follow_the_reference() {
    use screwbatch::dynamics::rigid::{Integrator, Steps};
    let mut rng = Rng::fresh("fast_bodies");
    let gravity = nalgebra::Vector3::new(0.0, 0.0, -9.81);
    for n in [1, 17, 67] {
        let run = common::bodies::random(&mut rng, n);
        for integrator in Integrator::ALL {
            let steps = Steps { integrator, dt: 1e-3, steps: 300, record_every: 100 };
            let got = fast::bodies::simulate(&run.0, &run.1, &run.2, &gravity, &steps).unwrap();
            let worst = common::bodies::worst_error(&run, &gravity, &steps, &got);
            // As on the GPU: f32 rounding over 300 steps, relative to each state's size.
            eprintln!("{} × {n}: max relative error {worst:.2e} (tolerance 2e-5)", integrator.name());
            assert!(worst <= 2e-5, "{} × {n}: {worst:e}", integrator.name());
        }
    }
}

#[test]
fn rigid_bodies_midpoint_keeps_energy_and_refuses_bad_runs() {
    use screwbatch::dynamics::rigid::{self, Integrator, Steps};
    use screwbatch::lie::Wrench;
    let mut rng = Rng::fresh("fast_bodies_energy");
    let (bodies, states, _) = common::bodies::random(&mut rng, 130);
    let zero = vec![Wrench::zero(); 130];
    let g = nalgebra::Vector3::zeros();
    let steps = Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: 2000, record_every: 0 };
    let (finals, _) = fast::bodies::simulate(&bodies, &states, &zero, &g, &steps).unwrap();
    let worst = common::worst((0..130).map(|i| rigid::drift(&bodies[i], &states[i], &finals[i], &g).0));
    eprintln!("midpoint f32, 2000 steps: relative energy drift {worst:.2e}");
    // The GPU's bounds (f32 rounding alone, tests/gpu_bodies.rs).
    assert!(worst < 2e-5, "{worst}");
    let skew = common::bodies::worst_skew(&finals);
    eprintln!("midpoint f32, 2000 steps: max |RᵀR − 1| {skew:.2e}");
    assert!(skew < 1e-6, "{skew}");
    let mut bad = states[..3].to_vec();
    bad[2].twist.v.y = f64::NAN;
    let e = fast::bodies::simulate(&bodies[..3], &bad, &zero[..3], &g, &steps).unwrap_err();
    assert!(e.to_string().contains("body 2"), "{e}");
    let e = fast::bodies::simulate(&bodies[..3], &states[..3], &zero[..3], &g, &Steps { dt: 0.0, ..steps })
        .unwrap_err();
    assert!(e.to_string().contains("dt = 0"), "{e}");
    let (f, r) = fast::bodies::simulate(&[], &[], &[], &g, &steps).unwrap();
    assert!(f.is_empty() && r.is_empty());
}

#[test]
fn ik_solutions_reach_their_targets() {
    use screwbatch::kinematics::ik::{IkOptions, pose_error};
    let mut rng = Rng::fresh("fast_ik");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        // As the GPU's test: 301 targets × 32 seeds (two blocks of 16 lanes per target, the second
        // solved only if the first converged nowhere); then 16 seeds, a block per target; then 5,
        // blocks that mix targets, the last one partly empty.
        let n = 301;
        let targets: Vec<_> = (0..n).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
        for seeds in [32, 16, 5] {
            let best =
                fast::ik::solve_batch(&chain, &targets, seeds, rng.next_u64(), &IkOptions::f32()).unwrap();
            assert_eq!(best.len(), n);
            let mut converged = 0;
            for (s, t) in best.iter().zip(&targets) {
                for (x, j) in s.q.iter().zip(chain.joints()) {
                    assert!(j.limits.unwrap().contains(*x), "{name}: {} = {x}", j.name);
                }
                // What the solve reports is what the reference measures, to f32 rounding.
                let e = pose_error(&fk_space(&chain, &s.q), t);
                let (p, r) = (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm());
                assert!(
                    (p - s.position_error).abs() <= 2e-6 && (r - s.orientation_error).abs() <= 2e-5,
                    "{name}"
                );
                if s.converged {
                    converged += 1;
                    // Checked in f64 by the reference: 1e-5 m and 1e-4 rad (the redundancy issue).
                    assert!(p <= 1e-5 && r <= 1e-4, "{name}: {p:e} m, {r:e} rad");
                }
            }
            let rate = converged as f64 / n as f64;
            eprintln!(
                "{name}: fast f32 reached {converged}/{n} targets with {seeds} seeds ({:.1}%)",
                100.0 * rate
            );
            // With 16 seeds the reference reaches about 99.5% (44% per seed on the Panda); with 5,
            // a block holds the seeds of three or four targets, each stopping on its own, and
            // 1 − 0.56⁵ ≈ 94% of the Panda's targets are reached.
            let bound = match seeds {
                32 => 0.99,
                16 => 0.98,
                _ => 0.85,
            };
            assert!(rate >= bound, "{name}, {seeds} seeds: {rate}");
        }
    }
}

/// As on the GPU: the seeds that stop once one has converged choose what `first_converged`
/// chooses from every seed run to its end, to the bit. Up to 16 seeds a target's seeds share a
/// block (or two, with 5); past 16 the blocks run one after another, and a later block could do
/// better, so the property is for 16 or fewer.
#[test]
fn ik_seeds_that_stop_at_the_first_convergence_choose_as_if_all_ran_on() {
    use screwbatch::kinematics::ik::{IkOptions, first_converged};
    let mut rng = Rng::fresh("fast_ik_first");
    let chain = model::load("panda", None).unwrap();
    for (n, count) in [(37, 16), (41, 5)] {
        let targets: Vec<_> = (0..n).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
        let seed = rng.next_u64();
        let all = fast::ik::solve_all(&chain, &targets, count, seed, &IkOptions::f32()).unwrap();
        let chosen = fast::ik::solve_batch(&chain, &targets, count, seed, &IkOptions::f32()).unwrap();
        for (t, (runs, s)) in all.chunks(count).zip(&chosen).enumerate() {
            let e = first_converged(runs);
            assert_eq!(
                (&s.q, s.converged, s.iterations, s.position_error, s.orientation_error),
                (&e.q, e.converged, e.iterations, e.position_error, e.orientation_error),
                "{count} seeds, target {t}"
            );
        }
    }
}

#[test]
fn ik_refuses_bad_targets_and_takes_empty_batches() {
    use screwbatch::kinematics::ik::IkOptions;
    let chain = model::load("panda", None).unwrap();
    let mut bad = fk_space(&chain, chain.zero_configuration().as_slice());
    assert!(fast::ik::solve_batch(&chain, &[], 4, 0, &IkOptions::f32()).unwrap().is_empty());
    bad.p.x = f64::NAN;
    let e = fast::ik::solve_batch(&chain, &[bad, bad], 4, 0, &IkOptions::f32()).unwrap_err();
    assert!(e.to_string().contains("target 0"), "{e}");
    // Every pair of a batch, seed by seed: targets × seeds solutions.
    let t = fk_space(&chain, &[0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5]);
    assert_eq!(fast::ik::solve_all(&chain, &[t; 3], 5, 7, &IkOptions::f32()).unwrap().len(), 15);
    // 3 targets × 2^31 seeds: past the seeds' 32-bit index, an error before anything is drawn
    // (called directly, not only through the batched API).
    for e in [
        fast::ik::solve_all(&chain, &[t; 3], 1 << 31, 7, &IkOptions::f32()).unwrap_err(),
        fast::ik::solve_batch(&chain, &[t; 3], 1 << 31, 7, &IkOptions::f32()).unwrap_err(),
    ] {
        assert!(e.to_string().contains("3 targets × 2147483648 seeds"), "{e}");
    }
}
