//! Free rigid bodies on the GPU (`shaders/bodies.wgsl`): K steps per dispatch, one invocation
//! per body. States are moved to each body's principal frame here, in f64, and back.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::Precision;
use bytemuck::{Pod, Zeroable};

use super::buffers::{Constants, HostStruct, Launch};
use super::context::GpuContext;
use super::resident::ResidentBatch;
use super::shaders::ShaderFile;
pub use crate::dynamics::rigid::Steps;
use crate::dynamics::rigid::{BodyState, Integrator, Principal, PrincipalBody, from_principal, prepare};
use crate::error::{Error, Result};
use crate::layout::{pose_from_flat, pose_to_flat, twist_from_flat};
use crate::lie::{SpatialInertia, Wrench};

/// Steps per dispatch: llvmpipe stops an invocation after 65535 loop iterations (nested ones
/// included, and a midpoint step may iterate up to 20 times), so runs go in segments, the
/// state staying in f32 between them (f32 → f64 → f32 is exact).
const SEGMENT: usize = 3000;

/// Each body's final state, and per body its records (`steps.records()` of them, in order).
pub fn simulate(
    ctx: &GpuContext,
    precision: Precision,
    bodies: &[SpatialInertia],
    states: &[BodyState],
    body_wrenches: &[Wrench],
    gravity: &Vector3<f64>,
    steps: &Steps,
) -> Result<(Vec<BodyState>, Vec<Vec<BodyState>>)> {
    steps.check()?;
    let prepared = prepare(bodies, states, body_wrenches)?;
    let mut input = body_rows(&prepared);
    ctx.require(precision)?;
    let records = steps.records();
    let n = bodies.len();
    let mut recorded_flat: Vec<Vec<f64>> = vec![Vec::with_capacity(18 * records); n];
    let mut done = 0;
    while done < steps.steps {
        let seg = SEGMENT.min(steps.steps - done);
        let seg_records = match steps.record_every {
            0 => 0,
            m => (done + seg) / m - done / m,
        };
        let constants = segment(ctx, precision, steps, gravity, done, seg, seg_records)?;
        let out = ctx.run(&launch(steps, precision, &constants, &input, seg_records))?;
        recorded_flat
            .par_iter_mut()
            .zip(input.par_chunks_exact_mut(28))
            .zip(out.par_chunks_exact(18 * (seg_records + 1)))
            .for_each(|((recorded, row), body)| {
                recorded.extend_from_slice(&body[..18 * seg_records]);
                row[..18].copy_from_slice(&body[18 * seg_records..]);
            });
        done += seg;
    }
    let state = |p: &Principal, x: &[f64]| {
        from_principal(p, &BodyState { pose: pose_from_flat(&x[..12]), twist: twist_from_flat(&x[12..18]) })
    };
    let finals =
        prepared.par_iter().zip(input.par_chunks_exact(28)).map(|(b, x)| state(&b.principal, x)).collect();
    let recorded = prepared
        .par_iter()
        .zip(&recorded_flat)
        .map(|(b, r)| r.chunks_exact(18).map(|x| state(&b.principal, x)).collect())
        .collect();
    Ok((finals, recorded))
}

/// A run of `steps` kept on the device, for timing the kernel alone ([`ResidentBatch`]): one
/// segment, without records.
pub fn resident(
    ctx: &GpuContext,
    precision: Precision,
    bodies: &[SpatialInertia],
    states: &[BodyState],
    body_wrenches: &[Wrench],
    gravity: &Vector3<f64>,
    steps: &Steps,
) -> Result<ResidentBatch> {
    steps.check()?;
    if steps.record_every != 0 || steps.steps > SEGMENT {
        return Err(Error::KernelLimit {
            kernel: "the bodies kernel, resident",
            message: format!(
                "one segment without records (up to {SEGMENT} steps), not {} steps recording every {}",
                steps.steps, steps.record_every
            ),
        });
    }
    ctx.require(precision)?;
    let input = body_rows(&prepare(bodies, states, body_wrenches)?);
    let constants = segment(ctx, precision, steps, gravity, 0, steps.steps, 0)?;
    ResidentBatch::new(ctx, &launch(steps, precision, &constants, &input, 0))
}

/// The kernel's input: per body in its principal frame, the pose, the twist, the principal
/// moments, the mass and the wrench (28 scalars).
fn body_rows(prepared: &[PrincipalBody]) -> Vec<f64> {
    let mut input = vec![0.0; 28 * prepared.len()];
    input.par_chunks_exact_mut(28).zip(prepared).for_each(|(row, b)| {
        row[..12].copy_from_slice(&pose_to_flat(&b.state.pose));
        row[12..18].copy_from_slice(b.state.twist.to_vector().as_slice());
        row[18..21].copy_from_slice(b.principal.moments.as_slice());
        row[21] = b.principal.mass;
        row[22..].copy_from_slice(b.wrench.to_vector().as_slice());
    });
    input
}

/// `BodiesConstants` of shaders/bodies.wgsl: a segment of steps, counts as reals (exact to 2^24
/// in f32).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct BodiesConstants {
    pub gravity: [f64; 3],
    pub dt: f64,
    /// The steps of this segment.
    pub steps: f64,
    pub record_every: f64,
    /// The steps done before this segment.
    pub done: f64,
    /// The records this segment writes.
    pub records: f64,
}
const _: () = assert!(std::mem::size_of::<BodiesConstants>() == 8 * 8);

/// The constants of a segment of `seg` steps after `done` that writes `records` records.
fn segment(
    ctx: &GpuContext,
    precision: Precision,
    steps: &Steps,
    gravity: &Vector3<f64>,
    done: usize,
    seg: usize,
    records: usize,
) -> Result<Constants> {
    let constants = BodiesConstants {
        gravity: (*gravity).into(),
        dt: steps.dt,
        steps: seg as f64,
        record_every: steps.record_every as f64,
        done: done as f64,
        records: records as f64,
    };
    let mut host = HostStruct::default();
    host.push("constants", &[constants]);
    Constants::new(ctx, "bodies constants", &host, precision)
}

fn launch<'a>(
    steps: &Steps,
    precision: Precision,
    constants: &'a Constants,
    input: &'a [f64],
    records: usize,
) -> Launch<'a> {
    Launch {
        file: ShaderFile::Bodies,
        entry: match steps.integrator {
            Integrator::LieEuler => "bodies_lie_euler",
            Integrator::Rkmk4 => "bodies_rkmk4",
            Integrator::Midpoint => "bodies_midpoint",
        },
        precision,
        constants: Some(constants),
        dof: 0,
        iterations: 0,
        seed: 0,
        input: input.into(),
        in_stride: 28,
        out_stride: 18 * (records + 1),
        vec4_rows: false,
        group: 0,
        per_row: 1,
    }
}

#[cfg(test)]
mod tests {
    use super::super::buffers::layout_tests::{assert_matches, host_members};
    use super::super::shaders::{ShaderFile, Shape};
    use super::BodiesConstants;

    #[test]
    fn bodies_constants_match_bodies_wgsl() {
        let host = host_members!(BodiesConstants; gravity, dt, steps, record_every, done, records);
        let shape = Shape::default();
        let size = std::mem::size_of::<BodiesConstants>();
        assert_matches(ShaderFile::Bodies, &shape, "BodiesConstants", &host, size);
    }
}
