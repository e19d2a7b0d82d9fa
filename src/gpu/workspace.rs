//! The typed wrapper of the fused workspace kernel (`shaders/workspace.wgsl`): it streams the
//! sample indices in chunks and reads back only the reductions (and the samples on request).

use bytemuck::{Pod, Zeroable};
use rayon::prelude::*;
use wgpu::util::DeviceExt;

use super::Precision;
use super::buffers::{PARAMS_BYTES, Params, WORKGROUP, read_u32};
use super::context::{GpuContext, Pace};
use super::kernels::GpuChain;
use super::resident::PassTimer;
use super::shaders::{ShaderFile, Shape};
use crate::error::{Error, Result};
use crate::kinematics::reach::{Grid, Plan, Reduction, sum_scale};

/// The `Workspace` uniform of the kernel.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct WsParams {
    pub(crate) origin: [f32; 3],
    pub(crate) voxel: f32,
    pub(crate) dims: [u32; 3],
    pub(crate) offset: u32,
    pub(crate) seed: u32,
    pub(crate) sampler: u32,
    pub(crate) hist_bins: u32,
    /// 1: write each sample's row to the output (`--save-samples`).
    pub(crate) save_samples: u32,
    pub(crate) hist_max: f32,
    pub(crate) sigma_threshold: f32,
    pub(crate) sum_scale: f32,
    pub(crate) pad: f32,
    /// The capability map's fields (`shaders/workspace.wgsl`).
    pub(crate) map: MapParams,
}
const _: () = assert!(std::mem::size_of::<WsParams>() == 112);

/// The capability map's part of the `Workspace` uniform.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable, Default)]
pub(crate) struct MapParams {
    pub nside: u32,
    pub rolls: u32,
    pub capacity: u32,
    pub words: u32,
    pub sweep: u32,
    pub sweep_coordinate: u32,
    pub sweep_gain: f32,
    pub sweep_lower: f32,
    pub sweep_upper: f32,
    pub frames_at: u32,
    pub pad: [u32; 2],
}

const VOXEL_FIELDS: usize = 5;

/// The host's bytes per voxel of a GPU study's grid: the read-back of the device's voxels, and
/// the reduction they become.
pub const HOST_BYTES_PER_VOXEL: usize = VOXEL_FIELDS * 4 + Reduction::BYTES_PER_VOXEL;
const STAT_HIST: usize = 16;

/// Inverse of the kernel's `ordered`.
fn unordered(u: u32) -> f64 {
    f64::from(if u & 0x8000_0000 != 0 { f32::from_bits(u ^ 0x8000_0000) } else { f32::from_bits(!u) })
}

pub(crate) struct Request<'a> {
    pub grid: &'a Grid,
    pub plan: &'a Plan,
    /// The first sample index, and how many from it (a shard's range, or the whole study).
    pub first: u64,
    pub samples: u64,
    pub hist_bins: usize,
    pub hist_max: f64,
    pub sigma_threshold: f64,
    pub save_samples: bool,
    pub checkpoints: [u64; 3],
}

/// One field of every voxel of the grid `v`.
fn field<T: Send>(v: &[u32], get: impl Fn(&[u32]) -> T + Sync + Send) -> Vec<T> {
    v.par_chunks_exact(VOXEL_FIELDS).map(get).collect()
}

/// The fewest samples a paced dispatch of the workspace kernel takes ([`Pace`]).
const PACE_FLOOR: u64 = 16_384;

/// The most dispatches of one [`reduce`] that its timestamp queries time (two a pass, of the 4096
/// of a query set): on a slow adapter a long study's dispatches are at least its samples over
/// this (but at most [`MAX_CHUNK`]: a study of more than 2³¹ samples goes untimed).
const MAX_PASSES: u64 = 2000;

/// The most samples of one dispatch.
const MAX_CHUNK: usize = 1 << 20;

/// What [`reduce`] gives back.
pub(crate) struct Reduced {
    pub reduction: Reduction,
    pub samples: Option<Vec<f64>>,
    /// The dispatches' own time, by timestamp queries where the adapter has them.
    pub kernel_s: Option<f64>,
}

/// Runs the study's samples through the fused kernel.
pub(crate) fn reduce(
    ctx: &GpuContext,
    chain: &GpuChain,
    req: &Request,
    mut progress: impl FnMut(u64) -> Result<()>,
) -> Result<Reduced> {
    if chain.precision() != Precision::F32 {
        return Err(Error::KernelLimit {
            kernel: "the workspace kernel",
            message: "it runs in f32 only".into(),
        });
    }
    let dof = chain.chain().dof();
    if dof > 32 {
        return Err(Error::KernelLimit {
            kernel: "the workspace kernel",
            message: format!("it takes chains of up to 32 joints, not {dof}"),
        });
    }
    let shape = Shape { dof: dof as u32, coupling: chain.constants().coupling, ..Shape::default() };
    let pipeline = ctx.pipeline(ShaderFile::Workspace, "workspace", Precision::F32, &shape)?;
    let grid = req.grid;
    let voxel_bytes = (grid.len() * VOXEL_FIELDS * 4) as u64;
    let limit = ctx.binding_bytes();
    if voxel_bytes > limit {
        return Err(Error::parameter(
            "voxel",
            grid.voxel,
            format!(
                "the grid of {} voxels needs {} MiB on the device, more than its {} MiB per buffer; use larger voxels",
                grid.len(),
                voxel_bytes >> 20,
                limit >> 20
            ),
        ));
    }
    use wgpu::BufferUsages as U;
    let device = &ctx.device;
    let init = |label, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
    };
    // From the pool, so cleared first (the queue runs it before the dispatches).
    let voxels = ctx.take_buffer("voxels", U::STORAGE | U::COPY_SRC | U::COPY_DST, voxel_bytes);
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.clear_buffer(&voxels, 0, Some(voxel_bytes));
    ctx.queue.submit([encoder.finish()]);
    let mut stats0 = vec![0u32; STAT_HIST + req.hist_bins];
    for i in [0, 1, 2, 6] {
        stats0[i] = u32::MAX;
    }
    let stats = init("stats", bytemuck::cast_slice(&stats0), U::STORAGE | U::COPY_SRC);
    let mut directions: Vec<u32> = req.plan.directions.iter().flatten().copied().collect();
    directions.resize(directions.len().max(32), 0);
    let directions = init("directions", bytemuck::cast_slice(&directions), U::STORAGE);
    let limits: Vec<f32> = req.plan.limits.iter().flat_map(|l| [l.lower as f32, l.upper as f32]).collect();
    let limits = init("limits", bytemuck::cast_slice(&limits), U::STORAGE);
    let snapshots = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("occupied snapshots"),
        size: 16,
        usage: U::COPY_DST | U::COPY_SRC,
        mapped_at_creation: false,
    });
    let params = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("params"),
        size: PARAMS_BYTES,
        usage: U::UNIFORM | U::COPY_DST,
        mapped_at_creation: false,
    });
    let ws = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("workspace"),
        size: std::mem::size_of::<WsParams>() as u64,
        usage: U::UNIFORM | U::COPY_DST,
        mapped_at_creation: false,
    });

    let stride = dof + 14;
    let max_chunk = MAX_CHUNK.min(if req.save_samples { ctx.chunk_items(stride * 4) } else { usize::MAX });
    let samples_out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("samples"),
        size: if req.save_samples { (max_chunk.min(req.samples as usize) * stride * 4) as u64 } else { 16 },
        usage: U::STORAGE | U::COPY_SRC,
        mapped_at_creation: false,
    });
    let staging = req.save_samples.then(|| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("samples read-back"),
            size: samples_out.size(),
            usage: U::MAP_READ | U::COPY_DST,
            mapped_at_creation: false,
        })
    });
    let group0 = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("workspace group 0"),
        layout: &ctx.layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: chain.constants().buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: ctx.dummy.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: samples_out.as_entire_binding() },
        ],
    });
    let group1 = ctx.group1("workspace group 1", [&ws, &directions, &limits, &voxels, &stats]);

    let mut saved = req.save_samples.then(|| Vec::with_capacity(req.samples as usize * stride));
    // The dispatches: at most `max_chunk` samples each, paced to a tenth of a second or so
    // ([`Pace`]: the host hears of progress between them), none across a checkpoint. The timer
    // has a pass for each of the most dispatches there can be, at the pace's floor.
    let floor = req.samples.div_ceil(MAX_PASSES).max(PACE_FLOOR).min(max_chunk as u64);
    let most = req.samples.div_ceil(floor.max(1)) + req.checkpoints.len() as u64;
    let mut timer = if most <= MAX_PASSES + req.checkpoints.len() as u64 {
        PassTimer::new(ctx, most as u32)
    } else {
        None
    };
    let mut pace = Pace::new(floor, max_chunk as u64);
    let mut d = 0u32;
    let mut done = req.first;
    for (k, &stop) in req.checkpoints.iter().enumerate() {
        while done < stop {
            let count = pace.next(stop - done) as usize;
            let started = std::time::Instant::now();
            let p = Params::chunk(done as usize, count);
            let w = WsParams {
                origin: grid.origin.map(|x| x as f32),
                voxel: grid.voxel as f32,
                dims: grid.dims.map(|d| d as u32),
                offset: done as u32,
                seed: req.plan.seed,
                sampler: req.plan.sampler.code(),
                hist_bins: req.hist_bins as u32,
                save_samples: u32::from(req.save_samples),
                hist_max: req.hist_max as f32,
                sigma_threshold: req.sigma_threshold as f32,
                sum_scale: sum_scale(req.hist_max) as f32,
                pad: 0.0,
                map: MapParams::default(),
            };
            ctx.queue.write_buffer(&params, 0, bytemuck::bytes_of(&p));
            ctx.queue.write_buffer(&ws, 0, bytemuck::bytes_of(&w));
            let mut encoder =
                device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("workspace") });
            {
                let timestamp_writes = timer.as_ref().map(|t| t.writes(d));
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("workspace"),
                    timestamp_writes,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &group0, &[]);
                pass.set_bind_group(1, &group1, &[]);
                pass.dispatch_workgroups(count.div_ceil(WORKGROUP) as u32, 1, 1);
            }
            let end = done + count as u64;
            if end == stop {
                encoder.copy_buffer_to_buffer(&stats, 9 * 4, &snapshots, (4 * k) as u64, 4);
            }
            let bytes = (count * stride * 4) as u64;
            if let Some(staging) = &staging {
                encoder.copy_buffer_to_buffer(&samples_out, 0, staging, 0, bytes);
            }
            let submission = ctx.queue.submit([encoder.finish()]);
            ctx.wait(Some(submission))?;
            if let (Some(staging), Some(out)) = (&staging, saved.as_mut()) {
                ctx.map_read(staging.slice(..bytes))?;
                {
                    let view =
                        staging.slice(..bytes).get_mapped_range().map_err(|e| Error::Gpu(e.to_string()))?;
                    out.extend(bytemuck::cast_slice::<u8, f32>(&view).iter().map(|&x| f64::from(x)));
                }
                staging.unmap();
            }
            pace.took(count as u64, started.elapsed());
            (done, d) = (end, d + 1);
            progress(end)?;
        }
    }
    if let Some(t) = timer.as_mut() {
        t.truncate(d);
    }

    let kernel_s = match &timer {
        None => None,
        Some(t) => {
            let mut encoder = device.create_command_encoder(&Default::default());
            t.resolve(&mut encoder);
            ctx.queue.submit([encoder.finish()]);
            Some(t.total(ctx)?.as_secs_f64())
        }
    };
    let s = read_u32(ctx, &stats, stats.size(), <[u32]>::to_vec)?;
    let snaps = read_u32(ctx, &snapshots, snapshots.size(), <[u32]>::to_vec)?;
    let f = |u: u32| f64::from(f32::from_bits(u));
    // The four fields, each decoded on every core straight from the mapped grid.
    let fields = read_u32(ctx, &voxels, voxel_bytes, |v| {
        rayon::join(
            || rayon::join(|| field(v, |c| u64::from(c[0])), || field(v, |c| f(c[1]))),
            || {
                rayon::join(
                    || field(v, |c| (u64::from(c[3]) << 32) | u64::from(c[2])),
                    || field(v, |c| f(c[4])),
                )
            },
        )
    });
    ctx.give_back([voxels]);
    let ((counts, max_manipulability), (sum_fixed, max_inverse_condition)) = fields?;
    let red = Reduction {
        refined: vec![0; counts.len()],
        counts,
        max_manipulability,
        sum_fixed,
        sum_scale: sum_scale(req.hist_max),
        max_inverse_condition,
        histogram: s[STAT_HIST..].iter().map(|&c| u64::from(c)).collect(),
        hist_max: req.hist_max,
        bbox_min: [unordered(s[0]), unordered(s[1]), unordered(s[2])],
        bbox_max: [unordered(s[3]), unordered(s[4]), unordered(s[5])],
        reach_min: unordered(s[6]),
        reach_max: unordered(s[7]),
        near_singular: u64::from(s[8]),
        outside: u64::from(s[10]),
        occupied_at: req.checkpoints.iter().zip(&snaps).map(|(&n, &o)| (n, u64::from(o))).collect(),
    };
    Ok(Reduced { reduction: red, samples: saved, kernel_s })
}

#[cfg(test)]
mod tests {
    use std::mem::offset_of;

    use super::{MapParams, WsParams};
    use crate::gpu::buffers::layout_tests::wgsl_struct;
    use crate::gpu::shaders::ShaderFile;

    /// `WsParams` (with its `MapParams`) against `struct Workspace` of shaders/workspace.wgsl.
    #[test]
    fn workspace_uniform_matches_the_wgsl() {
        let (members, span) = wgsl_struct(ShaderFile::Workspace, "Workspace");
        assert_eq!(span as usize, std::mem::size_of::<WsParams>());
        let map = offset_of!(WsParams, map);
        let host = [
            ("origin", offset_of!(WsParams, origin)),
            ("voxel", offset_of!(WsParams, voxel)),
            ("dims", offset_of!(WsParams, dims)),
            ("offset", offset_of!(WsParams, offset)),
            ("seed", offset_of!(WsParams, seed)),
            ("sampler", offset_of!(WsParams, sampler)),
            ("hist_bins", offset_of!(WsParams, hist_bins)),
            ("save_samples", offset_of!(WsParams, save_samples)),
            ("hist_max", offset_of!(WsParams, hist_max)),
            ("sigma_threshold", offset_of!(WsParams, sigma_threshold)),
            ("sum_scale", offset_of!(WsParams, sum_scale)),
            ("pad", offset_of!(WsParams, pad)),
            ("nside", map + offset_of!(MapParams, nside)),
            ("rolls", map + offset_of!(MapParams, rolls)),
            ("capacity", map + offset_of!(MapParams, capacity)),
            ("words", map + offset_of!(MapParams, words)),
            ("sweep", map + offset_of!(MapParams, sweep)),
            ("sweep_coordinate", map + offset_of!(MapParams, sweep_coordinate)),
            ("sweep_gain", map + offset_of!(MapParams, sweep_gain)),
            ("sweep_lower", map + offset_of!(MapParams, sweep_lower)),
            ("sweep_upper", map + offset_of!(MapParams, sweep_upper)),
            ("frames_at", map + offset_of!(MapParams, frames_at)),
            ("pad1", map + offset_of!(MapParams, pad)),
            ("pad2", map + offset_of!(MapParams, pad) + 4),
        ];
        let host: Vec<(String, u32)> = host.iter().map(|&(n, o)| (n.to_string(), o as u32)).collect();
        assert_eq!(members, host);
    }
}
