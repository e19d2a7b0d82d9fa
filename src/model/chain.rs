//! The immutable serial chain: joints, their screw axes, home poses and link inertias.

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::lie::{Pose, SpatialInertia, Twist};

/// Revolute or prismatic: the only one-degree-of-freedom pairs a chain holds (section 2.1.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// Joint position limits, in radians or metres.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
}

impl Limits {
    pub fn contains(&self, x: f64) -> bool {
        self.lower <= x && x <= self.upper
    }
}

/// One moving joint of a chain.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// `None` for a continuous joint.
    pub limits: Option<Limits>,
    /// The link that this joint moves; its frame is the joint frame.
    pub child_link: String,
}

/// A serial chain of `n` revolute or prismatic joints, from a base link to a tip link.
///
/// It never changes after loading (the model, in Pinocchio's terms); every per-configuration
/// result lives outside it. All poses are at the zero configuration, in the base frame.
#[derive(Clone, Debug)]
pub struct Chain {
    name: String,
    base_link: String,
    tip_link: String,
    joints: Vec<Joint>,
    space_screws: Vec<Twist>,
    body_screws: Vec<Twist>,
    link_homes: Vec<Pose>,
    home: Pose,
    link_inertias: Vec<SpatialInertia>,
}

impl Chain {
    /// Builds a chain from its parts. `link_homes[i]` is the pose of joint i's frame (its child
    /// link) at the zero configuration, and `space_screws[i]` joint i's unit twist in the base
    /// frame. `link_inertias[i]` is everything rigidly moved by joint i and not by joint i+1,
    /// in joint i's frame.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: String,
        base_link: String,
        tip_link: String,
        joints: Vec<Joint>,
        space_screws: Vec<Twist>,
        link_homes: Vec<Pose>,
        home: Pose,
        link_inertias: Vec<SpatialInertia>,
    ) -> Self {
        let n = joints.len();
        assert!(space_screws.len() == n && link_homes.len() == n && link_inertias.len() == n);
        let m_inv = home.inverse();
        let body_screws = space_screws.iter().map(|s| m_inv.act_twist(s)).collect();
        Self { name, base_link, tip_link, joints, space_screws, body_screws, link_homes, home, link_inertias }
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn base_link(&self) -> &str {
        &self.base_link
    }
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }
    /// The number of joints, n.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The joint unit twists `S_i` in the base frame at the zero configuration.
    pub fn space_screws(&self) -> &[Twist] {
        &self.space_screws
    }
    /// The same axes in the tool frame, `B_i = Ad_{M⁻¹} S_i`.
    pub fn body_screws(&self) -> &[Twist] {
        &self.body_screws
    }
    /// The tip's pose at the zero configuration, `M = H_n^0(0)`.
    pub fn home(&self) -> &Pose {
        &self.home
    }
    /// Each joint frame's pose at the zero configuration.
    pub fn link_homes(&self) -> &[Pose] {
        &self.link_homes
    }
    /// Each moving link's inertia in its joint frame, with rigid attachments folded in.
    pub fn link_inertias(&self) -> &[SpatialInertia] {
        &self.link_inertias
    }

    /// Each joint's `(lower, upper)` for the batched solvers to clamp to: ±1e30 (finite in f32)
    /// for a joint without limits.
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        self.joints.iter().map(|j| j.limits.map_or((-1e30, 1e30), |l| (l.lower, l.upper))).collect()
    }

    /// The limits to sample within: a joint without limits spans [−π, π].
    pub fn sampling_limits(&self) -> Vec<Limits> {
        self.joints
            .iter()
            .map(|j| j.limits.unwrap_or(Limits { lower: -std::f64::consts::PI, upper: std::f64::consts::PI }))
            .collect()
    }

    /// Checks one configuration: its length, finiteness, and (if `check_limits`) the limits.
    /// `input` and `row` name it in the error.
    pub fn check_configuration(&self, q: &[f64], input: &str, row: usize, check_limits: bool) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::Shape {
                input: input.to_string(),
                message: format!(
                    "row {row} has {} joint values, but '{}' (tip '{}') has {} joints",
                    q.len(),
                    self.name,
                    self.tip_link,
                    self.dof()
                ),
            });
        }
        for (&x, joint) in q.iter().zip(&self.joints) {
            if !x.is_finite() {
                return Err(Error::NonFinite {
                    input: input.into(),
                    row,
                    joint: joint.name.clone(),
                    value: x,
                });
            }
            if let (true, Some(l)) = (check_limits, joint.limits)
                && !l.contains(x)
            {
                return Err(Error::OutOfLimits {
                    input: input.into(),
                    row,
                    joint: joint.name.clone(),
                    value: x,
                    lower: l.lower,
                    upper: l.upper,
                });
            }
        }
        Ok(())
    }

    /// Checks rows of `dof` values as [`Chain::check_configuration`] does, the first bad row
    /// named. `rows.len()` must be a multiple of `dof`. A batch of finite values within limits
    /// costs one vectorised pass.
    pub fn check_rows(&self, rows: &[f64], input: &str, check_limits: bool) -> Result<()> {
        let dof = self.dof().max(1);
        let fine = if check_limits {
            let bounds = self.bounds();
            rows.chunks_exact(dof).all(|q| q.iter().zip(&bounds).all(|(x, &(lo, hi))| *x >= lo && *x <= hi))
        } else {
            // Not finite: every exponent bit set. Or-ed over blocks, which vectorises.
            const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
            rows.chunks(64)
                .all(|c| !c.iter().fold(false, |bad, x| bad | (x.to_bits() & EXPONENT == EXPONENT)))
        };
        if fine {
            return Ok(());
        }
        for (row, q) in rows.chunks_exact(dof).enumerate() {
            self.check_configuration(q, input, row, check_limits)?;
        }
        Ok(())
    }

    /// The configuration of all zeros, as a vector.
    pub fn zero_configuration(&self) -> DVector<f64> {
        DVector::zeros(self.dof())
    }
}
