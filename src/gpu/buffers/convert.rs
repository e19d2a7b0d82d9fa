//! Rows between the host's scalars and the kernel's precision, on every core: converted and
//! padded straight into wgpu's staging memory on the way up, and out of the read-back mapping,
//! padding dropped, on the way down.

use rayon::prelude::*;

use crate::gpu::Precision;
use crate::layout::Real;

use super::launch::Input;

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
pub(super) fn write_rows<T: Real>(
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
        let (sides, widths) = (rows.parts(), rows.widths(row));
        part.write_iter((0..items).flat_map(|i| {
            let scalars = sides.iter().zip(widths).flat_map(move |(p, w)| &p[i * w..(i + 1) * w]);
            scalars.map(|x| bytes(x.to_f64())).chain(std::iter::repeat_n([0; N], pad))
        }))
    });
}
