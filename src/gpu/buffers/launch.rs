//! What one dispatch of a kernel over a batch is: its [`Launch`] (file, entry point, precision,
//! constants, input rows, strides), the uniform [`Params`] of each chunk, and what the context
//! derives from a launch: its pipeline, its chunk size, its input buffer and its bind group.

use bytemuck::{Pod, Zeroable};

use crate::error::Result;
use crate::gpu::Precision;
use crate::gpu::context::GpuContext;
use crate::gpu::shaders::{ShaderFile, Shape, WORKGROUP};
use crate::layout::Real;

use super::constants::Constants;
use super::convert::write_rows;
use super::texels::InputTexels;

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

/// A launch's input rows: row i is row i of each part in turn. One part is the rows as they
/// are; the dynamics' q, q̇ and q̈ or τ are three of one width, and a tree's q, v, v̇ or τ and
/// its external wrenches up to four of their own widths, put side by side only as they are
/// uploaded ([`write_rows`]), so that no interleaved copy of the batch is made on the host.
#[derive(Clone, Copy)]
pub(crate) struct Input<'a, T> {
    parts: [&'a [T]; 4],
    count: usize,
    /// Each part's scalars per row, where they differ; `None`: the row's scalars split evenly.
    widths: Option<[usize; 4]>,
}

impl<'a, T> Input<'a, T> {
    /// Rows of `q`, `q̇` and `x` (`q̈` or `τ`) side by side, each as long as the others.
    pub(crate) fn side_by_side(parts: [&'a [T]; 3]) -> Self {
        debug_assert!(parts.iter().all(|p| p.len() == parts[0].len()));
        Input { parts: [parts[0], parts[1], parts[2], &[]], count: 3, widths: None }
    }

    /// Rows of parts of their own widths side by side (`(rows, scalars per row)`, up to four,
    /// each of as many rows).
    pub(crate) fn of_widths(parts: &[(&'a [T], usize)]) -> Self {
        assert!((1..=4).contains(&parts.len()), "one to four parts");
        let (mut p, mut w) = ([&[][..]; 4], [0; 4]);
        for (k, (part, width)) in parts.iter().enumerate() {
            (p[k], w[k]) = (*part, *width);
        }
        Input { parts: p, count: parts.len(), widths: Some(w) }
    }

    pub(crate) fn parts(&self) -> &[&'a [T]] {
        &self.parts[..self.count]
    }

    /// Each part's scalars in a row of `row` in all.
    pub(crate) fn widths(&self, row: usize) -> [usize; 4] {
        self.widths.unwrap_or([row / self.count; 4])
    }

    /// Scalars in all.
    pub(crate) fn len(&self) -> usize {
        self.parts().iter().map(|p| p.len()).sum()
    }

    /// Rows `first..first + items` of `row` scalars in all.
    pub(crate) fn rows(&self, first: usize, items: usize, row: usize) -> Self {
        let widths = self.widths(row);
        let mut parts = self.parts;
        for (p, width) in parts[..self.count].iter_mut().zip(widths) {
            *p = &p[first * width..(first + items) * width];
        }
        Input { parts, ..*self }
    }
}

impl<'a, T> From<&'a [T]> for Input<'a, T> {
    fn from(rows: &'a [T]) -> Self {
        Input { parts: [rows, &[], &[], &[]], count: 1, widths: None }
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
            tree: self.constants.and_then(|c| c.tree),
        }
    }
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
}

#[cfg(test)]
mod tests {
    use std::mem::offset_of;

    use super::{PARAMS_BYTES, Params};
    use crate::gpu::buffers::layout_tests::wgsl_struct;
    use crate::gpu::shaders::ShaderFile;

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
}
