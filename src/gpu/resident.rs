//! A batch kept on the device, for timing the kernel alone: inputs uploaded once, outputs left
//! in device memory, each run one submission of every chunk's dispatch.

use std::time::{Duration, Instant};

use wgpu::util::DeviceExt;

use super::buffers::{InputTexels, Launch, WORKGROUP};
use super::context::GpuContext;
use super::kernels::GpuChain;
use crate::error::{Error, Result};
use crate::kinematics::Frame;

/// A batch kept on the device, bound to one kernel's pipeline: its inputs uploaded once, its
/// outputs left in device memory, one bind group per chunk.
pub struct ResidentBatch {
    pipeline: std::sync::Arc<wgpu::ComputePipeline>,
    chunks: Vec<(wgpu::BindGroup, usize)>,
    _buffers: Vec<wgpu::Buffer>,
    /// Each chunk's output, and its bytes; with the precision and the stride, what the crate's
    /// tests read back.
    #[cfg_attr(not(test), allow(dead_code))]
    outputs: Vec<(wgpu::Buffer, u64)>,
    #[cfg_attr(not(test), allow(dead_code))]
    precision: super::Precision,
    #[cfg_attr(not(test), allow(dead_code))]
    stride: usize,
    _texels: Vec<InputTexels>,
    timestamps: Option<PassTimer>,
    items: usize,
}

impl ResidentBatch {
    pub(crate) fn new<T: crate::layout::Real>(ctx: &GpuContext, launch: &Launch<T>) -> Result<Self> {
        let pipeline = ctx.pipeline_for(launch)?;
        let n = launch.items();
        let elem = launch.precision.size();
        let chunk = ctx.launch_chunk(launch);
        let (mut chunks, mut buffers, mut textures, mut outputs) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        use wgpu::BufferUsages as U;
        for start in (0..n).step_by(chunk.max(1)) {
            let items = chunk.min(n - start);
            let params = launch.params(start, items);
            let params = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytemuck::bytes_of(&params),
                usage: U::UNIFORM,
            });
            let buffer = |label, size: u64, usage| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: size.max(16),
                    usage,
                    mapped_at_creation: false,
                })
            };
            let (in_bytes, in_usage) = ctx.input_bytes(launch, items);
            let input = buffer("input", in_bytes, in_usage);
            let out_bytes = (items * launch.device_out_stride() * elem) as u64;
            let output = buffer("output", out_bytes, U::STORAGE | U::COPY_SRC);
            launch.write_input(&ctx.queue, &input, start, items);
            // Where the kernel reads texels, they are copied once, here.
            let texels = ctx.input_texels(launch.file, launch.precision).map(|format| {
                let t = InputTexels::new(ctx, format, in_bytes);
                let mut encoder = ctx.device.create_command_encoder(&Default::default());
                t.copy_from(&mut encoder, &input, in_bytes);
                ctx.queue.submit([encoder.finish()]);
                t
            });
            let resource = InputTexels::binding(texels.as_ref(), &input);
            chunks.push((ctx.bind_group(launch, &params, resource, &output), items));
            buffers.extend([params, input]);
            outputs.push((output, out_bytes));
            textures.extend(texels);
        }
        let timestamps = PassTimer::new(ctx, 1);
        ctx.check()?;
        Ok(Self {
            pipeline,
            chunks,
            _buffers: buffers,
            outputs,
            precision: launch.precision,
            stride: launch.device_out_stride(),
            _texels: textures,
            timestamps,
            items: n,
        })
    }

    /// Scalars per item in [`Self::outputs`]: the kernel's row, padded as the device keeps it
    /// (FK 12; the Jacobian `12 + 6 dof` to a multiple of 4).
    #[cfg(test)]
    pub(crate) fn stride(&self) -> usize {
        self.stride
    }

    /// What the last [`Self::run`] left on the device, read back: every item's row as the kernel
    /// wrote it ([`Self::stride`] scalars each, in its precision, widened to f64). For tests
    /// that a resident run does the whole batch's work, as a timed one must.
    #[cfg(test)]
    pub(crate) fn outputs(&self, ctx: &GpuContext) -> Result<Vec<f64>> {
        let mut out = Vec::with_capacity(self.items * self.stride);
        for (buffer, bytes) in &self.outputs {
            super::buffers::read_u32(ctx, buffer, *bytes, |words| match self.precision {
                super::Precision::F32 => out.extend(words.iter().map(|&w| f64::from(f32::from_bits(w)))),
                super::Precision::F64 => out.extend(
                    words.chunks_exact(2).map(|w| f64::from_bits(u64::from(w[0]) | (u64::from(w[1]) << 32))),
                ),
            })?;
        }
        Ok(out)
    }

    /// Items in the batch.
    pub fn len(&self) -> usize {
        self.items
    }

    pub fn is_empty(&self) -> bool {
        self.items == 0
    }

    /// Runs every chunk once and waits. Returns the wall time of submit-and-wait, and the
    /// GPU's own time between the pass's timestamps where the adapter has them.
    pub fn run(&self, ctx: &GpuContext) -> Result<(Duration, Option<Duration>)> {
        let start = Instant::now();
        let mut encoder =
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("resident") });
        {
            let timestamp_writes = self.timestamps.as_ref().map(|t| t.writes(0));
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("resident"),
                timestamp_writes,
            });
            pass.set_pipeline(&self.pipeline);
            for (bind, items) in &self.chunks {
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(items.div_ceil(WORKGROUP) as u32, 1, 1);
            }
        }
        if let Some(t) = &self.timestamps {
            t.resolve(&mut encoder);
        }
        let submission = ctx.queue.submit([encoder.finish()]);
        ctx.wait(Some(submission))?;
        let wall = start.elapsed();
        let gpu = self.timestamps.as_ref().map(|t| t.total(ctx)).transpose()?;
        Ok((wall, gpu))
    }
}

/// Timestamp queries at the start and end of each of `passes` compute passes, where the adapter
/// has them: the kernels' own time, without the submission and the wait.
pub(crate) struct PassTimer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    passes: u32,
}

impl PassTimer {
    /// `None` where the adapter has no timestamp queries, or for no passes.
    pub(crate) fn new(ctx: &GpuContext, passes: u32) -> Option<Self> {
        if !ctx.adapter().timestamp_query || passes == 0 {
            return None;
        }
        let buffer = |label, usage| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16 * u64::from(passes),
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        Some(Self {
            set: ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("kernel time"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * passes,
            }),
            resolve: buffer("resolve", U::QUERY_RESOLVE | U::COPY_SRC),
            read: buffer("timestamps", U::MAP_READ | U::COPY_DST),
            passes,
        })
    }

    /// The timestamp writes of pass `pass` (of `0..passes`).
    pub(crate) fn writes(&self, pass: u32) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * pass),
            end_of_pass_write_index: Some(2 * pass + 1),
        }
    }

    /// Only the first `passes` passes ran (a paced study dispatched fewer than it had room for):
    /// [`Self::resolve`] and [`Self::total`] take those.
    pub(crate) fn truncate(&mut self, passes: u32) {
        self.passes = self.passes.min(passes);
    }

    /// Resolves every pass's timestamps into the read-back buffer, after the passes in `encoder`.
    pub(crate) fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.set, 0..2 * self.passes, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, 16 * u64::from(self.passes));
    }

    /// The passes' summed time, once the submission with [`Self::resolve`] is done.
    pub(crate) fn total(&self, ctx: &GpuContext) -> Result<Duration> {
        ctx.map_read(self.read.slice(..))?;
        let ticks: u64 = {
            let view = self.read.slice(..).get_mapped_range().map_err(|e| Error::Gpu(e.to_string()))?;
            // Little-endian u64s, read as bytes: the mapping need not be 8-aligned.
            let stamp = |k: usize| u64::from_le_bytes(view[8 * k..8 * k + 8].try_into().unwrap());
            (0..self.passes as usize).map(|p| stamp(2 * p + 1).saturating_sub(stamp(2 * p))).sum()
        };
        self.read.unmap();
        let ns = ticks as f64 * f64::from(ctx.queue.get_timestamp_period());
        Ok(Duration::from_secs_f64(ns * 1e-9))
    }
}

/// Forward kinematics on a resident batch (outputs stay on the device).
pub(crate) fn resident_fk(ctx: &GpuContext, chain: &GpuChain, q: &[f64]) -> Result<ResidentBatch> {
    chain.check(q)?;
    ResidentBatch::new(ctx, &chain.launch("fk_tip", super::shaders::ShaderFile::Fk, q, 12))
}

/// Pose and Jacobian on a resident batch.
pub(crate) fn resident_jacobian(
    ctx: &GpuContext,
    chain: &GpuChain,
    q: &[f64],
    frame: Frame,
) -> Result<ResidentBatch> {
    chain.check(q)?;
    let dof = chain.chain().dof();
    ResidentBatch::new(
        ctx,
        &chain.launch(
            super::kernels::jacobian_entry(frame),
            super::shaders::ShaderFile::Jacobian,
            q,
            12 + 6 * dof,
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::{resident_fk, resident_jacobian};
    use crate::gpu::kernels::{GpuChain, fk, jacobian};
    use crate::kinematics::Frame;
    use crate::model;
    use crate::testing::gpu::{new_context, precisions};
    use crate::testing::{Rng, batch};

    /// A resident batch (the kernel-only timings of `screwbatch bench` and
    /// [`crate::batch::Robot::resident`]) does the whole batch's work, as a timed one must: what
    /// its run leaves on the device is, row for row (the device's padding stripped), what a plain
    /// run of the same batch reads back, to the bit. 2,500 Panda configurations, not a whole
    /// number of workgroups, in chunks of 999, so that one pass runs three dispatches; FK and the
    /// Jacobian, in each precision the adapter has.
    #[test]
    fn a_resident_run_computes_what_a_plain_run_reads_back() {
        let Some(mut ctx) = new_context() else { return };
        ctx.set_max_chunk_items(Some(999));
        let mut rng = Rng::fresh("resident");
        let chain = model::load("panda", None).unwrap();
        let q = batch(&mut rng, &chain, 2_500);
        for (precision, _, _) in precisions(&ctx) {
            let gc = GpuChain::new(&ctx, &chain, precision).unwrap();
            let cases = [
                ("fk", resident_fk(&ctx, &gc, &q).unwrap(), fk(&ctx, &gc, &q).unwrap(), 12usize),
                (
                    "jacobian",
                    resident_jacobian(&ctx, &gc, &q, Frame::Space).unwrap(),
                    jacobian(&ctx, &gc, &q, Frame::Space).unwrap(),
                    12 + 42,
                ),
            ];
            for (name, resident, plain, row) in cases {
                assert_eq!((resident.len(), resident.stride()), (2_500, row.next_multiple_of(4)), "{name}");
                resident.run(&ctx).unwrap();
                let out = resident.outputs(&ctx).unwrap();
                assert_eq!(out.len(), 2_500 * resident.stride(), "{name}");
                let rows: Vec<f64> =
                    out.chunks_exact(resident.stride()).flat_map(|r| r[..row].to_vec()).collect();
                assert!(rows == plain, "{name} ({}): the resident rows differ", precision.name());
            }
        }
    }
}
