//! A batch kept on the device, for timing the kernel alone: inputs uploaded once, outputs left
//! in device memory, each run one submission of every chunk's dispatch.

use std::time::{Duration, Instant};

use wgpu::util::DeviceExt;

use super::buffers::{Launch, WORKGROUP};
use super::context::GpuContext;
use super::kernels::GpuChain;
use crate::error::{Error, Result};
use crate::kinematics::Frame;

/// A kernel bound to a resident batch.
pub struct ResidentKernel {
    pipeline: std::sync::Arc<wgpu::ComputePipeline>,
    chunks: Vec<(wgpu::BindGroup, usize)>,
    _buffers: Vec<wgpu::Buffer>,
    timestamps: Option<(wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer)>,
    items: usize,
}

impl ResidentKernel {
    pub(crate) fn new(ctx: &GpuContext, launch: &Launch) -> Result<Self> {
        let pipeline = ctx.pipeline_for(launch)?;
        let n = launch.input.len() / launch.in_stride.max(1);
        let elem = launch.precision.size();
        let chunk = ctx.launch_chunk(launch);
        let (mut chunks, mut buffers) = (Vec::new(), Vec::new());
        use wgpu::BufferUsages as U;
        for start in (0..n).step_by(chunk.max(1)) {
            let items = chunk.min(n - start);
            let params = launch.params(start, items);
            let params = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytemuck::bytes_of(&params),
                usage: U::UNIFORM,
            });
            let buffer = |label, size: usize, usage| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: (size * elem).max(16) as u64,
                    usage,
                    mapped_at_creation: false,
                })
            };
            let input = buffer("input", items * launch.device_in_stride(), U::STORAGE | U::COPY_DST);
            let output = buffer("output", items * launch.device_out_stride(), U::STORAGE);
            let slice = &launch.input[start * launch.in_stride..(start + items) * launch.in_stride];
            launch.write_input(&ctx.queue, &input, slice);
            chunks.push((ctx.bind_group(launch, &params, &input, &output), items));
            buffers.extend([params, input, output]);
        }
        let timestamps = ctx.adapter().timestamp_query.then(|| {
            let set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("kernel time"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            });
            let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("resolve"),
                size: 16,
                usage: U::QUERY_RESOLVE | U::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 16,
                usage: U::MAP_READ | U::COPY_DST,
                mapped_at_creation: false,
            });
            (set, resolve, read)
        });
        ctx.check()?;
        Ok(Self { pipeline, chunks, _buffers: buffers, timestamps, items: n })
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
            let timestamp_writes =
                self.timestamps.as_ref().map(|(set, _, _)| wgpu::ComputePassTimestampWrites {
                    query_set: set,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: Some(1),
                });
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
        if let Some((set, resolve, read)) = &self.timestamps {
            encoder.resolve_query_set(set, 0..2, resolve, 0);
            encoder.copy_buffer_to_buffer(resolve, 0, read, 0, 16);
        }
        let submission = ctx.queue.submit([encoder.finish()]);
        ctx.device
            .poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: None })
            .map_err(|e| Error::DeviceLost(e.to_string()))?;
        let wall = start.elapsed();
        ctx.check()?;
        let gpu = match &self.timestamps {
            None => None,
            Some((_, _, read)) => {
                let (tx, rx) = std::sync::mpsc::channel();
                read.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                    let _ = tx.send(r);
                });
                ctx.device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .map_err(|e| Error::DeviceLost(e.to_string()))?;
                rx.recv()
                    .map_err(|_| Error::DeviceLost("timestamp read-back dropped".into()))?
                    .map_err(|e| Error::Gpu(e.to_string()))?;
                let ticks: [u64; 2] = {
                    let view = read.slice(..).get_mapped_range().map_err(|e| Error::Gpu(e.to_string()))?;
                    let t: &[u64] = bytemuck::cast_slice(&view);
                    [t[0], t[1]]
                };
                read.unmap();
                let ns =
                    ticks[1].saturating_sub(ticks[0]) as f64 * f64::from(ctx.queue.get_timestamp_period());
                Some(Duration::from_secs_f64(ns * 1e-9))
            }
        };
        Ok((wall, gpu))
    }
}

/// Forward kinematics on a resident batch (outputs stay on the device).
pub fn resident_fk(ctx: &GpuContext, chain: &GpuChain, q: &[f64]) -> Result<ResidentKernel> {
    chain.check(q)?;
    ResidentKernel::new(ctx, &chain.launch("fk_tip", super::shaders::ShaderFile::Fk, q, 12, 0))
}

/// Pose and Jacobian on a resident batch.
pub fn resident_jacobian(
    ctx: &GpuContext,
    chain: &GpuChain,
    q: &[f64],
    frame: Frame,
) -> Result<ResidentKernel> {
    chain.check(q)?;
    let dof = chain.chain().dof();
    ResidentKernel::new(
        ctx,
        &chain.launch(
            super::kernels::jacobian_entry(frame),
            super::shaders::ShaderFile::Jacobian,
            q,
            12 + 6 * dof,
            0,
        ),
    )
}
