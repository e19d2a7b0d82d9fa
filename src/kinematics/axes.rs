//! A tree in its joints' axis frames: the constants that the fast path's f32 lanes and the GPU's
//! tree kernels compute with, derived here once for both.
//!
//! Each revolute or prismatic joint works in its axis frame `Z_i = H_i A_i` (`A_i` a constant
//! turn that takes ẑ to the joint's axis), so that its motion is a turn about (or a slide along)
//! z, as the chain kernels' factors of [`crate::kinematics::ZFactors`]: `Z_i = Z_parent · C_i ·
//! M_i(q)` with the constant `C_i = A_parentᵀ · placement_i · A_i`. A free joint's motion is its
//! quaternion and position, a planar one's `Trans(x, y, 0) Rot(z, θ)`. A frame on joint `b` is
//! `Z_b · A_bᵀ · placement`, one constant product.

use nalgebra::{Matrix3, Vector3};

use crate::lie::{Pose, SpatialInertia};
use crate::model::{Motion, Tree};

/// How a joint moves in its axis frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AxisMotion {
    /// `Rot(z, θ)`, velocity column `(ẑ, 0)`.
    Turn,
    /// `Trans(z, d)`, velocity column `(0, ẑ)`.
    Slide,
    /// The pose `(x, y, z, qw, qx, qy, qz)`, velocity the body twist `(ω, v)`.
    Free,
    /// `Trans(x, y, 0) Rot(z, θ)`, velocity `(ω_z, v_x, v_y)`.
    Planar,
}

/// One joint in its axis frame.
#[derive(Clone, Debug)]
pub(crate) struct AxisJoint {
    pub parent: Option<usize>,
    /// `C_i`: its axis frame in its parent's at zero.
    pub constant: Pose,
    pub motion: AxisMotion,
    /// Where its coordinates start in `q` and its velocities in `v` (its master's, for a mimic).
    pub q: usize,
    pub v: usize,
    /// `θ = a q + b`: `(1, 0)` but for a mimic.
    pub mimic: (f64, f64),
    /// Its body in its axis frame.
    pub body: SpatialInertia,
}

/// A tree's joints and frames in their axis frames.
#[derive(Clone, Debug)]
pub(crate) struct AxisTree {
    pub joints: Vec<AxisJoint>,
    /// Per link of [`Tree::frames`]: the joint it rides on, and its pose in that joint's axis
    /// frame (in the world's, for none).
    pub frames: Vec<(Option<usize>, Pose)>,
    /// Whether a mimic joint follows another (whatever its multiplier: one of 1 still shares
    /// its master's velocity).
    pub coupled: bool,
}

/// A constant turn that takes ẑ to the unit `axis`.
fn axis_frame(axis: &Vector3<f64>) -> Matrix3<f64> {
    let z = Vector3::z();
    let c = z.dot(axis);
    if c > 1.0 - 1e-12 {
        return Matrix3::identity();
    }
    if c < -1.0 + 1e-12 {
        return Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    }
    let k = z.cross(axis).normalize();
    crate::lie::so3::exp(&(k * c.clamp(-1.0, 1.0).acos()))
}

impl AxisTree {
    pub(crate) fn new(tree: &Tree) -> Self {
        let axes: Vec<Pose> = tree
            .joints()
            .iter()
            .map(|j| match j.motion {
                Motion::Revolute(a) | Motion::Prismatic(a) => Pose::new(axis_frame(&a), Vector3::zeros()),
                Motion::Free | Motion::Planar => Pose::identity(),
            })
            .collect();
        let joints = tree
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let above = j.parent.map_or(Pose::identity(), |p| axes[p].inverse());
                let motion = match j.motion {
                    Motion::Revolute(_) => AxisMotion::Turn,
                    Motion::Prismatic(_) => AxisMotion::Slide,
                    Motion::Free => AxisMotion::Free,
                    Motion::Planar => AxisMotion::Planar,
                };
                AxisJoint {
                    parent: j.parent,
                    constant: above * j.placement * axes[i],
                    motion,
                    q: j.q_index,
                    v: j.v_index,
                    mimic: j.mimic.map_or((1.0, 0.0), |f| (f.multiplier, f.offset)),
                    body: j.inertia.transformed(&axes[i].inverse()),
                }
            })
            .collect();
        let frames = tree
            .frames()
            .iter()
            .map(|f| match f.body {
                Some(b) => (Some(b), axes[b].inverse() * f.placement),
                None => (None, f.placement),
            })
            .collect();
        Self { joints, frames, coupled: tree.joints().iter().any(|j| j.mimic.is_some()) }
    }
}

#[cfg(test)]
mod tests {
    use super::AxisTree;
    use crate::model::{Base, Tree};

    /// The axis frames reproduce the tree: each frame's world pose at a random configuration,
    /// through `Z_i = Z_parent C_i (A_iᵀ M_i(q) A_i)` in f64, is the reference's (to 1e-12, some
    /// thousands of roundings of poses of order 1), and each body keeps its mass.
    #[test]
    fn axis_frames_give_the_references_poses() {
        let tree = Tree::builtin("panda", Base::Free).unwrap();
        let axes = AxisTree::new(&tree);
        let q = tree.random(3, 7).unwrap();
        let reference = tree.placements(&q);
        let mut z: Vec<crate::lie::Pose> = Vec::new();
        for (i, j) in axes.joints.iter().enumerate() {
            let above = j.parent.map_or(crate::lie::Pose::identity(), |p| z[p]);
            let motion = tree.local(i, &q);
            let m = tree.joints()[i].placement.inverse() * motion; // M_i(q) in the joint frame
            z.push(above * j.constant * m_in_axis(&tree, i, &m));
            assert!((j.body.mass - tree.joints()[i].inertia.mass).abs() < 1e-15);
        }
        for (k, f) in tree.frames().iter().enumerate() {
            let (b, h) = axes.frames[k];
            let world = b.map_or(h, |b| z[b] * h);
            let expected = crate::kinematics::tree::frame_pose(&tree, &reference, k);
            let d = (world.to_matrix() - expected.to_matrix()).abs().max();
            assert!(d < 1e-12, "{}: {d}", f.name);
        }
    }

    /// `M_i(q)` (given in the joint frame) in the axis frame: `Aᵀ M A`.
    fn m_in_axis(tree: &Tree, i: usize, m: &crate::lie::Pose) -> crate::lie::Pose {
        use crate::model::Motion;
        let a = match tree.joints()[i].motion {
            Motion::Revolute(axis) | Motion::Prismatic(axis) => {
                crate::lie::Pose::new(super::axis_frame(&axis), nalgebra::Vector3::zeros())
            }
            _ => crate::lie::Pose::identity(),
        };
        a.inverse() * *m * a
    }
}
