//! The texel path: a kernel's input as a texture, for adapters whose texel fetches beat their
//! storage loads (`GpuContext::input_texels`), pooled by the context as buffers are.

use crate::gpu::context::GpuContext;
use crate::gpu::shaders::TEXELS_WIDE;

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
