//! The context's pool of buffers, reused from launch to launch (on lavapipe a new buffer's
//! memory is fresh pages, faulted in by its first use), and the one-off read-back of a buffer
//! through a pooled staging buffer.

use crate::error::{Error, Result};
use crate::gpu::context::GpuContext;

impl GpuContext {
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
