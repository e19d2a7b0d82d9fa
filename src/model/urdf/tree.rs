//! URDF → [`Tree`]: every link and joint of the root's tree, in Pinocchio's order.

use std::collections::{HashMap, HashSet};

use super::{JointType, Links, UrdfJoint};
use crate::error::{Error, Result};
use crate::lie::{Pose, SpatialInertia};
use crate::model::chain::InertiaNote;
use crate::model::tree::{Base, Follow, LinkFrame, Motion, ROOT_JOINT, Tree, TreeJoint};

impl<'f, 'a, 'i> Links<'f, 'a, 'i> {
    /// The tree of the root with the most links (the others left out, with a warning), on
    /// `base`. A link's children are visited in the byte order of their joints' names, as
    /// urdfdom stores them and so Pinocchio's parser visits them: the joints come in
    /// Pinocchio's order.
    pub(super) fn tree(&self, base: Base) -> Result<Tree> {
        let root = self.main_root();
        let mut children: HashMap<&str, Vec<&'f UrdfJoint<'a, 'i>>> = HashMap::new();
        for j in self.parent_joint.values() {
            children.entry(j.parent).or_default().push(j);
        }
        for c in children.values_mut() {
            c.sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));
        }

        let mut joints: Vec<TreeJoint> = Vec::new();
        let mut frames: Vec<LinkFrame> = Vec::new();
        // Per tree joint, the file's joint it comes from (none for the base's).
        let mut sources: Vec<Option<&'f UrdfJoint<'a, 'i>>> = Vec::new();
        let root_body = match base {
            Base::Fixed => None,
            Base::Free | Base::Planar => {
                let motion = if base == Base::Free { Motion::Free } else { Motion::Planar };
                joints.push(base_joint(ROOT_JOINT, motion, None, Pose::identity(), root));
                sources.push(None);
                Some(0)
            }
        };
        frames.push(LinkFrame {
            name: root.into(),
            parent: None,
            joint: root_body.map(|_| ROOT_JOINT.to_string()),
            body: root_body,
            placement: Pose::identity(),
        });

        // Depth first: each link with the joint it rides on and its pose in that joint's frame.
        let mut stack: Vec<(&'f UrdfJoint<'a, 'i>, Option<usize>, Pose)> = Vec::new();
        let push_children = |stack: &mut Vec<_>, link: &str, body: Option<usize>, at: Pose| {
            for j in children.get(link).into_iter().flatten().rev() {
                stack.push((*j, body, at));
            }
        };
        push_children(&mut stack, root, root_body, Pose::identity());
        while let Some((j, body, at)) = stack.pop() {
            let placed = at * j.origin().map_err(|f| self.bad(j, f))?;
            let motion = match j.kind {
                JointType::Fixed => None,
                JointType::Revolute | JointType::Continuous => {
                    Some(Motion::Revolute(j.axis().map_err(|f| self.bad(j, f))?))
                }
                JointType::Prismatic => Some(Motion::Prismatic(j.axis().map_err(|f| self.bad(j, f))?)),
                JointType::Floating => Some(Motion::Free),
                JointType::Planar => Some(self.planar(j)?),
                JointType::Other => {
                    return Err(Error::BadJoint {
                        source_name: self.src().into(),
                        joint: j.name.into(),
                        message: format!(
                            "a {} joint, which the tree does not take (its joints: revolute, continuous, prismatic, fixed, floating and planar)",
                            j.type_name
                        ),
                    });
                }
            };
            let (body, at) = match motion {
                None => (body, placed),
                Some(motion) => {
                    joints.push(base_joint(j.name, motion, body, placed, j.child));
                    sources.push(Some(j));
                    (Some(joints.len() - 1), Pose::identity())
                }
            };
            frames.push(LinkFrame {
                name: j.child.into(),
                parent: Some(j.parent.into()),
                joint: Some(j.name.into()),
                body,
                placement: at,
            });
            push_children(&mut stack, j.child, body, at);
        }

        self.couple(&mut joints, &sources)?;
        let (mut nq, mut nv) = (0, 0);
        for j in joints.iter_mut().filter(|j| j.mimic.is_none()) {
            (j.q_index, j.v_index) = (nq, nv);
            nq += j.motion.nq();
            nv += j.motion.nv();
        }
        for i in 0..joints.len() {
            if let Some(f) = joints[i].mimic {
                (joints[i].q_index, joints[i].v_index) = (joints[f.master].q_index, joints[f.master].v_index);
            }
        }
        if nq == 0 {
            // Nothing moves: no configuration to compute at (a batch of rows of no values).
            return Err(Error::parameter(
                "base",
                base.name(),
                format!(
                    "{}: the tree of '{root}' has no moving joint, so nothing moves on a fixed base: load it on a free or planar base",
                    self.src()
                ),
            ));
        }
        let notes = self.fold_inertias(&mut joints, &frames);
        Ok(Tree {
            name: self.file.name.clone(),
            base,
            joints,
            frames,
            nq,
            nv,
            inertia_notes: notes,
            warnings: self.warnings.take(),
        })
    }

    /// The root whose tree holds the most links (the first in the file, among equals), with a
    /// warning naming the trees left out.
    fn main_root(&self) -> &'a str {
        let mut sizes: HashMap<&str, usize> = HashMap::new();
        for &link in &self.file.link_names {
            let mut at = link;
            while let Some(j) = self.parent_joint.get(at) {
                at = j.parent;
            }
            *sizes.entry(at).or_default() += 1;
        }
        let best = self.roots.iter().copied().max_by_key(|r| (sizes[r], std::cmp::Reverse(self.rank(r))));
        let root = best.expect("a checked file has a root");
        if self.roots.len() > 1 {
            let others: Vec<String> = self
                .roots
                .iter()
                .filter(|r| **r != root)
                .map(|r| format!("'{r}' ({} links)", sizes[r]))
                .collect();
            self.warnings.borrow_mut().push(format!(
                "the links form {} trees: the robot is the largest, the tree of '{root}' ({} links), and the trees of {} are left out",
                self.roots.len(),
                sizes[root],
                others.join(", ")
            ));
        }
        root
    }

    fn rank(&self, link: &str) -> usize {
        self.file.link_names.iter().position(|l| *l == link).unwrap_or(usize::MAX)
    }

    /// A planar joint moves in its frame's xy plane, as Pinocchio's: its axis, the plane's
    /// normal, must be z (or left out).
    fn planar(&self, j: &UrdfJoint) -> Result<Motion> {
        if super::child(j.node, "axis").is_some() {
            let axis = j.axis().map_err(|f| self.bad(j, f))?;
            if (axis - nalgebra::Vector3::z()).norm() > 1e-9 {
                return Err(Error::BadJoint {
                    source_name: self.src().into(),
                    joint: j.name.into(),
                    message: format!(
                        "a planar joint with axis {:?}: only the joint frame's xy plane (axis 0 0 1) is supported",
                        axis.as_slice()
                    ),
                });
            }
        }
        Ok(Motion::Planar)
    }

    /// Reads each joint's limits and mimic: a mimic joint follows its master's coordinate, with
    /// its own limits checked; one whose master is not in the tree moves on its own.
    fn couple(&self, joints: &mut [TreeJoint], sources: &[Option<&'f UrdfJoint<'a, 'i>>]) -> Result<()> {
        let names: Vec<String> = joints.iter().map(|j| j.name.clone()).collect();
        let index: HashMap<&str, usize> = names.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
        let mut follows = Vec::with_capacity(joints.len());
        for (joint, source) in joints.iter_mut().zip(sources) {
            let Some(j) = source else {
                follows.push(None);
                continue;
            };
            let one = matches!(joint.motion, Motion::Revolute(_) | Motion::Prismatic(_));
            if one {
                (joint.limits, _, joint.unlimited) = j.limits().map_err(|f| self.bad(j, f))?;
            }
            let (master, a, b) = if one { self.master_of(j, true)? } else { (*j, 1.0, 0.0) };
            follows.push(match index.get(master.name) {
                Some(&m) if master.name != j.name => Some(Follow { master: m, multiplier: a, offset: b }),
                Some(_) => None,
                None => {
                    self.warnings.borrow_mut().push(format!(
                        "joint '{}' mimics '{}', which is not in the robot's tree: it moves as a joint of its own",
                        j.name, master.name
                    ));
                    None
                }
            });
        }
        for (joint, follow) in joints.iter_mut().zip(follows) {
            joint.mimic = follow;
        }
        Ok(())
    }

    /// Folds every link's inertia into the joint that moves it, in that joint's frame; the
    /// links fixed to the world carry none. What is wrong with an inertia is noted on its link.
    fn fold_inertias(&self, joints: &mut [TreeJoint], frames: &[LinkFrame]) -> Vec<InertiaNote> {
        let nodes: HashMap<&str, roxmltree::Node> =
            self.file.link_names.iter().copied().zip(self.file.links.iter().copied()).collect();
        let mut notes = Vec::new();
        let in_tree: HashSet<&str> = frames.iter().map(|f| f.name.as_str()).collect();
        for frame in frames.iter().filter(|f| in_tree.contains(f.name.as_str())) {
            let Some(body) = frame.body else { continue };
            let link = frame.name.as_str();
            match super::inertial(nodes[link]) {
                Ok(None) => {}
                Ok(Some(inertia)) => {
                    if let Err(problem) = inertia.check() {
                        notes.push(InertiaNote::new(link, problem.to_string(), problem.is_fatal()));
                    }
                    let folded = inertia.transformed(&frame.placement);
                    joints[body].inertia = joints[body].inertia.combined(&folded);
                }
                Err(flaw) => notes.push(InertiaNote::new(link, flaw.to_string(), true)),
            }
        }
        notes
    }
}

/// A joint of the tree before its coupling and indices are known.
fn base_joint(name: &str, motion: Motion, parent: Option<usize>, placement: Pose, link: &str) -> TreeJoint {
    TreeJoint {
        name: name.into(),
        motion,
        parent,
        placement,
        link: link.into(),
        q_index: 0,
        v_index: 0,
        mimic: None,
        limits: None,
        unlimited: None,
        inertia: SpatialInertia::zero(),
    }
}
