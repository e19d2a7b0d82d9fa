//! RNEA, CRBA and ABA on the GPU (`shaders/dynamics.wgsl`): one invocation per configuration.

use std::borrow::Cow;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::Precision;
use super::buffers::{Constants, Launch};
use super::context::GpuContext;
use super::resident::ResidentKernel;
use super::shaders::ShaderFile;
use crate::dynamics::{Algorithm, Batch, Model};
use crate::error::Result;
use crate::layout::{Real, pose_to_flat};
use crate::model::Chain;

/// A chain's dynamics model and gravity, uploaded once: gravity (4), then per link `A_i` (6),
/// `B_i` (12), mass, centre of mass (3) and `J_com` (xx, yy, zz, xy, xz, yz).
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
        let model = Model::new(chain);
        let mut data = vec![gravity.x, gravity.y, gravity.z, 0.0];
        for ((a, b), body) in model.axes.iter().zip(&model.parent_from_link).zip(&model.bodies) {
            data.extend_from_slice(a.to_vector().as_slice());
            data.extend_from_slice(&pose_to_flat(b));
            let j = &body.inertia_com;
            data.extend_from_slice(&[body.mass, body.com.x, body.com.y, body.com.z]);
            data.extend_from_slice(&[j[(0, 0)], j[(1, 1)], j[(2, 2)], j[(0, 1)], j[(0, 2)], j[(1, 2)]]);
        }
        let constants = Constants::new(ctx, "dynamics chain", &data, precision)?;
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
    let rows = rows(dynamics, algo, batch)?;
    ctx.run(&launch(dynamics, algo, &rows))
}

/// The batch kept on the device, for timing the kernel alone ([`ResidentKernel`]).
pub fn resident(
    ctx: &GpuContext,
    dynamics: &GpuDynamics,
    algo: Algorithm,
    batch: &Batch,
) -> Result<ResidentKernel> {
    let rows = rows(dynamics, algo, batch)?;
    ResidentKernel::new(ctx, &launch(dynamics, algo, &rows))
}

/// The checked batch as the kernel reads it: rows of q (CRBA), or of q, q̇ and q̈ or τ side by
/// side.
fn rows<'a, T: Real>(dynamics: &GpuDynamics, algo: Algorithm, batch: &Batch<'a, T>) -> Result<Cow<'a, [T]>> {
    let chain = &dynamics.chain;
    let n = batch.check(chain, algo)?;
    if algo == Algorithm::Aba && chain.link_inertias().last().is_some_and(|b| b.mass == 0.0) {
        return Err(crate::dynamics::batch::massless(chain));
    }
    let dof = chain.dof();
    Ok(match algo {
        Algorithm::Crba => batch.q.into(),
        _ => {
            let mut rows = vec![T::default(); n * 3 * dof];
            rows.par_chunks_mut(3 * dof).enumerate().for_each(|(i, row)| {
                for (k, part) in [batch.q, batch.qd, batch.x].iter().enumerate() {
                    row[k * dof..(k + 1) * dof].copy_from_slice(&part[i * dof..(i + 1) * dof]);
                }
            });
            rows.into()
        }
    })
}

fn launch<'a, T: Real>(dynamics: &'a GpuDynamics, algo: Algorithm, rows: &'a [T]) -> Launch<'a, T> {
    let dof = dynamics.chain.dof();
    Launch {
        file: ShaderFile::Dynamics,
        entry: algo.name(),
        precision: dynamics.precision,
        chain: Some(&dynamics.constants),
        dof: dof as u32,
        iterations: 0,
        seed: 0,
        input: rows,
        in_stride: if algo == Algorithm::Crba { dof } else { 3 * dof },
        out_stride: algo.out_len(dof),
        vec4_rows: false,
        group: 0,
    }
}
