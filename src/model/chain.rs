//! The immutable serial chain: joints, their screw axes, home poses and link inertias.

use nalgebra::{DMatrix, DVector};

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

/// How a mimic joint follows the coordinate that drives it: `θ = multiplier · q + offset`
/// (URDF's `<mimic>`, followed through mimics of mimics).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Mimic {
    /// The joint that moves freely: one of the chain's coordinates.
    pub joint: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// One joint as the file gives it: a coordinate of the chain, or a joint on the chain.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// The limits that are checked; `None` for an unlimited joint.
    pub limits: Option<Limits>,
    /// `<limit lower upper>` as the file writes them, where it has a `<limit>`.
    pub file_limits: Option<[f64; 2]>,
    /// Why the joint is unlimited, where it is: continuous, no `<limit>`, empty or inverted.
    pub unlimited: Option<String>,
    /// The link that this joint moves; its frame is the joint frame.
    pub child_link: String,
    /// Set on a joint of the chain that follows a coordinate.
    pub mimic: Option<Mimic>,
}

impl Joint {
    /// A joint that moves freely, with its limits as checked.
    pub fn new(name: &str, kind: JointKind, limits: Option<Limits>, child_link: &str) -> Self {
        Self {
            name: name.into(),
            kind,
            limits,
            file_limits: limits.map(|l| [l.lower, l.upper]),
            unlimited: limits.is_none().then(|| "no limits".into()),
            child_link: child_link.into(),
            mimic: None,
        }
    }
}

/// Joint `i` of the chain turns (or slides) by `θ_i = multiplier · q[coordinate]`, the offset of
/// a mimic already folded into the chain's constants.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Coupling {
    pub coordinate: usize,
    pub multiplier: f64,
}

/// What is wrong with a link's inertia. `fatal`: a non-finite number, a negative mass or a
/// broken `<inertial>`, which no dynamics can use; otherwise a non-physical inertia (moments
/// that break the triangle inequality, zero or negative moments, zero mass with inertia),
/// used as given, as Pinocchio uses it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct InertiaNote {
    pub link: String,
    pub problem: String,
    pub fatal: bool,
}

impl InertiaNote {
    pub fn new(link: &str, problem: String, fatal: bool) -> Self {
        Self { link: link.into(), problem, fatal }
    }
}

impl std::fmt::Display for InertiaNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "link '{}': {}", self.link, self.problem)
    }
}

/// The parts of a chain, as a loader finds them: the joints on the chain in order from the
/// base, each with the coordinate that drives it and `θ_i = a_i q[c_i] + b_i`; the screws and
/// frames at `θ = 0`, with every link's inertia in its joint frame.
pub struct ChainParts {
    pub name: String,
    pub base_link: String,
    pub tip_link: String,
    pub coordinates: Vec<Joint>,
    pub chain_joints: Vec<Joint>,
    /// Per joint on the chain: `(c_i, a_i, b_i)`.
    pub coupling: Vec<(usize, f64, f64)>,
    pub space_screws: Vec<Twist>,
    pub link_homes: Vec<Pose>,
    pub home: Pose,
    pub link_inertias: Vec<SpatialInertia>,
    pub inertia_notes: Vec<InertiaNote>,
    /// What the loader tolerated, for every command to show.
    pub warnings: Vec<String>,
    /// The bodies off the chain that its coordinates move ([`Chain::branches`]).
    pub branches: Vec<Chain>,
}

/// A serial chain of revolute or prismatic joints, from a base link to a tip link.
///
/// It never changes after loading (the model, in Pinocchio's terms); every per-configuration
/// result lives outside it. All poses are at the zero configuration, in the base frame.
///
/// Its configuration `q` has one entry per coordinate ([`Chain::joints`], [`Chain::dof`]): the
/// joints that move freely. Where mimic joints follow a coordinate, the chain has more joints
/// ([`Chain::chain_joints`]) than coordinates, and joint `i` turns by `θ_i = a_i q[c_i]`
/// ([`Chain::coupling`], the mimic's offset folded into the frames); the joint-level arrays
/// (screws, frames, inertias) are per joint of the chain. Without mimics the two coincide.
#[derive(Clone, Debug)]
pub struct Chain {
    name: String,
    base_link: String,
    tip_link: String,
    joints: Vec<Joint>,
    chain_joints: Vec<Joint>,
    coupling: Vec<Coupling>,
    /// Mimic offsets `b_i`, for the limit checks of the mimic joints.
    offsets: Vec<f64>,
    space_screws: Vec<Twist>,
    body_screws: Vec<Twist>,
    link_homes: Vec<Pose>,
    home: Pose,
    link_inertias: Vec<SpatialInertia>,
    inertia_notes: Vec<InertiaNote>,
    warnings: Vec<String>,
    branches: Vec<Chain>,
}

impl Chain {
    /// Builds a chain without mimic joints from its parts. `link_homes[i]` is the pose of joint
    /// i's frame (its child link) at the zero configuration, and `space_screws[i]` joint i's unit
    /// twist in the base frame. `link_inertias[i]` is everything rigidly moved by joint i and not
    /// by joint i+1, in joint i's frame.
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
        let coupling = (0..joints.len()).map(|i| (i, 1.0, 0.0)).collect();
        Self::from_parts(ChainParts {
            name,
            base_link,
            tip_link,
            coordinates: joints.clone(),
            chain_joints: joints,
            coupling,
            space_screws,
            link_homes,
            home,
            link_inertias,
            inertia_notes: Vec::new(),
            warnings: Vec::new(),
            branches: Vec::new(),
        })
    }

    /// Builds a chain from a loader's parts. The mimic offsets move into the constants: with
    /// `E_i = exp(S_i b_i)` and `P_i = E_1 ··· E_i`, `exp(S_i (a_i q + b_i)) = E_i exp(S_i a_i q)`
    /// and the `E` commute to the right, so that `S'_i = Ad_{P_{i−1}} S_i`, `M'_i = P_i M_i` and
    /// `M' = P_n M`: the chain at `q = 0` is the file's chain at `θ = b`. A multiplier of ±1 on
    /// the only joint that a coordinate drives folds into the screw's sign.
    pub fn from_parts(parts: ChainParts) -> Self {
        let ChainParts { mut space_screws, mut link_homes, mut home, .. } = parts;
        let coupling = parts.coupling;
        let n = parts.chain_joints.len();
        assert!(space_screws.len() == n && link_homes.len() == n && parts.link_inertias.len() == n);
        assert_eq!(coupling.len(), n);
        let mut prefix = Pose::identity();
        for i in 0..n {
            let offset = Pose::exp(&(space_screws[i] * coupling[i].2));
            space_screws[i] = prefix.act_twist(&space_screws[i]);
            prefix = prefix * offset;
            link_homes[i] = prefix * link_homes[i];
        }
        home = prefix * home;
        let drives = |c: usize| coupling.iter().filter(|x| x.0 == c).count();
        let kinematic: Vec<Coupling> = coupling
            .iter()
            .enumerate()
            .map(|(i, &(coordinate, a, _))| {
                if a.abs() == 1.0 && drives(coordinate) == 1 {
                    space_screws[i] = space_screws[i] * a;
                    Coupling { coordinate, multiplier: 1.0 }
                } else {
                    Coupling { coordinate, multiplier: a }
                }
            })
            .collect();
        let m_inv = home.inverse();
        let body_screws = space_screws.iter().map(|s| m_inv.act_twist(s)).collect();
        Self {
            name: parts.name,
            base_link: parts.base_link,
            tip_link: parts.tip_link,
            joints: parts.coordinates,
            chain_joints: parts.chain_joints,
            offsets: coupling.iter().map(|c| c.2).collect(),
            coupling: kinematic,
            space_screws,
            body_screws,
            link_homes,
            home,
            link_inertias: parts.link_inertias,
            inertia_notes: parts.inertia_notes,
            warnings: parts.warnings,
            branches: parts.branches,
        }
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
    /// The number of coordinates: the joints that move freely, and the masters that mimic joints
    /// on the chain follow.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// The configuration's size `nq`: a row of `q`. On a chain of revolute, prismatic and mimic
    /// joints it is [`Chain::dof`], as is [`Chain::nv`]; a free base's orientation would make it
    /// one more than `nv` (a unit quaternion for three angular velocities).
    ///
    /// ```
    /// let panda = screwbatch::Chain::builtin("panda")?;
    /// assert_eq!((panda.nq(), panda.nv(), panda.dof()), (7, 7, 7));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn nq(&self) -> usize {
        self.joints.len()
    }
    /// The velocity's size `nv`: a row of `q̇`, `q̈` and `τ`, and the columns of a Jacobian.
    pub fn nv(&self) -> usize {
        self.joints.len()
    }
    /// The coordinates, in the order of `q`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The moving joints on the chain, from the base: [`Chain::joints`] where nothing mimics.
    pub fn chain_joints(&self) -> &[Joint] {
        &self.chain_joints
    }
    /// Per joint on the chain, the coordinate that drives it.
    pub fn coupling(&self) -> &[Coupling] {
        &self.coupling
    }
    /// Whether some coordinate drives a joint other than its own, or drives it scaled: then the
    /// joint values `θ` differ from `q` ([`Chain::joint_values`]).
    pub fn is_coupled(&self) -> bool {
        self.chain_joints.len() != self.joints.len()
            || self.coupling.iter().enumerate().any(|(i, c)| c.coordinate != i || c.multiplier != 1.0)
    }
    /// The bodies off the chain that its coordinates move, for the dynamics: where a joint off
    /// the chain follows a coordinate (the Panda's right finger mimics `panda_finger_joint1`,
    /// on the chain to the left finger), the links below it move with `q` too. Each branch is a
    /// chain of the same coordinates, from the base along this chain's joints to where the
    /// branch leaves it, then through the moving joints off the chain to the last one, with
    /// mass on that last link alone. The dynamics of the tree are the sums over the chain and
    /// its branches (every body's wrench depends only on the joints above it):
    /// `M = M_chain + Σ M_b` and `τ = τ_chain + Σ τ_b`. Kinematics never read them. Joints off
    /// the chain that no coordinate drives are held at zero, their links riding rigidly on the
    /// link above them.
    ///
    /// ```
    /// let panda = screwbatch::model::load("panda", Some("panda_leftfinger"))?;
    /// let right = &panda.branches()[0];
    /// assert_eq!((right.tip_link(), right.dof()), ("panda_rightfinger", 8));
    /// // The arm's seven joints, then the right finger's, which follows coordinate 8.
    /// assert_eq!(right.chain_joints()[7].name, "panda_finger_joint2");
    /// assert_eq!(right.coupling()[7].coordinate, 7);
    /// assert_eq!(right.link_inertias()[7].mass, 0.015);
    /// // At the hand, no coordinate drives the fingers: they ride on the hand.
    /// assert!(screwbatch::Chain::builtin("panda")?.branches().is_empty());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn branches(&self) -> &[Chain] {
        &self.branches
    }
    /// What the loader tolerated in the file (a mimic of a joint that is not there, a joint to a
    /// link that is not there).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// What is wrong with the inertias of the links that the chain moves (see [`InertiaNote`]).
    pub fn inertia_notes(&self) -> &[InertiaNote] {
        &self.inertia_notes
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

    /// Each coordinate's `(lower, upper)` for the batched solvers to clamp to: its own limits
    /// and those of the mimic joints it drives; ±1e30 (finite in f32) where there are none.
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        let mut b: Vec<(f64, f64)> =
            self.joints.iter().map(|j| j.limits.map_or((-1e30, 1e30), |l| (l.lower, l.upper))).collect();
        for (i, j) in self.chain_joints.iter().enumerate() {
            if let (Some(m), Some(l)) = (&j.mimic, j.limits) {
                let c = self.coupling[i].coordinate;
                // lower ≤ a q + b ≤ upper, for q.
                let (x, y) = ((l.lower - m.offset) / m.multiplier, (l.upper - m.offset) / m.multiplier);
                b[c] = (b[c].0.max(x.min(y)), b[c].1.min(x.max(y)));
            }
        }
        b
    }

    /// The limits to sample within: [`Chain::bounds`]; for a revolute coordinate whose range is
    /// wider than a turn (or unlimited), one turn of it, as near [−π, π] as the limits allow:
    /// the same poses, and angles that f32 holds to its precision. An unlimited prismatic
    /// coordinate has no range to sample: an error that names it.
    pub fn sampling_limits(&self) -> Result<Vec<Limits>> {
        use std::f64::consts::PI;
        self.joints
            .iter()
            .zip(self.bounds())
            .map(|(j, (lower, upper))| match j.kind {
                JointKind::Revolute if upper - lower > 2.0 * PI => {
                    let lower = lower.max(-PI).min(upper - 2.0 * PI);
                    Ok(Limits { lower, upper: lower + 2.0 * PI })
                }
                JointKind::Prismatic if !(upper < 1e30 && lower > -1e30) => {
                    Err(Error::Unsampleable { joint: j.name.clone() })
                }
                _ => Ok(Limits { lower, upper }),
            })
            .collect()
    }

    /// Per coordinate, whether it lives on a circle: `q` and `q + 2π` in it are the same state of
    /// the arm. So is a revolute coordinate with no limits (its own or a mimic's, [`Chain::bounds`])
    /// whose every joint on the chain is revolute and turns by a whole multiple of it. A limited
    /// one is not, however wide its range: a turn further is nearer a limit (a cable's wind).
    ///
    /// ```
    /// let text = screwbatch::model::builtin::urdf_source("panda").unwrap()
    ///     .replace(r#"name="panda_joint1" type="revolute""#, r#"name="panda_joint1" type="continuous""#);
    /// let panda = screwbatch::Chain::from_urdf_str(&text, "panda", Some("panda_hand"))?;
    /// assert_eq!(panda.periodic(), [true, false, false, false, false, false, false]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn periodic(&self) -> Vec<bool> {
        let mut periodic: Vec<bool> = (self.joints.iter().zip(self.bounds()))
            .map(|(j, (lower, upper))| j.kind == JointKind::Revolute && lower <= -1e30 && upper >= 1e30)
            .collect();
        for (j, c) in self.chain_joints.iter().zip(&self.coupling) {
            if j.kind != JointKind::Revolute || c.multiplier.fract() != 0.0 {
                periodic[c.coordinate] = false;
            }
        }
        periodic
    }

    /// The joint values `θ_i = a_i q[c_i]` of one configuration: `q` itself when nothing is
    /// coupled.
    ///
    /// ```
    /// let panda = screwbatch::model::load("panda", Some("panda_rightfinger")).unwrap();
    /// // The right finger follows panda_finger_joint1, the chain's 8th coordinate.
    /// assert_eq!(panda.joints()[7].name, "panda_finger_joint1");
    /// assert_eq!(panda.chain_joints()[7].name, "panda_finger_joint2");
    /// let q = [0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.02];
    /// assert_eq!(&*panda.joint_values(&q), &q);
    /// ```
    pub fn joint_values<'q>(&self, q: &'q [f64]) -> std::borrow::Cow<'q, [f64]> {
        if !self.is_coupled() {
            return q.into();
        }
        self.coupling.iter().map(|c| c.multiplier * q[c.coordinate]).collect::<Vec<_>>().into()
    }

    /// [`Chain::joint_values`] of many configurations, `dof` values each, into rows of one value
    /// per joint on the chain.
    pub fn joint_rows<'q>(&self, q: &'q [f64]) -> std::borrow::Cow<'q, [f64]> {
        if !self.is_coupled() {
            return q.into();
        }
        let dof = self.dof().max(1);
        q.chunks_exact(dof)
            .flat_map(|row| self.coupling.iter().map(|c| c.multiplier * row[c.coordinate]))
            .collect::<Vec<_>>()
            .into()
    }

    /// The chain with its joints as its coordinates, each driven by its own value, and without
    /// its branches: the serial chain that the batched chain dynamics run (fast path and GPU),
    /// on the values of [`Chain::joint_rows`], before `dynamics::batch::run_coupled` reduces
    /// them and adds the branches. Itself when nothing is coupled and nothing branches off.
    pub fn joint_chain(&self) -> std::borrow::Cow<'_, Chain> {
        if !self.is_coupled() && self.branches.is_empty() {
            return std::borrow::Cow::Borrowed(self);
        }
        if !self.is_coupled() {
            return std::borrow::Cow::Owned(Chain { branches: Vec::new(), ..self.clone() });
        }
        let n = self.chain_joints.len();
        let mut plain = self.clone();
        plain.joints = self.chain_joints.iter().map(|j| Joint { mimic: None, ..j.clone() }).collect();
        plain.chain_joints = plain.joints.clone();
        plain.coupling = (0..n).map(|coordinate| Coupling { coordinate, multiplier: 1.0 }).collect();
        plain.offsets = vec![0.0; n];
        plain.branches = Vec::new();
        std::borrow::Cow::Owned(plain)
    }

    /// `G`: the `n × dof` matrix of `θ = G q`, one entry `a_i` per row at `(i, c_i)`.
    pub fn coupling_matrix(&self) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(self.chain_joints.len(), self.dof());
        for (i, c) in self.coupling.iter().enumerate() {
            g[(i, c.coordinate)] = c.multiplier;
        }
        g
    }

    /// Columns per joint on the chain (a Jacobian `J_θ`, `rows × n` column-major, or per-joint
    /// forces as one row) into columns per coordinate: `J_q = J_θ G`, a coordinate's column the
    /// sum of its joints' columns, each times `a_i`. `rows` values per column.
    pub fn gather_columns(&self, per_joint: &[f64], rows: usize) -> Vec<f64> {
        let mut out = vec![0.0; rows * self.dof()];
        for (i, c) in self.coupling.iter().enumerate() {
            for r in 0..rows {
                out[c.coordinate * rows + r] += c.multiplier * per_joint[i * rows + r];
            }
        }
        out
    }

    /// An error for a coupled chain ([`Chain::is_coupled`]) where `what` runs on the joints
    /// alone: it names the mimic joints.
    pub fn require_uncoupled(&self, what: &str) -> Result<()> {
        if !self.is_coupled() {
            return Ok(());
        }
        let mimics: Vec<String> = self
            .chain_joints
            .iter()
            .filter_map(|j| {
                j.mimic.as_ref().map(|m| {
                    format!("'{}' follows '{}' ×{}", j.name, m.joint, crate::error::short(m.multiplier))
                })
            })
            .collect();
        Err(Error::Coupled { what: what.into(), chain: self.name.clone(), mimics: mimics.join(", ") })
    }

    /// Checks that every inertia the dynamics use can be used: a fatal [`InertiaNote`] is an
    /// error, and so is any note when `strict`. Returns the warnings to show.
    pub fn check_inertias(&self, strict: bool) -> Result<&[InertiaNote]> {
        if let Some(bad) = self.inertia_notes.iter().find(|n| n.fatal || strict) {
            return Err(Error::Inertia {
                source_name: self.name.clone(),
                link: bad.link.clone(),
                problem: bad.problem.clone(),
                strict: !bad.fatal,
            });
        }
        Ok(&self.inertia_notes)
    }

    /// Checks that the numbers that kernels in `precision` take from the chain are finite in it
    /// (f32 holds `|x|` up to 3.4e38; f64 all that a chain holds): the mimic multipliers and
    /// offsets, each joint's frame and screw axis at zero and the tip's pose, and, with
    /// `dynamics`, each link's inertia (its branches' too). The backends that hold the chain in
    /// f32 check it once, as they derive their constants from it; an error names the joint or
    /// link and the URDF element the number comes from.
    ///
    /// ```
    /// use screwbatch::layout::Precision;
    /// let far = screwbatch::model::builtin::urdf_source("ur5e").unwrap()
    ///     .replace(r#"<origin xyz="0 0 0.1625""#, r#"<origin xyz="1e300 0 0.1625""#);
    /// let chain = screwbatch::Chain::from_urdf_str(&far, "far", None)?;
    /// assert!(chain.check_precision(Precision::F64, true).is_ok());
    /// let e = chain.check_precision(Precision::F32, false).unwrap_err().to_string();
    /// assert!(e.contains("joint 'shoulder_pan_joint'") && e.contains("<origin xyz>") && e.contains("1e300"), "{e}");
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn check_precision(&self, precision: crate::layout::Precision, dynamics: bool) -> Result<()> {
        if precision == crate::layout::Precision::F64 {
            return Ok(());
        }
        let beyond = |item: String, values: Vec<f64>| match values.into_iter().find(|&x| !precision.holds(x))
        {
            Some(value) => Err(Error::ModelBeyondF32 { chain: self.name.clone(), item, value }),
            None => Ok(()),
        };
        for (i, joint) in self.chain_joints.iter().enumerate() {
            let name = &joint.name;
            if let Some(m) = &joint.mimic {
                beyond(format!("joint '{name}': its <mimic multiplier>"), vec![m.multiplier])?;
                beyond(format!("joint '{name}': its <mimic offset>"), vec![m.offset])?;
            }
            let (frame, screw) = (&self.link_homes[i], &self.space_screws[i]);
            beyond(
                format!(
                    "joint '{name}': its frame at zero (the <origin xyz> of it and of the fixed joints above it)"
                ),
                frame.p.iter().chain(screw.v.iter()).chain(screw.w.iter()).copied().collect(),
            )?;
        }
        beyond(
            format!(
                "tip link '{}': its pose at zero (the <origin xyz> of the joints above it)",
                self.tip_link
            ),
            self.home.p.iter().copied().collect(),
        )?;
        if !dynamics {
            return Ok(());
        }
        for (joint, body) in self.chain_joints.iter().zip(&self.link_inertias) {
            let link = &joint.child_link;
            let (m, c) = (body.mass, body.com);
            beyond(format!("link '{link}': its <inertial> <mass value>"), vec![m])?;
            beyond(format!("link '{link}': its <inertial> <origin xyz>"), c.iter().copied().collect())?;
            beyond(
                format!("link '{link}': its <inertial> <inertia>"),
                body.inertia_com.iter().copied().collect(),
            )?;
            // What the dynamics hold of it: the first moment, and the inertia about the joint.
            beyond(
                format!("link '{link}': its <inertial> mass times the square of its <origin xyz>"),
                vec![m * c.norm(), m * c.norm_squared()],
            )?;
        }
        self.branches.iter().try_for_each(|b| b.check_precision(precision, dynamics))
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
        if !check_limits {
            return Ok(());
        }
        // A mimic's own limits, on θ = a q + b.
        for ((joint, c), b) in self.chain_joints.iter().zip(&self.coupling).zip(&self.offsets) {
            if let (Some(m), Some(l)) = (&joint.mimic, joint.limits) {
                let theta = m.multiplier * q[c.coordinate] + b;
                if !l.contains(theta) {
                    return Err(Error::OutOfLimits {
                        input: input.into(),
                        row,
                        joint: format!("{}' (which follows '{}", joint.name, m.joint),
                        value: theta,
                        lower: l.lower,
                        upper: l.upper,
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks rows of `dof` values as [`Chain::check_configuration`] does, the first bad row
    /// named. `rows.len()` must be a multiple of `dof`. A batch of finite values within limits
    /// costs one vectorised pass.
    pub fn check_rows<T: crate::layout::Real>(
        &self,
        rows: &[T],
        input: &str,
        check_limits: bool,
    ) -> Result<()> {
        use rayon::prelude::*;
        let dof = self.dof().max(1);
        let fine = if check_limits {
            let bounds = self.bounds();
            rows.par_chunks(dof * 4096).all(|rows| {
                rows.chunks_exact(dof)
                    .all(|q| q.iter().zip(&bounds).all(|(x, &(lo, hi))| x.to_f64() >= lo && x.to_f64() <= hi))
            })
        } else {
            !crate::layout::any_value(rows, |x| !x.is_finite())
        };
        if fine {
            return Ok(());
        }
        for (row, q) in rows.chunks_exact(dof).enumerate() {
            let q: Vec<f64> = q.iter().map(|x| x.to_f64()).collect();
            self.check_configuration(&q, input, row, check_limits)?;
        }
        Ok(())
    }

    /// The configuration of all zeros, as a vector.
    pub fn zero_configuration(&self) -> DVector<f64> {
        DVector::zeros(self.dof())
    }
}
