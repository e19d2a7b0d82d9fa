//! RNEA, CRBA and ABA on the GPU (`shaders/dynamics.wgsl`): one invocation per configuration.

use nalgebra::Vector3;

use super::Precision;
use bytemuck::{Pod, Zeroable};

use super::buffers::{Constants, DeviceValues, HostStruct, Input, Launch, copy_rows};
use super::context::GpuContext;
use super::resident::ResidentBatch;
use super::shaders::{ShaderFile, baked_accessor, constructor, literal, unrolls};
use crate::dynamics::{Algorithm, Batch};
use crate::error::{Error, Result};
use crate::kinematics::steps::{Step, Steps};
use crate::layout::Real;
use crate::model::Chain;

/// Link j's modified Denavit–Hartenberg step and body ([`Step`]): `DynamicsLink` of
/// shaders/dynamics.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct DynamicsLink {
    /// `p_j`, then `δ_j`.
    pub p: [f64; 3],
    pub offset: f64,
    /// `cos β_j`, `sin β_j`, `cos 2β_j`, `sin 2β_j`.
    pub beta: [f64; 4],
    pub turn: f64,
    pub slide: f64,
    pub mass: f64,
    pub pad0: f64,
    /// `m c`.
    pub mc: [f64; 3],
    pub pad1: f64,
    /// `J_o`: (xx, yy, zz), then (xy, xz, yz).
    pub j_diagonal: [f64; 3],
    pub pad2: f64,
    pub j_products: [f64; 3],
    pub pad3: f64,
}
const _: () = assert!(std::mem::size_of::<DynamicsLink>() == 24 * 8);

impl From<&Step> for DynamicsLink {
    fn from(l: &Step) -> Self {
        let [xx, yy, zz, xy, xz, yz] = l.j;
        DynamicsLink {
            p: l.p,
            offset: l.offset,
            beta: l.beta,
            turn: l.turn,
            slide: l.slide,
            mass: l.mass,
            pad0: 0.0,
            mc: l.mc,
            pad1: 0.0,
            j_diagonal: [xx, yy, zz],
            pad2: 0.0,
            j_products: [xy, xz, yz],
            pad3: 0.0,
        }
    }
}

/// `DynamicsConstants` of shaders/dynamics.wgsl: gravity in the steps' base frame, then the
/// steps of `chain` (a chain whose joints are its coordinates, [`Chain::joint_chain`]).
pub(crate) fn dynamics_constants(chain: &Chain, gravity: &Vector3<f64>) -> HostStruct {
    let steps = Steps::new(chain, gravity);
    let links: Vec<DynamicsLink> = steps.links.iter().map(DynamicsLink::from).collect();
    let mut host = HostStruct::default();
    host.push("gravity", &steps.gravity).push("pad", &[0.0]).push("links", &links);
    host
}

/// A chain's dynamics model and gravity, uploaded once (`dynamics_constants`).
pub struct GpuDynamics {
    chain: Chain,
    precision: Precision,
    constants: Constants,
}

impl GpuDynamics {
    pub fn new(
        ctx: &GpuContext,
        chain: &Chain,
        gravity: &Vector3<f64>,
        precision: Precision,
    ) -> Result<Self> {
        ctx.require(precision)?;
        // The chain's joints as its coordinates; a coupled chain runs through
        // `dynamics::batch::run_coupled`.
        let chain = &*chain.joint_chain();
        let data = dynamics_constants(chain, gravity);
        let mut constants = Constants::new(ctx, "dynamics chain", &data, precision)?;
        if unrolls(chain.dof()) {
            constants.baked = Some(baked_links(&data, precision).into());
        }
        Ok(Self { chain: chain.clone(), precision, constants })
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }
}

/// The batch on the GPU: `n × algo.out_len(dof)` values, row-major, as [`crate::dynamics::run_cpu`],
/// in the batch's scalar type (converted to the kernel's precision on the way up and back).
pub fn run<T: Real>(
    ctx: &GpuContext,
    dynamics: &GpuDynamics,
    algo: Algorithm,
    batch: &Batch<T>,
) -> Result<Vec<T>> {
    let (n, rows) = rows(dynamics, algo, batch)?;
    let mut out = T::zeros(n * algo.out_len(dynamics.chain.dof()));
    rows_into(ctx, dynamics, algo, rows, &mut out)?;
    Ok(out)
}

/// [`run`] into `out`, the caller's `n × algo.out_len(dof)` values, written from the read-back
/// mapping directly.
pub fn run_into<T: Real>(
    ctx: &GpuContext,
    dynamics: &GpuDynamics,
    algo: Algorithm,
    batch: &Batch<T>,
    out: &mut [T],
) -> Result<()> {
    let (n, rows) = rows(dynamics, algo, batch)?;
    let out_len = algo.out_len(dynamics.chain.dof());
    if out.len() != n * out_len {
        return Err(Error::Shape {
            input: "out".into(),
            message: format!("{} values for {n} rows of {out_len} ({})", out.len(), algo.name()),
        });
    }
    rows_into(ctx, dynamics, algo, rows, out)
}

/// The batch kept on the device, for timing the kernel alone ([`ResidentBatch`]).
pub fn resident(
    ctx: &GpuContext,
    dynamics: &GpuDynamics,
    algo: Algorithm,
    batch: &Batch,
) -> Result<ResidentBatch> {
    let (_, input) = rows(dynamics, algo, batch)?;
    ResidentBatch::new(ctx, &launch(dynamics, algo, input))
}

/// The checked batch's size, and its rows as the kernel reads them: CRBA's rows of q, the
/// others' rows of q, q̇ and q̈ or τ side by side, put together (and converted to the kernel's
/// precision) only as they are uploaded.
fn rows<'a, T: Real>(
    dynamics: &GpuDynamics,
    algo: Algorithm,
    batch: &Batch<'a, T>,
) -> Result<(usize, Input<'a, T>)> {
    let chain = &dynamics.chain;
    let n = batch.check(chain, algo)?;
    if algo == Algorithm::Aba && chain.link_inertias().last().is_some_and(|b| b.mass == 0.0) {
        return Err(crate::dynamics::batch::massless(chain));
    }
    Ok((
        n,
        match algo {
            Algorithm::Crba => batch.q.into(),
            _ => Input::side_by_side([batch.q, batch.qd, batch.qdd_or_tau]),
        },
    ))
}

/// The rows through the kernel, each chunk's results copied from the mapping into its place in
/// `out`.
fn rows_into<T: Real>(
    ctx: &GpuContext,
    dynamics: &GpuDynamics,
    algo: Algorithm,
    input: Input<T>,
    out: &mut [T],
) -> Result<()> {
    let dof = dynamics.chain.dof();
    let out_len = algo.out_len(dof);
    // The device's rows of dof values, each padded to whole vec4s ([`launch`]): one per item,
    // or (CRBA) one per row of M.
    let padded = padded_values(dof);
    ctx.run_with(&launch(dynamics, algo, input), |r| match r.values {
        DeviceValues::F32(v) => copy_rows(v, padded, dof, &mut out[r.first * out_len..]),
        DeviceValues::F64(v) => copy_rows(v, padded, dof, &mut out[r.first * out_len..]),
    })
}

/// The links of [`dynamics_constants`] as WGSL, for pipelines built for this chain alone
/// ([`Shape::baked`](super::shaders::Shape::baked)): `dyn_link` of dynamics.wgsl
/// ([`DYNAMICS_ACCESSOR`](super::shaders::DYNAMICS_ACCESSOR)) reading an array of the links
/// ([`baked_accessor`]), each scalar a [`literal`](super::shaders::literal) (snapped to 0 or ±1
/// within 1e-12), up to [`UNROLL_MAX_DOF`](super::shaders::UNROLL_MAX_DOF) joints ([`unrolls`]).
/// Gravity stays in the uniform. A URDF's quarter turns make most of `β_j`'s cosines and sines
/// 0 or ±1, and a revolute joint's slide 0: the compiler then drops those terms of each step.
pub(crate) fn baked_links(host: &HostStruct, precision: Precision) -> String {
    let v3 = |x: &[f64]| constructor("vec3<real>", x, precision);
    let v4 = |x: &[f64]| constructor("vec4<real>", x, precision);
    let s = |x: f64| literal(x, precision);
    let links: Vec<String> = host
        .member("links")
        .chunks_exact(std::mem::size_of::<DynamicsLink>() / 8)
        .map(|l| {
            format!(
                "DynamicsLink({}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {})",
                v3(&l[0..3]),
                s(l[3]),
                v4(&l[4..8]),
                s(l[8]),
                s(l[9]),
                s(l[10]),
                s(l[11]),
                v3(&l[12..15]),
                s(l[15]),
                v3(&l[16..19]),
                s(l[19]),
                v3(&l[20..23]),
                s(l[23])
            )
        })
        .collect();
    baked_accessor("dyn_link", "DynamicsLink", &links)
}

/// Scalars of dof values padded to whole vec4s: `4 DOF4` of dynamics.wgsl.
fn padded_values(dof: usize) -> usize {
    dof.next_multiple_of(4)
}

/// The kernel's launch: its input rows as they are (read as scalars), its output rows of dof
/// values (τ, q̈, or each of M's rows) each padded to whole vec4s, as dynamics.wgsl writes them.
fn launch<'a, T: Real>(dynamics: &'a GpuDynamics, algo: Algorithm, input: Input<'a, T>) -> Launch<'a, T> {
    let dof = dynamics.chain.dof();
    Launch {
        file: ShaderFile::Dynamics,
        entry: algo.name(),
        precision: dynamics.precision,
        constants: Some(&dynamics.constants),
        dof: dof as u32,
        iterations: 0,
        seed: 0,
        input,
        in_stride: if algo == Algorithm::Crba { dof } else { 3 * dof },
        out_stride: algo.out_len(dof) / dof.max(1) * padded_values(dof),
        vec4_rows: false,
        group: 0,
        per_row: 1,
    }
}

#[cfg(test)]
mod tests {
    use super::super::buffers::layout_tests::{assert_baked, assert_matches, host_members};
    use super::super::shaders::{ShaderFile, Shape};
    use super::*;

    #[test]
    fn dynamics_constants_match_dynamics_wgsl() {
        let panda = Chain::builtin("panda").unwrap();
        let host = dynamics_constants(&panda, &Vector3::new(0.0, 0.0, -9.81));
        let shape = Shape { dof: 7, ..Shape::default() };
        let link = host_members!(DynamicsLink; p, offset, beta, turn, slide, mass, pad0, mc, pad1,
            j_diagonal, pad2, j_products, pad3);
        let file = ShaderFile::Dynamics;
        assert_matches(file, &shape, "DynamicsLink", &link, std::mem::size_of::<DynamicsLink>());
        assert_matches(file, &shape, "DynamicsConstants", &host.members, 8 * host.data.len());
    }

    /// The baked links hold the uniform's numbers in its order (but for the snapping), and the
    /// dynamics built with them validate and read no link from the uniform.
    #[test]
    fn baked_links_hold_the_uniforms_numbers_and_validate() {
        for name in crate::model::builtin::NAMES {
            let chain = Chain::builtin(name).unwrap();
            let host = dynamics_constants(&chain, &Vector3::new(0.0, 0.0, -9.81));
            for precision in [Precision::F32, Precision::F64] {
                let baked = baked_links(&host, precision);
                let links = host.member("links");
                assert_baked(
                    ShaderFile::Dynamics,
                    precision,
                    chain.dof() as u32,
                    links,
                    &baked,
                    "constants.links",
                );
            }
        }
    }
}
