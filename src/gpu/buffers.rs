//! Chunked streaming of a batch through one kernel, with double-buffered slots so that the
//! upload and dispatch of one chunk overlap the read-back of the previous one. Buffers come
//! from the context's pool and go back to it.

use std::sync::mpsc;

use bytemuck::{Pod, Zeroable};
use rayon::prelude::*;

use super::Precision;
use super::context::GpuContext;
pub(crate) use super::shaders::WORKGROUP;
use super::shaders::{ShaderFile, Shape, TEXELS_WIDE};
use crate::error::{Error, Result};
use crate::layout::{Real, pose_to_flat};

/// Scalars past a chunk's last input row that every input buffer holds: `load_scalars` in
/// io.wgsl reads whole aligned pairs, up to two scalars past the row.
pub(crate) const INPUT_SLACK: usize = 2;

/// The uniform block of `shaders/common/io.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct Params {
    /// Items in this chunk.
    pub count: u32,
    /// The batch index of the chunk's first item.
    pub first: u32,
    /// The most iterations of an iterative kernel (IK); 0 for the others.
    pub iterations: u32,
    /// Consecutive items that form one group (IK: the seeds of one target), or 0.
    pub group: u32,
    /// The seed of a kernel that draws its own random numbers (IK's seeds), or 0.
    pub seed: u32,
    /// Consecutive items that read one input row (IK: a target's seeds); 1 for the others.
    pub per_row: u32,
    pub pad: [u32; 2],
}
const _: () = assert!(std::mem::size_of::<Params>() == PARAMS_BYTES as usize);

/// The size of [`Params`], which WGSL pads to a multiple of 16 bytes.
pub(crate) const PARAMS_BYTES: u64 = 32;

impl Params {
    /// The chunk of `count` items from batch index `first`, for a kernel with no settings.
    pub(crate) fn chunk(first: usize, count: usize) -> Self {
        Params {
            count: count as u32,
            first: first as u32,
            iterations: 0,
            group: 0,
            seed: 0,
            per_row: 1,
            pad: [0; 2],
        }
    }
}

/// A launch's input rows: row i is row i of each part in turn, every part of the same width
/// (`in_stride` over the parts). One part is the rows as they are; the dynamics' q, q̇ and q̈
/// or τ are three, put side by side only as they are uploaded ([`write_rows`]), so that no
/// interleaved copy of the batch is made on the host.
#[derive(Clone, Copy)]
pub(crate) struct Input<'a, T> {
    parts: [&'a [T]; 3],
    count: usize,
}

impl<'a, T> Input<'a, T> {
    /// Rows of `q`, `q̇` and `x` (`q̈` or `τ`) side by side, each as long as the others.
    pub(crate) fn side_by_side(parts: [&'a [T]; 3]) -> Self {
        debug_assert!(parts.iter().all(|p| p.len() == parts[0].len()));
        Input { parts, count: 3 }
    }

    pub(crate) fn parts(&self) -> &[&'a [T]] {
        &self.parts[..self.count]
    }

    /// Scalars in all.
    pub(crate) fn len(&self) -> usize {
        self.parts().iter().map(|p| p.len()).sum()
    }

    /// Rows `first..first + items` of `row` scalars in all.
    pub(crate) fn rows(&self, first: usize, items: usize, row: usize) -> Self {
        let width = row / self.count;
        let mut parts = self.parts;
        for p in &mut parts[..self.count] {
            *p = &p[first * width..(first + items) * width];
        }
        Input { parts, count: self.count }
    }
}

impl<'a, T> From<&'a [T]> for Input<'a, T> {
    fn from(rows: &'a [T]) -> Self {
        Input { parts: [rows, &[], &[]], count: 1 }
    }
}

/// One kernel over a batch: `input` holds `in_stride` scalars per item (per `per_row` items), the
/// result `out_stride` per item. The host's scalars `T` are converted to the kernel's precision
/// as they are uploaded and back as they are read (nothing is copied where the two are the same
/// type).
pub(crate) struct Launch<'a, T: Real = f64> {
    pub file: ShaderFile,
    pub entry: &'static str,
    pub precision: Precision,
    /// The kernel's constants (binding 1), or none.
    pub constants: Option<&'a Constants>,
    pub dof: u32,
    /// The most iterations of an iterative kernel, as `Params::iterations`; 0 for the others.
    pub iterations: u32,
    /// The seed of a kernel that draws its own random numbers, as `Params::seed`; 0 for the others.
    pub seed: u32,
    pub input: Input<'a, T>,
    pub in_stride: usize,
    pub out_stride: usize,
    /// The kernel reads and writes its rows as whole vec4s (`input4`, `output4`, io.wgsl): on
    /// the device each row is padded to a multiple of 4 scalars.
    pub vec4_rows: bool,
    /// Items that belong together in runs of this many (the IK's seeds of one target), or 0:
    /// the kernel gets it as `Params::group`, and chunks hold whole runs.
    pub group: usize,
    /// Consecutive items that read one input row (IK: a target's seeds, so that the host does
    /// not copy the target once per seed), as `Params::per_row`; 1 for the others. Item i reads
    /// row i / per_row of the batch.
    pub per_row: usize,
}

impl<T: Real> Launch<'_, T> {
    /// Scalars per input row on the device.
    pub fn device_in_stride(&self) -> usize {
        if self.vec4_rows { self.in_stride.next_multiple_of(4) } else { self.in_stride }
    }

    /// Scalars per output row on the device.
    pub fn device_out_stride(&self) -> usize {
        if self.vec4_rows { self.out_stride.next_multiple_of(4) } else { self.out_stride }
    }

    /// The uniform block of the chunk of `items` from batch index `first`.
    pub(crate) fn params(&self, first: usize, items: usize) -> Params {
        Params {
            iterations: self.iterations,
            group: self.group as u32,
            seed: self.seed,
            per_row: self.per_row as u32,
            ..Params::chunk(first, items)
        }
    }

    /// Items in the batch.
    pub(crate) fn items(&self) -> usize {
        self.input.len() / self.in_stride.max(1) * self.per_row.max(1)
    }

    /// The input rows that items `first..first + items` read: `(first row, rows)`.
    pub(crate) fn input_rows(&self, first: usize, items: usize) -> (usize, usize) {
        let p = self.per_row.max(1);
        if items == 0 {
            return (first / p, 0);
        }
        (first / p, (first + items - 1) / p - first / p + 1)
    }

    /// Uploads the input rows of items `first..first + items` into `buffer`, padded as the
    /// kernel reads them.
    pub(crate) fn write_input(&self, queue: &wgpu::Queue, buffer: &wgpu::Buffer, first: usize, items: usize) {
        let (row, rows) = self.input_rows(first, items);
        let rows = self.input.rows(row, rows, self.in_stride);
        write_rows(queue, buffer, rows, self.in_stride, self.device_in_stride(), self.precision);
    }

    /// What its pipeline is built for.
    pub fn shape(&self) -> Shape {
        Shape {
            dof: if self.constants.is_some() { self.dof } else { 0 },
            coupling: self.constants.and_then(|c| c.coupling),
            baked: self.constants.and_then(|c| c.baked.clone()),
        }
    }
}

struct Slot {
    params: wgpu::Buffer,
    input: wgpu::Buffer,
    /// The input as texels, where the kernel reads them (`GpuContext::input_texels`): copied
    /// from `input` before each dispatch.
    texels: Option<InputTexels>,
    output: wgpu::Buffer,
    staging: wgpu::Buffer,
}

/// A kernel's input as a texture [`TEXELS_WIDE`] texels wide, in the texel format that the
/// kernel reads (`GpuContext::input_texels`), which holds an input buffer's bytes as they are:
/// texel `k` the buffer's bytes from `k` times the texel's size on.
pub(crate) struct InputTexels {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl InputTexels {
    /// The bytes of one row of texels of `format`.
    pub(crate) fn row_bytes(format: wgpu::TextureFormat) -> u64 {
        u64::from(TEXELS_WIDE) * u64::from(format.block_copy_size(None).unwrap_or(16))
    }

    /// The rows of texels of `format` that hold `bytes`.
    fn rows(format: wgpu::TextureFormat, bytes: u64) -> u32 {
        bytes.div_ceil(Self::row_bytes(format)).max(1) as u32
    }

    /// A texture of `format` with the rows that hold `bytes`: one from the context's pool, or
    /// a new one (on lavapipe a new one's memory is fresh pages, faulted in by the first copy,
    /// which is why buffers are pooled too).
    pub(crate) fn take(ctx: &GpuContext, format: wgpu::TextureFormat, bytes: u64) -> Self {
        let rows = Self::rows(format, bytes);
        let mut pool = ctx.texel_pool.lock().unwrap();
        if let Some(i) = pool.iter().position(|t| t.format() == format && t.height() >= rows) {
            let texture = pool.swap_remove(i);
            let view = texture.create_view(&Default::default());
            return Self { texture, view };
        }
        drop(pool);
        Self::new(ctx, format, bytes)
    }

    /// Textures back to the context's pool, which keeps the largest few.
    pub(crate) fn give_back(ctx: &GpuContext, texels: impl IntoIterator<Item = Self>) {
        let mut pool = ctx.texel_pool.lock().unwrap();
        pool.extend(texels.into_iter().map(|t| t.texture));
        pool.sort_by_key(|t| std::cmp::Reverse(t.height()));
        pool.truncate(4);
    }

    /// A new texture of `format` with the rows that hold `bytes`.
    pub(crate) fn new(ctx: &GpuContext, format: wgpu::TextureFormat, bytes: u64) -> Self {
        let rows = Self::rows(format, bytes);
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("input texels"),
            size: wgpu::Extent3d { width: TEXELS_WIDE, height: rows, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        Self { texture, view }
    }

    /// What a kernel binds as its input: `texels`' view where it reads texels, else `input`.
    pub(crate) fn binding<'a>(
        texels: Option<&'a Self>,
        input: &'a wgpu::Buffer,
    ) -> wgpu::BindingResource<'a> {
        match texels {
            Some(t) => wgpu::BindingResource::TextureView(&t.view),
            None => input.as_entire_binding(),
        }
    }

    /// Copies the rows of texels that hold the first `bytes` of `input` (a buffer of whole rows,
    /// [`GpuContext::input_bytes`]) into the texture.
    pub(crate) fn copy_from(&self, encoder: &mut wgpu::CommandEncoder, input: &wgpu::Buffer, bytes: u64) {
        let row = Self::row_bytes(self.texture.format());
        let rows = Self::rows(self.texture.format(), bytes).min(self.texture.height());
        encoder.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: input,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row as u32),
                    rows_per_image: None,
                },
            },
            self.texture.as_image_copy(),
            wgpu::Extent3d { width: TEXELS_WIDE, height: rows, depth_or_array_layers: 1 },
        );
    }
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
    /// The pipeline of a launch, compiled on first use. (Here, not in `context.rs`, so that
    /// the context knows nothing of launches and the two modules do not import each other.)
    pub(crate) fn pipeline_for<T: Real>(
        &self,
        launch: &Launch<T>,
    ) -> Result<std::sync::Arc<wgpu::ComputePipeline>> {
        self.pipeline(launch.file, launch.entry, launch.precision, &launch.shape())
    }

    /// Items per chunk: within the storage-binding and buffer limits (with room for the input's
    /// [`INPUT_SLACK`]), and within 65535 workgroups in one dimension.
    pub(crate) fn chunk_items(&self, bytes_per_item: usize) -> usize {
        let r = self.adapter();
        let slack = (INPUT_SLACK * Precision::F64.size()) as u64;
        let by_binding = self.binding_bytes().saturating_sub(slack) as usize / bytes_per_item.max(1);
        let by_dispatch = r.max_compute_workgroups_per_dimension as usize * WORKGROUP;
        let cap = self.max_chunk_items.unwrap_or(usize::MAX);
        by_binding.min(by_dispatch).min(cap).max(1)
    }

    /// Items per chunk of `launch`: [`Self::chunk_items`], in whole groups where it has them,
    /// and within the rows of a texture where it reads texels.
    pub(crate) fn launch_chunk<T: Real>(&self, launch: &Launch<T>) -> usize {
        let elem = launch.precision.size();
        let mut chunk = self.chunk_items(launch.device_in_stride().max(launch.device_out_stride()) * elem);
        if let Some(format) = self.input_texels(launch.file, launch.precision) {
            let bytes = InputTexels::row_bytes(format) * u64::from(self.adapter().max_texture_dimension_2d);
            let by_rows =
                (bytes as usize / elem).saturating_sub(INPUT_SLACK) / launch.device_in_stride().max(1);
            chunk = chunk.min(by_rows.max(1));
        }
        if launch.group > 0 && chunk >= launch.group { chunk - chunk % launch.group } else { chunk }
    }

    /// The bytes of an input buffer for `items` items of `launch` (their rows and the
    /// [`INPUT_SLACK`]), and its usage: a storage buffer, or where the kernel reads texels, a
    /// copy source of whole rows of texels.
    pub(crate) fn input_bytes<T: Real>(&self, launch: &Launch<T>, items: usize) -> (u64, wgpu::BufferUsages) {
        use wgpu::BufferUsages as U;
        // The most rows that `items` consecutive items read, wherever they start.
        let rows = if launch.per_row > 1 { items / launch.per_row + 2 } else { items };
        let bytes = ((rows * launch.device_in_stride() + INPUT_SLACK) * launch.precision.size()) as u64;
        match self.input_texels(launch.file, launch.precision) {
            Some(format) => {
                (bytes.next_multiple_of(InputTexels::row_bytes(format)), U::COPY_SRC | U::COPY_DST)
            }
            None => (bytes.max(16), U::STORAGE | U::COPY_DST),
        }
    }

    /// A buffer of `usage` and at least `size` bytes: one from the pool, or a new one.
    pub(crate) fn take_buffer(&self, label: &str, usage: wgpu::BufferUsages, size: u64) -> wgpu::Buffer {
        let mut pool = self.pool.lock().unwrap();
        if let Some(i) = pool.iter().position(|(u, b)| *u == usage && b.size() >= size) {
            return pool.swap_remove(i).1;
        }
        drop(pool);
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    }

    /// Buffers back to the pool, for the next launch.
    pub(crate) fn give_back(&self, buffers: impl IntoIterator<Item = wgpu::Buffer>) {
        let mut pool = self.pool.lock().unwrap();
        for b in buffers {
            pool.push((b.usage(), b));
        }
        // Keep the pool small: the largest few buffers of each kind.
        pool.sort_by_key(|(_, b)| std::cmp::Reverse(b.size()));
        pool.truncate(16);
    }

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

    /// The bind group of the one layout: params, constants (or the dummy), input (a buffer,
    /// or the texels' view where the kernel reads texels), output.
    pub(crate) fn bind_group<T: Real>(
        &self,
        launch: &Launch<T>,
        params: &wgpu::Buffer,
        input: wgpu::BindingResource,
        output: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let constants = launch.constants.map_or(&self.dummy, |c| &c.buffer);
        let texels = matches!(input, wgpu::BindingResource::TextureView(_));
        let resources =
            [params.as_entire_binding(), constants.as_entire_binding(), input, output.as_entire_binding()];
        let entries: Vec<wgpu::BindGroupEntry> = resources
            .into_iter()
            .enumerate()
            .map(|(i, resource)| wgpu::BindGroupEntry { binding: i as u32, resource })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(launch.entry),
            layout: if texels { &self.texel_layout } else { &self.layout },
            entries: &entries,
        })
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

/// The first `size` bytes of `buffer` as u32s, given to `decode` straight from the mapped
/// staging buffer (a pooled one: a workspace grid is tens of MiB, and fresh host memory costs
/// its page faults on every run).
pub(crate) fn read_u32<T>(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    size: u64,
    decode: impl FnOnce(&[u32]) -> T,
) -> Result<T> {
    let staging =
        ctx.take_buffer("read-back", wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, size);
    let out = read_into(ctx, buffer, &staging, size, decode);
    ctx.give_back([staging]);
    out
}

fn read_into<T>(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    staging: &wgpu::Buffer,
    size: u64,
    decode: impl FnOnce(&[u32]) -> T,
) -> Result<T> {
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, staging, 0, size);
    ctx.queue.submit([encoder.finish()]);
    ctx.map_read(staging.slice(..size))?;
    let out = decode(bytemuck::cast_slice::<u8, u32>(
        &staging.slice(..size).get_mapped_range().map_err(|e| Error::Gpu(e.to_string()))?,
    ));
    staging.unmap();
    ctx.check()?;
    Ok(out)
}

/// A pose as three vec4s, `R` row-major then `p`: `PackedPose` of shaders/common/io.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct PackedPose {
    pub rows: [[f64; 4]; 3],
}
const _: () = assert!(std::mem::size_of::<PackedPose>() == 12 * 8);

impl PackedPose {
    pub fn new(h: &crate::lie::Pose) -> Self {
        let f = pose_to_flat(h);
        Self { rows: [[f[0], f[1], f[2], f[3]], [f[4], f[5], f[6], f[7]], [f[8], f[9], f[10], f[11]]] }
    }
}

/// A kernel's constants as the host lays them out: the members of its WGSL struct, in order, each
/// a slice of `repr(C)` structs of f64. This is the f64 image. The f32 image converts each
/// scalar, which halves every offset: every member is made of reals, aligned as WGSL aligns them
/// in both precisions (`layout_tests` checks each struct against naga's reading of the WGSL).
#[derive(Clone, Debug, Default)]
pub(crate) struct HostStruct {
    pub data: Vec<f64>,
    /// Each member's name and byte offset in the f64 image.
    pub members: Vec<(&'static str, usize)>,
}

impl HostStruct {
    pub fn push<T: Pod>(&mut self, name: &'static str, items: &[T]) -> &mut Self {
        self.members.push((name, 8 * self.data.len()));
        self.data.extend_from_slice(bytemuck::cast_slice(items));
        self
    }

    /// The scalars of member `name`, up to the next member's offset.
    pub fn member(&self, name: &str) -> &[f64] {
        let at = self.members.iter().position(|(m, _)| *m == name).expect("a member of the struct");
        let start = self.members[at].1 / 8;
        let end = self.members.get(at + 1).map_or(self.data.len(), |(_, o)| o / 8);
        &self.data[start..end]
    }
}

/// A kernel's constants (a chain, the integrator's settings): the uniform struct at binding 1 of
/// its file, uploaded once.
pub(crate) struct Constants {
    pub buffer: wgpu::Buffer,
    /// A coupled chain's map from joints to coordinates, which the pipeline is built for too.
    pub coupling: Option<super::shaders::CouplingMap>,
    /// The same constants as WGSL, for pipelines built for this chain alone (`Shape::baked`).
    pub baked: Option<std::sync::Arc<str>>,
}

impl Constants {
    /// Uploads `host` in `precision`; refuses more than the adapter's uniform binding holds.
    pub fn new(ctx: &GpuContext, label: &str, host: &HostStruct, precision: Precision) -> Result<Self> {
        // WGSL sizes a uniform struct to a multiple of 16 bytes in f32 (32 in f64).
        let bytes = host.data.len().div_ceil(4).max(1) * 4 * precision.size();
        let limit = ctx.adapter().max_uniform_buffer_binding_size;
        if bytes as u64 > limit {
            return Err(Error::KernelLimit {
                kernel: "a GPU kernel's constants",
                message: format!(
                    "the {label} needs {bytes} bytes in {}, more than the {limit} of a uniform buffer on {}",
                    precision.name(),
                    ctx.adapter().name
                ),
            });
        }
        // A new buffer reads as zeros past `data`.
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        write_scalars(&ctx.queue, &buffer, &host.data, precision);
        Ok(Self { buffer, coupling: None, baked: None })
    }
}

/// Uploads f64 scalars in the kernel's precision.
pub(crate) fn write_scalars(queue: &wgpu::Queue, buffer: &wgpu::Buffer, data: &[f64], precision: Precision) {
    write_rows(queue, buffer, data.into(), 1, 1, precision);
}

/// Rows per rayon task when the host converts rows to and from the kernel's precision.
const ROWS_PER_TASK: usize = 4096;

/// Appends rows of `stride` device scalars `D` to `out` as `T`, each without its padding past
/// `row`.
pub(crate) fn read_rows<D: Real, T: Real>(values: &[D], stride: usize, row: usize, out: &mut Vec<T>) {
    let start = out.len();
    if D::PRECISION == T::PRECISION && stride == row {
        // The same type, unpadded: one copy from the mapping.
        out.extend_from_slice(bytemuck::cast_slice(values));
        return;
    }
    out.resize(start + values.len() / stride * row, T::default());
    copy_rows(values, stride, row, &mut out[start..]);
}

/// Rows of `stride` device scalars `D` into `out` as `T`, `row` scalars each (the padding past
/// them skipped), on every core: `out` holds the rows' first `row` scalars, in order.
pub(crate) fn copy_rows<D: Real, T: Real>(values: &[D], stride: usize, row: usize, out: &mut [T]) {
    let out = &mut out[..values.len() / stride * row];
    if D::PRECISION == T::PRECISION && stride == row {
        return out.copy_from_slice(bytemuck::cast_slice(values));
    }
    out.par_chunks_mut(row * ROWS_PER_TASK).zip(values.par_chunks(stride * ROWS_PER_TASK)).for_each(
        |(out, values)| {
            for (dst, padded) in out.chunks_exact_mut(row).zip(values.chunks_exact(stride)) {
                for (d, &x) in dst.iter_mut().zip(padded) {
                    *d = T::from_f64(x.to_f64());
                }
            }
        },
    );
}

/// Uploads rows of `row` host scalars in the kernel's precision, each padded with zeros to
/// `stride` scalars: converted (and the parts put side by side) on every core straight into
/// wgpu's staging memory (`write_buffer_with`), where a converted copy and then
/// `write_buffer`'s own copy of it were two passes over fresh pages.
fn write_rows<T: Real>(
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    input: Input<T>,
    row: usize,
    stride: usize,
    precision: Precision,
) {
    let items = input.len() / row.max(1);
    if items == 0 {
        return;
    }
    // One part in the same type, unpadded, and no more than one task's rows: write_buffer's
    // one copy. More are copied on every core below (write_buffer copies on one).
    if let [data] = input.parts()
        && precision == T::PRECISION
        && row == stride
        && items <= ROWS_PER_TASK
    {
        return queue.write_buffer(buffer, 0, bytemuck::cast_slice(data));
    }
    let bytes = (items * stride * precision.size()) as u64;
    // None: wgpu has reported the invalid write to the device's error handler, as write_buffer does.
    let Some(mut view) =
        wgpu::BufferSize::new(bytes).and_then(|size| queue.write_buffer_with(buffer, 0, size))
    else {
        return;
    };
    let staging = view.slice(..);
    match precision {
        Precision::F32 => {
            convert_into(staging.into_chunks().0, input, row, stride, |x| (x as f32).to_ne_bytes())
        }
        Precision::F64 => convert_into(staging.into_chunks().0, input, row, stride, f64::to_ne_bytes),
    }
}

/// A disjoint part of a staging view, sent to a rayon task.
struct Part<'a, const N: usize>(wgpu::WriteOnly<'a, [[u8; N]]>);

// SAFETY: a `WriteOnly<[E]>` is an exclusive, write-only `&mut [E]` (wgpu-types' own comment on
// its `Send`), and `&mut [[u8; N]]` is `Send`; wgpu 30 implements `Send` for sized `T` only.
// Each `Part` comes from `split_at`, so no two overlap.
unsafe impl<const N: usize> Send for Part<'_, N> {}

/// Each row of `input` into `out` as the bytes of `N`-byte device scalars, zeros past `row`
/// (staging memory is not zeroed), [`ROWS_PER_TASK`] rows to a rayon task.
fn convert_into<T: Real, const N: usize>(
    out: wgpu::WriteOnly<[[u8; N]]>,
    input: Input<T>,
    row: usize,
    stride: usize,
    bytes: impl Fn(f64) -> [u8; N] + Sync,
) {
    let (mut rest, mut parts) = (out, Vec::new());
    while rest.len() > stride * ROWS_PER_TASK {
        let (part, tail) = rest.split_at(stride * ROWS_PER_TASK);
        parts.push(Part(part));
        rest = tail;
    }
    parts.push(Part(rest));
    let pad = stride - row;
    parts.into_par_iter().enumerate().for_each(|(t, Part(part))| {
        let items = part.len() / stride;
        let rows = input.rows(t * ROWS_PER_TASK, items, row);
        let (sides, width) = (rows.parts(), row / rows.parts().len());
        part.write_iter((0..items).flat_map(|i| {
            let scalars = sides.iter().flat_map(move |p| &p[i * width..(i + 1) * width]);
            scalars.map(|x| bytes(x.to_f64())).chain(std::iter::repeat_n([0; N], pad))
        }))
    });
}

/// The host's uniform structs against the WGSL structs they fill, member by member, as naga lays
/// the WGSL out: a field added, dropped or moved on one side only fails here.
#[cfg(test)]
pub(crate) mod layout_tests {
    use std::mem::offset_of;

    use super::super::shaders::{ShaderFile, Shape, precisions, source, source_for};
    use super::{PARAMS_BYTES, PackedPose, Params};
    use crate::layout::Precision;

    /// The struct `name` as naga reads `source`: its members' names and byte offsets, and its
    /// size.
    pub(crate) fn wgsl_struct_in(source: &str, name: &str) -> (Vec<(String, u32)>, u32) {
        let module =
            naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
        let ty = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).expect(name).1;
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => {
                (members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect(), *span)
            }
            other => panic!("{name} is not a struct: {other:?}"),
        }
    }

    /// The struct `name` of `file` (f32).
    pub(crate) fn wgsl_struct(file: ShaderFile, name: &str) -> (Vec<(String, u32)>, u32) {
        wgsl_struct_in(&source(file, Precision::F32), name)
    }

    /// A `repr(C)` struct's fields and their offsets.
    macro_rules! host_members {
        ($t:ty; $($f:ident),* $(,)?) => {
            vec![$((stringify!($f), std::mem::offset_of!($t, $f))),*]
        };
    }
    pub(crate) use host_members;

    /// A baked file (`Shape::baked`, `baked` built from `host` in `precision`) holds the host's
    /// scalars in the host's order, snapped and in `precision`, reads none of them from the
    /// uniform (`uniform_reads`, the text that reads it), and validates.
    pub(crate) fn assert_baked(
        file: ShaderFile,
        precision: Precision,
        dof: u32,
        host: &[f64],
        baked: &str,
        uniform_reads: &str,
    ) {
        let literals: Vec<f64> = baked
            .split(['(', ')', ','])
            .filter_map(|t| match precision {
                // An f32 literal names the f32 nearest it, as WGSL converts it.
                Precision::F32 => t.trim().parse::<f32>().ok().map(f64::from),
                Precision::F64 => t.trim().parse::<f64>().ok(),
            })
            .collect();
        let expected: Vec<f64> = host
            .iter()
            .map(|&x| match precision {
                Precision::F32 => f64::from(crate::kinematics::fk::snapped(x) as f32),
                Precision::F64 => crate::kinematics::fk::snapped(x),
            })
            .collect();
        assert_eq!(literals, expected, "{} ({})", file.name(), precision.name());
        let shape = Shape { dof, coupling: None, baked: Some(baked.into()) };
        let text = source_for(file, precision, &shape, precision == Precision::F32, false);
        assert!(!text.contains(uniform_reads), "{} reads the uniform", file.name());
        let module =
            naga::front::wgsl::parse_str(&text).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
    }

    /// The WGSL struct `name` of `file`, built for `shape` in each precision the file is built
    /// in, has the host's members at the host's f64 offsets in f64, and at half of them in f32;
    /// its size is the host's `size` rounded up to whole vec4s.
    pub(crate) fn assert_matches(
        file: ShaderFile,
        shape: &Shape,
        name: &str,
        host: &[(&str, usize)],
        size: usize,
    ) {
        for &precision in precisions(file) {
            let scale = 8 / precision.size();
            let (members, span) = wgsl_struct_in(&source_for(file, precision, shape, false, false), name);
            let host: Vec<(String, u32)> =
                host.iter().map(|&(n, o)| (n.to_string(), (o / scale) as u32)).collect();
            assert_eq!(members, host, "{name} in {}", precision.name());
            let vec4 = 32 / scale;
            assert_eq!(
                span as usize,
                (size / scale).next_multiple_of(vec4),
                "{name}'s size in {}",
                precision.name()
            );
        }
    }

    #[test]
    fn params_match_io_wgsl() {
        let (members, span) = wgsl_struct(ShaderFile::Fk, "Params");
        assert_eq!(u64::from(span), PARAMS_BYTES);
        let host = [
            ("count", offset_of!(Params, count)),
            ("first", offset_of!(Params, first)),
            ("iterations", offset_of!(Params, iterations)),
            ("group", offset_of!(Params, group)),
            ("seed", offset_of!(Params, seed)),
            ("per_row", offset_of!(Params, per_row)),
            ("pad0", offset_of!(Params, pad)),
            ("pad1", offset_of!(Params, pad) + 4),
        ];
        let host: Vec<(String, u32)> = host.iter().map(|&(n, o)| (n.to_string(), o as u32)).collect();
        assert_eq!(members, host);
    }

    #[test]
    fn packed_pose_matches_io_wgsl() {
        let shape = Shape { dof: 7, ..Shape::default() };
        let host = host_members!(PackedPose; rows);
        assert_matches(ShaderFile::Fk, &shape, "PackedPose", &host, std::mem::size_of::<PackedPose>());
    }

    /// A layout mismatch the test must catch: a pose member one scalar off.
    #[test]
    #[should_panic(expected = "PackedPose")]
    fn a_mismatch_fails() {
        let shape = Shape { dof: 7, ..Shape::default() };
        assert_matches(ShaderFile::Fk, &shape, "PackedPose", &[("rows", 8)], 96);
    }
}
