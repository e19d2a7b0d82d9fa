//! Chunked streaming of a batch through one kernel, with double-buffered slots so that the
//! upload and dispatch of one chunk overlap the read-back of the previous one. Buffers come
//! from the context's pool and go back to it.

use std::sync::mpsc;

use crate::error::{Error, Result};
use crate::gpu::Precision;
use crate::gpu::context::GpuContext;
use crate::gpu::shaders::WORKGROUP;
use crate::layout::Real;

use super::convert::{read_rows, write_scalars};
use super::launch::{Launch, PARAMS_BYTES};
use super::texels::InputTexels;

struct Slot {
    params: wgpu::Buffer,
    input: wgpu::Buffer,
    /// The input as texels, where the kernel reads them (`GpuContext::input_texels`): copied
    /// from `input` before each dispatch.
    texels: Option<InputTexels>,
    output: wgpu::Buffer,
    staging: wgpu::Buffer,
}

/// One chunk's results as the device wrote them: the rows of the items from batch index
/// `first` on, `stride` scalars each (a row's padding included, [`Launch::device_out_stride`]).
pub(crate) struct DeviceRows<'a> {
    pub first: usize,
    pub stride: usize,
    pub values: DeviceValues<'a>,
}

/// A chunk's scalars in the kernel's precision.
pub(crate) enum DeviceValues<'a> {
    F32(&'a [f32]),
    F64(&'a [f64]),
}

/// A chunk in flight: which slot, its first item and how many, and its map signal.
struct InFlight {
    slot: usize,
    first: usize,
    items: usize,
    submission: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<std::result::Result<(), wgpu::BufferAsyncError>>,
}

impl GpuContext {
    /// Runs `launch` over its whole batch and returns `n × out_stride` results in the host's
    /// scalar type.
    pub(crate) fn run<T: Real>(&self, launch: &Launch<T>) -> Result<Vec<T>> {
        let n = launch.items();
        let mut result = Vec::with_capacity(n * launch.out_stride);
        self.run_with(launch, |rows| match rows.values {
            DeviceValues::F32(v) => read_rows(v, rows.stride, launch.out_stride, &mut result),
            DeviceValues::F64(v) => read_rows(v, rows.stride, launch.out_stride, &mut result),
        })?;
        Ok(result)
    }

    /// Runs `launch` over its whole batch, handing `sink` each chunk's results as the device
    /// wrote them, in order, straight from the read-back mapping: a caller that lays them out
    /// its own way (the batched API's poses and Jacobians) converts them once, into its own
    /// memory, with no intermediate copy.
    pub(crate) fn run_with<T: Real>(&self, launch: &Launch<T>, sink: impl FnMut(DeviceRows)) -> Result<()> {
        self.run_with_from(launch, 0, sink)
    }

    /// [`Self::run_with`] of a launch that is a block of a larger batch, whose items start at the
    /// batch's item `base`: the kernel's `Params::first` counts from there (IK draws its seeds
    /// from the item's index in the batch), the rows the sink gets from the block's first. A
    /// kernel that groups items or reads a row for several (IK) takes a `base` that is a multiple
    /// of both.
    pub(crate) fn run_with_from<T: Real>(
        &self,
        launch: &Launch<T>,
        base: usize,
        mut sink: impl FnMut(DeviceRows),
    ) -> Result<()> {
        let n = launch.items();
        if n == 0 {
            return Ok(());
        }
        self.check()?;
        let pipeline = self.pipeline_for(launch)?;
        let elem = launch.precision.size();
        let out_stride = launch.device_out_stride();
        // A small batch takes buffers of its own size, not of a whole chunk.
        let chunk = self.launch_chunk(launch).min(n);
        let ((in_bytes, in_usage), out_bytes) =
            (self.input_bytes(launch, chunk), (chunk * out_stride * elem) as u64);
        let texels = self.input_texels(launch.file, launch.precision);
        use wgpu::BufferUsages as U;
        let slots: Vec<Slot> = (0..2.min(n.div_ceil(chunk)))
            .map(|_| Slot {
                params: self.take_buffer("params", U::UNIFORM | U::COPY_DST, PARAMS_BYTES),
                input: self.take_buffer("input", in_usage, in_bytes),
                texels: texels.map(|format| InputTexels::take(self, format, in_bytes)),
                output: self.take_buffer("output", U::STORAGE | U::COPY_SRC | U::COPY_DST, out_bytes.max(16)),
                staging: self.take_buffer("staging", U::MAP_READ | U::COPY_DST, out_bytes.max(16)),
            })
            .collect();

        let mut pending: Option<InFlight> = None;
        let outcome = (|| {
            for (c, start) in (0..n).step_by(chunk).enumerate() {
                let items = chunk.min(n - start);
                let slot = c % slots.len();
                let next = self.submit(launch, &pipeline, &slots[slot], slot, (base, start), items)?;
                if let Some(prev) = pending.replace(next) {
                    self.read(&slots[prev.slot], prev, launch, &mut sink)?;
                }
            }
            if let Some(last) = pending.take() {
                self.read(&slots[last.slot], last, launch, &mut sink)?;
            }
            self.check()
        })();
        let mut textures = Vec::new();
        self.give_back(slots.into_iter().flat_map(|s| {
            textures.extend(s.texels);
            [s.params, s.input, s.output, s.staging]
        }));
        InputTexels::give_back(self, textures);
        outcome
    }

    fn submit<T: Real>(
        &self,
        launch: &Launch<T>,
        pipeline: &wgpu::ComputePipeline,
        slot: &Slot,
        index: usize,
        (base, first): (usize, usize),
        items: usize,
    ) -> Result<InFlight> {
        let params = launch.params(base + first, items);
        self.queue.write_buffer(&slot.params, 0, bytemuck::bytes_of(&params));
        launch.write_input(&self.queue, &slot.input, first, items);
        let out_len = items * launch.device_out_stride();
        if self.poison_outputs {
            write_scalars(&self.queue, &slot.output, &vec![f64::NAN; out_len], launch.precision);
        }
        let out_size = (out_len * launch.precision.size()) as u64;
        let input = InputTexels::binding(slot.texels.as_ref(), &slot.input);
        let bind = self.bind_group(launch, &slot.params, input, &slot.output);
        let mut encoder =
            self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(launch.entry) });
        if let Some(t) = &slot.texels {
            t.copy_from(&mut encoder, &slot.input, self.input_bytes(launch, items).0);
        }
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(launch.entry),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(items.div_ceil(WORKGROUP) as u32, 1, 1);
        }
        encoder.copy_buffer_to_buffer(&slot.output, 0, &slot.staging, 0, out_size);
        let submission = self.queue.submit([encoder.finish()]);
        let (tx, rx) = mpsc::channel();
        slot.staging.slice(..out_size).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        Ok(InFlight { slot: index, first, items, submission, mapped: rx })
    }

    fn read<T: Real>(
        &self,
        slot: &Slot,
        chunk: InFlight,
        launch: &Launch<T>,
        sink: &mut impl FnMut(DeviceRows),
    ) -> Result<()> {
        self.wait(Some(chunk.submission))?;
        chunk
            .mapped
            .recv()
            .map_err(|_| Error::DeviceLost("the read-back was dropped".into()))?
            .map_err(|e| Error::Gpu(format!("read-back failed: {e}")))?;
        let stride = launch.device_out_stride();
        let size = (chunk.items * stride * launch.precision.size()) as u64;
        {
            let view = slot
                .staging
                .slice(..size)
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("read-back failed: {e}")))?;
            let values = match launch.precision {
                Precision::F32 => DeviceValues::F32(bytemuck::cast_slice(&view)),
                Precision::F64 => DeviceValues::F64(bytemuck::cast_slice(&view)),
            };
            sink(DeviceRows { first: chunk.first, stride, values });
        }
        slot.staging.unmap();
        Ok(())
    }
}
