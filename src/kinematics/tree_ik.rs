//! Inverse kinematics of several frames of a tree at once: damped least squares on the stacked,
//! weighted errors and Jacobians of the frames (Nakamura & Hanafusa's damped inverse; the
//! minimum-norm inverse of the text's section 2.2.3), with adaptive damping (Levenberg–Marquardt)
//! and joint limits respected by projection, many seeds per target. The f64 reference.
//!
//! It follows the chain's solver ([`super::ik`]) in everything but the stacking:
//!
//! - the error of frame `f` is the world-aligned twist that would carry it onto its target,
//!   `e_f = (log(R_t Rᵀ), p_t − p)` ([`pose_error`]), against the world-aligned Jacobian of the
//!   frame ([`frame_jacobian`] in [`Frame::WorldAligned`], `6 × nv`);
//! - each part is weighted, `(w_o e_ω, w_p e_v)` and the same rows of `J`; a part of weight 0
//!   leaves the solve (a foot's position only, say);
//! - the step is `Δv = Jᵀ (J Jᵀ + λ 1)⁻¹ e` over the stacked rows (the same `λ` as
//!   [`super::ik::dls_step`]: some texts write `λ²`), or the equal `(JᵀJ + λ 1)⁻¹ Jᵀ e` when
//!   there are more rows than velocities; it is applied by [`Tree::integrate`] for unit time, so
//!   a free base moves on SE(3) and its quaternion stays unit (it is normalised again after each
//!   step, against rounding);
//! - a step that lowers the weighted `|e|` is taken and `λ` shrinks (÷3, to 1e-12); otherwise `λ`
//!   grows (×4, to 1e6) and the step is tried again; a step is at most [`MAX_STEP`] in each
//!   velocity (rad, m); a joint held at a limit that the step would push past is locked for the
//!   step (its column leaves the solve);
//! - after each step, each revolute or prismatic coordinate is clamped into its [`bounds`]: its
//!   own limits and those of the mimic joints it drives, as [`crate::Chain::bounds`].
//!
//! Converged when every weighted part is within the tolerances of [`IkOptions`]: `|p_t − p| ≤
//! position_tolerance` (m) for each frame of position weight > 0, `|log(R_t Rᵀ)| ≤
//! orientation_tolerance` (rad) for each of orientation weight > 0.

use nalgebra::{DMatrix, DVector, Vector6};

use super::Frame;
use super::ik::{IkOptions, IkSolution, MAX_STEP, best, check_seed_pairs, pose_error};
use super::tree::{frame_jacobian, frame_pose};
use crate::error::Result;
use crate::lie::Pose;
use crate::model::{Motion, Tree};

/// How much each part of a frame's error counts: its position (per metre) and its orientation
/// (per radian), each finite and ≥ 0; 0 drops that part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameWeight {
    pub position: f64,
    pub orientation: f64,
}

impl FrameWeight {
    /// The whole pose, both parts at 1.
    pub const POSE: Self = Self { position: 1.0, orientation: 1.0 };
    /// The position alone (a foot's contact point).
    pub const POSITION: Self = Self { position: 1.0, orientation: 0.0 };
    /// The orientation alone.
    pub const ORIENTATION: Self = Self { position: 0.0, orientation: 1.0 };
}

impl Default for FrameWeight {
    fn default() -> Self {
        Self::POSE
    }
}

/// A coordinate of `q` with limits: where it is in `q` and in `v`, and its range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    pub q_index: usize,
    pub v_index: usize,
    pub lower: f64,
    pub upper: f64,
}

/// The limited coordinates of the tree: each revolute or prismatic joint's limits, intersected
/// with those of the mimic joints it drives (`lower ≤ a q + b ≤ upper`, solved for `q`), as
/// [`crate::Chain::bounds`] takes them. A coordinate limited by none is not listed, nor are a
/// free or planar joint's.
///
/// ```
/// use screwbatch::kinematics::tree_ik::bounds;
/// use screwbatch::model::{Base, Tree};
/// let panda = Tree::builtin("panda", Base::Free)?;
/// let b = bounds(&panda);
/// // The arm's seven joints and the left finger, whose range is also its mimic's.
/// assert_eq!(b.len(), 8);
/// assert_eq!((b[0].q_index, b[0].v_index), (7, 6));
/// assert!((b[7].lower, b[7].upper) == (0.0, 0.04));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn bounds(tree: &Tree) -> Vec<Bound> {
    let mut out: Vec<Bound> = Vec::new();
    let one = |m: &Motion| matches!(m, Motion::Revolute(_) | Motion::Prismatic(_));
    for j in tree.joints().iter().filter(|j| one(&j.motion)) {
        let Some(l) = j.limits else { continue };
        let (lower, upper) = match j.mimic {
            None => (l.lower, l.upper),
            Some(f) if f.multiplier != 0.0 => {
                let (x, y) = ((l.lower - f.offset) / f.multiplier, (l.upper - f.offset) / f.multiplier);
                (x.min(y), x.max(y))
            }
            // θ = b whatever q: no bound on q.
            Some(_) => continue,
        };
        match out.iter_mut().find(|b| b.q_index == j.q_index) {
            Some(b) => {
                b.lower = b.lower.max(lower);
                b.upper = b.upper.min(upper);
            }
            None => out.push(Bound { q_index: j.q_index, v_index: j.v_index, lower, upper }),
        }
    }
    out.sort_by_key(|b| b.q_index);
    out
}

/// `q` into the bounds (as `max(lower)` then `min(upper)`: an empty range, from a mimic's limits
/// that disagree with its master's, lands on `upper` rather than panicking), and each free
/// joint's quaternion back to unit norm.
fn settle(tree: &Tree, bounds: &[Bound], q: &mut [f64]) {
    for b in bounds {
        q[b.q_index] = q[b.q_index].max(b.lower).min(b.upper);
    }
    for j in tree.joints().iter().filter(|j| j.mimic.is_none() && j.motion == Motion::Free) {
        let r = &mut q[j.q_index + 3..j.q_index + 7];
        let norm = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            r.iter_mut().for_each(|x| *x /= norm);
        }
    }
}

/// The damped least-squares step `Jᵀ (J Jᵀ + λ 1)⁻¹ e` for `J` of `m ≤ n` rows, and the same
/// vector as `(JᵀJ + λ 1)⁻¹ Jᵀ e` (an `n × n` solve) for more rows than columns; zero where the
/// damped matrix is not positive definite (`λ ≤ 0` on a singular `J`).
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use screwbatch::kinematics::tree_ik::stacked_step;
/// // Three rows on two columns: the tall form, the same as the wide one's would be.
/// let j = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
/// let e = DVector::from_column_slice(&[1.0, 2.0, 3.0]);
/// let wide = j.transpose() * (&j * j.transpose() + DMatrix::identity(3, 3) * 0.5).try_inverse().unwrap() * &e;
/// assert!((stacked_step(&j, &e, 0.5) - wide).amax() < 1e-14);
/// ```
pub fn stacked_step(j: &DMatrix<f64>, e: &DVector<f64>, damping: f64) -> DVector<f64> {
    let (m, n) = j.shape();
    let step = if m <= n {
        super::redundancy::damped_gram(j, damping).cholesky().map(|c| j.transpose() * c.solve(e))
    } else {
        (j.transpose() * j + DMatrix::identity(n, n) * damping)
            .cholesky()
            .map(|c| c.solve(&(j.transpose() * e)))
    };
    step.unwrap_or_else(|| DVector::zeros(n))
}

/// The weighted rows of a solve: per row block, the frame (its index in `frames`), where its
/// part starts in the frame's `(ω, v)` (0 or 3) and its weight.
fn weighted_rows(weights: &[FrameWeight]) -> Vec<(usize, usize, f64)> {
    let mut rows = Vec::new();
    for (f, w) in weights.iter().enumerate() {
        if w.orientation > 0.0 {
            rows.push((f, 0, w.orientation));
        }
        if w.position > 0.0 {
            rows.push((f, 3, w.position));
        }
    }
    rows
}

/// A configuration's joint placements and each frame's error `(log(R_t Rᵀ), p_t − p)`.
struct State {
    q: Vec<f64>,
    bodies: Vec<Pose>,
    errors: Vec<Vector6<f64>>,
}

impl State {
    fn new(tree: &Tree, frames: &[usize], targets: &[Pose], q: Vec<f64>) -> Self {
        let bodies = tree.placements(&q);
        let errors =
            frames.iter().zip(targets).map(|(&f, t)| pose_error(&frame_pose(tree, &bodies, f), t)).collect();
        Self { q, bodies, errors }
    }

    /// The stacked weighted error.
    fn stacked(&self, rows: &[(usize, usize, f64)]) -> DVector<f64> {
        let mut e = DVector::zeros(3 * rows.len());
        for (r, &(f, at, w)) in rows.iter().enumerate() {
            for k in 0..3 {
                e[3 * r + k] = w * self.errors[f][at + k];
            }
        }
        e
    }

    /// The worst `|p_t − p|` and `|log(R_t Rᵀ)|` over the frames whose part is weighted (0
    /// where no frame's is).
    fn worst(&self, weights: &[FrameWeight]) -> (f64, f64) {
        let mut out = (0.0f64, 0.0f64);
        for (e, w) in self.errors.iter().zip(weights) {
            if w.position > 0.0 {
                out.0 = out.0.max(e.fixed_rows::<3>(3).norm());
            }
            if w.orientation > 0.0 {
                out.1 = out.1.max(e.fixed_rows::<3>(0).norm());
            }
        }
        out
    }
}

/// Solves for the poses `targets` of `frames` (indices into [`Tree::frames`], distinct), weighted
/// by `weights` (one per frame), from `seed` (`nq` values; clamped into the [`bounds`] first),
/// by the damped least squares of the module's description. The inputs are not checked here:
/// the batched API that calls it checks them. The solution's `position_error` and
/// `orientation_error` are the worst over the frames whose part is weighted.
///
/// ```
/// use screwbatch::kinematics::ik::IkOptions;
/// use screwbatch::kinematics::tree::frame_poses;
/// use screwbatch::kinematics::tree_ik::{FrameWeight, solve};
/// use screwbatch::model::{Base, Tree};
/// // The Panda on a free base: its hand's whole pose and its left finger's position.
/// let panda = Tree::builtin("panda", Base::Free)?;
/// let frames = panda.select_frames("panda_hand, panda_leftfinger")?;
/// let goal = [0.3, -0.2, 0.5, 1.0, 0.0, 0.0, 0.0, 0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5, 0.02];
/// let targets = frame_poses(&panda, &goal, &frames);
/// let weights = [FrameWeight::POSE, FrameWeight::POSITION];
/// let s = solve(&panda, &frames, &targets, &weights, &panda.neutral(), &IkOptions::f64());
/// assert!(s.converged && s.position_error <= 1e-10 && s.orientation_error <= 1e-10);
/// let reached = frame_poses(&panda, &s.q, &frames);
/// assert!((reached[0].p - targets[0].p).norm() < 1e-10 && (reached[1].p - targets[1].p).norm() < 1e-10);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn solve(
    tree: &Tree,
    frames: &[usize],
    targets: &[Pose],
    weights: &[FrameWeight],
    seed: &[f64],
    options: &IkOptions,
) -> IkSolution {
    let bounds = bounds(tree);
    let rows = weighted_rows(weights);
    let mut q = seed.to_vec();
    settle(tree, &bounds, &mut q);
    let mut state = State::new(tree, frames, targets, q);
    let done = |s: &State| {
        let (p, o) = s.worst(weights);
        p <= options.position_tolerance && o <= options.orientation_tolerance
    };
    let mut e = state.stacked(&rows);
    let mut damping = options.damping;
    let mut jacobian: Option<DMatrix<f64>> = None;
    let mut iterations = 0;
    while iterations < options.max_iterations && !done(&state) {
        iterations += 1;
        let j = jacobian.get_or_insert_with(|| stacked_jacobian(tree, &state.bodies, frames, &rows));
        let mut dv = stacked_step(j, &e, damping);
        // Joints held at a limit that the step would push past are locked for this step: their
        // columns leave the solve, so the others take up the task instead of stalling.
        let locked: Vec<usize> = bounds
            .iter()
            .filter(|b| {
                let (x, d) = (state.q[b.q_index], dv[b.v_index]);
                (x <= b.lower && d < 0.0) || (x >= b.upper && d > 0.0)
            })
            .map(|b| b.v_index)
            .collect();
        if !locked.is_empty() {
            let mut j = j.clone();
            for &c in &locked {
                j.column_mut(c).fill(0.0);
            }
            dv = stacked_step(&j, &e, damping);
        }
        // A trust region: long steps overshoot into the limits, where the clamp stalls them.
        let norm = dv.amax();
        if norm > MAX_STEP {
            dv *= MAX_STEP / norm;
        }
        let mut trial = tree.integrate(&state.q, dv.as_slice(), 1.0);
        settle(tree, &bounds, &mut trial);
        let next = State::new(tree, frames, targets, trial);
        let e_next = next.stacked(&rows);
        if e_next.norm_squared() < e.norm_squared() {
            state = next;
            e = e_next;
            jacobian = None;
            damping = (damping / 3.0).max(1e-12);
        } else {
            damping = (damping * 4.0).min(1e6);
        }
    }
    let (position_error, orientation_error) = state.worst(weights);
    IkSolution { converged: done(&state), iterations, position_error, orientation_error, q: state.q }
}

/// The stacked weighted world-aligned Jacobian, `3 × rows` by `nv`.
fn stacked_jacobian(
    tree: &Tree,
    bodies: &[Pose],
    frames: &[usize],
    rows: &[(usize, usize, f64)],
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(3 * rows.len(), tree.nv());
    let mut per_frame: Vec<Option<DMatrix<f64>>> = vec![None; frames.len()];
    for (r, &(f, at, w)) in rows.iter().enumerate() {
        let jf =
            per_frame[f].get_or_insert_with(|| frame_jacobian(tree, bodies, frames[f], Frame::WorldAligned));
        j.view_mut((3 * r, 0), (3, tree.nv())).copy_from(&(jf.view((at, 0), (3, tree.nv())) * w));
    }
    j
}

/// The seeds of target `target`: `count` configurations, seed `k` the tree's random
/// configuration [`Tree::random`]`(seed, target · count + k)` (the chain's stream index,
/// [`super::ik::seeds`]), a pure function of `(seed, target, k)` for a given `count`; with
/// `initial`, seed 0 is it instead. A stream index past 2³² is an error
/// ([`super::ik::MAX_SEED_PAIRS`]), as is a prismatic joint without limits (no range to draw
/// from), naming it.
///
/// ```
/// use screwbatch::kinematics::tree_ik::seeds;
/// use screwbatch::model::{Base, Tree};
/// let tree = Tree::builtin("ur5e", Base::Free)?;
/// let s = seeds(&tree, 3, 1, 4, None)?;
/// assert_eq!((s.len(), s[0].len()), (4, 13));
/// assert_eq!(s, seeds(&tree, 3, 1, 4, None)?);
/// assert_eq!(s[2], tree.random(3, 1 * 4 + 2)?);
/// let guess = tree.neutral();
/// let g = seeds(&tree, 3, 1, 4, Some(&guess))?;
/// assert_eq!((&g[0], &g[1..]), (&guess, &s[1..]));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn seeds(
    tree: &Tree,
    seed: u64,
    target: usize,
    count: usize,
    initial: Option<&[f64]>,
) -> Result<Vec<Vec<f64>>> {
    check_seed_pairs(target as u64 + 1, count)?;
    (0..count)
        .map(|k| match (k, initial) {
            (0, Some(q)) => Ok(q.to_vec()),
            _ => tree.random(seed, (target * count + k) as u32),
        })
        .collect()
}

/// Solves from each of `seeds` in turn, stopping at the first that converges; else the best of
/// them ([`super::ik::best`]: the smallest sum of the two errors).
///
/// ```
/// use screwbatch::kinematics::ik::IkOptions;
/// use screwbatch::kinematics::tree::frame_poses;
/// use screwbatch::kinematics::tree_ik::{FrameWeight, seeds, solve_seeds};
/// use screwbatch::model::{Base, Tree};
/// let tree = Tree::builtin("iiwa14", Base::Fixed)?;
/// let tip = [tree.frames().len() - 1];
/// let targets = frame_poses(&tree, &tree.random(9, 0)?, &tip);
/// let s = solve_seeds(&tree, &tip, &targets, &[FrameWeight::POSE], &seeds(&tree, 0, 0, 8, None)?, &IkOptions::f64());
/// assert!(s.converged);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn solve_seeds(
    tree: &Tree,
    frames: &[usize],
    targets: &[Pose],
    weights: &[FrameWeight],
    seeds: &[Vec<f64>],
    options: &IkOptions,
) -> IkSolution {
    let mut runs = Vec::with_capacity(seeds.len());
    for s in seeds {
        runs.push(solve(tree, frames, targets, weights, s, options));
        if runs.last().is_some_and(|r| r.converged) {
            break;
        }
    }
    best(&runs).clone()
}
