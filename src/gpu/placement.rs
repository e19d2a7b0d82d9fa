//! Base placement on the GPU (`shaders/placement.wgsl`): the map's lookup tables and the tasks
//! uploaded once, then one invocation per candidate base, in dispatches of at most a million
//! candidates. The fast path's `fast::placement` is its twin.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use super::Precision;
use super::buffers::{PARAMS_BYTES, Params, WORKGROUP, read_u32};
use super::context::GpuContext;
use super::shaders::{ShaderFile, Shape};
use crate::error::{Error, Result};
use crate::kinematics::capability::CapabilityMap;
use crate::kinematics::capability::placement::Tally;
use crate::lie::Pose;

/// `Placement` of shaders/placement.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct PlaceParams {
    pub origin: [f32; 3],
    pub voxel: f32,
    pub dims: [u32; 3],
    pub tasks: u32,
    pub nside: u32,
    pub rolls: u32,
    pub words: u32,
    pub bits_at: u32,
    pub reached_at: u32,
    pub tasks_at: u32,
    pub pad0: u32,
    pub pad1: u32,
}
const _: () = assert!(std::mem::size_of::<PlaceParams>() == 64);

/// Candidates per dispatch, at most.
const CHUNK: usize = 1 << 20;

/// A map and its tasks on the device.
pub(crate) struct GpuPlacement<'a> {
    ctx: &'a GpuContext,
    pipeline: std::sync::Arc<wgpu::ComputePipeline>,
    group1: wgpu::BindGroup,
    params: wgpu::Buffer,
    no_output: wgpu::Buffer,
    tallies: wgpu::Buffer,
}

impl<'a> GpuPlacement<'a> {
    /// Uploads the map's tables (a slot per grid voxel, the slots' bitsets and reached cells),
    /// the pixel frames and the tasks; an error where they do not fit a buffer binding.
    pub(crate) fn new(ctx: &'a GpuContext, map: &CapabilityMap, tasks: &[Pose]) -> Result<Self> {
        let pipeline = ctx.pipeline(ShaderFile::Placement, "placement", Precision::F32, &Shape::default())?;
        let lookup = crate::fast::placement::Lookup::new(map);
        let (slot, bits) = map.slots();
        let mut tables: Vec<u32> = Vec::with_capacity(slot.len() + bits.len() + lookup.reached_cells().len());
        tables.extend_from_slice(slot);
        let bits_at = tables.len();
        tables.extend_from_slice(bits);
        let reached_at = tables.len();
        tables.extend_from_slice(lookup.reached_cells());
        tables.push(0); // never empty
        let o = &map.orientations;
        let mut floats: Vec<f32> = o.frames().iter().map(|&x| x as f32).collect();
        let tasks_at = floats.len();
        floats.extend(tasks.iter().flat_map(crate::fast::placement::flat));
        let limit = ctx.binding_bytes();
        for (what, bytes) in [("the map's tables", tables.len() * 4), ("the tasks", floats.len() * 4)] {
            if bytes as u64 > limit || u32::try_from(bytes / 4).is_err() {
                return Err(Error::KernelLimit {
                    kernel: "the placement kernel",
                    message: format!(
                        "{what} take {bytes} bytes, past the adapter's {limit}-byte buffer binding: use a coarser map or fewer tasks"
                    ),
                });
            }
        }
        let g = &map.grid;
        let uniform = PlaceParams {
            origin: g.origin.map(|x| x as f32),
            voxel: g.voxel as f32,
            dims: g.dims.map(|d| d as u32),
            tasks: tasks.len() as u32,
            nside: o.nside(),
            rolls: o.rolls(),
            words: o.words() as u32,
            bits_at: bits_at as u32,
            reached_at: reached_at as u32,
            tasks_at: tasks_at as u32,
            pad0: 0,
            pad1: 0,
        };
        use wgpu::BufferUsages as U;
        let device = &ctx.device;
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let uniform = init("placement", bytemuck::bytes_of(&uniform), U::UNIFORM);
        let tables = init("placement tables", bytemuck::cast_slice(&tables), U::STORAGE);
        let floats = init("pixel frames and tasks", bytemuck::cast_slice(&floats), U::STORAGE);
        let tallies = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tallies"),
            size: (CHUNK * 4 * 4) as u64,
            usage: U::STORAGE | U::COPY_SRC,
            mapped_at_creation: false,
        });
        let stub = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage: U::STORAGE,
                mapped_at_creation: false,
            })
        };
        let (no_output, no_stats) = (stub("no output"), stub("no stats"));
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: PARAMS_BYTES,
            usage: U::UNIFORM | U::COPY_DST,
            mapped_at_creation: false,
        });
        let group1 = ctx.group1("placement group 1", [&uniform, &tables, &floats, &tallies, &no_stats]);
        Ok(Self { ctx, pipeline, group1, params, no_output, tallies })
    }

    /// The tallies of the tasks from each of `bases`.
    pub(crate) fn tallies(&self, bases: &[Pose]) -> Result<Vec<Tally>> {
        let (ctx, device) = (self.ctx, &self.ctx.device);
        let mut out = Vec::with_capacity(bases.len());
        for chunk in bases.chunks(CHUNK) {
            let flat: Vec<f32> = chunk.iter().flat_map(crate::fast::placement::flat).collect();
            let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("bases"),
                contents: bytemuck::cast_slice(&flat),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let group0 = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("placement group 0"),
                layout: &ctx.layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: ctx.dummy.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: input.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 3, resource: self.no_output.as_entire_binding() },
                ],
            });
            ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&Params::chunk(0, chunk.len())));
            ctx.dispatch_two_groups(
                "placement",
                &self.pipeline,
                [&group0, &self.group1],
                chunk.len().div_ceil(WORKGROUP) as u32,
            )?;
            let bytes = (chunk.len() * 16) as u64;
            read_u32(ctx, &self.tallies, bytes, |t| {
                out.extend(t.chunks_exact(4).map(|c| Tally {
                    reached: c[0],
                    cells: u64::from(c[1]) | u64::from(c[2]) << 32,
                    fewest: c[3],
                }))
            })?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::buffers::layout_tests::{host_members, wgsl_struct};
    use super::super::shaders::ShaderFile;
    use super::PlaceParams;

    /// `PlaceParams` against `struct Placement` of shaders/placement.wgsl, member by member.
    #[test]
    fn place_params_match_placement_wgsl() {
        let (members, span) = wgsl_struct(ShaderFile::Placement, "Placement");
        assert_eq!(span as usize, std::mem::size_of::<PlaceParams>());
        let host = host_members!(PlaceParams; origin, voxel, dims, tasks, nside, rolls, words, bits_at, reached_at, tasks_at, pad0, pad1);
        let host: Vec<(String, u32)> = host.into_iter().map(|(n, o)| (n.to_string(), o as u32)).collect();
        assert_eq!(members, host);
    }
}
