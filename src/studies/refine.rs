//! Boundary refinement of the workspace study. Plain Monte Carlo reaches the boundary voxels
//! last, because few configurations put the tip there: after the uniform samples, refinement
//! draws configurations near those whose tip landed in a boundary voxel (an occupied voxel with
//! an empty face neighbour), moved in joint space towards an empty neighbour and perturbed,
//! clamped to the limits, in rounds, until the occupied volume changes by less than a tolerance
//! from one round to the next or the sample budget is spent.
//!
//! A round draws [`PER_VOXEL`] configurations per frontier voxel on average: up to [`ACTIVE`]
//! for a voxel that is new or whose draws found a new voxel in the round before, the rest
//! spread over the others (late on, mostly the outer surface, which no configuration passes).
//! Each voxel's draws take three starts in turn from its representative (its latest sample):
//! Newton (damped least-squares) steps of the tip towards an empty neighbour's centre, the
//! first-order step of one voxel towards it, each perturbed a little; and a wider perturbation.
//!
//! Every refinement sample is a real evaluation of forward kinematics (and the measures) at a
//! configuration within the limits, so refinement never adds a voxel that no configuration
//! reaches. Its samples are biased towards the boundary, so they feed only the occupancy and
//! the per-voxel maxima ([`Reduction::add_refined`]); the densities, the histogram and the
//! percentiles stay those of the uniform samples.
//!
//! Each round is a pure function of the study's seed and of what the earlier rounds found (the
//! frontier is walked in voxel order and reduced in sample order), so a study gives the same
//! result on any number of threads.

use std::collections::HashMap;
use std::ops::Range;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::fast::FastChain;
use crate::kinematics::reach::{Grid, Plan, Reduction};
use crate::kinematics::{self, Frame, Measures};
use crate::lie::Pose;
use crate::model::Chain;
use crate::sampling::{pcg_hash, random_bits, unit};

/// The default `tolerance`: 0.5% change of volume between rounds.
pub const DEFAULT_TOLERANCE: f64 = 0.005;

/// Draws per frontier voxel and round, on average.
pub const PER_VOXEL: u64 = 8;

/// The most draws of an active voxel in a round: one that is new or whose draws reached a new
/// voxel in the round before. The other voxels (most of them, late on: the outer surface, whose
/// empty neighbours no configuration reaches) share the rest of the round, one draw at least.
pub const ACTIVE: u64 = 16;

/// Samples per block of refinement work between two calls of its `progress` (forward
/// kinematics, or the measures too), and frontier voxels per block of Newton steps: a few
/// hundredths of a second of each on a few cores.
pub const BLOCK: usize = 1 << 14;
pub const BLOCK_VOXELS: usize = 1 << 10;

/// Damped least-squares steps of the tip towards an empty neighbour's centre, per draw's start.
const NEWTON_STEPS: usize = 2;

/// The perturbation after the steps, as a fraction of each joint's range: log-uniform between
/// these.
const SCALE: (f64, f64) = (0.0002, 0.01);

/// The exploring draws' perturbation: wider, to probe both the next voxel and a few voxels away.
const WIDE: (f64, f64) = (0.002, 0.05);

/// How far to refine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refine {
    /// Stop when the volume changes by less than this fraction from one round to the next.
    pub tolerance: f64,
    /// The most samples of the whole study, the uniform ones included.
    pub max_samples: u64,
}

/// One round: the samples of the study (or of its shard) so far, uniform included, and the
/// volume after it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Round {
    pub samples: u64,
    pub frontier_voxels: u64,
    pub reachable_volume_m3: f64,
}

/// What refinement did, for the summary.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Refinement {
    /// The volume of the uniform samples alone.
    pub uniform_volume_m3: f64,
    /// The rounds; empty for merged shards (each refined its own boundary: see `shards`).
    pub rounds: Vec<Round>,
    /// Whether the last round changed the volume by less than `tolerance` (or left no frontier);
    /// false when the sample budget ran out first. Merged shards: whether every shard converged.
    pub converged: bool,
    pub tolerance: f64,
    /// The budget, uniform samples included: a shard's is its share of the study's
    /// ([`Shard::range`](crate::studies::Shard::range) of the study's `max_samples`), merged
    /// shards' their sum.
    pub max_samples: u64,
    pub refinement_samples: u64,
    #[serde(skip_deserializing, default = "note")]
    pub note: &'static str,
    /// Merged shards: what each shard's own refinement did, in shard order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shards: Vec<ShardRefinement>,
}

/// One shard's refinement, in the summary of merged shards.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShardRefinement {
    pub index: u32,
    /// The shard's uniform samples alone, and after its refinement.
    pub uniform_volume_m3: f64,
    pub reachable_volume_m3: f64,
    pub rounds: Vec<Round>,
    pub converged: bool,
    pub refinement_samples: u64,
}

fn note() -> &'static str {
    NOTE
}

impl Refinement {
    /// The refinement of merged shards (`parts`: each shard's index and refinement), whose
    /// uniform samples together reach `uniform_volume_m3`. Each shard refined the boundary of its
    /// own uniform samples, so the merged occupancy is the union of theirs: every voxel in it a
    /// real configuration's, and at least as many as any shard found. Its `rounds` are empty and
    /// each shard's are in `shards`; it converged where every shard did. The shards must share
    /// one tolerance.
    ///
    /// ```
    /// use screwbatch::studies::refine::{Refinement, Round};
    /// let part = |volume: f64, converged| Refinement {
    ///     uniform_volume_m3: 1.0,
    ///     rounds: vec![Round { samples: 150, frontier_voxels: 10, reachable_volume_m3: volume }],
    ///     converged,
    ///     tolerance: 0.005,
    ///     max_samples: 200,
    ///     refinement_samples: 50,
    ///     note: screwbatch::studies::refine::NOTE,
    ///     shards: vec![],
    /// };
    /// let m = Refinement::merged(&[(2, part(1.2, false)), (1, part(1.1, true))], 1.05)?;
    /// assert_eq!((m.max_samples, m.refinement_samples, m.converged), (400, 100, false));
    /// assert_eq!(m.shards.iter().map(|s| (s.index, s.reachable_volume_m3)).collect::<Vec<_>>(), [(1, 1.1), (2, 1.2)]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn merged(parts: &[(u32, Refinement)], uniform_volume_m3: f64) -> Result<Refinement> {
        let bad = |message: String| Error::Shape { input: "shards".into(), message };
        let first = &parts.first().ok_or_else(|| bad("no refined shard to merge".into()))?.1;
        if let Some((index, r)) = parts.iter().find(|(_, r)| r.tolerance != first.tolerance) {
            return Err(bad(format!(
                "shard {index} refined to a tolerance of {}, beside {}: shards of another study",
                r.tolerance, first.tolerance
            )));
        }
        let mut shards: Vec<ShardRefinement> = parts
            .iter()
            .map(|(index, r)| ShardRefinement {
                index: *index,
                uniform_volume_m3: r.uniform_volume_m3,
                reachable_volume_m3: r.rounds.last().map_or(r.uniform_volume_m3, |x| x.reachable_volume_m3),
                rounds: r.rounds.clone(),
                converged: r.converged,
                refinement_samples: r.refinement_samples,
            })
            .collect();
        shards.sort_by_key(|s| s.index);
        Ok(Refinement {
            uniform_volume_m3,
            rounds: Vec::new(),
            converged: parts.iter().all(|(_, r)| r.converged),
            tolerance: first.tolerance,
            max_samples: parts.iter().map(|(_, r)| r.max_samples).sum(),
            refinement_samples: parts.iter().map(|(_, r)| r.refinement_samples).sum(),
            note: NOTE,
            shards,
        })
    }
}

/// The note every refined summary carries.
pub const NOTE: &str = "refinement samples are biased towards the boundary: they feed only the occupancy \
     (the volume) and the per-voxel maxima; densities, counts, the histogram, the percentiles and the \
     near-singular fraction are those of the uniform samples alone";

/// How refinement evaluates its configurations: the reference in f64, or the fast path in f32
/// (for the fast CPU study and the GPU's, whose kernel is f32 too). The steps towards empty
/// neighbours take the reference's Jacobian either way (one per frontier voxel).
pub enum Evaluator<'a> {
    Reference(&'a Chain),
    Fast(&'a Chain, FastChain),
}

impl Evaluator<'_> {
    fn chain(&self) -> &Chain {
        match self {
            Evaluator::Reference(chain) | Evaluator::Fast(chain, _) => chain,
        }
    }

    /// Tip positions of `q` (rows of `dof`): forward kinematics alone.
    fn tips(&self, q: &[f64], dof: usize) -> Vec<[f64; 3]> {
        match self {
            Evaluator::Reference(chain) => q
                .par_chunks_exact(dof)
                .map(|qi| {
                    let p = kinematics::fk_space(chain, qi).p;
                    [p.x, p.y, p.z]
                })
                .collect(),
            Evaluator::Fast(_, fc) => {
                crate::fast::fk(fc, q).chunks_exact(12).map(|x| [x[9], x[10], x[11]]).collect()
            }
        }
    }

    /// Tip poses and measures of `q`.
    fn evaluate(&self, q: &[f64], dof: usize) -> Vec<(Pose, Measures)> {
        match self {
            Evaluator::Reference(chain) => q
                .par_chunks_exact(dof)
                .map(|qi| {
                    let j = kinematics::jacobian(chain, qi, Frame::WorldAligned);
                    (kinematics::fk_space(chain, qi), kinematics::measures(&j))
                })
                .collect(),
            Evaluator::Fast(_, fc) => crate::fast::measures::tip_and_measures(fc, q),
        }
    }
}

/// Whether voxel `v` is occupied and has a face neighbour that is not (or the grid's edge).
fn on_boundary(grid: &Grid, red: &Reduction, v: usize) -> bool {
    red.is_occupied(v) && !empty_neighbours(grid, red, v).is_empty()
}

/// The unit directions from voxel `v` to its empty face neighbours (the grid's edge counts as
/// empty).
fn empty_neighbours(grid: &Grid, red: &Reduction, v: usize) -> Vec<[f64; 3]> {
    let [nx, ny, nz] = grid.dims;
    let at = [v % nx, (v / nx) % ny, v / (nx * ny)];
    let (stride, size) = ([1, nx, nx * ny], [nx, ny, nz]);
    let mut out = Vec::new();
    for a in 0..3 {
        let mut d = [0.0; 3];
        if at[a] == 0 || !red.is_occupied(v - stride[a]) {
            d[a] = -1.0;
            out.push(d);
        }
        if at[a] + 1 == size[a] || !red.is_occupied(v + stride[a]) {
            d[a] = 1.0;
            out.push(d);
        }
    }
    out
}

/// Refines `red` (the uniform samples `uniform` of `plan`: the study's, or a shard's) in rounds,
/// within `refine.max_samples` samples in all (the shard's share of the study's, for a shard).
/// A shard's rounds draw their own perturbations (the round's seed mixes in `uniform.start`;
/// the whole study, from 0, draws as ever). `progress` hears the sample index reached,
/// `uniform.start` plus the run's samples so far, after each block of work of
/// [`BLOCK`] samples or [`BLOCK_VOXELS`] frontier voxels; an error from it stops the refinement,
/// which returns it.
pub fn refine(
    grid: &Grid,
    plan: &Plan,
    red: &mut Reduction,
    uniform: Range<u64>,
    refine: &Refine,
    evaluator: &Evaluator,
    mut progress: impl FnMut(u64) -> Result<()>,
) -> Result<Refinement> {
    let dof = plan.limits.len();
    let cell = grid.voxel.powi(3);
    let uniform_volume_m3 = red.occupied() as f64 * cell;

    // One representative configuration per boundary voxel: the first uniform sample in it, by a
    // pass of forward kinematics alone over the uniform samples (they are pure functions of the
    // index).
    let mut reps: HashMap<usize, Vec<f64>> = HashMap::new();
    let mut start = uniform.start;
    while start < uniform.end {
        let end = (start + BLOCK as u64).min(uniform.end);
        let mut q = vec![0.0; (end - start) as usize * dof];
        q.par_chunks_exact_mut(dof)
            .enumerate()
            .for_each(|(k, row)| plan.configuration((start + k as u64) as u32, row));
        for (k, p) in evaluator.tips(&q, dof).iter().enumerate() {
            if let Some(v) = grid.cell(p)
                && !reps.contains_key(&v)
                && on_boundary(grid, red, v)
            {
                reps.insert(v, q[k * dof..(k + 1) * dof].to_vec());
            }
        }
        start = end;
        progress(uniform.end)?;
    }

    let mut total = uniform.end - uniform.start;
    let stream = match uniform.start {
        0 => 0,
        first => pcg_hash(first as u32 ^ pcg_hash((first >> 32) as u32)),
    };
    let mut rounds = Vec::new();
    let mut converged = false;
    let mut previous = red.occupied();
    // The voxels whose draws found a new voxel in the last round, and the voxels found.
    let mut active = std::collections::HashSet::new();
    for round in 0u32.. {
        let mut frontier: Vec<usize> = reps.keys().copied().filter(|&v| on_boundary(grid, red, v)).collect();
        frontier.sort_unstable();
        // Voxels no longer on the boundary need no representative.
        reps.retain(|v, _| frontier.binary_search(v).is_ok());
        if frontier.is_empty() {
            converged = true;
            break;
        }
        let left = refine.max_samples.saturating_sub(total);
        let (idle, busy) = frontier
            .iter()
            .fold((0, 0), |(i, b), v| if active.contains(v) { (i, b + 1) } else { (i + 1, b) });
        // A round's draws go up to ACTIVE per active voxel (none in the first round), the rest
        // spread over the others.
        let size = round_size(frontier.len() as u64, left);
        let per_active = if busy == 0 { 0 } else { ACTIVE.min(size.saturating_sub(idle) / busy).max(1) };
        let per_idle = if idle == 0 { 0 } else { (size.saturating_sub(busy * per_active) / idle).max(1) };
        let draws_of = |v: &usize| if active.contains(v) { per_active } else { per_idle };
        let mut wanted: u64 = frontier.iter().map(draws_of).sum();
        let thinned = wanted > left;
        while wanted > left && !frontier.is_empty() {
            // The last round's budget, spread evenly over the frontier rather than spent on the
            // lowest voxel indices (the bottom of the grid).
            let len = frontier.len();
            let keep = ((len as u64 * left / wanted) as usize).min(len - 1);
            frontier = (0..keep).map(|i| frontier[i * len / keep]).collect();
            wanted = frontier.iter().map(draws_of).sum();
        }
        if frontier.is_empty() {
            break;
        }
        // Frontier voxel i draws samples offsets[i]..offsets[i + 1].
        let mut offsets = vec![0usize];
        offsets.extend(frontier.iter().scan(0usize, |at, v| {
            *at += draws_of(v) as usize;
            Some(*at)
        }));
        let n = wanted as usize;
        let seed = pcg_hash(plan.seed ^ pcg_hash(round.wrapping_add(0x5EED) ^ stream));
        // Per frontier voxel and empty neighbour, two starts: where its representative goes by
        // damped least-squares (Newton) steps of the tip towards that neighbour's centre, within
        // the limits, and by the first-order step of one voxel towards it.
        let steps_of = |&v: &usize| -> Vec<(Vec<f64>, Vec<f64>)> {
            let (_, centre) = grid.centre(v);
            let base = &reps[&v];
            let j = kinematics::jacobian(evaluator.chain(), base, Frame::WorldAligned);
            empty_neighbours(grid, red, v)
                .iter()
                .map(|d| {
                    let target = nalgebra::Vector3::from(centre) + nalgebra::Vector3::from(*d) * grid.voxel;
                    let axis: Vec<f64> = base
                        .iter()
                        .zip(towards(&j, &(nalgebra::Vector3::from(*d) * grid.voxel)))
                        .map(|(b, s)| b + s)
                        .collect();
                    (newton(evaluator.chain(), plan, base, &target), axis)
                })
                .collect()
        };
        let mut steps: Vec<Vec<(Vec<f64>, Vec<f64>)>> = Vec::with_capacity(frontier.len());
        for block in frontier.chunks(BLOCK_VOXELS) {
            steps.par_extend(block.par_iter().map(steps_of));
            progress(uniform.start + total)?;
        }
        let mut q = vec![0.0; n * dof];
        let source = |k: usize| offsets.partition_point(|&o| o <= k) - 1;
        // Each voxel's draws (counted on from one round to the next) take in turn: the Newton
        // steps towards one of its empty neighbours (in turn), the first-order step of one
        // voxel towards it, each then perturbed a little; and a wider perturbation of the
        // representative, to explore.
        q.par_chunks_exact_mut(dof).enumerate().for_each(|(k, row)| {
            let i = source(k);
            let draw = k - offsets[i] + round as usize;
            let (newton, step) = &steps[i][draw % steps[i].len()];
            match draw % 3 {
                0 => perturb(plan, seed, k as u32, newton, SCALE, row),
                1 => perturb(plan, seed, k as u32, step, SCALE, row),
                _ => perturb(plan, seed, k as u32, &reps[&frontier[i]], WIDE, row),
            }
        });
        let mut evaluated = Vec::with_capacity(n);
        for block in q.chunks(BLOCK * dof) {
            evaluated.extend(evaluator.evaluate(block, dof));
            progress(uniform.start + total + evaluated.len() as u64)?;
        }
        active.clear();
        for (k, (pose, m)) in evaluated.iter().enumerate() {
            let new = grid.cell(&[pose.p.x, pose.p.y, pose.p.z]).is_some_and(|v| !red.is_occupied(v));
            // The voxel's representative becomes its latest sample: the next round walks on
            // from there rather than from the same configuration again.
            if let Some(v) = red.add_refined(grid, pose, m) {
                reps.insert(v, q[k * dof..(k + 1) * dof].to_vec());
                if new {
                    active.insert(v);
                    active.insert(frontier[source(k)]);
                }
            }
        }
        total += n as u64;
        progress(uniform.start + total)?;
        let occupied = red.occupied();
        rounds.push(Round {
            samples: total,
            frontier_voxels: frontier.len() as u64,
            reachable_volume_m3: occupied as f64 * cell,
        });
        let change = (occupied - previous) as f64 / occupied.max(1) as f64;
        previous = occupied;
        if thinned {
            // The budget is spent, and a thinned round says nothing of convergence.
            break;
        }
        if change < refine.tolerance {
            converged = true;
            break;
        }
    }
    Ok(Refinement {
        uniform_volume_m3,
        rounds,
        converged,
        tolerance: refine.tolerance,
        max_samples: refine.max_samples,
        refinement_samples: total - (uniform.end - uniform.start),
        note: NOTE,
        shards: Vec::new(),
    })
}

/// How many configurations a round draws for a frontier of `count` voxels with `left` samples
/// of the budget left: [`PER_VOXEL`] per voxel, halved (but never below one per voxel) while
/// that would take more than half of what is left, so that a large frontier leaves rounds to
/// come.
///
/// ```text
/// round_size(100, 10_000) = 800   round_size(100, 1_000) = 400   round_size(100, 50) = 100
/// ```
fn round_size(count: u64, left: u64) -> u64 {
    let mut size = PER_VOXEL * count;
    while size > count && size > left / 2 {
        size = (size / 2).max(count);
    }
    size
}

/// `q` moved towards putting the tip at `target`: [`NEWTON_STEPS`] damped least-squares steps
/// ([`towards`]), each clamped to the limits.
fn newton(chain: &Chain, plan: &Plan, q: &[f64], target: &nalgebra::Vector3<f64>) -> Vec<f64> {
    let mut q = q.to_vec();
    for _ in 0..NEWTON_STEPS {
        let p = kinematics::fk_space(chain, &q).p;
        let step = towards(&kinematics::jacobian(chain, &q, Frame::WorldAligned), &(target - p));
        for ((x, s), l) in q.iter_mut().zip(&step).zip(&plan.limits) {
            *x = (*x + s).clamp(l.lower, l.upper);
        }
    }
    q
}

/// The joint step that moves the tip by `dp` to first order: the damped least-squares inverse
/// of the Jacobian's linear rows (world-aligned `v`, rows 3..6), `Jᵥᵀ (Jᵥ Jᵥᵀ + λ² 1)⁻¹ dp`,
/// damped with λ = 0.05 m so that a singular arm at its boundary takes a bounded step.
fn towards(j: &nalgebra::DMatrix<f64>, dp: &nalgebra::Vector3<f64>) -> Vec<f64> {
    let jv = j.rows(3, 3);
    let a = jv * jv.transpose() + nalgebra::Matrix3::identity() * 0.05f64.powi(2);
    match a.try_inverse() {
        Some(inv) => (jv.transpose() * (inv * dp)).iter().copied().collect(),
        None => vec![0.0; j.ncols()],
    }
}

/// `base` perturbed by a normal step of a log-uniform scale in `scale` times each joint's range,
/// clamped to the limits, and rounded to f32 as the uniform samples are: a pure function of
/// `(seed, k)`.
fn perturb(plan: &Plan, seed: u32, k: u32, base: &[f64], scale: (f64, f64), out: &mut [f64]) {
    let u = |dim: u32| unit(random_bits(seed, k, dim));
    let scale = scale.0 * (scale.1 / scale.0).powf(u(0));
    for (j, ((x, &b), l)) in out.iter_mut().zip(base).zip(&plan.limits).enumerate() {
        // Box–Muller: a standard normal from two uniforms (the first kept away from 0).
        let (u1, u2) = (1.0 - u(1 + 2 * j as u32), u(2 + 2 * j as u32));
        let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        *x = (b + scale * (l.upper - l.lower) * z).clamp(l.lower, l.upper) as f32 as f64;
        // Rounding may leave the limit by half an ulp of f32: the limit wins.
        *x = x.clamp(l.lower, l.upper);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Sampler;

    #[test]
    fn a_round_draws_per_voxel_halved_to_half_of_what_is_left() {
        assert_eq!(round_size(100, 10_000), 800);
        assert_eq!(round_size(100, 1_600), 800); // exactly half of what is left
        assert_eq!(round_size(100, 1_000), 400);
        assert_eq!(round_size(100, 500), 200);
        assert_eq!(round_size(100, 50), 100); // one per voxel at least: the round is thinned later
        assert_eq!(round_size(3, 11), 3); // 24 → 12 → 6 → 3 (halving floors at the voxel count)
        assert_eq!(round_size(0, 0), 0);
    }

    /// The tip of the UR5e, away from its singularities, moved by a voxel (2 cm) in each axis
    /// direction. The first-order step moves it by the displacement to within 10% (2 mm): the
    /// damping leaves λ²/(σ² + λ²) of it undone, 4% for λ = 0.05 m and the smallest linear
    /// singular value here, σ = 0.25 m, and the rest is second order (up to 0.95 mm measured).
    /// The Newton starts, two such steps from where the last one ended, put the tip within 1%
    /// of a voxel (0.2 mm; 0.04 mm measured) of the target, within the limits.
    #[test]
    fn newton_and_the_first_order_step_take_the_tip_to_an_empty_neighbour() {
        let chain = Chain::builtin("ur5e").unwrap();
        let plan = Plan::new(&chain, Sampler::Random, 0).unwrap();
        let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.2];
        let tip = |q: &[f64]| kinematics::fk_space(&chain, q).p;
        let j = kinematics::jacobian(&chain, &q, Frame::WorldAligned);
        let sigma = j.rows(3, 3).singular_values();
        assert!(sigma.min() > 0.2, "a regular configuration: σ(Jᵥ) = {sigma}");
        for axis in 0..6 {
            let mut dp = nalgebra::Vector3::zeros();
            dp[axis % 3] = if axis < 3 { 0.02 } else { -0.02 };
            let target = tip(&q) + dp;
            let moved = newton(&chain, &plan, &q, &target);
            assert!(moved.iter().zip(&plan.limits).all(|(x, l)| l.lower <= *x && *x <= l.upper));
            let miss = (tip(&moved) - target).norm();
            assert!(miss < 2e-4, "Newton towards {dp:?} missed by {miss} m");
            let stepped: Vec<f64> = q.iter().zip(towards(&j, &dp)).map(|(a, s)| a + s).collect();
            let miss = (tip(&stepped) - target).norm();
            assert!(miss < 2e-3, "the first-order step towards {dp:?} missed by {miss} m");
        }
    }

    /// Perturbations are standard normal steps times a log-uniform scale times each joint's
    /// range: over 100,000 draws from the middle of the range (so that no clamp acts), half go up,
    /// and the mean |step| and the mean square step match the scale's moments (E|z| = √(2/π),
    /// E z² = 1, s log-uniform on (a, b): E s = (b − a)/ln(b/a), E s² = (b² − a²)/(2 ln(b/a))), to
    /// within 5% (their standard errors are 0.5% and 0.9%). Every value is an f32 within the limits.
    #[test]
    fn perturbations_are_normal_steps_of_a_log_uniform_scale() {
        let chain = Chain::builtin("ur5e").unwrap();
        let plan = Plan::new(&chain, Sampler::Random, 7).unwrap();
        let l = plan.limits[1];
        let base: Vec<f64> = plan.limits.iter().map(|l| 0.5 * (l.lower + l.upper)).collect();
        let (a, b) = WIDE;
        let mut out = vec![0.0; base.len()];
        let (mut up, mut abs, mut square, n) = (0, 0.0, 0.0, 100_000);
        for k in 0..n {
            perturb(&plan, 99, k, &base, WIDE, &mut out);
            assert!(out.iter().zip(&plan.limits).all(|(x, l)| l.lower <= *x && *x <= l.upper));
            assert!(out.iter().all(|x| *x == f64::from(*x as f32)));
            let step = (out[1] - base[1]) / (l.upper - l.lower);
            up += usize::from(step > 0.0);
            (abs, square) = (abs + step.abs(), square + step * step);
        }
        let n = f64::from(n);
        let ln = (b / a).ln();
        let (mean_s, mean_s2) = ((b - a) / ln, (b * b - a * a) / (2.0 * ln));
        let up = up as f64 / n;
        assert!((up - 0.5).abs() < 0.01, "{up} of the steps go up"); // standard error 0.0016
        let abs = abs / n / (mean_s * (2.0 / std::f64::consts::PI).sqrt());
        assert!((abs - 1.0).abs() < 0.05, "mean |step| {abs} of the expected");
        let square = square / n / mean_s2;
        assert!((square - 1.0).abs() < 0.05, "mean square step {square} of the expected");
    }
}
