//! URDF → [`Chain`], through the `urdf-rs` crate.
//!
//! The chain runs from the root link to a chosen tip. Continuous joints become revolute joints
//! without limits; fixed joints fold into the next transform. Everything rigidly attached to a
//! moving link (fixed children, and branches off the chain with their joints held at zero, like
//! the Panda's fingers) folds its inertia into that link. Meshes are never read.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::chain::{Chain, Joint, JointKind, Limits};
use crate::error::{Error, Result};
use crate::lie::{Pose, SpatialInertia, Twist};

/// Reads a URDF file and cuts its chain at `tip` (or at the single leaf).
pub fn chain_from_file(path: &Path, tip: Option<&str>) -> Result<Chain> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    chain_from_str(&text, &path.display().to_string(), tip)
}

/// Parses URDF text; `source_name` names it in errors.
pub fn chain_from_str(text: &str, source_name: &str, tip: Option<&str>) -> Result<Chain> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| Error::Urdf { source_name: source_name.into(), message: e.to_string() })?;
    Tree::new(&robot, source_name)?.chain(tip)
}

fn origin_pose(o: &urdf_rs::Pose) -> Pose {
    Pose::from_xyz_rpy(o.xyz.0, o.rpy.0)
}

/// The link tree of a URDF, checked: every named link exists, each link has one parent at most,
/// and there is one root and no cycle.
struct Tree<'a> {
    robot: &'a urdf_rs::Robot,
    src: &'a str,
    parent_joint: HashMap<&'a str, &'a urdf_rs::Joint>,
    root: &'a str,
}

impl<'a> Tree<'a> {
    fn new(robot: &'a urdf_rs::Robot, src: &'a str) -> Result<Self> {
        let names: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for j in &robot.joints {
            for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !names.contains(link.as_str()) {
                    return Err(Error::MissingLink {
                        source_name: src.into(),
                        joint: j.name.clone(),
                        role,
                        link: link.clone(),
                    });
                }
            }
            if let Some(first) = parent_joint.insert(&j.child.link, j) {
                return Err(Error::TwoParents {
                    source_name: src.into(),
                    link: j.child.link.clone(),
                    first: first.name.clone(),
                    second: j.name.clone(),
                });
            }
        }
        // Walking up from any link must end at a root within as many steps as there are links.
        for link in &robot.links {
            let mut at = link.name.as_str();
            for _ in 0..=robot.links.len() {
                match parent_joint.get(at) {
                    Some(j) => at = &j.parent.link,
                    None => break,
                }
            }
            if parent_joint.contains_key(at) {
                return Err(Error::Cycle { source_name: src.into(), link: link.name.clone() });
            }
        }
        let roots: Vec<&str> =
            robot.links.iter().map(|l| l.name.as_str()).filter(|l| !parent_joint.contains_key(l)).collect();
        match roots.as_slice() {
            [root] => Ok(Self { robot, src, parent_joint, root }),
            [] => Err(Error::Urdf { source_name: src.into(), message: "no links".into() }),
            many => Err(Error::Urdf {
                source_name: src.into(),
                message: format!("the links form several trees, with roots {}", many.join(", ")),
            }),
        }
    }

    /// The joints from the root down to `link`.
    fn path_to(&self, link: &str) -> Vec<&'a urdf_rs::Joint> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(j) = self.parent_joint.get(at) {
            path.push(*j);
            at = &j.parent.link;
        }
        path.reverse();
        path
    }

    /// The pose of a link in the root frame with every joint at zero.
    fn zero_pose(&self, link: &str) -> Pose {
        self.path_to(link).iter().fold(Pose::identity(), |h, j| h * origin_pose(&j.origin))
    }

    fn choose_tip(&self, tip: Option<&str>) -> Result<&'a str> {
        let links = &self.robot.links;
        if let Some(tip) = tip {
            return links.iter().find(|l| l.name == tip).map(|l| l.name.as_str()).ok_or_else(|| {
                Error::UnknownTip {
                    source_name: self.src.into(),
                    tip: tip.into(),
                    links: links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", "),
                }
            });
        }
        let parents: HashSet<&str> = self.robot.joints.iter().map(|j| j.parent.link.as_str()).collect();
        let leaves: Vec<&str> =
            links.iter().map(|l| l.name.as_str()).filter(|l| !parents.contains(l)).collect();
        match leaves.as_slice() {
            [leaf] => Ok(leaf),
            _ => Err(Error::AmbiguousTip { source_name: self.src.into(), leaves: leaves.join(", ") }),
        }
    }

    fn chain(&self, tip: Option<&str>) -> Result<Chain> {
        let tip = self.choose_tip(tip)?;
        let path = self.path_to(tip);
        let bad = |j: &urdf_rs::Joint, message: String| Error::BadJoint {
            source_name: self.src.into(),
            joint: j.name.clone(),
            message,
        };

        let (mut joints, mut screws, mut homes) = (Vec::new(), Vec::new(), Vec::new());
        // The segment of each link on the path: the index of the last moving joint above it.
        let mut segment: HashMap<&str, Option<usize>> = HashMap::from([(self.root, None)]);
        for j in &path {
            use urdf_rs::JointType as T;
            let kind = match j.joint_type {
                T::Revolute | T::Continuous => Some(JointKind::Revolute),
                T::Prismatic => Some(JointKind::Prismatic),
                T::Fixed => None,
                ref other => {
                    return Err(Error::UnsupportedJoint {
                        source_name: self.src.into(),
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    });
                }
            };
            if let Some(m) = &j.mimic {
                return Err(Error::MimicJoint {
                    source_name: self.src.into(),
                    joint: j.name.clone(),
                    mimicked: m.joint.clone(),
                });
            }
            let Some(kind) = kind else {
                let above = segment[j.parent.link.as_str()];
                segment.insert(&j.child.link, above);
                continue;
            };
            let axis = Vector3::from(j.axis.xyz.0);
            if !(axis.norm() > 1e-9 && axis.iter().all(|x| x.is_finite())) {
                return Err(bad(j, format!("axis {:?} is not a direction", j.axis.xyz.0)));
            }
            let limits = if j.joint_type == urdf_rs::JointType::Continuous {
                None
            } else {
                let (lower, upper) = (j.limit.lower, j.limit.upper);
                if lower.is_infinite() && upper.is_infinite() && kind == JointKind::Revolute {
                    None
                } else if !(lower < upper) || lower.is_nan() || upper.is_nan() {
                    return Err(bad(j, format!("limits [{lower}, {upper}] are empty or missing")));
                } else {
                    Some(Limits { lower, upper })
                }
            };
            let home = self.zero_pose(&j.child.link);
            let unit = match kind {
                JointKind::Revolute => Twist::revolute(&axis, &Vector3::zeros()),
                JointKind::Prismatic => Twist::prismatic(&axis),
            };
            screws.push(home.act_twist(&unit));
            homes.push(home);
            segment.insert(&j.child.link, Some(joints.len()));
            joints.push(Joint { name: j.name.clone(), kind, limits, child_link: j.child.link.clone() });
        }
        if joints.is_empty() {
            return Err(Error::NoJoints {
                source_name: self.src.into(),
                base: self.root.into(),
                tip: tip.into(),
            });
        }

        // Fold every link's inertia into the segment that carries it rigidly.
        let mut inertias = vec![SpatialInertia::zero(); joints.len()];
        for link in &self.robot.links {
            let seg = self.segment_of(&link.name, &segment);
            let inertial = &link.inertial;
            let o = origin_pose(&inertial.origin);
            let i = &inertial.inertia;
            let j_local = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
            let body =
                SpatialInertia::new(inertial.mass.value, o.p, o.r * j_local * o.r.transpose()).map_err(
                    |source| Error::Inertia { source_name: self.src.into(), link: link.name.clone(), source },
                )?;
            if let Some(s) = seg {
                let in_joint_frame = homes[s].inverse() * self.zero_pose(&link.name);
                inertias[s] = inertias[s].combined(&body.transformed(&in_joint_frame));
            }
        }

        Ok(Chain::new(
            self.robot.name.clone(),
            self.root.to_string(),
            tip.to_string(),
            joints,
            screws,
            homes,
            self.zero_pose(tip),
            inertias,
        ))
    }

    /// The segment of any link: its own if it is on the path, else that of its nearest ancestor
    /// on the path (off-path branches are held at zero and ride on that link).
    fn segment_of(&self, link: &str, on_path: &HashMap<&str, Option<usize>>) -> Option<usize> {
        let mut at = link;
        loop {
            if let Some(&s) = on_path.get(at) {
                return s;
            }
            at = &self.parent_joint[at].parent.link;
        }
    }
}
