//! The whole robot: every link and joint of a URDF's root tree, on a fixed, free or planar base
//! (Pinocchio's model). A [`Chain`](super::Chain) is one path of it, to one tip.
//!
//! The tree's joints are in depth-first order from the root, a parent always before its
//! children; each moves its child link, whose frame is the joint frame, relative to its parent
//! joint's frame. Fixed joints fold into the frames and inertias of the joint above them. The
//! configuration `q` has [`Tree::nq`] coordinates and the velocity [`Tree::nv`]: a free joint
//! takes seven and six, a planar one three and three, a revolute or prismatic joint one and one,
//! a mimic joint none (it follows its master's).

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

mod space;

pub use space::{QUATERNION_NORM_TOLERANCE, RANDOM_POSITION_RANGE};

use super::chain::{InertiaNote, Limits};
use crate::error::{Error, Result};
use crate::lie::{Pose, SpatialInertia, Twist, so3};

/// What the root link stands on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Base {
    /// Bolted to the world: the root link's frame is the world's.
    #[default]
    Fixed,
    /// A free-flyer joint named `root_joint` above the root link: its pose in the world, and
    /// its body twist.
    Free,
    /// A planar joint named `root_joint` above the root link: its pose in the world's xy plane.
    Planar,
}

impl Base {
    pub const ALL: [Base; 3] = [Base::Fixed, Base::Free, Base::Planar];

    /// ```
    /// use screwbatch::model::Base;
    /// assert_eq!(Base::ALL.map(Base::name), ["fixed", "free", "planar"]);
    /// assert_eq!("free".parse::<Base>()?, Base::Free);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Base::Fixed => "fixed",
            Base::Free => "free",
            Base::Planar => "planar",
        }
    }
}

crate::names::named!(Base, "bases", "base");

/// The name of the joint that a free or planar base adds above the root link, as Pinocchio
/// names it.
pub const ROOT_JOINT: &str = "root_joint";

/// How a joint moves its child link relative to its own frame at zero, and what its
/// coordinates and velocities are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// A turn `θ` about a unit axis of the joint frame.
    Revolute(Vector3<f64>),
    /// A slide `θ` along a unit axis of the joint frame.
    Prismatic(Vector3<f64>),
    /// A free joint: the coordinates `(x, y, z, qw, qx, qy, qz)`, the child's position and
    /// orientation (a unit quaternion, w first) in the parent frame; the velocity its body twist
    /// `(ω, v)` in the child frame.
    Free,
    /// A planar joint: the coordinates `(x, y, θ)` in the parent's xy plane; the velocity
    /// `(ω_z, v_x, v_y)` in the child frame.
    Planar,
}

impl Motion {
    /// The coordinates it takes in `q`.
    pub fn nq(&self) -> usize {
        match self {
            Motion::Revolute(_) | Motion::Prismatic(_) => 1,
            Motion::Free => 7,
            Motion::Planar => 3,
        }
    }

    /// The velocities it takes in `v`.
    pub fn nv(&self) -> usize {
        match self {
            Motion::Revolute(_) | Motion::Prismatic(_) => 1,
            Motion::Free => 6,
            Motion::Planar => 3,
        }
    }

    /// The names of its coordinates and of its velocities, for a joint of more than one.
    pub fn components(&self) -> (&'static [&'static str], &'static [&'static str]) {
        match self {
            Motion::Revolute(_) | Motion::Prismatic(_) => (&[], &[]),
            Motion::Free => (&["x", "y", "z", "qw", "qx", "qy", "qz"], &["wx", "wy", "wz", "vx", "vy", "vz"]),
            Motion::Planar => (&["x", "y", "theta"], &["wz", "vx", "vy"]),
        }
    }

    /// The child frame in the joint frame at the coordinates `q` (`nq` of them): `exp(S θ)` for
    /// one degree of freedom, the pose itself for a free or planar joint.
    ///
    /// ```
    /// use screwbatch::model::Motion;
    /// let h = Motion::Planar.transform(&[1.0, 2.0, std::f64::consts::FRAC_PI_2]);
    /// assert!((h.p - nalgebra::Vector3::new(1.0, 2.0, 0.0)).norm() < 1e-15);
    /// assert!((h.r * nalgebra::Vector3::x() - nalgebra::Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn transform(&self, q: &[f64]) -> Pose {
        match self {
            Motion::Revolute(axis) => Pose::new(so3::exp(&(axis * q[0])), Vector3::zeros()),
            Motion::Prismatic(axis) => Pose::from_translation(axis * q[0]),
            Motion::Free => {
                let quaternion = Quaternion::new(q[3], q[4], q[5], q[6]);
                let r = UnitQuaternion::new_unchecked(quaternion).to_rotation_matrix().into_inner();
                Pose::new(r, Vector3::new(q[0], q[1], q[2]))
            }
            Motion::Planar => Pose::new(rotation_z(q[2]), Vector3::new(q[0], q[1], 0.0)),
        }
    }

    /// The joint's motion subspace: the unit twist, in the child frame, of each of its
    /// velocities (`S`, constant in that frame for every joint here, so that `Ṡ = 0`).
    pub fn subspace(&self) -> Vec<Twist> {
        let (w, v) = (|a: Vector3<f64>| Twist::new(a, Vector3::zeros()), |a| Twist::new(Vector3::zeros(), a));
        match *self {
            Motion::Revolute(axis) => vec![w(axis)],
            Motion::Prismatic(axis) => vec![v(axis)],
            Motion::Free => vec![
                w(Vector3::x()),
                w(Vector3::y()),
                w(Vector3::z()),
                v(Vector3::x()),
                v(Vector3::y()),
                v(Vector3::z()),
            ],
            Motion::Planar => vec![w(Vector3::z()), v(Vector3::x()), v(Vector3::y())],
        }
    }
}

fn rotation_z(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// A mimic joint's coupling: `θ = multiplier · q[master] + offset`, `master` a revolute or
/// prismatic joint of the tree that moves freely.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Follow {
    pub master: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// One joint of the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeJoint {
    /// The file's name, or [`ROOT_JOINT`] for the base's joint.
    pub name: String,
    pub motion: Motion,
    /// The joint whose child link this joint hangs from; `None` for the world.
    pub parent: Option<usize>,
    /// The joint frame in its parent joint's frame (the world's, for `parent: None`) at zero, the
    /// fixed joints between them folded in.
    pub placement: Pose,
    /// The link it moves, whose frame is the joint frame.
    pub link: String,
    /// Where its coordinates start in `q`, and its velocities in `v`: its master's, for a mimic.
    pub q_index: usize,
    pub v_index: usize,
    pub mimic: Option<Follow>,
    /// The limits that are checked, for a revolute or prismatic joint; `None` where there are
    /// none.
    pub limits: Option<Limits>,
    /// Why a one-coordinate joint is unlimited, where it is.
    pub unlimited: Option<String>,
    /// Everything the joint moves rigidly (its link, and the links fixed to it), in its frame.
    pub inertia: SpatialInertia,
}

impl TreeJoint {
    /// The coordinates it takes of `q`: none for a mimic joint.
    pub fn nq(&self) -> usize {
        if self.mimic.is_some() { 0 } else { self.motion.nq() }
    }

    /// The velocities it takes of `v`: none for a mimic joint.
    pub fn nv(&self) -> usize {
        if self.mimic.is_some() { 0 } else { self.motion.nv() }
    }
}

/// A link of the tree and where it is: on which joint it rides, and at which pose in that
/// joint's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkFrame {
    pub name: String,
    /// The link above it; `None` for the root.
    pub parent: Option<String>,
    /// The joint of the file that joins it to its parent ([`ROOT_JOINT`] for the root on a free
    /// or planar base; `None` for the root on a fixed base).
    pub joint: Option<String>,
    /// The tree joint that moves it; `None` where it is fixed to the world.
    pub body: Option<usize>,
    /// Its pose in that joint's frame (in the world's, for `body: None`).
    pub placement: Pose,
}

/// The kinematic tree of a robot: its joints in depth-first order, and every link as a frame.
///
/// It never changes after loading. Each configuration and velocity lives outside it, `nq` and
/// `nv` values long.
///
/// ```
/// use screwbatch::model::{Base, Tree};
/// let panda = Tree::builtin("panda", Base::Free)?;
/// // The free base (7 coordinates, 6 velocities), seven arm joints and the left finger; the
/// // right finger mimics it.
/// assert_eq!((panda.nq(), panda.nv()), (7 + 8, 6 + 8));
/// assert_eq!(panda.joints()[0].name, "root_joint");
/// assert_eq!(panda.frames()[0].name, "panda_link0");
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Tree {
    pub(crate) name: String,
    pub(crate) base: Base,
    pub(crate) joints: Vec<TreeJoint>,
    pub(crate) frames: Vec<LinkFrame>,
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    pub(crate) inertia_notes: Vec<InertiaNote>,
    pub(crate) warnings: Vec<String>,
}

impl Tree {
    /// A built-in robot ([`super::builtin::NAMES`]), whole, on `base`.
    pub fn builtin(name: &str, base: Base) -> Result<Tree> {
        match super::builtin::urdf_source(name) {
            Some(source) => super::urdf::tree_from_str(source, name, base),
            None => {
                Err(Error::UnknownBuiltin { name: name.to_string(), known: super::builtin::NAMES.join(", ") })
            }
        }
    }

    /// A URDF file, whole, on `base`.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>, base: Base) -> Result<Tree> {
        super::urdf::tree_from_file(path.as_ref(), base)
    }

    /// URDF text, whole, on `base`; `source_name` names it in errors and warnings.
    pub fn from_urdf_str(text: &str, source_name: &str, base: Base) -> Result<Tree> {
        super::urdf::tree_from_str(text, source_name, base)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn base(&self) -> Base {
        self.base
    }

    /// The size of a configuration.
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// The size of a velocity, an acceleration and a force, and the columns of a Jacobian.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// The joints, parents before children.
    pub fn joints(&self) -> &[TreeJoint] {
        &self.joints
    }

    /// Every link of the tree, in depth-first order from the root: the order of
    /// `fk --frames all`.
    pub fn frames(&self) -> &[LinkFrame] {
        &self.frames
    }

    /// The index of the link named `name` in [`Tree::frames`].
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// The frames that `spec` names: `all` (every link, in [`Tree::frames`]' order) or link
    /// names separated by commas, in the order given. An unknown name is an error that lists
    /// the links; a name given twice is one too, and so are an empty name (`""`, `"a,,b"`) and
    /// `all` among names.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("panda", Base::Fixed)?;
    /// assert_eq!(tree.select_frames("all")?.len(), tree.frames().len());
    /// let two = tree.select_frames("panda_leftfinger, panda_rightfinger")?;
    /// assert_eq!(tree.frames()[two[1]].name, "panda_rightfinger");
    /// assert!(tree.select_frames("panda_link9").is_err());
    /// assert!(tree.select_frames("all,panda_hand").unwrap_err().to_string().contains("cannot be combined"));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn select_frames(&self, spec: &str) -> Result<Vec<usize>> {
        if spec.trim() == "all" {
            return Ok((0..self.frames.len()).collect());
        }
        let names: Vec<&str> = spec.split(',').map(str::trim).collect();
        self.frames_by_name(&names, spec, true)
    }

    /// The frames of the links `names`, each a link's exact name, in the order given (a list's
    /// names, as Python's `frames=[...]` gives them: no `all`, no commas, nothing trimmed). An
    /// unknown name, a name given twice and an empty list are errors that say so.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("panda", Base::Fixed)?;
    /// let two = tree.frames_named(&["panda_hand", "panda_link0"])?;
    /// assert_eq!(tree.frames()[two[0]].name, "panda_hand");
    /// assert!(tree.frames_named(&["panda_hand,panda_link0"]).is_err());
    /// assert!(tree.frames_named::<&str>(&[]).is_err());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn frames_named<S: AsRef<str>>(&self, names: &[S]) -> Result<Vec<usize>> {
        let names: Vec<&str> = names.iter().map(AsRef::as_ref).collect();
        let spec = names.iter().map(|n| format!("'{n}'")).collect::<Vec<_>>().join(", ");
        self.frames_by_name(&names, &format!("[{spec}]"), false)
    }

    /// `names` as frames; `spec` is how the caller wrote them, for the errors; `listed`: they
    /// come from a comma-separated list, where `all` has a meaning of its own.
    fn frames_by_name(&self, names: &[&str], spec: &str, listed: bool) -> Result<Vec<usize>> {
        if names.iter().all(|n| n.is_empty()) {
            return Err(Error::parameter("frames", format!("'{spec}'"), "name at least one frame, or all"));
        }
        let mut out = Vec::with_capacity(names.len());
        for (k, &name) in names.iter().enumerate() {
            let Some(f) = self.frame_index(name) else {
                let message = if name.is_empty() {
                    format!("name {} is empty: separate link names by single commas", k + 1)
                } else if listed && name == "all" {
                    "'all' names every frame: it cannot be combined with link names".to_string()
                } else {
                    let known: Vec<&str> = self.frames.iter().map(|f| f.name.as_str()).collect();
                    let all = if listed { "all, " } else { "" };
                    format!(
                        "'{name}' is not a link of '{}' (its links: {all}{})",
                        self.name,
                        known.join(", ")
                    )
                };
                return Err(Error::parameter("frames", spec, message));
            };
            if out.contains(&f) {
                return Err(Error::parameter("frames", spec, format!("'{name}' is named twice")));
            }
            out.push(f);
        }
        Ok(out)
    }

    /// The links that no joint hangs from.
    pub fn leaves(&self) -> Vec<&str> {
        let parents: std::collections::HashSet<&str> =
            self.frames.iter().filter_map(|f| f.parent.as_deref()).collect();
        self.frames.iter().map(|f| f.name.as_str()).filter(|n| !parents.contains(n)).collect()
    }

    /// What the loader tolerated in the file.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// What is wrong with the inertias of the links that the tree moves.
    pub fn inertia_notes(&self) -> &[InertiaNote] {
        &self.inertia_notes
    }

    /// Refuses the tree for the dynamics where an inertia is broken (a non-finite number, a
    /// negative mass), naming the link.
    pub fn check_inertias(&self) -> Result<()> {
        match self.inertia_notes.iter().find(|n| n.fatal) {
            Some(n) => Err(Error::Inertia {
                source_name: self.name.clone(),
                link: n.link.clone(),
                problem: n.problem.clone(),
                strict: false,
            }),
            None => Ok(()),
        }
    }

    /// Per coordinate of `q`, the joint it belongs to and, for a joint of several, which
    /// component it is; the same per velocity of `v`.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("ur5e", Base::Planar)?;
    /// let (q, v) = tree.coordinates();
    /// assert_eq!(q[2], ("root_joint", Some("theta")));
    /// assert_eq!(v[0], ("root_joint", Some("wz")));
    /// assert_eq!(q[3], ("shoulder_pan_joint", None));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    #[allow(clippy::type_complexity)]
    pub fn coordinates(&self) -> (Vec<(&str, Option<&'static str>)>, Vec<(&str, Option<&'static str>)>) {
        let (mut q, mut v) = (Vec::with_capacity(self.nq), Vec::with_capacity(self.nv));
        for j in self.joints.iter().filter(|j| j.mimic.is_none()) {
            let (qc, vc) = j.motion.components();
            let name = j.name.as_str();
            let each = |names: &'static [&'static str], n: usize| -> Vec<(&str, Option<&'static str>)> {
                if names.is_empty() {
                    vec![(name, None); n]
                } else {
                    names.iter().map(|c| (name, Some(*c))).collect()
                }
            };
            q.extend(each(qc, j.motion.nq()));
            v.extend(each(vc, j.motion.nv()));
        }
        (q, v)
    }

    /// Entry `c` of a velocity (or acceleration, force) row by what it drives: "joint 'FL_KFE'",
    /// "joint 'root_joint.vx'" for one of a joint's several, as errors name them.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("panda", Base::Free)?;
    /// assert_eq!(tree.velocity_name(3), "joint 'root_joint.vx'");
    /// assert_eq!(tree.velocity_name(6), "joint 'panda_joint1'");
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn velocity_name(&self, c: usize) -> String {
        match self.coordinates().1[c] {
            (joint, Some(component)) => format!("joint '{joint}.{component}'"),
            (joint, None) => format!("joint '{joint}'"),
        }
    }

    /// Entry `c` of a row of external wrenches (`(m, f)` per link of [`Tree::frames`]) by its
    /// link and component: "link 'panda_link0' (frame 0), fz".
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("panda", Base::Fixed)?;
    /// assert_eq!(tree.wrench_name(5), "link 'panda_link0' (frame 0), fz");
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn wrench_name(&self, c: usize) -> String {
        let part = ["mx", "my", "mz", "fx", "fy", "fz"][c % 6];
        format!("link '{}' (frame {}), {part}", self.frames[c / 6].name, c / 6)
    }

    /// The child frame of joint `i` in its parent joint's frame at `q`: `placement · motion(θ)`,
    /// with `θ = a q[master] + b` for a mimic.
    pub fn local(&self, i: usize, q: &[f64]) -> Pose {
        let j = &self.joints[i];
        let motion = match j.mimic {
            Some(f) => j.motion.transform(&[f.multiplier * q[j.q_index] + f.offset]),
            None => j.motion.transform(&q[j.q_index..j.q_index + j.motion.nq()]),
        };
        j.placement * motion
    }

    /// Every joint frame in the world at `q`, `H_i^0 = H_parent^0 · local_i`.
    pub fn placements(&self, q: &[f64]) -> Vec<Pose> {
        let mut out: Vec<Pose> = Vec::with_capacity(self.joints.len());
        for i in 0..self.joints.len() {
            let local = self.local(i, q);
            let h = match self.joints[i].parent {
                Some(p) => out[p] * local,
                None => local,
            };
            out.push(h);
        }
        out
    }

    /// The columns of joint `i`'s velocities: each unit twist in its frame, the entry of `v`
    /// that drives it, and by how much (a mimic's multiplier).
    pub fn columns(&self, i: usize) -> impl Iterator<Item = (Twist, usize, f64)> + '_ {
        let j = &self.joints[i];
        let scale = j.mimic.map_or(1.0, |f| f.multiplier);
        j.motion.subspace().into_iter().enumerate().map(move |(k, s)| (s, j.v_index + k, scale))
    }

    /// The joints from the world down to `body`, top first.
    pub fn path(&self, body: Option<usize>) -> Vec<usize> {
        let mut path = Vec::new();
        let mut at = body;
        while let Some(i) = at {
            path.push(i);
            at = self.joints[i].parent;
        }
        path.reverse();
        path
    }
}
