//! The self-motion of a redundant arm (sections 2.2.3 and 2.3.2): many IK solutions of one
//! target, grouped into branches, each branch traced in order by null-space continuation, and
//! along it the dexterity, the joint-limit margin, the arm angle, and how the Euclidean and the
//! inertia-weighted inverses resolve one task twist.

use nalgebra::{DVector, Vector3};
use rayon::prelude::*;

use crate::batch::{IkRequest, IkSolutions, Poses, Robot};
use crate::dynamics::{Model, crba};
use crate::error::{Error, Result};
use crate::kinematics::ik::{IkOptions, solve};
use crate::kinematics::redundancy::{min_norm_inverse, null_space_projector, weighted_inverse};
use crate::kinematics::{Frame, fk_links, jacobian, measures};
use crate::lie::Pose;
use crate::model::Chain;

/// The arm (elbow) angle of a 7-joint arm with shoulder, elbow and wrist at joints 2, 4 and 6
/// (the Panda, the iiwa): the angle about the shoulder–wrist line from the plane through that
/// line and the base's z axis (its half on the side of +z) to the plane of the elbow,
/// right-handed about the line from shoulder to wrist. `None` for other chains, or when the
/// shoulder–wrist line is vertical or the elbow on it.
pub fn arm_angle(chain: &Chain, q: &[f64]) -> Option<f64> {
    if chain.dof() != 7 {
        return None;
    }
    let links = fk_links(chain, q);
    let (s, e, w) = (links[1].p, links[3].p, links[5].p);
    let u = (w - s).try_normalize(1e-9)?;
    let reference = (Vector3::z() - u * u.z).try_normalize(1e-9)?;
    let elbow = (e - s) - u * (e - s).dot(&u);
    if elbow.norm() < 1e-9 {
        return None;
    }
    Some(u.dot(&reference.cross(&elbow)).atan2(reference.dot(&elbow)))
}

/// The distance in `q` to the nearest joint limit: each coordinate's own and those of the mimic
/// joints it drives ([`Chain::bounds`]); infinite without limits.
///
/// ```
/// use screwbatch::studies::redundancy::limit_margin;
/// let panda = screwbatch::Chain::builtin("panda")?;
/// // Joint 4's limits are [−3.0718, −0.0698]: at −0.1 it is 0.0302 from the upper.
/// let q = [0.0, 0.0, 0.0, -0.1, 0.0, 1.5, 0.0];
/// assert!((limit_margin(&panda, &q) - 0.0302).abs() < 1e-12);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn limit_margin(chain: &Chain, q: &[f64]) -> f64 {
    let side = |d: f64| if d < 1e29 { d } else { f64::INFINITY }; // ±1e30: no limit on that side
    (q.iter().zip(chain.bounds()))
        .map(|(x, (lower, upper))| side(x - lower).min(side(upper - x)))
        .fold(f64::INFINITY, f64::min)
}

/// One configuration on the self-motion, with what the study reports of it.
#[derive(Clone, Debug)]
pub struct Sample {
    pub branch: usize,
    pub q: Vec<f64>,
    pub arm_angle: Option<f64>,
    pub measures: crate::kinematics::Measures,
    pub limit_margin: f64,
    /// `|J⁺ T|` and `|J# T|`, and their kinetic energies `½ q̇ᵀ M q̇`, for the study's task twist.
    pub euclidean_speed: f64,
    pub weighted_speed: f64,
    pub euclidean_energy: f64,
    pub weighted_energy: f64,
}

/// What to do.
#[derive(Clone, Debug)]
pub struct Options {
    pub seeds: usize,
    pub seed: u64,
    /// Joint-space distance under which two solutions are on the same branch (rad).
    pub branch_radius: f64,
    /// Step along the null space in the continuation (rad).
    pub step: f64,
    pub max_steps: usize,
    /// The task twist resolved along the self-motion, world-aligned `(ω, v)`.
    pub task: [f64; 6],
}

impl Options {
    pub fn new(seeds: usize) -> Self {
        Self {
            seeds,
            seed: 0,
            branch_radius: 0.25,
            step: 0.02,
            max_steps: 4000,
            task: [0.0, 0.0, 0.0, 0.1, 0.0, 0.0],
        }
    }

    /// Refuses a study that cannot run on `chain`: one that is not redundant (6 coordinates or
    /// fewer), or no seeds. [`run`] checks it; a caller that writes files checks it first.
    ///
    /// ```
    /// use screwbatch::studies::redundancy::Options;
    /// let ur5e = screwbatch::Chain::builtin("ur5e")?;
    /// assert!(Options::new(100).check(&ur5e).is_err()); // six joints: no self-motion
    /// let panda = screwbatch::Chain::builtin("panda")?;
    /// assert!(Options::new(100).check(&panda).is_ok());
    /// assert!(Options::new(0).check(&panda).is_err());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn check(&self, chain: &Chain) -> Result<()> {
        if chain.dof() <= 6 {
            return Err(Error::NotRedundant { chain: chain.name().to_string(), dof: chain.dof() });
        }
        if self.seeds == 0 {
            return Err(Error::parameter("seeds", 0, "a self-motion study needs at least one seed"));
        }
        Ok(())
    }
}

/// The study's outcome.
pub struct Study {
    pub target: Pose,
    pub solutions: Vec<Vec<f64>>,
    pub converged: usize,
    /// Branch of each converged solution.
    pub labels: Vec<usize>,
    pub branches: usize,
    /// The continuation samples, branch by branch, in order along each.
    pub samples: Vec<Sample>,
}

/// The unit null-space direction of a 7-joint arm's Jacobian, `(1 − J⁺ J) z` normalised, with
/// `z` the previous direction (so the walk keeps its sense).
fn null_direction(chain: &Chain, q: &[f64], previous: &DVector<f64>) -> Option<DVector<f64>> {
    let j = jacobian(chain, q, Frame::WorldAligned);
    let n = null_space_projector(&j, &min_norm_inverse(&j, 0.0)?);
    (n * previous).try_normalize(1e-9)
}

/// One direction of [`continuation`]; `closed` when it came back to its start.
fn walk(chain: &Chain, target: &Pose, q0: &[f64], sense: f64, options: &Options) -> (Vec<Vec<f64>>, bool) {
    let n = chain.dof();
    let ik = IkOptions { max_iterations: 20, ..IkOptions::f64() };
    let mut path = vec![q0.to_vec()];
    let mut dir = DVector::from_element(n, sense);
    let mut q = q0.to_vec();
    let periodic = chain.periodic();
    for k in 0..options.max_steps {
        let Some(d) = null_direction(chain, &q, &dir) else { break };
        dir = d;
        let moved: Vec<f64> = q.iter().zip(dir.iter()).map(|(a, b)| a + options.step * b).collect();
        let corrected = solve(chain, target, &moved, &ik);
        let travelled = corrected.q.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if !corrected.converged || travelled < 0.25 * options.step {
            return (path, false); // a limit or a singularity stops the walk
        }
        q = corrected.q;
        path.push(q.clone());
        if k > 10 && distance(&periodic, &q, q0) < options.step {
            return (path, true); // the branch is a loop
        }
    }
    (path, false)
}

/// Traces the self-motion through `q0` by null-space continuation: each step moves `step`
/// along `(1 − J⁺J) z`, then returns to the target with a few IK iterations. It walks one way
/// until it comes back to its start (a loop), or until a correction fails (a limit, a
/// singularity) or `max_steps`, and then the other way; the path is in order from one end.
pub fn continuation(chain: &Chain, target: &Pose, q0: &[f64], options: &Options) -> Vec<Vec<f64>> {
    let (ahead, closed) = walk(chain, target, q0, 1.0, options);
    if closed {
        return ahead;
    }
    let (behind, _) = walk(chain, target, q0, -1.0, options);
    behind.into_iter().rev().chain(ahead.into_iter().skip(1)).collect()
}

/// The largest joint-space difference of two configurations, each coordinate on a circle
/// ([`Chain::periodic`]) taken the short way round: a self-motion that turns a continuous joint
/// once comes back to where it started.
fn distance(periodic: &[bool], a: &[f64], b: &[f64]) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a.iter().zip(b).zip(periodic))
        .map(
            |((x, y), &circle)| {
                if circle { ((x - y + PI).rem_euclid(TAU) - PI).abs() } else { (x - y).abs() }
            },
        )
        .fold(0.0, f64::max)
}

/// Branches by continuation: trace the self-motion from a solution no branch holds yet; every
/// solution within `radius` of the traced path belongs to it; repeat. Returns each solution's
/// branch and the paths.
pub fn traced_branches(
    chain: &Chain,
    target: &Pose,
    solutions: &[Vec<f64>],
    options: &Options,
) -> (Vec<usize>, Vec<Vec<Vec<f64>>>) {
    let mut label = vec![usize::MAX; solutions.len()];
    let mut paths = Vec::new();
    let periodic = chain.periodic();
    while let Some(start) = label.iter().position(|&l| l == usize::MAX) {
        let path = continuation(chain, target, &solutions[start], options);
        let b = paths.len();
        label[start] = b;
        let near: Vec<usize> = (0..solutions.len())
            .into_par_iter()
            .filter(|&i| {
                label[i] == usize::MAX
                    && path.iter().any(|p| distance(&periodic, p, &solutions[i]) < options.branch_radius)
            })
            .collect();
        for i in near {
            label[i] = b;
        }
        paths.push(path);
    }
    (label, paths)
}

fn sample(chain: &Chain, model: &Model, branch: usize, q: &[f64], task: &DVector<f64>) -> Sample {
    let j = jacobian(chain, q, Frame::WorldAligned);
    let m = crba(model, q);
    let energy = |v: &DVector<f64>| 0.5 * v.dot(&(&m * v));
    // The exact minimum-norm inverse, damped only where J Jᵀ is singular: a damped J⁺ misses the
    // task a little, and could then undercut J#'s kinetic energy.
    let e = min_norm_inverse(&j, 0.0)
        .or_else(|| min_norm_inverse(&j, 1e-12))
        .map(|p| p * task)
        .unwrap_or_else(|| DVector::from_element(q.len(), f64::NAN));
    let w = weighted_inverse(&j, &m)
        .map(|p| p * task)
        .unwrap_or_else(|| DVector::from_element(q.len(), f64::NAN));
    Sample {
        branch,
        q: q.to_vec(),
        arm_angle: arm_angle(chain, q),
        measures: measures(&j),
        limit_margin: limit_margin(chain, q),
        euclidean_speed: e.norm(),
        weighted_speed: w.norm(),
        euclidean_energy: energy(&e),
        weighted_energy: energy(&w),
    }
}

/// The study on a backend: every seed's solve of `target` through the batched API
/// ([`Robot::ik_every_seed`]), an f32 backend's converged solutions polished in f64, so that every
/// sample reaches the target to the reference's 1e-10.
pub fn run(robot: &Robot, target: &Pose, options: &Options) -> Result<Study> {
    options.check(robot.chain())?;
    let request = IkRequest { seeds: options.seeds, seed: options.seed, options: None, polish: true };
    let found = robot.ik_every_seed(&Poses::from_poses(std::slice::from_ref(target)), &request)?;
    from_solutions(robot.chain(), target, &found, options)
}

/// The study from IK solutions already found (the converged ones reach `target`).
pub fn from_solutions(chain: &Chain, target: &Pose, found: &IkSolutions, options: &Options) -> Result<Study> {
    let converged: Vec<Vec<f64>> = (found.q.as_slice().chunks_exact(chain.dof()).zip(&found.converged))
        .filter(|(_, c)| **c)
        .map(|(q, _)| q.to_vec())
        .collect();
    if converged.is_empty() {
        return Err(Error::Unreached { seeds: found.len() });
    }
    // Branches from at most 3000 solutions.
    let stride = converged.len().div_ceil(3000);
    let subset: Vec<Vec<f64>> = converged.iter().step_by(stride).cloned().collect();
    let (labels, traced) = traced_branches(chain, target, &subset, options);
    let count = traced.len();
    let model = Model::new(chain);
    let task = DVector::from_column_slice(&options.task);
    let paths: Vec<(usize, Vec<Vec<f64>>)> = traced.into_iter().enumerate().collect();
    let samples = paths
        .iter()
        .flat_map(|(b, path)| path.iter().map(|q| sample(chain, &model, *b, q, &task)).collect::<Vec<_>>())
        .collect();
    Ok(Study {
        target: *target,
        converged: converged.len(),
        solutions: subset,
        labels,
        branches: count,
        samples,
    })
}

/// The columns of `samples.npy` after the joints: branch, arm angle, the measures
/// ([`crate::kinematics::Measures::NAMES`]), limit margin, the kinetic energies of `J⁺ T` and
/// `J# T`, and `|J# T|`.
pub fn sample_columns() -> Vec<&'static str> {
    let mut c = vec!["branch", "arm_angle"];
    c.extend(crate::kinematics::Measures::NAMES);
    c.extend(["limit_margin", "euclidean_energy", "weighted_energy", "weighted_speed"]);
    c
}

impl Sample {
    /// One row of `samples.npy`, in the order of [`sample_columns`].
    pub fn row(&self) -> Vec<f64> {
        let mut r = self.q.clone();
        r.extend([self.branch as f64, self.arm_angle.unwrap_or(f64::NAN)]);
        r.extend(self.measures.to_array());
        r.extend([self.limit_margin, self.euclidean_energy, self.weighted_energy, self.weighted_speed]);
        r
    }
}
