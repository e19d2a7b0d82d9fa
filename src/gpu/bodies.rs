//! Free rigid bodies on the GPU (`shaders/bodies.wgsl`): K steps per dispatch, one invocation
//! per body. States are moved to each body's principal frame here, in f64, and back.

use nalgebra::Vector3;

use super::Precision;
use super::buffers::{Constants, Launch};
use super::context::GpuContext;
use super::kernels::{pose_from_flat, pose_to_flat, twist_from_flat};
use super::shaders::ShaderFile;
pub use crate::dynamics::rigid::Steps;
use crate::dynamics::rigid::{BodyState, Integrator, Principal, from_principal, prepare};
use crate::error::Result;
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
    let mut input: Vec<f64> = Vec::with_capacity(28 * bodies.len());
    for b in &prepared {
        input.extend(pose_to_flat(&b.state.pose));
        input.extend(b.state.twist.to_vector().iter());
        input.extend(b.principal.moments.iter());
        input.push(b.principal.mass);
        input.extend(b.wrench.to_vector().iter());
    }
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
        let constants = [
            steps.dt,
            gravity.x,
            gravity.y,
            gravity.z,
            seg as f64,
            steps.record_every as f64,
            done as f64,
            seg_records as f64,
        ];
        let constants = Constants::new(ctx, "bodies constants", &constants, precision)?;
        let out = ctx.run(&Launch {
            file: ShaderFile::Bodies,
            entry: match steps.integrator {
                Integrator::LieEuler => "bodies_lie_euler",
                Integrator::Rkmk4 => "bodies_rkmk4",
                Integrator::Midpoint => "bodies_midpoint",
            },
            precision,
            chain: Some(&constants),
            dof: 0,
            frame: 0,
            input: &input,
            in_stride: 28,
            out_stride: 18 * (seg_records + 1),
            vec4_rows: false,
            group: 0,
        })?;
        for (i, body) in out.chunks_exact(18 * (seg_records + 1)).enumerate() {
            recorded_flat[i].extend_from_slice(&body[..18 * seg_records]);
            input[28 * i..28 * i + 18].copy_from_slice(&body[18 * seg_records..]);
        }
        done += seg;
    }
    let state = |p: &Principal, x: &[f64]| {
        from_principal(p, &BodyState { pose: pose_from_flat(&x[..12]), twist: twist_from_flat(&x[12..18]) })
    };
    let finals = prepared.iter().zip(input.chunks_exact(28)).map(|(b, x)| state(&b.principal, x)).collect();
    let recorded = prepared
        .iter()
        .zip(&recorded_flat)
        .map(|(b, r)| r.chunks_exact(18).map(|x| state(&b.principal, x)).collect())
        .collect();
    Ok((finals, recorded))
}
