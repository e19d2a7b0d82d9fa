//! A kernel's constants on the host and on the device: [`HostStruct`], the f64 image of a WGSL
//! uniform struct, with [`PackedPose`] its poses, and [`Constants`], that struct uploaded once.

use bytemuck::{Pod, Zeroable};

use crate::error::{Error, Result};
use crate::gpu::Precision;
use crate::gpu::context::GpuContext;
use crate::layout::pose_to_flat;

use super::convert::write_scalars;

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
    pub coupling: Option<crate::gpu::shaders::CouplingMap>,
    /// The same constants as WGSL, for pipelines built for this chain alone (`Shape::baked`).
    pub baked: Option<std::sync::Arc<str>>,
    /// A tree's sizes, which the pipeline is built for too (`Shape::tree`).
    pub tree: Option<crate::gpu::shaders::TreeSizes>,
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
        Ok(Self { buffer, coupling: None, baked: None, tree: None })
    }
}

#[cfg(test)]
mod tests {
    use super::PackedPose;
    use crate::gpu::buffers::layout_tests::{assert_matches, host_members};
    use crate::gpu::shaders::{ShaderFile, Shape};

    #[test]
    fn packed_pose_matches_io_wgsl() {
        let shape = Shape { dof: 7, ..Shape::default() };
        let host = host_members!(PackedPose; rows);
        assert_matches(ShaderFile::Fk, &shape, "PackedPose", &host, std::mem::size_of::<PackedPose>());
    }
}
