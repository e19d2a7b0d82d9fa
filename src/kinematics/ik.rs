//! Inverse kinematics by damped least squares with adaptive damping (Levenberg–Marquardt),
//! joint limits respected by projection, many seeds per target.
//!
//! The error of a configuration is the world-aligned twist that would carry the tip onto the
//! target, `e = (log(R_t Rᵀ), p_t − p)`, and the step solves `J Δq = e` in the damped
//! least-squares sense with the world-aligned Jacobian `J`: `Δq = Jᵀ (J Jᵀ + λ 1)⁻¹ e`, a 6x6
//! solve whatever the number of joints. A step that lowers `|e|` is taken and `λ` shrinks;
//! otherwise `λ` grows and the step is tried again.

use nalgebra::{DMatrix, DVector, Vector6};

use super::{Frame, fk_space, jacobian};
use crate::error::{Error, Result};
use crate::lie::{Pose, so3};
use crate::model::Chain;

/// The largest change of one joint in one iteration (rad, or m for prismatic joints).
pub const MAX_STEP: f64 = 0.3;

/// When a solve stops.
#[derive(Clone, Copy, Debug)]
pub struct IkOptions {
    /// Converged: position error (m) and orientation error (rad) at or below these.
    pub position_tolerance: f64,
    pub orientation_tolerance: f64,
    pub max_iterations: usize,
    /// The starting damping `λ` (m², rad²).
    pub damping: f64,
}

impl IkOptions {
    /// The f64 reference: 1e-10 m and rad.
    ///
    /// ```
    /// use screwbatch::kinematics::ik::IkOptions;
    /// assert_eq!((IkOptions::f64().position_tolerance, IkOptions::f64().damping), (1e-10, 1e-3));
    /// ```
    pub fn f64() -> Self {
        Self { position_tolerance: 1e-10, orientation_tolerance: 1e-10, max_iterations: 100, damping: 1e-3 }
    }

    /// What f32 can reach, for the fast CPU path: 5e-6 m and 5e-5 rad, as the GPU's
    /// (`GpuIkOptions::for_precision(F32)`), half the redundancy issue's 1e-5 m and 1e-4 rad.
    ///
    /// ```
    /// use screwbatch::kinematics::ik::IkOptions;
    /// assert_eq!((IkOptions::f32().position_tolerance, IkOptions::f32().orientation_tolerance), (5e-6, 5e-5));
    /// ```
    pub fn f32() -> Self {
        Self { position_tolerance: 5e-6, orientation_tolerance: 5e-5, max_iterations: 100, damping: 1e-3 }
    }
}

/// Refuses a batch of targets with one that is not finite, naming it.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::Pose;
/// use screwbatch::kinematics::ik::check_targets;
/// let bad = [Pose::identity(), Pose::from_translation(Vector3::new(f64::NAN, 0.0, 0.0))];
/// assert_eq!(check_targets(&bad).unwrap_err().to_string(), "targets: target 1 is not finite");
/// ```
pub fn check_targets(targets: &[Pose]) -> Result<()> {
    match targets.iter().position(|t| !t.is_finite()) {
        Some(t) => {
            Err(Error::Shape { input: "targets".into(), message: format!("target {t} is not finite") })
        }
        None => Ok(()),
    }
}

/// One solve's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct IkSolution {
    pub q: Vec<f64>,
    pub converged: bool,
    pub iterations: usize,
    /// `|p_t − p|`, metres.
    pub position_error: f64,
    /// `|log(R_t Rᵀ)|`, radians.
    pub orientation_error: f64,
}

/// `e = (log(R_t Rᵀ), p_t − p)`.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::Pose;
/// use screwbatch::kinematics::ik::pose_error;
/// let h = Pose::identity();
/// let target = Pose::from_xyz_rpy([0.1, 0.0, 0.0], [0.0, 0.0, 0.2]); // 10 cm along x, 0.2 rad about z
/// let e = pose_error(&h, &target);
/// assert!((e - nalgebra::Vector6::new(0.0, 0.0, 0.2, 0.1, 0.0, 0.0)).amax() < 1e-15); // (ω, v)
/// ```
pub fn pose_error(h: &Pose, target: &Pose) -> Vector6<f64> {
    let w = so3::log(&(target.r * h.r.transpose()));
    let v = target.p - h.p;
    Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
}

/// Into [`Chain::bounds`]: each coordinate's limits and those of the mimic joints it drives.
fn clamp_to_limits(bounds: &[(f64, f64)], q: &mut [f64]) {
    for (x, &(lower, upper)) in q.iter_mut().zip(bounds) {
        *x = x.clamp(lower, upper);
    }
}

/// The damped least-squares step `Jᵀ (J Jᵀ + λ 1)⁻¹ e`: the damped minimum-norm inverse
/// ([`crate::kinematics::redundancy::min_norm_inverse`], the same convention for `λ`) applied
/// to `e`, by a solve rather than an inverse.
///
/// ```
/// use nalgebra::{DMatrix, Vector6};
/// use screwbatch::kinematics::ik::dls_step;
/// // One joint that moves the tip along x: the step asks for e_x / (1 + λ) of it.
/// let j = DMatrix::from_column_slice(6, 1, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
/// let e = Vector6::new(0.0, 0.0, 0.0, 0.5, 0.0, 0.0);
/// assert!((dls_step(&j, &e, 0.25)[0] - 0.5 / 1.25).abs() < 1e-15);
/// ```
pub fn dls_step(j: &DMatrix<f64>, e: &Vector6<f64>, damping: f64) -> DVector<f64> {
    let y = super::redundancy::damped_gram(j, damping)
        .cholesky()
        .expect("J Jᵀ + λ 1 is positive definite for λ > 0")
        .solve(&DVector::from_column_slice(e.as_slice()));
    j.transpose() * y
}

/// Solves for `target` from `seed` (clamped into the limits first).
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::fk_space;
/// use screwbatch::kinematics::ik::{IkOptions, solve};
/// let ur5e = Chain::builtin("ur5e")?;
/// let goal = [0.3, -1.2, 1.4, -0.6, 1.1, 0.2];
/// let s = solve(&ur5e, &fk_space(&ur5e, &goal), &[0.2, -1.0, 1.2, -0.5, 1.0, 0.0], &IkOptions::f64());
/// assert!(s.converged && s.position_error < 1e-10 && s.orientation_error < 1e-10);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn solve(chain: &Chain, target: &Pose, seed: &[f64], options: &IkOptions) -> IkSolution {
    let bounds = chain.bounds();
    let mut q = seed.to_vec();
    clamp_to_limits(&bounds, &mut q);
    let mut e = pose_error(&fk_space(chain, &q), target);
    let mut damping = options.damping;
    let done = |e: &Vector6<f64>| {
        e.fixed_rows::<3>(3).norm() <= options.position_tolerance
            && e.fixed_rows::<3>(0).norm() <= options.orientation_tolerance
    };
    let mut iterations = 0;
    while iterations < options.max_iterations && !done(&e) {
        iterations += 1;
        let mut j = jacobian(chain, &q, Frame::WorldAligned);
        let mut dq = dls_step(&j, &e, damping);
        // Joints held at a limit that the step would push past are locked for this step: their
        // columns leave the solve, so the others take up the task instead of stalling.
        let mut locked = false;
        for (k, &(lower, upper)) in bounds.iter().enumerate() {
            if (q[k] <= lower && dq[k] < 0.0) || (q[k] >= upper && dq[k] > 0.0) {
                j.column_mut(k).fill(0.0);
                locked = true;
            }
        }
        if locked {
            dq = dls_step(&j, &e, damping);
        }
        // A trust region: long steps overshoot into the limits, where the clamp stalls them.
        let norm = dq.amax();
        if norm > MAX_STEP {
            dq *= MAX_STEP / norm;
        }
        let mut trial: Vec<f64> = q.iter().zip(dq.iter()).map(|(a, b)| a + b).collect();
        clamp_to_limits(&bounds, &mut trial);
        let e_trial = pose_error(&fk_space(chain, &trial), target);
        if e_trial.norm() < e.norm() {
            q = trial;
            e = e_trial;
            damping = (damping / 3.0).max(1e-12);
        } else {
            damping = (damping * 4.0).min(1e6);
        }
    }
    IkSolution {
        converged: done(&e),
        iterations,
        position_error: e.fixed_rows::<3>(3).norm(),
        orientation_error: e.fixed_rows::<3>(0).norm(),
        q,
    }
}

/// The better of two solutions: converged first, then the smaller combined error.
///
/// ```
/// use screwbatch::kinematics::ik::{IkSolution, better};
/// let run = |converged, position_error| IkSolution { q: vec![], converged, iterations: 5, position_error, orientation_error: 0.0 };
/// let (a, b) = (run(true, 1e-9), run(false, 1e-12));
/// assert!(std::ptr::eq(better(&a, &b), &a)); // converged first, whatever the error
/// ```
pub fn better<'a>(a: &'a IkSolution, b: &'a IkSolution) -> &'a IkSolution {
    let key = |s: &IkSolution| (!s.converged, s.position_error + s.orientation_error);
    if (b.converged && !a.converged) || (key(b).0 == key(a).0 && key(b).1 < key(a).1) { b } else { a }
}

/// The best of several solutions of one target, by [`better`]; the first of equals.
///
/// ```
/// use screwbatch::kinematics::ik::{IkSolution, best};
/// let run = |position_error| IkSolution { q: vec![], converged: false, iterations: 100, position_error, orientation_error: 0.0 };
/// assert_eq!(best(&[run(0.3), run(0.1), run(0.2)]).position_error, 0.1);
/// ```
pub fn best(runs: &[IkSolution]) -> &IkSolution {
    runs.iter().reduce(|a, b| better(a, b)).expect("at least one solution")
}

/// The solution of a target whose seeds stop once one of them has converged (the fast path and
/// the GPU): of the converged ones, those of the fewest iterations, the best of them by
/// [`better`]; else the best. Seeds that ran on after the first convergence (on a GPU, one that
/// had not yet seen it) cannot change the choice, so it does not depend on the device's order.
///
/// ```
/// use screwbatch::kinematics::ik::{IkSolution, first_converged};
/// let run = |converged, iterations, position_error| IkSolution { q: vec![], converged, iterations, position_error, orientation_error: 0.0 };
/// // The one that converged first wins over one that converged later with a smaller error.
/// let runs = [run(false, 100, 0.5), run(true, 12, 1e-9), run(true, 30, 1e-12)];
/// assert_eq!(first_converged(&runs).iterations, 12);
/// ```
pub fn first_converged(runs: &[IkSolution]) -> &IkSolution {
    let fewest = runs.iter().filter(|r| r.converged).map(|r| r.iterations).min();
    match fewest {
        Some(m) => {
            runs.iter().filter(|r| r.converged && r.iterations == m).reduce(|a, b| better(a, b)).unwrap()
        }
        None => best(runs),
    }
}

pub use crate::sampling::seed_word;

/// The most `(target, seed)` pairs that one stream of seeds tells apart: seed `k` of target `t`
/// is drawn from the 32-bit index `t · seeds + k`, here and on the GPU (`shaders/ik.wgsl`).
pub const MAX_SEED_PAIRS: u64 = 1 << 32;

/// Refuses `targets × seeds` past [`MAX_SEED_PAIRS`], where the seeds would repeat.
pub fn check_seed_pairs(targets: u64, seeds: usize) -> Result<()> {
    if targets.saturating_mul(seeds as u64) > MAX_SEED_PAIRS {
        return Err(Error::parameter(
            "seeds",
            seeds,
            format!(
                "{targets} targets × {seeds} seeds is past the {MAX_SEED_PAIRS} (target, seed) pairs that \
                 the seeds' 32-bit index tells apart, after which they would repeat: split the targets"
            ),
        ));
    }
    Ok(())
}

/// The seeds of target `t`: `seeds` configurations uniform within the limits, a pure function
/// of `(seed, t, k)`. The GPU draws the same ones itself (`seed_joint` in `shaders/ik.wgsl`),
/// in f32 to within its rounding.
/// A prismatic joint without limits has no range to draw from: an error that names it. So is a
/// seed past [`MAX_SEED_PAIRS`], whose index would wrap onto another target's.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::ik::seeds;
/// let panda = Chain::builtin("panda")?;
/// let s = seeds(&panda, 7, 0, 4)?;
/// assert_eq!((s.len(), s[0].len()), (4, 7));
/// assert_eq!(s, seeds(&panda, 7, 0, 4)?); // a pure function of (seed, target, k)
/// // Another target, other seeds: none of target 1's is one of target 0's.
/// assert!(seeds(&panda, 7, 1, 4)?.iter().all(|x| !s.contains(x)));
/// assert!(seeds(&panda, 7, 1 << 30, 4).is_err()); // index 2^32: past MAX_SEED_PAIRS
/// assert!(s.iter().flatten().zip(panda.bounds().iter().cycle()).all(|(x, (lo, hi))| lo <= x && x <= hi));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn seeds(chain: &Chain, seed: u64, target: usize, count: usize) -> Result<Vec<Vec<f64>>> {
    use crate::sampling::{random_bits, unit};
    let s = seed_word(seed);
    let limits = chain.sampling_limits()?;
    check_seed_pairs(target as u64 + 1, count)?;
    Ok((0..count)
        .map(|k| {
            let index = (target * count + k) as u32;
            limits
                .iter()
                .enumerate()
                .map(|(j, l)| l.lower + (l.upper - l.lower) * unit(random_bits(s, index, j as u32)))
                .collect()
        })
        .collect())
}

/// Every (target, seed) pair's solve, target by target (`targets.len() × count`), none stopped
/// early, on every core: the reference twin of `fast::ik::solve_all` and `gpu::ik::solve_all`.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::fk_space;
/// use screwbatch::kinematics::ik::{IkOptions, solve_all};
/// let panda = Chain::builtin("panda")?;
/// let target = fk_space(&panda, &[0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5]);
/// let all = solve_all(&panda, &[target], 6, 0, &IkOptions::f64())?;
/// assert_eq!(all.len(), 6);
/// assert!(all.iter().filter(|s| s.converged).all(|s| s.position_error < 1e-10));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn solve_all(
    chain: &Chain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    use rayon::prelude::*;
    let pairs: Vec<(usize, Vec<f64>)> = (0..targets.len())
        .map(|t| Ok(seeds(chain, seed, t, count)?.into_iter().map(move |s| (t, s))))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .collect();
    Ok(pairs.par_iter().map(|(t, s)| solve(chain, &targets[*t], s, options)).collect())
}

/// Per target, the first of `count` seeded solves that converges (or else the best), on every
/// core.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::fk_space;
/// use screwbatch::kinematics::ik::{IkOptions, solve_batch};
/// let panda = Chain::builtin("panda")?;
/// let goals = [[0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5], [-0.5, 0.2, 0.1, -1.5, 0.4, 1.2, -0.3]];
/// let targets: Vec<_> = goals.iter().map(|q| fk_space(&panda, q)).collect();
/// let solutions = solve_batch(&panda, &targets, 16, 0, &IkOptions::f64())?;
/// assert!(solutions.iter().all(|s| s.converged && s.position_error < 1e-10));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn solve_batch(
    chain: &Chain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    solve_batch_from(chain, targets, 0, count, seed, options)
}

/// [`solve_batch`] of targets that are a block of a larger batch, from its target `first` on:
/// each target takes the seeds of its index in the batch, so that a batch solved block by block
/// is the batch solved at once.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::fk_space;
/// use screwbatch::kinematics::ik::{IkOptions, solve_batch, solve_batch_from};
/// let ur5e = Chain::builtin("ur5e")?;
/// let goals = [[0.3, -1.2, 1.4, -0.6, 1.1, 0.2], [-0.5, -0.8, 1.1, 0.4, -0.9, 0.7]];
/// let targets: Vec<_> = goals.iter().map(|q| fk_space(&ur5e, q)).collect();
/// let whole = solve_batch(&ur5e, &targets, 2, 5, &IkOptions::f64())?;
/// let second = solve_batch_from(&ur5e, &targets[1..], 1, 2, 5, &IkOptions::f64())?;
/// assert_eq!(second[0], whole[1]);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn solve_batch_from(
    chain: &Chain,
    targets: &[Pose],
    first: usize,
    count: usize,
    seed: u64,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    use rayon::prelude::*;
    chain.sampling_limits()?;
    check_seed_pairs((first + targets.len()) as u64, count.max(1))?;
    Ok(targets
        .par_iter()
        .enumerate()
        .map(|(t, target)| {
            let mut runs = Vec::new();
            for s in seeds(chain, seed, first + t, count.max(1)).expect("the limits were checked") {
                runs.push(solve(chain, target, &s, options));
                if runs.last().is_some_and(|r| r.converged) {
                    break;
                }
            }
            best(&runs).clone()
        })
        .collect())
}
