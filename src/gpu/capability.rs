//! The typed wrapper of the capability-map kernel (`capability` in `shaders/workspace.wgsl`):
//! it streams sample indices in chunks, the bitsets OR-ed on the device into a hash table
//! sparse over the reached voxels, and reads the map back when the study asks for it.

use wgpu::util::DeviceExt;

use super::Precision;
use super::buffers::{PARAMS_BYTES, Params, WORKGROUP, read_u32};
use super::context::{GpuContext, Pace};
use super::kernels::GpuChain;
use super::shaders::{ShaderFile, Shape};
use super::workspace::{MapParams, WsParams};
use crate::error::{Error, Result};
use crate::kinematics::capability::{CapabilityMap, Orientations, RollSweep};
use crate::kinematics::reach::{Grid, Plan};

/// The most samples per dispatch, and the fewest (the dispatches are paced between, [`Pace`]).
const CHUNK: u64 = 1 << 20;
const PACE_FLOOR: u64 = 16_384;

/// A map being built on the device.
pub(crate) struct GpuMap<'a> {
    ctx: &'a GpuContext,
    pipeline: std::sync::Arc<wgpu::ComputePipeline>,
    group0: wgpu::BindGroup,
    group1: wgpu::BindGroup,
    params: wgpu::Buffer,
    uniform: wgpu::Buffer,
    table: wgpu::Buffer,
    stats: wgpu::Buffer,
    base: WsParams,
    grid: Grid,
    orientations: Orientations,
    capacity: u32,
    table_bytes: u64,
    pace: Pace,
}

impl<'a> GpuMap<'a> {
    /// Uploads the sampling plan and the pixel frames, and sizes the hash table: a slot for
    /// every voxel of the grid where that fits one buffer binding, else as many as fit (the
    /// reached voxels are a fraction of the grid's cube).
    pub(crate) fn new(
        ctx: &'a GpuContext,
        chain: &GpuChain,
        grid: &Grid,
        plan: &Plan,
        orientations: &Orientations,
        sweep: Option<RollSweep>,
    ) -> Result<Self> {
        let dof = chain.chain().dof();
        if chain.precision() != Precision::F32 || dof > 32 {
            return Err(Error::KernelLimit {
                kernel: "the capability kernel",
                message: format!("it runs in f32 on chains of up to 32 joints ({dof} here)"),
            });
        }
        let shape = Shape { dof: dof as u32, coupling: chain.constants().coupling, ..Shape::default() };
        let pipeline = ctx.pipeline(ShaderFile::Workspace, "capability", Precision::F32, &shape)?;
        let words = orientations.words() as u64;
        let limit = ctx.binding_bytes();
        // Per slot: its key, its count and its words.
        let fits = limit / 4 / (words + 2);
        let capacity = (grid.len() as u64).min(fits).min(u64::from(u32::MAX - 1)) as u32;
        if capacity == 0 {
            return Err(Error::parameter(
                "orientations",
                format!("{}x{}", orientations.directions(), orientations.rolls()),
                "one voxel's bitset does not fit the adapter's buffer binding",
            ));
        }
        use wgpu::BufferUsages as U;
        let device = &ctx.device;
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let table_bytes = u64::from(capacity) * (words + 2) * 4;
        let table = ctx.take_buffer("capability table", U::STORAGE | U::COPY_SRC | U::COPY_DST, table_bytes);
        let stats = init("capability stats", bytemuck::cast_slice(&[0u32; 4]), U::STORAGE | U::COPY_SRC);
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.clear_buffer(&table, 0, Some(table_bytes));
        ctx.queue.submit([encoder.finish()]);
        let mut directions: Vec<u32> = plan.directions.iter().flatten().copied().collect();
        directions.resize(directions.len().max(32), 0);
        let directions = init("directions", bytemuck::cast_slice(&directions), U::STORAGE);
        let mut limits: Vec<f32> =
            plan.limits.iter().flat_map(|l| [l.lower as f32, l.upper as f32]).collect();
        let frames_at = limits.len() as u32;
        limits.extend(orientations.frames().iter().map(|&x| x as f32));
        let limits = init("limits and pixel frames", bytemuck::cast_slice(&limits), U::STORAGE);
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: PARAMS_BYTES,
            usage: U::UNIFORM | U::COPY_DST,
            mapped_at_creation: false,
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("capability"),
            size: std::mem::size_of::<WsParams>() as u64,
            usage: U::UNIFORM | U::COPY_DST,
            mapped_at_creation: false,
        });
        // The kernel writes no per-sample output; the layout's output binding gets a stub.
        let no_output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("no output"),
            size: 16,
            usage: U::STORAGE,
            mapped_at_creation: false,
        });
        let group0 = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("capability group 0"),
            layout: &ctx.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: chain.constants().buffer.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: ctx.dummy.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: no_output.as_entire_binding() },
            ],
        });
        let group1 = ctx.group1("capability group 1", [&uniform, &directions, &limits, &table, &stats]);
        let sweep_of = |f: fn(&RollSweep) -> f32| sweep.as_ref().map_or(0.0, f);
        let base = WsParams {
            origin: grid.origin.map(|x| x as f32),
            voxel: grid.voxel as f32,
            dims: grid.dims.map(|d| d as u32),
            offset: 0,
            seed: plan.seed,
            sampler: plan.sampler.code(),
            hist_bins: 0,
            save_samples: 0,
            hist_max: 0.0,
            sigma_threshold: 0.0,
            sum_scale: 0.0,
            pad: 0.0,
            map: MapParams {
                nside: orientations.nside(),
                rolls: orientations.rolls(),
                capacity,
                words: words as u32,
                sweep: u32::from(sweep.is_some()),
                sweep_coordinate: sweep.map_or(0, |s| s.coordinate as u32),
                sweep_gain: sweep_of(|s| s.gain as f32),
                sweep_lower: sweep_of(|s| s.lower as f32),
                sweep_upper: sweep_of(|s| s.upper as f32),
                frames_at,
                pad: [0; 2],
            },
        };
        Ok(Self {
            ctx,
            pipeline,
            group0,
            group1,
            params,
            uniform,
            table,
            stats,
            base,
            grid: *grid,
            orientations: orientations.clone(),
            capacity,
            table_bytes,
            pace: Pace::new(PACE_FLOOR, CHUNK),
        })
    }

    /// Adds samples `from..to`, in dispatches of at most [`CHUNK`] paced to a tenth of a second
    /// or so ([`Pace`]); `progress` hears of each, and an error from it stops the map there.
    pub(crate) fn advance(
        &mut self,
        from: u64,
        to: u64,
        progress: &mut dyn FnMut(u64) -> Result<()>,
    ) -> Result<()> {
        let ctx = self.ctx;
        let mut done = from;
        while done < to {
            let count = self.pace.next(to - done);
            let started = std::time::Instant::now();
            let p = Params::chunk(done as usize, count as usize);
            let w = WsParams { offset: done as u32, ..self.base };
            ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
            ctx.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&w));
            ctx.dispatch_two_groups(
                "capability",
                &self.pipeline,
                [&self.group0, &self.group1],
                (count as usize).div_ceil(WORKGROUP) as u32,
            )?;
            self.pace.took(count, started.elapsed());
            done += count;
            progress(done)?;
        }
        Ok(())
    }

    /// The map so far, read back; an error where the table ran out of slots.
    pub(crate) fn read(&self) -> Result<CapabilityMap> {
        let stats = read_u32(self.ctx, &self.stats, 16, <[u32]>::to_vec)?;
        if stats[1] > 0 {
            return Err(Error::parameter(
                "voxel",
                self.grid.voxel,
                format!(
                    "the map reached more voxels than the device's table of {} slots holds (or crowded it past 1024 probes): use larger voxels or fewer orientation cells",
                    self.capacity
                ),
            ));
        }
        let words = self.orientations.words();
        let capacity = self.capacity as usize;
        let (voxels, counts, bits) = read_u32(self.ctx, &self.table, self.table_bytes, |t| {
            let (keys, slots) = t.split_at(capacity);
            let (mut voxels, mut counts, mut bits) = (Vec::new(), Vec::new(), Vec::new());
            for (h, &key) in keys.iter().enumerate().filter(|(_, k)| **k != 0) {
                let slot = &slots[h * (words + 1)..(h + 1) * (words + 1)];
                voxels.push(key - 1);
                counts.push(u64::from(slot[0]));
                bits.extend_from_slice(&slot[1..]);
            }
            (voxels, counts, bits)
        })?;
        let mut map =
            CapabilityMap::from_parts(self.grid, self.orientations.clone(), &voxels, &bits, &counts)?;
        map.outside = u64::from(stats[0]);
        Ok(map)
    }
}

impl Drop for GpuMap<'_> {
    fn drop(&mut self) {
        let table = std::mem::replace(&mut self.table, self.ctx.dummy.clone());
        self.ctx.give_back([table]);
    }
}
