//! Free rigid bodies on the GPU (`shaders/bodies.wgsl`): K steps per dispatch, one invocation
//! per body. States are moved to each body's principal frame here, in f64, and back.

use nalgebra::Vector3;

use super::Precision;
use super::buffers::{Launch, storage_of};
use super::context::GpuContext;
use super::kernels::{pose_from_flat, pose_to_flat, twist_from_flat};
use super::shaders::ShaderFile;
use crate::dynamics::rigid::{
    BodyState, Integrator, Principal, from_principal, principal_wrench, to_principal,
};
use crate::error::{Error, Result};
use crate::lie::{SpatialInertia, Wrench};

/// Steps per dispatch: llvmpipe stops an invocation after 65535 loop iterations (nested ones
/// included, and a midpoint step may iterate up to 20 times), so runs go in segments, the
/// state staying in f32 between them (f32 → f64 → f32 is exact).
const SEGMENT: usize = 3000;

/// The run: a time step, a step count, and optionally a record every `record_every` steps.
#[derive(Clone, Copy, Debug)]
pub struct Steps {
    pub integrator: Integrator,
    pub dt: f64,
    pub steps: usize,
    pub record_every: usize,
}

impl Steps {
    pub fn records(&self) -> usize {
        if self.record_every == 0 { 0 } else { self.steps / self.record_every }
    }

    pub fn check(&self) -> Result<()> {
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return Err(Error::Unsupported(format!(
                "--dt {}: the time step must be positive and finite",
                self.dt
            )));
        }
        if self.steps == 0 || self.steps > 1 << 24 {
            return Err(Error::Unsupported(format!("--steps {}: give 1 to 16,777,216 steps", self.steps)));
        }
        Ok(())
    }
}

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
    assert!(
        bodies.len() == states.len() && bodies.len() == body_wrenches.len(),
        "one state and wrench per body"
    );
    let principals = bodies.iter().map(Principal::of).collect::<Result<Vec<_>>>()?;
    let mut input: Vec<f64> = Vec::with_capacity(28 * bodies.len());
    for (i, ((p, s), w)) in principals.iter().zip(states).zip(body_wrenches).enumerate() {
        let c = to_principal(p, s);
        let w = principal_wrench(p, w);
        let row: Vec<f64> = pose_to_flat(&c.pose)
            .iter()
            .chain(c.twist.to_vector().iter())
            .chain(p.moments.iter())
            .chain([p.mass].iter())
            .chain(w.to_vector().iter())
            .copied()
            .collect();
        if let Some(k) = row.iter().position(|x| !x.is_finite()) {
            return Err(Error::Shape {
                input: "bodies".into(),
                message: format!("body {i}: entry {k} is not finite"),
            });
        }
        input.extend(row);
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
        let buffer = storage_of(ctx, "bodies constants", &constants, precision);
        let out = ctx.run(&Launch {
            file: ShaderFile::Bodies,
            entry: "bodies",
            precision,
            chain: Some(&buffer),
            dof: 0,
            frame: steps.integrator.code(),
            input: &input,
            in_stride: 28,
            out_stride: 18 * (seg_records + 1),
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
    let finals = principals.iter().zip(input.chunks_exact(28)).map(|(p, x)| state(p, x)).collect();
    let recorded = principals
        .iter()
        .zip(&recorded_flat)
        .map(|(p, r)| r.chunks_exact(18).map(|x| state(p, x)).collect())
        .collect();
    Ok((finals, recorded))
}
