//! The kinematics of a tree: the world pose of every link frame, computed once per
//! configuration over the tree, and the Jacobian of any frame.

use nalgebra::DMatrix;

use super::Frame;
use crate::lie::Pose;
use crate::model::Tree;

/// The world pose `H_f^0` of each of `frames` (indices into [`Tree::frames`]) at `q`, from the
/// joint placements ([`Tree::placements`]) computed once.
///
/// ```
/// use screwbatch::kinematics::tree::frame_poses;
/// use screwbatch::model::{Base, Tree};
/// use screwbatch::Chain;
/// // A tree's FK at a leaf is the chain's to it.
/// let tree = Tree::builtin("ur5e", Base::Fixed)?;
/// let chain = Chain::builtin("ur5e")?;
/// let q = [0.1, -0.5, 0.9, 0.2, 1.1, -0.3];
/// let tool = tree.frame_index(chain.tip_link()).unwrap();
/// let pose = frame_poses(&tree, &q, &[tool])[0];
/// let want = screwbatch::kinematics::fk_space(&chain, &q);
/// assert!((pose.to_matrix() - want.to_matrix()).abs().max() < 1e-12);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn frame_poses(tree: &Tree, q: &[f64], frames: &[usize]) -> Vec<Pose> {
    let bodies = tree.placements(q);
    frames.iter().map(|&f| frame_pose(tree, &bodies, f)).collect()
}

/// Frame `f`'s world pose from the joint placements `bodies`.
pub fn frame_pose(tree: &Tree, bodies: &[Pose], f: usize) -> Pose {
    let frame = &tree.frames()[f];
    match frame.body {
        Some(b) => bodies[b] * frame.placement,
        None => frame.placement,
    }
}

/// The `6 × nv` Jacobian of frame `f` at the joint placements `bodies` (from
/// [`Tree::placements`]), rows `(ω, v)`, in `frame`: the space Jacobian's column of each
/// velocity of a joint on the path from the world to the frame is `Ad_{H_j^0} S`, and every
/// other column is zero; the body and world-aligned ones follow as for a chain. A mimic joint's
/// column adds to its master's, times its multiplier.
///
/// ```
/// use screwbatch::kinematics::{Frame, tree::{frame_jacobian, frame_poses}};
/// use screwbatch::model::{Base, Tree};
/// // The free base's columns of the root's body Jacobian are the identity: its velocity is
/// // its body twist.
/// let tree = Tree::builtin("ur5e", Base::Free)?;
/// let q = tree.random(0, 1)?;
/// let j = frame_jacobian(&tree, &tree.placements(&q), 0, Frame::Body);
/// assert!((j.view((0, 0), (6, 6)) - nalgebra::DMatrix::<f64>::identity(6, 6)).abs().max() < 1e-12);
/// assert!(j.view((0, 6), (6, 6)).abs().max() == 0.0);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn frame_jacobian(tree: &Tree, bodies: &[Pose], f: usize, frame: Frame) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, tree.nv());
    let at = frame_pose(tree, bodies, f);
    let to_frame = match frame {
        Frame::Space => Pose::identity(),
        Frame::Body => at.inverse(),
        Frame::WorldAligned => Pose::from_translation(-at.p),
    };
    for b in tree.path(tree.frames()[f].body) {
        let h = to_frame * bodies[b];
        for (s, column, k) in tree.columns(b) {
            let t = h.act_twist(&s).to_vector() * k;
            let mut c = j.column_mut(column);
            c += t;
        }
    }
    j
}

/// Frame `f`'s acceleration at `v̇ = 0`, `J̇ v` of its world-aligned Jacobian: `(ω̇, p̈)` of the
/// frame's origin in world axes, what a contact on it needs (`A v̇ + Z J̇ v = 0`). As a chain's
/// ([`super::jacobian::world_aligned_bias`]) over the joints on the path to the frame: joint
/// `i`'s space twist `V_i = Ad_{H_i^0} S_i v_i` moves with the twists of the joints above it, so
/// the space twist's derivative is `Σ_i [V_{<i}, V_i]` (a joint's columns are fixed in its own
/// frame, so it adds nothing for itself: `[V_i, V_i] = 0`, the free base's too), and the
/// origin `p`, at `ṗ = v + ω × p`, has `p̈ = v̇ + ω̇ × p + ω × ṗ`.
///
/// ```
/// use screwbatch::kinematics::tree::{frame_bias, frame_pose};
/// use screwbatch::model::{Base, Tree};
/// // A free base spinning about the world's z at 1 rad/s, the arm still: the tool feels the
/// // centripetal 1 m/s² per metre from the axis, towards it.
/// let tree = Tree::builtin("ur5e", Base::Free)?;
/// let mut v = vec![0.0; tree.nv()];
/// v[2] = 1.0; // ω_z of the root's body twist, the world's z at the neutral pose
/// let bodies = tree.placements(&tree.neutral());
/// let tool = tree.frame_index("tool0").unwrap();
/// let (a, p) = (frame_bias(&tree, &bodies, tool, &v), frame_pose(&tree, &bodies, tool).p);
/// assert!((a.v - nalgebra::Vector3::new(-p.x, -p.y, 0.0)).norm() < 1e-12 && a.w.norm() < 1e-12);
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn frame_bias(tree: &Tree, bodies: &[Pose], f: usize, v: &[f64]) -> crate::lie::Twist {
    use crate::lie::Twist;
    let (mut total, mut dot) = (Twist::zero(), Twist::zero());
    for b in tree.path(tree.frames()[f].body) {
        let joint = tree
            .columns(b)
            .fold(Twist::zero(), |sum, (s, column, k)| sum + bodies[b].act_twist(&s) * (k * v[column]));
        dot = dot + total.bracket(&joint);
        total = total + joint;
    }
    let p = frame_pose(tree, bodies, f).p;
    let p_dot = total.v + total.w.cross(&p);
    Twist::new(dot.w, dot.v + dot.w.cross(&p) + total.w.cross(&p_dot))
}
