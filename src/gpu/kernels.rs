//! The chain's constants on the device, and one small wrapper per kinematics kernel. The kernels
//! write flat rows, which [`crate::batch::Robot`] turns into its typed batches as they are read
//! back:
//! - a pose is 12 scalars: `R` row-major, then `p`;
//! - a twist is 6: `(ω, v)`;
//! - a Jacobian is `6 × dof`, column by column (each column a twist).

use std::sync::{Arc, Mutex};

use super::Precision;
use bytemuck::{Pod, Zeroable};

use super::buffers::{Constants, DeviceRows, HostStruct, Launch, PackedPose};
use super::context::GpuContext;
use super::shaders::{
    CouplingMap, MAX_COUPLED_JOINTS, ShaderFile, baked_accessor, constructor, packed_pose, unrolls,
};
use crate::error::{Error, Result};
use crate::kinematics::{Frame, ZFactors};
use crate::layout::Real;
use crate::model::Chain;

/// Joint j's `exp(Z_j θ)` per unit θ: `JointRates` of shaders/common/chain.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct JointRates {
    pub turn: f64,
    pub slide: f64,
    pub pad0: f64,
    pub pad1: f64,
}
const _: () = assert!(std::mem::size_of::<JointRates>() == 4 * 8);

/// `ChainConstants` of shaders/common/chain.wgsl: `A_1 … A_{n+1}` (the factors of
/// [`ZFactors`]), each joint's turn and slide, and the link offsets `G_j⁻¹ M_j`. Where mimic
/// joints are coupled (`θ_j = a_j q[c_j]`), `a_j` scales joint j's turn and slide.
pub(crate) fn chain_constants(chain: &Chain) -> HostStruct {
    let factors = ZFactors::new(chain);
    let rates: Vec<JointRates> = (0..chain.chain_joints().len())
        .map(|j| {
            let (turn, slide) = factors.turn_and_slide(j);
            let a = chain.coupling()[j].multiplier;
            JointRates { turn: turn * a, slide: slide * a, pad0: 0.0, pad1: 0.0 }
        })
        .collect();
    let packed = |poses: &[crate::lie::Pose]| poses.iter().map(PackedPose::new).collect::<Vec<_>>();
    let mut host = HostStruct::default();
    host.push("factors", &packed(&factors.links))
        .push("rates", &rates)
        .push("link_offsets", &packed(&factors.link_offsets));
    host
}

/// The chain's constants ([`chain_constants`]) as WGSL, for pipelines built for this chain alone
/// ([`Shape::baked`](super::shaders::Shape::baked)): the accessors of `chain.wgsl`
/// ([`CHAIN_ACCESSORS`](super::shaders::CHAIN_ACCESSORS)) reading arrays of the chain's numbers
/// ([`baked_accessor`]). (A `switch` over the joints, each case returning its numbers, left
/// lavapipe's kernels as slow as with the uniform: its compiler did not fold the cases away.)
/// Each scalar is a [`literal`](super::shaders::literal): snapped to 0 or ±1 within 1e-12, so
/// that the baked and the uniform constants hold the same numbers but for the snapping. The
/// Panda's `A_2 = [[1, 0, 0, 0], [0, 0, 1, 0], [0, −1, 0, 0]]` is `PackedPose(array<vec4<real>,
/// 3>(vec4<real>(1.0, 0.0, 0.0, 0.0), vec4<real>(0.0, 1.0, 0.0, -1.0), vec4<real>(0.0, 0.0, 0.0,
/// 0.0)))` there, where its uniform holds 1.1e-16 for two of the zeros.
pub(crate) fn baked_chain(host: &HostStruct, precision: Precision) -> String {
    let poses = |name: &str| -> Vec<String> {
        host.member(name).chunks_exact(12).map(|p| packed_pose(p, precision)).collect()
    };
    let rates: Vec<String> =
        host.member("rates").chunks_exact(4).map(|r| constructor("JointRates", r, precision)).collect();
    [
        baked_accessor("chain_factor_at", "PackedPose", &poses("factors")),
        baked_accessor("chain_rates_at", "JointRates", &rates),
        baked_accessor("chain_link_offset_at", "PackedPose", &poses("link_offsets")),
    ]
    .concat()
}

/// A chain uploaded once, as constants (a uniform buffer), in one precision.
pub struct GpuChain {
    chain: Chain,
    precision: Precision,
    /// The uploaded constants, kept for kernels that put their own after them (IK).
    host: HostStruct,
    constants: Constants,
    /// The chain's constants extended by a kernel's own, uploaded once per key ([`Self::extended`]).
    extended: Mutex<Vec<(Extension, Arc<Constants>)>>,
}

/// What a kernel appends to the chain's constants: its name and the bits of the values that
/// decide them (IK: its two tolerances).
pub(crate) type Extension = (&'static str, [u64; 2]);

/// Extended constants kept per chain: a caller that changes its tolerances on every call uploads
/// again once this many are kept.
const EXTENSIONS_KEPT: usize = 8;

impl GpuChain {
    /// Uploads `chain` in its factored form (`chain_constants`). The kernels take the chain's
    /// coordinates; where mimic joints are coupled, the pipelines are built with the map
    /// `j → c_j`. Forward kinematics and the Jacobian are built for this chain alone, its
    /// constants in their source (`baked_chain`), up to [`UNROLL_MAX_DOF`](super::shaders::UNROLL_MAX_DOF) joints.
    pub fn new(ctx: &GpuContext, chain: &Chain, precision: Precision) -> Result<Self> {
        ctx.require(precision)?;
        // Constants f32 cannot hold would be `inf` in the shader's source, and in the uniform.
        chain.check_precision(precision, false)?;
        let joints = chain.chain_joints().len();
        let host = chain_constants(chain);
        let mut constants = Constants::new(ctx, "chain", &host, precision)?;
        if chain.is_coupled() {
            if joints > MAX_COUPLED_JOINTS {
                return Err(Error::KernelLimit {
                    kernel: "the GPU kernels",
                    message: format!(
                        "'{}' is a coupled chain of {joints} joints; they take {MAX_COUPLED_JOINTS} at most",
                        chain.name()
                    ),
                });
            }
            let mut coordinate_of = [0u8; MAX_COUPLED_JOINTS];
            for (k, c) in coordinate_of.iter_mut().zip(chain.coupling()) {
                *k = c.coordinate as u8;
            }
            constants.coupling = Some(CouplingMap { joints: joints as u32, coordinate_of });
        }
        // Baked where the joint loops are unrolled: the accessors are called there with
        // literals alone, and the compiler sees each entry.
        if unrolls(joints) {
            constants.baked = Some(baked_chain(&host, precision).into());
        }
        Ok(Self { chain: chain.clone(), precision, host, constants, extended: Mutex::default() })
    }

    /// A kernel's constants that hold the chain's as their first member (`own(chain)`, computed
    /// and uploaded the first time `key` is asked for, then kept): IK's tolerances and joint
    /// limits, so that a solve does not upload the chain again.
    pub(crate) fn extended(
        &self,
        ctx: &GpuContext,
        key: Extension,
        own: impl FnOnce(&HostStruct) -> Result<HostStruct>,
    ) -> Result<Arc<Constants>> {
        let mut kept = self.extended.lock().unwrap();
        if let Some((_, c)) = kept.iter().find(|(k, _)| *k == key) {
            return Ok(c.clone());
        }
        let mut constants = Constants::new(ctx, key.0, &own(&self.host)?, self.precision)?;
        // The chain leads them: so does its coupling.
        constants.coupling = self.constants.coupling;
        let constants = Arc::new(constants);
        if kept.len() == EXTENSIONS_KEPT {
            kept.remove(0);
        }
        kept.push((key, constants.clone()));
        Ok(constants)
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    pub fn precision(&self) -> Precision {
        self.precision
    }
    pub(crate) fn constants(&self) -> &Constants {
        &self.constants
    }

    /// Refuses NaN or infinite joint values before dispatch, naming the row and the joint.
    pub(crate) fn check<T: Real>(&self, q: &[T]) -> Result<usize> {
        let dof = self.chain.dof();
        if !q.len().is_multiple_of(dof) {
            return Err(Error::Shape {
                input: "configurations".into(),
                message: format!("{} values is not a whole number of {dof}-joint rows", q.len()),
            });
        }
        self.chain.check_rows(q, "configurations", false)?;
        Ok(q.len() / dof)
    }

    pub(crate) fn launch<'a, T: Real>(
        &'a self,
        entry: &'static str,
        file: ShaderFile,
        q: &'a [T],
        out_stride: usize,
    ) -> Launch<'a, T> {
        Launch {
            file,
            entry,
            precision: self.precision,
            constants: Some(&self.constants),
            dof: self.chain.dof() as u32,
            iterations: 0,
            seed: 0,
            input: q.into(),
            in_stride: self.chain.dof(),
            out_stride,
            vec4_rows: true,
            group: 0,
            per_row: 1,
        }
    }
}

/// Tip poses by the space product of exponentials (2.3), 12 scalars per configuration.
/// `q` holds `dof` joint values per configuration, in f64 or f32 (the results in the same).
#[cfg(test)]
pub(crate) fn fk<T: Real>(ctx: &GpuContext, chain: &GpuChain, q: &[T]) -> Result<Vec<T>> {
    chain.check(q)?;
    ctx.run(&fk_launch(chain, q))
}

/// Tip poses (12 scalars per configuration), each chunk's handed to `sink` as the device wrote
/// them.
pub(crate) fn fk_with<T: Real>(
    ctx: &GpuContext,
    chain: &GpuChain,
    q: &[T],
    sink: impl FnMut(DeviceRows),
) -> Result<()> {
    chain.check(q)?;
    ctx.run_with(&fk_launch(chain, q), sink)
}

fn fk_launch<'a, T: Real>(chain: &'a GpuChain, q: &'a [T]) -> Launch<'a, T> {
    chain.launch("fk_tip", ShaderFile::Fk, q, 12)
}

/// Every joint frame (one per joint on the chain) and then the tip: `12 (joints + 1)` scalars
/// per configuration.
#[cfg(test)]
pub(crate) fn fk_links(ctx: &GpuContext, chain: &GpuChain, q: &[f64]) -> Result<Vec<f64>> {
    chain.check(q)?;
    let joints = chain.chain.chain_joints().len();
    ctx.run(&chain.launch("fk_links", ShaderFile::Fk, q, 12 * (joints + 1)))
}

/// Tip poses and Jacobians in `frame`, in one pass: per configuration a pose (12) then the
/// Jacobian's columns (`6 dof`).
#[cfg(test)]
pub(crate) fn jacobian<T: Real>(ctx: &GpuContext, chain: &GpuChain, q: &[T], frame: Frame) -> Result<Vec<T>> {
    chain.check(q)?;
    ctx.run(&jacobian_launch(chain, q, frame))
}

/// Tip poses and Jacobians in `frame` (a pose, 12, then the Jacobian's columns, `6 dof`, per
/// configuration), each chunk's rows handed to `sink` as the device wrote them.
pub(crate) fn jacobian_with<T: Real>(
    ctx: &GpuContext,
    chain: &GpuChain,
    q: &[T],
    frame: Frame,
    sink: impl FnMut(DeviceRows),
) -> Result<()> {
    chain.check(q)?;
    ctx.run_with(&jacobian_launch(chain, q, frame), sink)
}

fn jacobian_launch<'a, T: Real>(chain: &'a GpuChain, q: &'a [T], frame: Frame) -> Launch<'a, T> {
    chain.launch(jacobian_entry(frame), ShaderFile::Jacobian, q, 12 + 6 * chain.chain.dof())
}

/// The entry point of `shaders/jacobian.wgsl` for `frame`.
pub(crate) fn jacobian_entry(frame: Frame) -> &'static str {
    match frame {
        Frame::Space => "jacobian_space",
        Frame::Body => "jacobian_body",
        Frame::WorldAligned => "jacobian_world_aligned",
    }
}

/// The SE(3) exponential of each twist (6 scalars in, 12 out).
#[cfg(test)]
pub(crate) fn se3_exp(ctx: &GpuContext, precision: Precision, twists: &[f64]) -> Result<Vec<f64>> {
    check_finite(twists, 6, "twists")?;
    ctx.run(&chainless("exp_kernel", precision, twists, 6, 12))
}

/// The SE(3) logarithm of each pose (12 scalars in, 6 out), `|ω| ∈ [0, π]`.
#[cfg(test)]
pub(crate) fn se3_log(ctx: &GpuContext, precision: Precision, poses: &[f64]) -> Result<Vec<f64>> {
    check_finite(poses, 12, "poses")?;
    ctx.run(&chainless("log_kernel", precision, poses, 12, 6))
}

/// For each angle: our `(sin, cos)` in `precision`, then the driver's f32 `(sin, cos)` (4 out).
pub fn sincos(ctx: &GpuContext, precision: Precision, x: &[f64]) -> Result<Vec<f64>> {
    check_finite(x, 1, "angles")?;
    ctx.run(&Launch { file: ShaderFile::Trig, ..chainless("sincos_kernel", precision, x, 1, 4) })
}

fn chainless<'a>(
    entry: &'static str,
    precision: Precision,
    input: &'a [f64],
    in_stride: usize,
    out_stride: usize,
) -> Launch<'a> {
    Launch {
        file: ShaderFile::Se3,
        entry,
        precision,
        constants: None,
        dof: 0,
        iterations: 0,
        seed: 0,
        input: input.into(),
        in_stride,
        out_stride,
        vec4_rows: false,
        group: 0,
        per_row: 1,
    }
}

fn check_finite(data: &[f64], stride: usize, input: &str) -> Result<()> {
    if !data.len().is_multiple_of(stride) {
        return Err(Error::Shape {
            input: input.into(),
            message: format!("{} values is not a whole number of rows of {stride}", data.len()),
        });
    }
    match data.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Error::Shape {
            input: input.into(),
            message: format!("row {}, entry {}: value is {}, not finite", i / stride, i % stride, data[i]),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use nalgebra::Vector3;

    use super::super::buffers::layout_tests::{assert_baked, assert_matches, host_members};
    use super::super::shaders::{CouplingMap, MAX_COUPLED_JOINTS, ShaderFile, Shape};
    use super::{
        GpuChain, JointRates, baked_chain, chain_constants, fk, fk_links, jacobian, se3_exp, se3_log,
    };
    use crate::kinematics::{Frame, fk_links as reference_links, fk_space};
    use crate::layout::{Precision, pose_to_flat, twist_from_flat};
    use crate::lie::{Pose, Twist};
    use crate::model::{self, Chain};
    use crate::testing::gpu::{context, precisions};
    use crate::testing::{Rng, batch, max_abs_diff, random_chain};

    /// Every joint frame and the tip (12 scalars each, `(joints + 1)` per configuration) against
    /// the reference's `fk_links`: the kernel that the batched API does not expose.
    #[test]
    fn all_link_poses() {
        let Some(ctx) = context() else { return };
        let mut rng = Rng::fresh("gpu_links");
        for chain in [model::load("panda", None).unwrap(), random_chain(&mut rng, 11)] {
            for (precision, tol, _) in precisions(ctx) {
                let gc = GpuChain::new(ctx, &chain, precision).unwrap();
                let q = batch(&mut rng, &chain, if chain.dof() == 7 { 100_003 } else { 129 });
                let got = fk_links(ctx, &gc, &q).unwrap();
                let want: Vec<f64> = q
                    .chunks_exact(chain.dof())
                    .flat_map(|qi| {
                        reference_links(&chain, qi).iter().flat_map(pose_to_flat).collect::<Vec<_>>()
                    })
                    .collect();
                let err = max_abs_diff(&got, &want);
                assert!(err <= tol, "{} links ({}): {err:e}", chain.name(), precision.name());
            }
        }
    }

    /// Twists of every kind: random, θ = 0, 1e-8, 1e-4, at and just below the series' switches
    /// (θ² = 1e-4 in f64, 1e-2 in f32), near and at π, pure translations.
    fn edge_twists(rng: &mut Rng, n: usize) -> Vec<Twist> {
        let mut t = Vec::new();
        for theta in [0.0, 1e-8, 1e-4, 0.0099, 1e-2, 0.0999, 0.1, 1.0, PI - 1e-3, PI - 1e-6, PI] {
            t.push(Twist::new(rng.unit_vector() * theta, rng.vector(1.0)));
        }
        t.push(Twist::new(Vector3::zeros(), rng.vector(1.0)));
        while t.len() < n {
            t.push(Twist::new(rng.unit_vector() * rng.uniform(0.0, PI), rng.vector(1.0)));
        }
        t
    }

    /// The SE(3) exponential and logarithm of `shaders/se3.wgsl` (flat twists in, flat poses
    /// out, and back) against the reference's, at every kind of angle.
    #[test]
    fn se3_exp_and_log_against_reference() {
        let Some(ctx) = context() else { return };
        let mut rng = Rng::fresh("gpu_se3");
        for n in [1, 63, 64, 65, 100_003] {
            let twists = edge_twists(&mut rng, n.max(10));
            let flat: Vec<f64> = twists.iter().flat_map(|t| t.to_vector().as_slice().to_vec()).collect();
            let poses: Vec<Pose> = twists.iter().map(Pose::exp).collect();
            let flat_poses: Vec<f64> = poses.iter().flat_map(pose_to_flat).collect();
            for (precision, tol, _) in precisions(ctx) {
                let got = se3_exp(ctx, precision, &flat).unwrap();
                let err = max_abs_diff(&got, &flat_poses);
                assert!(err <= tol, "se3_exp ({}): {err:e}", precision.name());
                // log: compared as exp(log(H)) = H, since at θ = π the axis sign is free.
                let logs = se3_log(ctx, precision, &flat_poses).unwrap();
                for (i, (l, h)) in logs.chunks_exact(6).zip(&poses).enumerate() {
                    let back = Pose::exp(&twist_from_flat(l));
                    let err = max_abs_diff(&pose_to_flat(&back), &pose_to_flat(h));
                    // log loses precision near π in f32 (the axis from a 1 − cos θ ≈ 2 division).
                    let tol = if precision == Precision::F32 { 2e-5 } else { 1e-11 };
                    assert!(
                        err <= tol,
                        "se3_log ({}) at item {i} θ = {}: {err:e}",
                        precision.name(),
                        twists[i].w.norm()
                    );
                    let reference = h.log();
                    if twists[i].w.norm() < PI - 1e-3 {
                        let e = max_abs_diff(l, reference.to_vector().as_slice());
                        // f64: measured at most 9e-16 on lavapipe (a few ulp of v); 1e-13 leaves
                        // room for a driver's own sqrt and division, and is 40x below the θ⁴ term
                        // of θ/sin θ's series at its switch (θ = 0.0099 is drawn above; that
                        // term's sign flipped moves ω by 4e-12 there).
                        let tol = if precision == Precision::F32 { 5e-5 } else { 1e-13 };
                        assert!(e <= tol, "se3_log ({}) twist at item {i}: {e:e}", precision.name());
                    }
                }
            }
        }
    }

    /// The flat kernels check their own inputs (the batched API checks before them, so only
    /// here are these checks reached): an empty batch is empty, a NaN joint is refused by row
    /// and joint, a batch that is not whole rows by the joints per row, and the chainless
    /// kernels refuse what is not finite, or not whole twists or poses.
    #[test]
    fn empty_and_bad_flat_batches() {
        let Some(ctx) = context() else { return };
        let chain = model::load("panda", None).unwrap();
        let gc = GpuChain::new(ctx, &chain, Precision::F32).unwrap();
        assert!(fk::<f64>(ctx, &gc, &[]).unwrap().is_empty());
        assert!(jacobian::<f64>(ctx, &gc, &[], Frame::Space).unwrap().is_empty());
        assert!(se3_exp(ctx, Precision::F32, &[]).unwrap().is_empty());
        let mut q = vec![0.1; 7 * 5];
        q[3 * 7 + 2] = f64::NAN;
        let err = fk(ctx, &gc, &q).unwrap_err().to_string();
        assert!(err.contains("row 3") && err.contains("panda_joint3"), "{err}");
        let err = jacobian(ctx, &gc, &q, Frame::Body).unwrap_err().to_string();
        assert!(err.contains("row 3") && err.contains("panda_joint3"), "{err}");
        let err = fk(ctx, &gc, &q[..10]).unwrap_err().to_string();
        assert!(err.contains("7-joint"), "{err}");
        let err =
            se3_exp(ctx, Precision::F32, &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0]).unwrap_err().to_string();
        assert!(err.contains("row 0"), "{err}");
        // Seven numbers are not a whole number of twists, nor eleven of poses.
        let err = se3_exp(ctx, Precision::F32, &[0.0; 7]).unwrap_err().to_string();
        assert!(err.contains("twists") && err.contains("rows of 6"), "{err}");
        let err = se3_log(ctx, Precision::F32, &[0.0; 11]).unwrap_err().to_string();
        assert!(err.contains("poses") && err.contains("rows of 12"), "{err}");
    }

    /// The flat FK and Jacobian rows, at a size that fills no workgroup evenly, are the
    /// reference's, the Jacobian column by column after its pose.
    #[test]
    fn flat_rows_are_the_references_pose_then_columns() {
        let Some(ctx) = context() else { return };
        let mut rng = Rng::fresh("gpu_flat_rows");
        let chain = model::load("iiwa14", None).unwrap();
        let q = batch(&mut rng, &chain, 65);
        for (precision, pose_tol, jac_tol) in precisions(ctx) {
            let gc = GpuChain::new(ctx, &chain, precision).unwrap();
            let want: Vec<f64> =
                q.chunks_exact(7).flat_map(|qi| pose_to_flat(&fk_space(&chain, qi))).collect();
            let err = max_abs_diff(&fk(ctx, &gc, &q).unwrap(), &want);
            assert!(err <= pose_tol, "fk ({}): {err:e}", precision.name());
            for frame in Frame::ALL {
                let want: Vec<f64> = q
                    .chunks_exact(7)
                    .flat_map(|qi| {
                        let mut item = pose_to_flat(&fk_space(&chain, qi)).to_vec();
                        item.extend_from_slice(crate::kinematics::jacobian(&chain, qi, frame).as_slice());
                        item
                    })
                    .collect();
                let err = max_abs_diff(&jacobian(ctx, &gc, &q, frame).unwrap(), &want);
                assert!(err <= pose_tol.max(jac_tol), "{frame:?} ({}): {err:e}", precision.name());
            }
        }
    }

    /// The baked constants hold the uniform's numbers in its order (but for the snapping), in
    /// each precision, and the kernels built with them validate and read no uniform constant.
    #[test]
    fn a_baked_chain_holds_the_uniforms_numbers_and_validates() {
        for name in crate::model::builtin::NAMES {
            let chain = Chain::builtin(name).unwrap();
            let host = chain_constants(&chain);
            for precision in [Precision::F32, Precision::F64] {
                let baked = baked_chain(&host, precision);
                for file in [ShaderFile::Fk, ShaderFile::Jacobian] {
                    assert_baked(file, precision, chain.dof() as u32, &host.data, &baked, "constants.chain.");
                }
            }
        }
        // The Panda's quarter turns are exact: no 1e-16 is left of cos(π/2).
        let panda = baked_chain(&chain_constants(&Chain::builtin("panda").unwrap()), Precision::F64);
        assert!(!panda.contains("e-1") && !panda.contains("e-3"), "{panda}");
    }

    #[test]
    fn chain_constants_match_chain_wgsl() {
        let panda = Chain::builtin("panda").unwrap();
        let host = chain_constants(&panda);
        // Panda: A_1 … A_8, 7 rates and 7 offsets, 12 + 4 + 12 scalars per joint, then the tip.
        assert_eq!(host.data.len(), 28 * 7 + 12);
        let shape = Shape { dof: 7, ..Shape::default() };
        let size = std::mem::size_of::<JointRates>();
        assert_matches(
            ShaderFile::Fk,
            &shape,
            "JointRates",
            &host_members!(JointRates; turn, slide, pad0, pad1),
            size,
        );
        for file in [ShaderFile::Fk, ShaderFile::Jacobian, ShaderFile::Workspace, ShaderFile::Ik] {
            assert_matches(file, &shape, "ChainConstants", &host.members, 8 * host.data.len());
        }
    }

    /// A coupled chain's arrays are sized by its joints, not its coordinates.
    #[test]
    fn coupled_chain_constants_match_chain_wgsl() {
        let gripper = Chain::from_urdf_str(
            r#"<robot name="g">
              <link name="base"/><link name="a"/><link name="b"/>
              <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
                <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
              <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1"/>
                <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
                <mimic joint="j1" multiplier="2"/></joint>
            </robot>"#,
            "gripper.urdf",
            Some("b"),
        )
        .unwrap();
        assert!(gripper.is_coupled());
        let host = chain_constants(&gripper);
        assert_eq!(host.data.len(), 28 * 2 + 12);
        let mut coordinate_of = [0u8; MAX_COUPLED_JOINTS];
        coordinate_of[1] = 0;
        let shape =
            Shape { dof: 1, coupling: Some(CouplingMap { joints: 2, coordinate_of }), ..Shape::default() };
        assert_matches(ShaderFile::Fk, &shape, "ChainConstants", &host.members, 8 * host.data.len());
    }
}
