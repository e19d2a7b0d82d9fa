//! A tree's frame poses on the fast path: f32 across [`LANES`] configurations, every joint once
//! per configuration, then every asked frame from its joint.
//!
//! Each joint works in its axis frame ([`crate::kinematics::axes`]), where a revolute or
//! prismatic joint's motion is a turn about (or a slide along) z.

mod dynamics;

pub(crate) use dynamics::run_into as dynamics_into;

use rayon::prelude::*;

use super::lanes::{F, LANES, Poses, V3, gather_rows, sincos, store_rows, with_best_simd};
use crate::kinematics::Frame;
use crate::kinematics::axes::AxisTree;
use crate::layout::{Real, pose_to_flat};
use crate::lie::Pose;
use crate::model::Tree;

/// Configurations per rayon task.
const TASK: usize = 16 * LANES;

/// How a joint moves in its axis frame.
pub(crate) use crate::kinematics::axes::AxisMotion as Move;

/// One joint in f32: its parent, its constant `C_i` (12 scalars, `R` row-major then `p`), how
/// it moves, and `θ = a q[at] + b` (`a = 1, b = 0` but for a mimic), its velocities from `v[v]`.
#[derive(Clone, Debug)]
struct Joint {
    parent: Option<usize>,
    constant: [f32; 12],
    motion: Move,
    at: usize,
    v: usize,
    a: f32,
    b: f32,
}

/// A tree's constants in f32 for the fast path's frame poses.
#[derive(Clone, Debug)]
pub struct FastTree {
    nq: usize,
    nv: usize,
    /// Whether a mimic joint follows another (ABA then runs as `M v̇ = τ − h`).
    coupled: bool,
    joints: Vec<Joint>,
    /// Each joint's body in its axis frame.
    bodies: Vec<crate::fast::dynamics::spatial::Rigid<f32>>,
    /// Per link of [`Tree::frames`]: the joint it rides on, and its pose in that joint's axis
    /// frame (in the world's, for none).
    frames: Vec<(Option<usize>, [f32; 12])>,
    /// Per link, the joints from the world down to the one it rides on, and the columns of `v`
    /// they move (each once: a mimic's is its master's).
    paths: Vec<Vec<usize>>,
    touched: Vec<Vec<usize>>,
}

impl FastTree {
    /// The tree's constants; those that f32 cannot hold are refused by [`crate::batch::TreeRobot`]
    /// before (its check of the model's precision).
    pub fn new(tree: &Tree) -> Self {
        let axes = AxisTree::new(tree);
        let flat = |h: &Pose| pose_to_flat(h).map(|x| x as f32);
        let joints = axes
            .joints
            .iter()
            .map(|j| Joint {
                parent: j.parent,
                constant: flat(&j.constant),
                motion: j.motion,
                at: j.q,
                v: j.v,
                a: j.mimic.0 as f32,
                b: j.mimic.1 as f32,
            })
            .collect();
        let frames = axes.frames.iter().map(|(b, h)| (*b, flat(h))).collect();
        let bodies = axes
            .joints
            .iter()
            .map(|j| {
                let b = &j.body;
                let jo = b.inertia_origin();
                let f = |x: f64| x as f32;
                crate::fast::dynamics::spatial::Rigid {
                    m: f(b.mass),
                    mc: (b.com * b.mass).map(f).into(),
                    j: [jo[(0, 0)], jo[(1, 1)], jo[(2, 2)], jo[(0, 1)], jo[(0, 2)], jo[(1, 2)]].map(f),
                }
            })
            .collect();
        let coupled = axes.coupled;
        let paths: Vec<Vec<usize>> = tree.frames().iter().map(|f| tree.path(f.body)).collect();
        let touched = paths
            .iter()
            .map(|path| {
                let mut c: Vec<usize> =
                    path.iter().flat_map(|&j| tree.columns(j).map(|(_, at, _)| at)).collect();
                c.sort_unstable();
                c.dedup();
                c
            })
            .collect();
        Self { nq: tree.nq(), nv: tree.nv(), coupled, joints, bodies, frames, paths, touched }
    }

    /// Whether ABA runs as `M v̇ = τ − h` (a mimic joint follows another), which the caller
    /// solves from the fast path's CRBA and RNEA.
    pub(crate) fn is_coupled(&self) -> bool {
        self.coupled
    }
}

/// The identity pose, 12 scalars (`R` row-major, then `p`): a root joint's parent, the world.
const IDENTITY_FLAT: [f32; 12] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];

/// The 4x4 entries of a pose in row-major order, as lanes: `R` and `p`, then the last row.
const LAST_ROW: [F; 4] = [F::ZERO, F::ZERO, F::ZERO, F::splat(1.0)];

#[inline(always)]
fn entry(h: &Poses, m: usize) -> &F {
    match m {
        12..=15 => &LAST_ROW[m - 12],
        _ if m % 4 == 3 => &h.p[m / 4],
        _ => &h.r[3 * (m / 4) + m % 4],
    }
}

/// `h · (R, p)` for a pose over the lanes.
#[inline(always)]
fn then_pose(h: &mut Poses, r: &[F; 9], p: &[F; 3]) {
    let g = *h;
    for a in 0..3 {
        let row = [g.r[3 * a], g.r[3 * a + 1], g.r[3 * a + 2]];
        for b in 0..3 {
            h.r[3 * a + b] = row[0].mul_add(r[b], row[1].mul_add(r[3 + b], row[2] * r[6 + b]));
        }
        h.p[a] = row[0].mul_add(p[0], row[1].mul_add(p[1], row[2].mul_add(p[2], g.p[a])));
    }
}

/// `h · M_j(q)`: joint `j`'s motion at the block's coordinates.
#[inline(always)]
fn then_motion(h: &mut Poses, j: &Joint, q: &[F]) {
    match j.motion {
        Move::Turn => {
            let (s, c) = sincos(q[j.at].mul_add(F::splat(j.a), F::splat(j.b)));
            h.then_turn::<true>(s, c);
        }
        Move::Slide => h.then_slide::<true>(q[j.at].mul_add(F::splat(j.a), F::splat(j.b))),
        Move::Free => {
            let [x, y, z, w, i_, j_, k] = std::array::from_fn(|c| q[j.at + c]);
            let two = F::splat(2.0);
            let one = F::splat(1.0);
            // The unit quaternion's rotation (the caller checked its norm).
            let r = [
                one - two * (j_ * j_ + k * k),
                two * (i_ * j_ - w * k),
                two * (i_ * k + w * j_),
                two * (i_ * j_ + w * k),
                one - two * (i_ * i_ + k * k),
                two * (j_ * k - w * i_),
                two * (i_ * k - w * j_),
                two * (j_ * k + w * i_),
                one - two * (i_ * i_ + j_ * j_),
            ];
            then_pose(h, &r, &[x, y, z]);
        }
        Move::Planar => {
            let (x, y) = (q[j.at], q[j.at + 1]);
            for a in 0..3 {
                h.p[a] = h.r[3 * a].mul_add(x, h.r[3 * a + 1].mul_add(y, h.p[a]));
            }
            let (s, c) = sincos(q[j.at + 2]);
            h.then_turn::<true>(s, c);
        }
    }
}

/// One block's joint frames `Z_i`, into `bodies`.
#[inline(always)]
fn block(tree: &FastTree, q: &[F], bodies: &mut [Poses]) {
    for (i, j) in tree.joints.iter().enumerate() {
        let mut h = match j.parent {
            Some(p) => bodies[p],
            None => Poses::splat(&IDENTITY_FLAT),
        };
        h.then_constant::<true>(&j.constant);
        then_motion(&mut h, j, q);
        bodies[i] = h;
    }
}

/// The world pose of frame `frame` from the block's joint frames.
#[inline(always)]
fn frame_pose(tree: &FastTree, bodies: &[Poses], frame: usize) -> Poses {
    let (body, constant) = &tree.frames[frame];
    let mut h = match body {
        Some(b) => bodies[*b],
        None => Poses::splat(&IDENTITY_FLAT),
    };
    h.then_constant::<true>(constant);
    h
}

/// The first `count` lanes' 4x4 poses (16 scalars each, row-major), `stride` apart.
#[inline(always)]
fn store_matrix<T: Real>(h: &Poses, out: &mut [T], stride: usize, count: usize) {
    if count == LANES {
        store_rows(
            16,
            #[inline(always)]
            |m| entry(h, m),
            out,
            stride,
        );
        return;
    }
    for l in 0..count {
        for m in 0..16 {
            out[l * stride + m] = T::from_f32(entry(h, m).0[l]);
        }
    }
}

/// The `6 × nv` Jacobian of a frame at world pose `at` in `kind`, into `columns` (a column of 6
/// lanes per velocity, zero where the velocity does not move the frame): each velocity of a
/// joint on the frame's path is its axis frame's unit twist in the world, `Ad_{Z_j} S`, a
/// mimic's times its multiplier, then moved to the frame's body or world-aligned coordinates,
/// as [`crate::kinematics::tree::frame_jacobian`].
#[inline(always)]
fn frame_columns(
    tree: &FastTree,
    bodies: &[Poses],
    frame: usize,
    at: &Poses,
    kind: Frame,
    columns: &mut [[F; 6]],
) {
    use super::lanes::{cross, sub};
    columns.iter_mut().for_each(|c| *c = [F::ZERO; 6]);
    for &j in &tree.paths[frame] {
        let joint = &tree.joints[j];
        let z = &bodies[j];
        let col = |k: usize| [z.r[k], z.r[3 + k], z.r[6 + k]];
        let scale = F::splat(joint.a);
        let mut add = |c: usize, w: V3, v: V3| {
            let t = &mut columns[c];
            for a in 0..3 {
                t[a] = w[a].mul_add(scale, t[a]);
                t[3 + a] = v[a].mul_add(scale, t[3 + a]);
            }
        };
        let turn = |axis: V3| (axis, cross(&z.p, &axis));
        let slide = |axis: V3| ([F::ZERO; 3], axis);
        match joint.motion {
            Move::Turn => {
                let (w, v) = turn(col(2));
                add(joint.v, w, v);
            }
            Move::Slide => {
                let (w, v) = slide(col(2));
                add(joint.v, w, v);
            }
            Move::Free => {
                for k in 0..3 {
                    let (w, v) = turn(col(k));
                    add(joint.v + k, w, v);
                    let (w, v) = slide(col(k));
                    add(joint.v + 3 + k, w, v);
                }
            }
            Move::Planar => {
                let (w, v) = turn(col(2));
                add(joint.v, w, v);
                let (w, v) = slide(col(0));
                add(joint.v + 1, w, v);
                let (w, v) = slide(col(1));
                add(joint.v + 2, w, v);
            }
        }
    }
    for &c in &tree.touched[frame] {
        let t = columns[c];
        let (w, v) = ([t[0], t[1], t[2]], [t[3], t[4], t[5]]);
        let (w, v) = match kind {
            Frame::Space => (w, v),
            Frame::Body => (at.rotate_back(&w), at.rotate_back(&sub(&v, &cross(&at.p, &w)))),
            Frame::WorldAligned => (w, super::lanes::add(&v, &cross(&w, &at.p))),
        };
        columns[c] = [w[0], w[1], w[2], v[0], v[1], v[2]];
    }
}

/// The poses of `frames` and their Jacobians in `kind` for every configuration of `q`: per
/// configuration a row-major 4x4 per frame into `poses` (`16 F`), and a row-major `6 × nv` per
/// frame into `jacobians` (`6 nv F`).
pub(crate) fn frame_jacobians_into<T: Real>(
    tree: &FastTree,
    q: &[T],
    frames: &[usize],
    kind: Frame,
    poses: &mut [T],
    jacobians: &mut [T],
) {
    let (nq, nv, f) = (tree.nq.max(1), tree.nv, frames.len());
    let (ps, js) = (16 * f, 6 * nv * f);
    let n = q.len() / nq;
    assert!(poses.len() == n * ps && jacobians.len() == n * js, "output buffer sizes");
    q.par_chunks(TASK * nq)
        .zip(poses.par_chunks_mut((TASK * ps).max(1)))
        .zip(jacobians.par_chunks_mut((TASK * js).max(1)))
        .for_each(|((q, poses), jacobians)| {
            let mut lanes = vec![F::ZERO; tree.nq];
            let identity = Poses::splat(&IDENTITY_FLAT);
            let mut bodies = vec![identity; tree.joints.len()];
            let mut columns = vec![[F::ZERO; 6]; nv];
            for ((qb, pb), jb) in
                q.chunks(LANES * nq).zip(poses.chunks_mut(LANES * ps)).zip(jacobians.chunks_mut(LANES * js))
            {
                let count = qb.len() / nq;
                with_best_simd(
                    #[inline(always)]
                    || {
                        gather_rows(qb, nq, count, &mut lanes);
                        block(tree, &lanes, &mut bodies);
                        for (k, &frame) in frames.iter().enumerate() {
                            let h = frame_pose(tree, &bodies, frame);
                            store_matrix(&h, &mut pb[16 * k..], ps, count);
                            frame_columns(tree, &bodies, frame, &h, kind, &mut columns);
                            let out = &mut jb[6 * nv * k..];
                            // Row r, column c of the row-major 6 × nv is entry r of column c.
                            if count == LANES {
                                store_rows(
                                    6 * nv,
                                    #[inline(always)]
                                    |m| &columns[m % nv][m / nv],
                                    out,
                                    js,
                                );
                            } else {
                                for l in 0..count {
                                    for m in 0..6 * nv {
                                        out[l * js + m] = T::from_f32(columns[m % nv][m / nv].0[l]);
                                    }
                                }
                            }
                        }
                    },
                )
            }
        });
}

/// The world poses of `frames` (indices into [`Tree::frames`]) of every configuration of `q`
/// (`nq` values each), into `out`: per configuration a row-major 4x4 per frame, `16 F` scalars.
pub(crate) fn frame_poses_into<T: Real>(tree: &FastTree, q: &[T], frames: &[usize], out: &mut [T]) {
    let (nq, f) = (tree.nq.max(1), frames.len());
    let stride = 16 * f;
    assert_eq!(out.len(), q.len() / nq * stride, "output buffer size");
    q.par_chunks(TASK * nq).zip(out.par_chunks_mut((TASK * stride).max(1))).for_each(|(q, out)| {
        let mut lanes = vec![F::ZERO; tree.nq];
        let identity = Poses::splat(&IDENTITY_FLAT);
        let mut bodies = vec![identity; tree.joints.len()];
        for (qb, ob) in q.chunks(LANES * nq).zip(out.chunks_mut(LANES * stride)) {
            let count = qb.len() / nq;
            with_best_simd(
                #[inline(always)]
                || {
                    gather_rows(qb, nq, count, &mut lanes);
                    block(tree, &lanes, &mut bodies);
                    for (k, &frame) in frames.iter().enumerate() {
                        let h = frame_pose(tree, &bodies, frame);
                        store_matrix(&h, &mut ob[16 * k..], stride, count);
                    }
                },
            )
        }
    });
}

#[cfg(test)]
mod tests {
    use super::{FastTree, frame_poses_into};
    use crate::model::{Base, Tree};

    /// Every entry of every asked frame is written, whatever the batch's size against the lanes
    /// and the tasks: the buffers are poisoned with NaN first, in f32 and f64; and the f32
    /// input gives the f64 input's values rounded (the arithmetic is f32 in both).
    #[test]
    fn every_entry_is_written_at_every_batch_size() {
        let tree = Tree::builtin("panda", Base::Free).unwrap();
        let fast = FastTree::new(&tree);
        let frames = tree.select_frames("panda_hand,panda_link0,panda_rightfinger").unwrap();
        for n in [0, 1, 15, 16, 17, 255, 256, 257, 1000] {
            let q: Vec<f64> = (0..n as u32).flat_map(|i| tree.random(5, i).unwrap()).collect();
            let mut out = vec![f64::NAN; 16 * frames.len() * n];
            frame_poses_into(&fast, &q, &frames, &mut out);
            assert!(out.iter().all(|x| x.is_finite()), "n = {n}");
            let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
            let mut out32 = vec![f32::NAN; out.len()];
            frame_poses_into(&fast, &q32, &frames, &mut out32);
            assert!(out32.iter().zip(&out).all(|(a, b)| *a == *b as f32), "n = {n}: f32 in, f32 out");
            for kind in crate::kinematics::Frame::ALL {
                let mut poses = vec![f64::NAN; out.len()];
                let mut jacobians = vec![f64::NAN; 6 * tree.nv() * frames.len() * n];
                super::frame_jacobians_into(&fast, &q, &frames, kind, &mut poses, &mut jacobians);
                assert!(poses == out, "n = {n}: the Jacobians' poses are the poses");
                assert!(jacobians.iter().all(|x| x.is_finite()), "n = {n}, {kind:?}");
            }
        }
    }
}
