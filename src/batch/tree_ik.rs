//! Inverse kinematics of several frames of a tree at once, over a batch of targets: the f64
//! reference ([`crate::kinematics::tree_ik`]) on every core, with its inputs checked once.

use rayon::prelude::*;

use super::{IkSolutions, Joints, Poses, TreeRobot};
use crate::error::{Error, Result};
use crate::kinematics::ik::{IkOptions, IkSolution, check_seed_pairs};
use crate::kinematics::tree_ik::{FrameWeight, seeds, solve_seeds};
use crate::layout::Real;
use crate::lie::Pose;

/// A tree's inverse-kinematics solutions: per row of targets, `q` `(n, nq)`, whether it
/// converged, its iterations, and the worst `|p_t − p|` (m) and `|log(R_t Rᵀ)|` (rad) over the
/// frames whose part is weighted.
pub type TreeIkSolutions<T = f64> = IkSolutions<T>;

/// How a tree's inverse-kinematics batch is solved.
#[derive(Clone, Debug)]
pub struct TreeIkRequest {
    /// Seeded solves per row of targets (at least 1).
    pub seeds: usize,
    /// The seeds' stream ([`crate::kinematics::tree_ik::seeds`]).
    pub seed: u64,
    /// Tolerances, iterations and damping; by default [`IkOptions::f64`] (1e-10 m and rad).
    pub options: Option<IkOptions>,
    /// One per frame, or none for every frame's whole pose ([`FrameWeight::POSE`]).
    pub weights: Vec<FrameWeight>,
    /// An initial guess per row of targets, `(n, nq)`: its first seed (clamped into the limits).
    pub initial: Option<Joints<'static, f64>>,
    /// The batch index of the first row, where the targets are a block of a larger batch (a
    /// file solved block by block): each row takes the seeds of its index in the batch, so that
    /// the blocks change no solution.
    pub first: usize,
}

impl Default for TreeIkRequest {
    fn default() -> Self {
        Self { seeds: 32, seed: 0, options: None, weights: Vec::new(), initial: None, first: 0 }
    }
}

impl TreeRobot {
    /// Inverse kinematics of `frames` (indices into [`crate::model::Tree::frames`], distinct) at
    /// once: `targets` holds `n × frames` poses, row by row and frame by frame within a row (the
    /// layout of [`super::FramePoses`]: `Poses::new(fk.into_vec())` turns [`TreeRobot::fk`]'s
    /// output into targets). Per row, the first of `request.seeds` seeded solves that converges,
    /// else the best ([`crate::kinematics::tree_ik::solve_seeds`]); rows in parallel. With a
    /// free or planar base, the base is part of the solution. It runs the f64 reference whatever
    /// the backend.
    ///
    /// Checked once, each error naming the input: the frames (at least one, known, distinct), the
    /// targets (whole rows; each rigid, as [`Poses::check_rigid`], named by row and frame), the
    /// weights (one per frame, finite, ≥ 0, not all 0), the seeds (≥ 1), the options, and the
    /// initial guesses (`n` rows of `nq`, finite, unit quaternions).
    ///
    /// ```
    /// use screwbatch::batch::{Backend, Joints, Poses, TreeIkRequest, TreeRobot};
    /// use screwbatch::kinematics::tree_ik::FrameWeight;
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("panda", Base::Free)?;
    /// let robot = TreeRobot::new(&tree, &Backend::Reference)?;
    /// let frames = tree.select_frames("panda_hand,panda_leftfinger")?;
    /// let goals = Joints::new([tree.random(5, 0)?, tree.random(5, 1)?].concat(), tree.nq())?;
    /// let targets = Poses::new(robot.fk(&goals, &frames)?.into_vec())?;
    /// let request = TreeIkRequest { seeds: 8, weights: vec![FrameWeight::POSE, FrameWeight::POSITION], ..Default::default() };
    /// let found = robot.ik(&frames, &targets, &request)?;
    /// assert_eq!(found.q.shape(), [2, tree.nq()]);
    /// assert!(found.converged.iter().all(|&c| c) && found.position_error.iter().all(|&e| e <= 1e-10));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn ik<T: Real>(
        &self,
        frames: &[usize],
        targets: &Poses<T>,
        request: &TreeIkRequest,
    ) -> Result<TreeIkSolutions<T>> {
        let tree = self.tree();
        self.check_ik_frames(frames)?;
        let f = frames.len();
        if !targets.len().is_multiple_of(f) {
            return Err(Error::Shape {
                input: "targets".into(),
                message: format!(
                    "{} poses is not a whole number of rows of {f} (one pose per frame per row)",
                    targets.len()
                ),
            });
        }
        let n = targets.len() / f;
        self.check_ik_targets(frames, targets)?;
        let weights = self.ik_weights(frames, &request.weights)?;
        if request.seeds == 0 {
            return Err(Error::parameter(
                "seeds",
                0,
                "inverse kinematics needs at least one seed per target",
            ));
        }
        check_seed_pairs(n as u64, request.seeds)?;
        let options = request.options.unwrap_or(IkOptions::f64());
        check_options(&options)?;
        if let Some(initial) = &request.initial {
            check_initial(self, initial, n)?;
        }
        if request.seeds > usize::from(request.initial.is_some()) {
            // An unlimited prismatic joint has no range to draw seeds from: refused by name.
            tree.random(request.seed, 0)?;
        }
        let poses: Vec<Pose> = targets.iter().collect();
        let solutions: Vec<IkSolution> = (0..n)
            .into_par_iter()
            .map(|i| {
                let initial = request.initial.as_ref().map(|q| q.row(i));
                let s = seeds(tree, request.seed, request.first + i, request.seeds, initial)
                    .expect("the seeds were checked");
                solve_seeds(tree, frames, &poses[i * f..(i + 1) * f], &weights, &s, &options)
            })
            .collect();
        Ok(IkSolutions::from_solutions(&solutions, tree.nq()))
    }

    fn check_ik_frames(&self, frames: &[usize]) -> Result<()> {
        let tree = self.tree();
        if frames.is_empty() {
            return Err(Error::parameter("frames", "(none)", "name at least one frame to solve for"));
        }
        for (k, &at) in frames.iter().enumerate() {
            if at >= tree.frames().len() {
                return Err(Error::parameter(
                    "frames",
                    at,
                    format!("'{}' has {} frames", tree.name(), tree.frames().len()),
                ));
            }
            if frames[..k].contains(&at) {
                let name = &tree.frames()[at].name;
                return Err(Error::parameter("frames", at, format!("frame '{name}' is given twice")));
            }
        }
        Ok(())
    }

    /// Each target rigid, as [`Poses::check_rigid`] has it, named by its row and frame.
    fn check_ik_targets<T: Real>(&self, frames: &[usize], targets: &Poses<T>) -> Result<()> {
        let f = frames.len();
        for k in 0..targets.len() {
            let name = &self.tree().frames()[frames[k % f]].name;
            targets.rigid(k).map_err(|message| Error::Shape {
                input: "targets".into(),
                message: format!("row {}, frame '{name}': {message}", k / f),
            })?;
        }
        Ok(())
    }

    /// The weights, one per frame (none given: every frame's whole pose), each finite and ≥ 0,
    /// not all 0.
    fn ik_weights(&self, frames: &[usize], weights: &[FrameWeight]) -> Result<Vec<FrameWeight>> {
        if weights.is_empty() {
            return Ok(vec![FrameWeight::POSE; frames.len()]);
        }
        if weights.len() != frames.len() {
            return Err(Error::parameter(
                "weights",
                weights.len(),
                format!(
                    "give one weight per frame ({} frames), or none for every frame's whole pose",
                    frames.len()
                ),
            ));
        }
        for (w, &at) in weights.iter().zip(frames) {
            for (part, x) in [("position", w.position), ("orientation", w.orientation)] {
                if !(x.is_finite() && x >= 0.0) {
                    let name = &self.tree().frames()[at].name;
                    return Err(Error::parameter(
                        "weights",
                        x,
                        format!("frame '{name}': its {part} weight must be finite and ≥ 0"),
                    ));
                }
            }
        }
        if weights.iter().all(|w| w.position == 0.0 && w.orientation == 0.0) {
            return Err(Error::parameter(
                "weights",
                0,
                "every weight is 0, which leaves nothing to solve for: give a frame a positive position or orientation weight",
            ));
        }
        Ok(weights.to_vec())
    }
}

/// Finite tolerances ≥ 0 and a finite damping > 0 (the damped matrix positive definite).
fn check_options(options: &IkOptions) -> Result<()> {
    for (name, x) in [
        ("position_tolerance", options.position_tolerance),
        ("orientation_tolerance", options.orientation_tolerance),
    ] {
        if !(x.is_finite() && x >= 0.0) {
            return Err(Error::parameter(name, x, "a tolerance must be finite and ≥ 0"));
        }
    }
    if !(options.damping.is_finite() && options.damping > 0.0) {
        return Err(Error::parameter("damping", options.damping, "the damping must be finite and > 0"));
    }
    Ok(())
}

/// `n` rows of the tree's `nq` coordinates, each a configuration ([`crate::model::Tree::check_rows`],
/// limits aside: a guess outside them is clamped).
fn check_initial(robot: &TreeRobot, initial: &Joints<'static, f64>, n: usize) -> Result<()> {
    let tree = robot.tree();
    if initial.dof() != tree.nq() || initial.len() != n {
        return Err(Error::Shape {
            input: "initial".into(),
            message: format!(
                "{} rows of {} values, but there are {n} rows of targets and '{}' has {} coordinates",
                initial.len(),
                initial.dof(),
                tree.name(),
                tree.nq()
            ),
        });
    }
    tree.check_rows(initial.as_slice(), "initial", false)
}
