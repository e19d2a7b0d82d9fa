//! A whole tree on the GPU (`shaders/tree.wgsl`): the poses and Jacobians of chosen frames and
//! the tree's RNEA, CRBA and ABA, one invocation per configuration, in each joint's axis frame
//! ([`crate::kinematics::axes`]).
//!
//! ABA on a tree with mimic joints is `M v̇ = τ − h`: `M` from the GPU's CRBA and `h` from its
//! RNEA at `v̇ = 0`, solved on the host in f64 by Cholesky (the GPU's ABA is the articulated-body
//! algorithm, which a mimic joint's coupling does not fit).

use bytemuck::{Pod, Zeroable};
use nalgebra::Vector3;
use rayon::prelude::*;

use super::Precision;
use super::buffers::{Constants, DeviceValues, HostStruct, Input, Launch, PackedPose, copy_rows};
use super::context::GpuContext;
use super::shaders::{ShaderFile, TreeSizes};
use crate::dynamics::Algorithm;
use crate::error::{Error, Result};
use crate::kinematics::Frame;
use crate::kinematics::axes::{AxisMotion, AxisTree};
use crate::layout::Real;
use crate::model::Tree;

/// The most joints, and the most velocities, of a tree on the GPU: each invocation holds a
/// pose, twists, wrenches and an articulated inertia per joint in private memory, which larger
/// trees would spill past what a GPU keeps close (TALOS has 45 joints and 38 velocities).
pub const MAX_TREE_JOINTS: usize = 64;

/// Joint i in its axis frame: `TreeJoint` of shaders/tree.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct TreeJoint {
    pub constant: PackedPose,
    /// parent + 1 (0: the world), how it moves, its first coordinate, its first velocity.
    pub indices: [f64; 4],
    /// `θ = a q + b`: `(a, b, 0, 0)`.
    pub mimic: [f64; 4],
    /// `m c`, then `m`.
    pub mass: [f64; 4],
    pub j_diagonal: [f64; 4],
    pub j_products: [f64; 4],
}
const _: () = assert!(std::mem::size_of::<TreeJoint>() == 32 * 8);

/// A frame on a joint: `TreeFrame` of shaders/tree.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct TreeFrame {
    pub placement: PackedPose,
    /// joint + 1 (0: the world), then zeros.
    pub indices: [f64; 4],
}
const _: () = assert!(std::mem::size_of::<TreeFrame>() == 16 * 8);

/// tree.wgsl's code of a motion (`TURN`, `SLIDE`, `FREE`, `PLANAR`).
fn code(m: AxisMotion) -> f64 {
    match m {
        AxisMotion::Turn => 0.0,
        AxisMotion::Slide => 1.0,
        AxisMotion::Free => 2.0,
        AxisMotion::Planar => 3.0,
    }
}

/// tree.wgsl's code of a Jacobian's frame.
fn frame_code(kind: Frame) -> f64 {
    match kind {
        Frame::Space => 0.0,
        Frame::Body => 1.0,
        Frame::WorldAligned => 2.0,
    }
}

/// A tree's constants for the GPU, in f64 until they are uploaded.
pub struct GpuTree {
    name: String,
    precision: Precision,
    nq: usize,
    nv: usize,
    coupled: bool,
    /// The order that ABA with mimic joints factors `M` in, on the CPU.
    branches: crate::dynamics::ltdl::Branches,
    joints: Vec<TreeJoint>,
    /// Every link of [`Tree::frames`].
    frames: Vec<TreeFrame>,
}

impl GpuTree {
    /// The tree's constants in `precision`; a tree of more than [`MAX_TREE_JOINTS`] joints or
    /// velocities is refused by name, as f64 on an adapter without it.
    ///
    /// ```no_run
    /// use screwbatch::gpu::{GpuContext, GpuOptions, Precision, tree::GpuTree};
    /// use screwbatch::model::{Base, Tree};
    /// let ctx = GpuContext::new(&GpuOptions::default())?;
    /// let solo = GpuTree::new(&ctx, &Tree::builtin("panda", Base::Free)?, Precision::F32)?;
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn new(ctx: &GpuContext, tree: &Tree, precision: Precision) -> Result<Self> {
        ctx.require(precision)?;
        let (joints, nv) = (tree.joints().len(), tree.nv());
        if joints > MAX_TREE_JOINTS || nv > MAX_TREE_JOINTS {
            return Err(Error::KernelLimit {
                kernel: "the GPU's tree kernels",
                message: format!(
                    "'{}' has {joints} joints and {nv} velocities; the GPU holds trees of up to {MAX_TREE_JOINTS} of each (--backend cpu runs any tree)",
                    tree.name()
                ),
            });
        }
        let axes = AxisTree::new(tree);
        let index = |x: Option<usize>| x.map_or(0.0, |i| i as f64 + 1.0);
        let joints = axes
            .joints
            .iter()
            .map(|j| {
                let (b, jo) = (&j.body, j.body.inertia_origin());
                let mc = b.com * b.mass;
                TreeJoint {
                    constant: PackedPose::new(&j.constant),
                    indices: [index(j.parent), code(j.motion), j.q as f64, j.v as f64],
                    mimic: [j.mimic.0, j.mimic.1, 0.0, 0.0],
                    mass: [mc.x, mc.y, mc.z, b.mass],
                    j_diagonal: [jo[(0, 0)], jo[(1, 1)], jo[(2, 2)], 0.0],
                    j_products: [jo[(0, 1)], jo[(0, 2)], jo[(1, 2)], 0.0],
                }
            })
            .collect();
        let frames = axes
            .frames
            .iter()
            .map(|(b, h)| TreeFrame { placement: PackedPose::new(h), indices: [index(*b), 0.0, 0.0, 0.0] })
            .collect();
        Ok(Self {
            name: tree.name().into(),
            precision,
            branches: crate::dynamics::ltdl::Branches::of(tree),
            nq: tree.nq(),
            nv,
            coupled: axes.coupled,
            joints,
            frames,
        })
    }

    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// Whether ABA runs as `M v̇ = τ − h` (a mimic joint follows another).
    pub fn is_coupled(&self) -> bool {
        self.coupled
    }

    /// The uniform of one launch: gravity and its flag (`TreeConstants::gravity`), the joints,
    /// and `frames`.
    fn constants(
        &self,
        ctx: &GpuContext,
        frames: &[TreeFrame],
        gravity: &Vector3<f64>,
        flag: f64,
    ) -> Result<Constants> {
        let mut host = HostStruct::default();
        host.push("gravity", &[gravity.x, gravity.y, gravity.z, flag])
            .push("joints", &self.joints)
            .push("frames", frames);
        let mut c = Constants::new(ctx, &format!("constants of '{}'", self.name), &host, self.precision)?;
        c.tree = Some(TreeSizes {
            joints: self.joints.len() as u32,
            frames: frames.len() as u32,
            nq: self.nq as u32,
            nv: self.nv as u32,
        });
        Ok(c)
    }

    fn launch<'a, T: Real>(
        &self,
        constants: &'a Constants,
        entry: &'static str,
        input: Input<'a, T>,
        in_stride: usize,
        out_stride: usize,
    ) -> Launch<'a, T> {
        Launch {
            file: ShaderFile::Tree,
            entry,
            precision: self.precision,
            constants: Some(constants),
            dof: 0,
            iterations: 0,
            seed: 0,
            input,
            in_stride,
            out_stride,
            vec4_rows: false,
            group: 0,
            per_row: 1,
        }
    }

    /// The selected frames' constants.
    fn selected(&self, frames: &[usize]) -> Vec<TreeFrame> {
        frames.iter().map(|&f| self.frames[f]).collect()
    }

    /// The world poses of `frames` at every row of `q` (`nq` each), into `out`: a row-major 4x4
    /// per frame per row. The caller has checked the inputs.
    pub fn fk<T: Real>(&self, ctx: &GpuContext, q: &[T], frames: &[usize], out: &mut [T]) -> Result<()> {
        let constants = self.constants(ctx, &self.selected(frames), &Vector3::zeros(), 0.0)?;
        let stride = 16 * frames.len();
        let launch = self.launch(&constants, "tree_fk", q.into(), self.nq.max(1), stride);
        ctx.run_with(&launch, |r| match r.values {
            DeviceValues::F32(v) => copy_rows(v, stride, stride, &mut out[r.first * stride..]),
            DeviceValues::F64(v) => copy_rows(v, stride, stride, &mut out[r.first * stride..]),
        })
    }

    /// The poses of `frames` into `poses` (as [`Self::fk`]) and their `6 × nv` Jacobians in
    /// `kind` into `jacobians`, row-major, per frame per row.
    pub fn jacobian<T: Real>(
        &self,
        ctx: &GpuContext,
        q: &[T],
        frames: &[usize],
        kind: Frame,
        poses: &mut [T],
        jacobians: &mut [T],
    ) -> Result<()> {
        let constants = self.constants(ctx, &self.selected(frames), &Vector3::zeros(), frame_code(kind))?;
        let (ps, js) = (16 * frames.len(), 6 * self.nv * frames.len());
        let launch = self.launch(&constants, "tree_jacobian", q.into(), self.nq.max(1), ps + js);
        ctx.run_with(&launch, |r| match r.values {
            DeviceValues::F32(v) => {
                split_rows(v, (ps, js), &mut poses[r.first * ps..], &mut jacobians[r.first * js..])
            }
            DeviceValues::F64(v) => {
                split_rows(v, (ps, js), &mut poses[r.first * ps..], &mut jacobians[r.first * js..])
            }
        })
    }

    /// `algo` on every row of `q` (and `v`, `x`, `fext`: `nv`, `nv` and `6 × links` per row;
    /// `fext` empty for none), into `out`: `algo.out_len(nv)` per row. ABA on a tree with mimic
    /// joints solves `M v̇ = τ − h` on the host; a row whose `M` is singular is an error that
    /// names it. The caller has checked the inputs.
    #[allow(clippy::too_many_arguments)]
    pub fn dynamics<T: Real>(
        &self,
        ctx: &GpuContext,
        algo: Algorithm,
        q: &[T],
        v: &[T],
        x: &[T],
        fext: &[T],
        gravity: &Vector3<f64>,
        out: &mut [T],
    ) -> Result<()> {
        if algo == Algorithm::Aba && self.coupled {
            return self.coupled_aba(ctx, q, v, x, fext, gravity, out);
        }
        let (nq, nv, links) = (self.nq.max(1), self.nv, self.frames.len());
        let external = !fext.is_empty();
        let constants = self.constants(ctx, &self.frames, gravity, if external { 1.0 } else { 0.0 })?;
        let width = algo.out_len(nv);
        let (input, stride) = match algo {
            Algorithm::Crba => (Input::from(q), nq),
            _ if external => {
                (Input::of_widths(&[(q, nq), (v, nv), (x, nv), (fext, 6 * links)]), nq + 2 * nv + 6 * links)
            }
            _ => (Input::of_widths(&[(q, nq), (v, nv), (x, nv)]), nq + 2 * nv),
        };
        let entry = match algo {
            Algorithm::Rnea => "tree_rnea",
            Algorithm::Crba => "tree_crba",
            Algorithm::Aba => "tree_aba",
        };
        let launch = self.launch(&constants, entry, input, stride, width);
        ctx.run_with(&launch, |r| match r.values {
            DeviceValues::F32(v) => copy_rows(v, width, width, &mut out[r.first * width..]),
            DeviceValues::F64(v) => copy_rows(v, width, width, &mut out[r.first * width..]),
        })
    }

    /// ABA with mimic joints: `M` (CRBA) and `h = rnea(q, v, 0)` (with the external wrenches)
    /// on the GPU, then `M v̇ = τ − h` in f64 on every core ([`crate::dynamics::tree::solve_rows`]).
    #[allow(clippy::too_many_arguments)]
    fn coupled_aba<T: Real>(
        &self,
        ctx: &GpuContext,
        q: &[T],
        v: &[T],
        tau: &[T],
        fext: &[T],
        gravity: &Vector3<f64>,
        out: &mut [T],
    ) -> Result<()> {
        let (nq, nv, per) = (self.nq.max(1), self.nv, 6 * self.frames.len());
        let zero = vec![T::default(); v.len()];
        let singular = crate::dynamics::tree::aba_by_blocks(&self.branches, tau, out, |rows, m, h| {
            let q = &q[rows.start * nq..rows.end * nq];
            let (v, zero) = (&v[rows.start * nv..rows.end * nv], &zero[rows.start * nv..rows.end * nv]);
            let fext = if fext.is_empty() { fext } else { &fext[rows.start * per..rows.end * per] };
            self.dynamics(ctx, Algorithm::Crba, q, &[], &[], &[], gravity, m)?;
            self.dynamics(ctx, Algorithm::Rnea, q, v, zero, fext, gravity, h)
        })?;
        match singular {
            Some(row) => Err(Error::SingularMass { model: self.name.clone(), row }),
            None => Ok(()),
        }
    }
}

/// Rows of `head + tail` device scalars into `a` (`head` per row) and `b` (`tail`), as `T`.
fn split_rows<D: Real, T: Real>(values: &[D], (head, tail): (usize, usize), a: &mut [T], b: &mut [T]) {
    let rows = values.len() / (head + tail);
    a[..rows * head]
        .par_chunks_exact_mut(head)
        .zip(b[..rows * tail].par_chunks_exact_mut(tail))
        .zip(values.par_chunks_exact(head + tail))
        .for_each(|((a, b), v)| {
            for (o, x) in a.iter_mut().chain(b.iter_mut()).zip(v) {
                *o = T::from_f64(x.to_f64());
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::buffers::layout_tests::{assert_matches, host_members};
    use crate::gpu::shaders::Shape;
    use crate::model::Base;

    /// The host's structs lay out as tree.wgsl's, member by member, at the sizes of a tree.
    #[test]
    fn tree_constants_match_tree_wgsl() {
        let tree = Tree::builtin("panda", Base::Free).unwrap();
        let sizes = TreeSizes {
            joints: tree.joints().len() as u32,
            frames: 3,
            nq: tree.nq() as u32,
            nv: tree.nv() as u32,
        };
        let shape = Shape { tree: Some(sizes), ..Shape::default() };
        let file = ShaderFile::Tree;
        let joint = host_members!(TreeJoint; constant, indices, mimic, mass, j_diagonal, j_products);
        assert_matches(file, &shape, "TreeJoint", &joint, std::mem::size_of::<TreeJoint>());
        let frame = host_members!(TreeFrame; placement, indices);
        assert_matches(file, &shape, "TreeFrame", &frame, std::mem::size_of::<TreeFrame>());
        let joints = vec![TreeJoint::zeroed(); tree.joints().len()];
        let mut host = HostStruct::default();
        host.push("gravity", &[0.0; 4]).push("joints", &joints).push("frames", &[TreeFrame::zeroed(); 3]);
        assert_matches(file, &shape, "TreeConstants", &host.members, 8 * host.data.len());
    }
}
