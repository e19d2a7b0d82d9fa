//! Inverse kinematics on the fast path: the damped least squares of [`crate::kinematics::ik`]
//! in f32, [`LANES`] (target, seed) pairs per block, every core, each lane iterating until it
//! converges, with its own damping. The seeds are those of [`ik::seeds`]; the orientation error
//! is `so3_log` over the lanes (`fast::lanes`).

use rayon::prelude::*;

use super::FastChain;
use super::lanes::{
    F, LANES, M3, SHADER, V3, array, change_frame, cross, dot, joint_values, mat_mul, mat_vec, so3_log,
    space_jacobian, sub, with_best_simd,
};
use crate::error::Result;
use crate::kinematics::ik::{self, IkOptions, IkSolution, MAX_STEP};
use crate::lie::Pose;
use crate::model::Chain;

/// Pairs (blocks of [`LANES`]) per rayon task.
const TASK: usize = 2;

/// Every (target, seed) pair's solution, target by target: `targets.len() × count`.
pub fn solve_all(
    chain: &Chain,
    targets: &[Pose],
    count: usize,
    seed: u64,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    solve_pairs(chain, targets, 0, count, seed, options, false)
}

/// The pairs of [`solve_all`], of targets from the batch's `first` on; with `first_converged`,
/// a target's seeds stop once one of them has converged (the others keep the error they had
/// then).
fn solve_pairs(
    chain: &Chain,
    targets: &[Pose],
    first: usize,
    count: usize,
    seed: u64,
    options: &IkOptions,
    first_converged: bool,
) -> Result<Vec<IkSolution>> {
    let (fast, limits) = prepare(chain, targets, first, count)?;
    chain.sampling_limits()?;
    let pairs: Vec<Pair> = targets
        .par_iter()
        .enumerate()
        .flat_map_iter(|(t, target)| {
            let seeds = ik::seeds(chain, seed, first + t, count).expect("the limits were checked");
            seeds.into_iter().map(move |s| (t, target, s))
        })
        .collect();
    Ok(pairs
        .par_chunks(TASK * LANES)
        .flat_map_iter(|task| {
            task.chunks(LANES).flat_map(|block| solve_block(&fast, &limits, block, options, first_converged))
        })
        .collect())
}

/// The best solution per target, by [`ik::first_converged`] as [`crate::gpu::ik::solve_batch`]
/// chooses it. Seeds stop once one has converged: within a block of [`LANES`], and with more
/// seeds than a block, block after block.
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
/// each target takes the seeds of its index in the batch, as
/// [`crate::kinematics::ik::solve_batch_from`].
pub fn solve_batch_from(
    chain: &Chain,
    targets: &[Pose],
    first: usize,
    count: usize,
    seed: u64,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    let count = count.max(1);
    if count <= LANES {
        let all = solve_pairs(chain, targets, first, count, seed, options, true)?;
        return Ok(all.par_chunks(count).map(|runs| ik::first_converged(runs).clone()).collect());
    }
    let (fast, limits) = prepare(chain, targets, first, count)?;
    chain.sampling_limits()?;
    Ok(targets
        .par_iter()
        .enumerate()
        .map(|(t, target)| {
            let seeds = ik::seeds(chain, seed, first + t, count).expect("the limits were checked");
            let mut runs = Vec::with_capacity(count);
            for chunk in seeds.chunks(LANES) {
                let block: Vec<Pair> = chunk.iter().map(|s| (t, target, s.clone())).collect();
                runs.extend(solve_block(&fast, &limits, &block, options, true));
                if runs.iter().any(|r| r.converged) {
                    break;
                }
            }
            ik::first_converged(&runs).clone()
        })
        .collect())
}

/// The chain's f32 constants and limits; refuses a target that is not finite, and more (target,
/// seed) pairs than [`ik::MAX_SEED_PAIRS`] (counting the `first` targets before these).
fn prepare(chain: &Chain, targets: &[Pose], first: usize, count: usize) -> Result<(FastChain, Limits)> {
    ik::check_targets(targets)?;
    ik::check_seed_pairs((first + targets.len()) as u64, count)?;
    let exact = chain.bounds();
    let limits = Limits {
        lower: exact.iter().map(|l| l.0 as f32).collect(),
        upper: exact.iter().map(|l| l.1 as f32).collect(),
        exact,
    };
    Ok((FastChain::checked(chain)?, limits))
}

struct Limits {
    lower: Vec<f32>,
    upper: Vec<f32>,
    /// The f64 limits: the f32 ones are rounded, and solutions are clamped to these.
    exact: Vec<(f64, f64)>,
}

/// A target's index, the target, and one seed.
type Pair<'a> = (usize, &'a Pose, Vec<f64>);

/// A block's state at one configuration: q, the tip error `(ω, v)` and the world-aligned
/// Jacobian's columns.
#[derive(Clone)]
struct Point {
    q: Vec<F>,
    /// The joint values of a coupled chain.
    joints: Vec<F>,
    ew: V3,
    ev: V3,
    columns: Vec<[F; 6]>,
}

fn solve_block(
    chain: &FastChain,
    limits: &Limits,
    block: &[Pair],
    options: &IkOptions,
    first_converged: bool,
) -> Vec<IkSolution> {
    let (n, count) = (chain.dof(), block.len());
    // Lanes past `count` chase the first target from its seed: valid, and never read.
    let pick = |l: usize| if l < count { l } else { 0 };
    let goal_r: M3 = array(|i| array(|k| F(array(|l| block[pick(l)].1.r[(i, k)] as f32))));
    let goal_p: V3 = array(|a| F(array(|l| block[pick(l)].1.p[a] as f32)));
    let q0: Vec<F> = (0..n)
        .map(|j| {
            let q = F(array(|l| block[pick(l)].2[j] as f32));
            clamp(q, limits.lower[j], limits.upper[j])
        })
        .collect();
    let (tol_p, tol_r) = (options.position_tolerance as f32, options.orientation_tolerance as f32);
    // Lanes of one target (with `first_converged`), so that one lane's success stops the others;
    // past `count`, each lane alone (and stopped from the start).
    let group: [usize; LANES] = array(|l| match (l < count, first_converged) {
        (true, true) => block[l].0,
        (true, false) => usize::MAX - LANES + l,
        (false, _) => usize::MAX - 2 * LANES + l,
    });
    let idle: [bool; LANES] = array(|l| l >= count);
    let (q, iterations, ep, er) = with_best_simd(
        #[inline(always)]
        || {
            let goal = Goal { r: goal_r, p: goal_p, tol_p, tol_r, group, idle };
            iterate(chain, limits, &goal, q0, options.max_iterations, options.damping as f32)
        },
    );
    (0..count)
        .map(|l| IkSolution {
            q: q.iter().zip(&limits.exact).map(|(x, (lo, hi))| f64::from(x.0[l]).clamp(*lo, *hi)).collect(),
            converged: ep.0[l] <= tol_p && er.0[l] <= tol_r,
            iterations: iterations[l],
            position_error: f64::from(ep.0[l]),
            orientation_error: f64::from(er.0[l]),
        })
        .collect()
}

#[inline(always)]
fn clamp(x: F, lo: f32, hi: f32) -> F {
    x.map(|v| v.clamp(lo, hi))
}

/// The tip error and world-aligned Jacobian at `p.q`, into `p`.
#[inline(always)]
fn evaluate(chain: &FastChain, goal_r: &M3, goal_p: &V3, p: &mut Point) {
    let h = space_jacobian::<SHADER>(chain, joint_values(chain, &p.q, &mut p.joints), &mut p.columns);
    for col in &mut p.columns {
        change_frame(col, &h, crate::kinematics::Frame::WorldAligned);
    }
    // R_t Rᵀ, then its log.
    let r: M3 = array(|i| array(|k| h.r[3 * i + k]));
    let rel: M3 = array(|i| array(|k| dot(&goal_r[i], &r[k])));
    p.ew = so3_log(&rel);
    p.ev = sub(goal_p, &h.p);
}

#[inline(always)]
fn norms(p: &Point) -> (F, F) {
    (dot(&p.ev, &p.ev).map(f32::sqrt), dot(&p.ew, &p.ew).map(f32::sqrt))
}

/// `Jᵀ (J Jᵀ + λ 1)⁻¹ e` by the 3x3 blocks of `G = [[A, B], [Bᵀ, C]]` and the Schur complement
/// `S = C − Bᵀ A⁻¹ B`, as `shaders/ik.wgsl`; columns with `held` set leave the solve.
#[inline(always)]
fn dls_step(p: &Point, damping: F, held: &[[bool; LANES]], dq: &mut [F]) {
    let zero = [[F::ZERO; 3]; 3];
    let (mut a, mut b, mut c) = (zero, zero, zero);
    for i in 0..3 {
        a[i][i] = damping;
        c[i][i] = damping;
    }
    for (col, h) in p.columns.iter().zip(held) {
        let col = live(col, h);
        for i in 0..3 {
            for k in 0..3 {
                a[i][k] = a[i][k] + col[i] * col[k];
                b[i][k] = b[i][k] + col[i] * col[3 + k];
                c[i][k] = c[i][k] + col[3 + i] * col[3 + k];
            }
        }
    }
    let ai = inverse3(&a);
    let bt: M3 = array(|i| array(|k| b[k][i]));
    let ai_b = mat_mul(&ai, &b);
    let schur: M3 = array(|i| array(|k| c[i][k] - dot(&bt[i], &col_of(&ai_b, k))));
    let yv = mat_vec(&inverse3(&schur), &sub(&p.ev, &mat_vec(&bt, &mat_vec(&ai, &p.ew))));
    let yw = mat_vec(&ai, &sub(&p.ew, &mat_vec(&b, &yv)));
    for ((d, col), h) in dq.iter_mut().zip(&p.columns).zip(held) {
        let col = live(col, h);
        *d = dot(&[col[0], col[1], col[2]], &yw) + dot(&[col[3], col[4], col[5]], &yv);
    }
}

/// A column with the lanes that hold its joint zeroed.
#[inline(always)]
fn live(col: &[F; 6], held: &[bool; LANES]) -> [F; 6] {
    array(|e| F::select(held, F::ZERO, col[e]))
}

#[inline(always)]
fn col_of(m: &M3, k: usize) -> V3 {
    [m[0][k], m[1][k], m[2][k]]
}

/// The inverse by cofactors: rows of `M⁻¹` are `(m_1 × m_2, m_2 × m_0, m_0 × m_1)ᵀ / det`, by
/// columns `m_k` of M.
#[inline(always)]
fn inverse3(m: &M3) -> M3 {
    let (c0, c1, c2) = (col_of(m, 0), col_of(m, 1), col_of(m, 2));
    let inv_det = dot(&c0, &cross(&c1, &c2)).map(|d| 1.0 / d);
    let rows = [cross(&c1, &c2), cross(&c2, &c0), cross(&c0, &c1)];
    array(|i| array(|k| rows[i][k] * inv_det))
}

/// What the lanes chase: the target pose, the tolerances, which lanes belong to one target
/// (a converged lane stops its group), and which lanes hold no pair.
struct Goal {
    r: M3,
    p: V3,
    tol_p: f32,
    tol_r: f32,
    group: [usize; LANES],
    idle: [bool; LANES],
}

/// The iterations of [`ik::solve`], every lane with its own damping; returns q, the iterations
/// per lane, and the final position and orientation errors.
#[inline(always)]
fn iterate(
    chain: &FastChain,
    limits: &Limits,
    goal: &Goal,
    q0: Vec<F>,
    max_iterations: usize,
    damping0: f32,
) -> (Vec<F>, [usize; LANES], F, F) {
    let n = chain.dof();
    let (goal_r, goal_p) = (&goal.r, &goal.p);
    // Every buffer is made once: the trial point, the step, the locked joints.
    let joints = vec![F::ZERO; chain.joint_count()];
    let mut point =
        Point { q: q0, joints, ew: [F::ZERO; 3], ev: [F::ZERO; 3], columns: vec![[F::ZERO; 6]; n] };
    evaluate(chain, goal_r, goal_p, &mut point);
    let mut trial = point.clone();
    let free = vec![[false; LANES]; n];
    let mut held = free.clone();
    let mut dq = vec![F::ZERO; n];
    let mut damping = F::splat(damping0);
    let mut iterations = [0usize; LANES];
    for _ in 0..max_iterations {
        let (ep, er) = norms(&point);
        let converged: [bool; LANES] = array(|l| ep.0[l] <= goal.tol_p && er.0[l] <= goal.tol_r);
        let done: [bool; LANES] = array(|l| {
            goal.idle[l]
                || (0..LANES).any(|k| converged[k] && !goal.idle[k] && goal.group[k] == goal.group[l])
        });
        if done.iter().all(|&d| d) {
            break;
        }
        for l in 0..LANES {
            iterations[l] += usize::from(!done[l]);
        }
        dls_step(&point, damping, &free, &mut dq);
        // Joints held at a limit that the step would push past are locked for this step.
        for (k, h) in held.iter_mut().enumerate() {
            *h = array(|l| {
                let (q, d) = (point.q[k].0[l], dq[k].0[l]);
                (q <= limits.lower[k] && d < 0.0) || (q >= limits.upper[k] && d > 0.0)
            });
        }
        if held.iter().any(|h| h.iter().any(|&x| x)) {
            dls_step(&point, damping, &held, &mut dq);
        }
        // A trust region per lane, then the clamp.
        let mut largest = F::ZERO;
        for d in &dq {
            largest = F(array(|l| largest.0[l].max(d.0[l].abs())));
        }
        let scale = largest.map(|x| if x > MAX_STEP as f32 { MAX_STEP as f32 / x } else { 1.0 });
        for (k, t) in trial.q.iter_mut().enumerate() {
            *t = clamp(point.q[k] + dq[k] * scale, limits.lower[k], limits.upper[k]);
        }
        evaluate(chain, goal_r, goal_p, &mut trial);
        let (e_old, e_new) = (error_norm(&point), error_norm(&trial));
        let better: [bool; LANES] = array(|l| !done[l] && e_new.0[l] < e_old.0[l]);
        let worse: [bool; LANES] = array(|l| !done[l] && !better[l]);
        point.take(&better, &trial);
        damping = F::select(&better, damping.map(|d| (d / 3.0).max(1e-12)), damping);
        damping = F::select(&worse, damping.map(|d| (d * 4.0).min(1e6)), damping);
    }
    let (ep, er) = norms(&point);
    (point.q, iterations, ep, er)
}

#[inline(always)]
fn error_norm(p: &Point) -> F {
    (dot(&p.ew, &p.ew) + dot(&p.ev, &p.ev)).map(f32::sqrt)
}

impl Point {
    /// Lane by lane, `other` where `take` is set.
    #[inline(always)]
    fn take(&mut self, take: &[bool; LANES], other: &Point) {
        for (x, y) in self.q.iter_mut().zip(&other.q) {
            *x = F::select(take, *y, *x);
        }
        self.ew = array(|i| F::select(take, other.ew[i], self.ew[i]));
        self.ev = array(|i| F::select(take, other.ev[i], self.ev[i]));
        for (x, y) in self.columns.iter_mut().zip(&other.columns) {
            *x = array(|e| F::select(take, y[e], x[e]));
        }
    }
}
