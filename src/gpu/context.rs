//! Adapter choice, the device, the pipeline cache and the error slot.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::Precision;
use super::shaders::{self, ShaderFile, Shape};
use crate::error::{Error, Result};

/// How to choose an adapter. [`GpuOptions::from_env`] reads `WGPU_ADAPTER_NAME` and
/// `WGPU_POWER_PREF`; `WGPU_BACKEND` is always honoured when adapters are enumerated.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// A case-insensitive part of the adapter's name.
    pub adapter: Option<String>,
    /// Choose a software (CPU) adapter, such as lavapipe.
    pub fallback: bool,
    pub power: Option<wgpu::PowerPreference>,
}

impl GpuOptions {
    pub fn from_env() -> Self {
        Self {
            adapter: std::env::var("WGPU_ADAPTER_NAME").ok().filter(|s| !s.is_empty()),
            fallback: false,
            power: wgpu::PowerPreference::from_env(),
        }
    }
}

/// One adapter, as `screwbatch info --adapters` lists it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AdapterReport {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    pub shader_f64: bool,
    pub timestamp_query: bool,
    /// Whether the f32 kernels read and write their vec4 rows as pairs of u64, and the dynamics
    /// read each aligned pair of input scalars as one (`shaders::source_for`): on a CPU adapter
    /// with 64-bit integers (lavapipe), which loads and stores lane by lane, one loop over the
    /// lanes per component. Where the adapter reads texels too ([`Self::texel_loads`]), the
    /// inputs come from those and only the outputs are paired.
    pub u64_pairs: bool,
    /// Whether the f32 kernels that read rows of joint values (FK, the Jacobian, the dynamics)
    /// read them as texels of a texture instead of from a storage buffer
    /// (`shaders::source_for`): on llvmpipe before Mesa 25, whose texel fetches are gathers
    /// where its storage loads go lane by lane (`context::texel_loads`).
    pub texel_loads: bool,
    pub max_storage_buffer_binding_size: u64,
    pub max_uniform_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_compute_workgroups_per_dimension: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub max_texture_dimension_2d: u32,
}

impl AdapterReport {
    /// The most bytes one storage binding may hold: within the binding and the buffer limits.
    pub fn max_binding_bytes(&self) -> u64 {
        self.max_storage_buffer_binding_size.min(self.max_buffer_size)
    }

    fn of(adapter: &wgpu::Adapter) -> Self {
        let info = adapter.get_info();
        let limits = adapter.limits();
        let features = adapter.features();
        let (u64_pairs, texel_loads) = (u64_pairs(&info, features), texel_loads(&info));
        Self {
            name: info.name,
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: format!("{} {}", info.driver, info.driver_info).trim().to_string(),
            shader_f64: features.contains(wgpu::Features::SHADER_F64),
            timestamp_query: features.contains(wgpu::Features::TIMESTAMP_QUERY),
            u64_pairs,
            texel_loads,
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_uniform_buffer_binding_size: limits.max_uniform_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
            max_texture_dimension_2d: limits.max_texture_dimension_2d,
        }
    }

    /// One line for humans. The driver is in it: two Mesas give their lavapipe the same name
    /// (`llvmpipe (LLVM 15.0.6, 256 bits)`), and ran the same kernels up to 2x apart.
    pub fn line(&self) -> String {
        let yes = |b: bool| if b { "yes" } else { "no" };
        format!(
            "{} ({}, {}; {}) f64: {}, timestamps: {}, u64 pairs: {}, texel loads: {}, max storage binding {} MiB, max workgroups/dim {}",
            self.name,
            self.backend,
            self.device_type,
            self.driver,
            yes(self.shader_f64),
            yes(self.timestamp_query),
            yes(self.u64_pairs),
            yes(self.texel_loads),
            self.max_storage_buffer_binding_size >> 20,
            self.max_compute_workgroups_per_dimension
        )
    }
}

/// Whether kernels on this adapter read and write their f32 rows as u64 pairs. Lavapipe (Mesa
/// 22.3) loads and stores each component of each lane in turn, about ten instructions apiece, and
/// a pair of f32 in one u64 halves those loops: the Panda's Jacobian ran 7–13% faster at 1e5–1e6
/// with its stores paired, FK 1.4–1.5x with its loads paired too, and RNEA 1.4x with its scalar
/// rows read as pairs (BENCHMARKS.md).
/// A real GPU moves a vec4 in one instruction and would gain nothing: the pairs are for CPU
/// adapters only. The u64 holds the two f32 in memory order only on a little-endian host.
fn u64_pairs(info: &wgpu::AdapterInfo, features: wgpu::Features) -> bool {
    info.device_type == wgpu::DeviceType::Cpu
        && features.contains(wgpu::Features::SHADER_INT64)
        && cfg!(target_endian = "little")
}

/// Whether kernels on this adapter read their f32 rows of joint values as texels: on a CPU
/// adapter of Mesa before 25. Mesa 22.3's llvmpipe loads a storage buffer one component of one
/// lane at a time, each through memory, where a texel fetch is a gather for all lanes at once:
/// on the Panda, kernel-only, FK ran 1.8–1.9x, the Jacobian 1.4x, RNEA 2.0x, CRBA 1.3x and ABA
/// 1.6x with their rows read as texels (Vulkan; on GL's llvmpipe 1.7–3.2x). Mesa 25.0 loads
/// storage well enough that texels lost there, 0–15% (RNEA the most; BENCHMARKS.md: the log's
/// entry on rows read as texels on Mesa 22.3); the Mesas between were not measured. A real GPU
/// reads storage at full speed.
fn texel_loads(info: &wgpu::AdapterInfo) -> bool {
    info.device_type == wgpu::DeviceType::Cpu && mesa_major(&info.driver_info).is_some_and(|v| v < 25)
}

/// The major version of a Mesa driver from its driver line ("Mesa 22.3.6 (LLVM 15.0.6)" on
/// Vulkan, "4.5 (Core Profile) Mesa 22.3.6" on GL), or `None` for another driver.
fn mesa_major(driver_info: &str) -> Option<u32> {
    let (_, after) = driver_info.split_once("Mesa ")?;
    after.split('.').next()?.parse().ok()
}

/// Pipelines built for one chain (`Shape::baked`) kept at most, all chains together: those of a
/// few chains in both precisions (the Panda's are 5 entry points a precision). Reaching it drops
/// them all; each is built again when next asked for.
const BAKED_PIPELINES_KEPT: usize = 64;

/// What a cached pipeline was built from: equal keys, the same WGSL and the same layout.
#[derive(PartialEq, Eq, Hash)]
struct PipelineKey {
    file: ShaderFile,
    entry: &'static str,
    precision: Precision,
    shape: Shape,
    /// Built with its f32 rows loaded and stored as u64 pairs ([`GpuContext::set_u64_pairs`]).
    u64_pairs: bool,
    /// Built to read its input as texels, not from a storage buffer
    /// ([`GpuContext::input_texels`]).
    texel_input: bool,
}

/// The GPU: chosen once, with its pipelines compiled once and its buffers reused.
pub struct GpuContext {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    report: AdapterReport,
    pub(crate) layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// The one layout with the input (binding 2) a texture, for kernels that read texels.
    pub(crate) texel_layout: wgpu::BindGroupLayout,
    texel_pipeline_layout: wgpu::PipelineLayout,
    /// Group 1 of the workspace kernel: its uniform, two tables, voxels and statistics.
    pub(crate) workspace_layout: wgpu::BindGroupLayout,
    workspace_pipeline_layout: wgpu::PipelineLayout,
    pipelines: Mutex<HashMap<PipelineKey, Arc<wgpu::ComputePipeline>>>,
    pub(crate) pool: Mutex<Vec<(wgpu::BufferUsages, wgpu::Buffer)>>,
    /// Input textures for reuse, as `pool` keeps buffers.
    pub(crate) texel_pool: Mutex<Vec<wgpu::Texture>>,
    pub(crate) dummy: wgpu::Buffer,
    /// The first uncaptured error or device loss, reported by the next call.
    failure: Arc<Mutex<Option<Error>>>,
    /// Fill output buffers with NaN before each dispatch, so that unwritten entries show.
    pub(crate) poison_outputs: bool,
    /// Build the f32 kernels with u64-paired loads and stores (the adapter's `u64_pairs` unless
    /// set).
    u64_pairs: bool,
    /// Read the rows of joint values as texels (the adapter's `texel_loads` unless a test
    /// turned it off).
    texel_loads: bool,
    /// A cap on items per chunk (tests use it to exercise streaming on small batches).
    pub(crate) max_chunk_items: Option<usize>,
    /// A cap on the bytes of one storage binding, below the adapter's (tests use it to reach the
    /// limits of large grids and maps on small ones).
    max_binding_bytes: Option<u64>,
}

/// Keeps Mesa's Vulkan layers from printing on a machine without a display, before the first
/// instance exists; [`instance`] calls it, so every program that opens a GPU through the library
/// has it (the command line, the Python package, a Rust program).
///
/// Mesa's implicit layer `VK_LAYER_MESA_device_select` orders the devices by the display
/// server's, and where there is none prints `error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment.` (libwayland's, since wgpu enables the Wayland surface extension on every
/// instance) for each instance: no error of ours, since we choose the adapter ourselves. Where
/// there is no display (`WAYLAND_DISPLAY`, `DISPLAY`) and the user has not asked the layer for a
/// device (`MESA_VK_DEVICE_SELECT`) nor set its switch (`NODEVICE_SELECT`), it is switched off:
/// `NODEVICE_SELECT=1`, the layer's own switch, read by the Vulkan loader at each instance.
///
/// Neither wgpu nor Vulkan offers another way: wgpu's `InstanceFlags` and backend options have
/// no switch for implicit layers, the loader reads the layers' switches (and its own
/// `VK_LOADER_LAYERS_DISABLE`) from the environment only, and wgpu always enables the Wayland
/// surface extension that makes the layer look for a display.
///
/// Setting a variable is unsafe where another thread may read the environment at the same
/// moment through libc (Rust's own readers take std's lock, and are safe). It is done once in
/// the process (a `Once`), before the first instance, so no thread of wgpu's or of the Vulkan
/// loader's exists yet; what remains is a foreign thread of the host program calling `getenv`
/// in that very instant. The command line calls this first thing in `main`, with no other
/// thread; a program that wants no such moment at all sets `NODEVICE_SELECT` itself before it
/// starts threads (then this sets nothing).
pub fn quiet_headless_vulkan() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let set = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
        let chosen = ["WAYLAND_DISPLAY", "DISPLAY", "MESA_VK_DEVICE_SELECT", "NODEVICE_SELECT"];
        if !chosen.iter().any(|k| set(k)) {
            // SAFETY: once, before any Vulkan instance, as above.
            unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
        }
    });
}

fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    quiet_headless_vulkan();
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = backends;
    wgpu::Instance::new(desc)
}

/// The adapters of `WGPU_BACKEND` if it is set; else the native compute APIs (Vulkan, Metal,
/// DX12), and GL only where none of those has an adapter. (An instance is made per try, so
/// that GL's EGL is not even started where Vulkan serves.)
fn enumerate() -> Vec<wgpu::Adapter> {
    let list = |b: wgpu::Backends| pollster::block_on(instance(b).enumerate_adapters(b));
    if let Some(backends) = wgpu::Backends::from_env() {
        return list(backends);
    }
    let primary = list(wgpu::Backends::PRIMARY);
    if !primary.is_empty() {
        return primary;
    }
    list(wgpu::Backends::SECONDARY)
}

impl GpuContext {
    /// Every adapter that wgpu finds on every backend (or those of `WGPU_BACKEND`).
    pub fn adapters() -> Vec<AdapterReport> {
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
        pollster::block_on(instance(backends).enumerate_adapters(backends))
            .iter()
            .map(AdapterReport::of)
            .collect()
    }

    /// Chooses an adapter and opens its device. A real GPU is preferred unless `fallback`.
    pub fn new(options: &GpuOptions) -> Result<Self> {
        Self::open(choose(enumerate(), options)?)
    }

    /// Every adapter, opened, for a study split over them (`--adapters all`): the real GPUs of
    /// the native APIs (Vulkan, Metal, DX12) where there are any (GL would list them again),
    /// else every adapter of every backend (the software ones: lavapipe, and GL's llvmpipe, a
    /// second driver on the same cores). `WGPU_BACKEND` narrows the backends.
    pub fn open_all() -> Result<Vec<Self>> {
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
        let adapters = pollster::block_on(instance(backends).enumerate_adapters(backends));
        let infos: Vec<wgpu::AdapterInfo> = adapters.iter().map(wgpu::Adapter::get_info).collect();
        let chosen = spread_over(&infos);
        if chosen.is_empty() {
            return Err(Error::NoAdapter { detail: String::new() });
        }
        chosen.into_iter().map(|i| Self::open(adapters[i].clone())).collect()
    }

    /// Opens `adapter`'s device, with f64 and timestamps where it has them.
    fn open(adapter: wgpu::Adapter) -> Result<Self> {
        let report = AdapterReport::of(&adapter);
        let mut features = wgpu::Features::empty();
        for f in [wgpu::Features::SHADER_F64, wgpu::Features::TIMESTAMP_QUERY] {
            if adapter.features().contains(f) {
                features |= f;
            }
        }
        if report.u64_pairs {
            features |= wgpu::Features::SHADER_INT64;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("screwbatch"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu(format!("{}: could not open the device: {e}", report.name)))?;

        let failure: Arc<Mutex<Option<Error>>> = Arc::default();
        let slot = failure.clone();
        device.set_device_lost_callback(move |reason, message| {
            slot.lock().unwrap().get_or_insert(Error::DeviceLost(format!("{reason:?}: {message}")));
        });
        let slot = failure.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            slot.lock().unwrap().get_or_insert(Error::Gpu(e.to_string()));
        }));

        let binding = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        };
        let entry = |at, ty| {
            binding(at, wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None })
        };
        let storage = |read_only| wgpu::BufferBindingType::Storage { read_only };
        // The one layout (params, constants, input, output), with the input a storage buffer or,
        // for kernels that read texels, a texture.
        let one_layout = |label, input| {
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries: &[
                    entry(0, wgpu::BufferBindingType::Uniform),
                    entry(1, wgpu::BufferBindingType::Uniform),
                    binding(2, input),
                    entry(3, storage(false)),
                ],
            });
            let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            (layout, pipeline)
        };
        let (layout, pipeline_layout) = one_layout(
            "params, chain, input, output",
            wgpu::BindingType::Buffer {
                ty: storage(true),
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        );
        let (texel_layout, texel_pipeline_layout) = one_layout(
            "params, chain, input texels, output",
            wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
        );
        let workspace_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("workspace: params, directions, limits, voxels, stats"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, storage(true)),
                entry(2, storage(true)),
                entry(3, storage(false)),
                entry(4, storage(false)),
            ],
        });
        let workspace_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("workspace"),
            bind_group_layouts: &[Some(&layout), Some(&workspace_layout)],
            immediate_size: 0,
        });
        let dummy = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("no chain, no input"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let (u64_pairs, texel_loads) = (report.u64_pairs, report.texel_loads);
        Ok(Self {
            device,
            queue,
            report,
            layout,
            pipeline_layout,
            texel_layout,
            texel_pipeline_layout,
            workspace_layout,
            workspace_pipeline_layout,
            pipelines: Mutex::default(),
            pool: Mutex::default(),
            texel_pool: Mutex::default(),
            dummy,
            failure,
            poison_outputs: false,
            u64_pairs,
            texel_loads,
            max_chunk_items: None,
            max_binding_bytes: None,
        })
    }

    /// The chosen adapter.
    pub fn adapter(&self) -> &AdapterReport {
        &self.report
    }

    pub fn supports_f64(&self) -> bool {
        self.report.shader_f64
    }

    /// Fill every output buffer with NaN before its dispatch (for tests: an entry that a kernel
    /// fails to write then fails the comparison).
    pub fn set_poison_outputs(&mut self, on: bool) {
        self.poison_outputs = on;
    }

    /// Build the kernels from now on with the u64-paired loads and stores or without them (for
    /// tests and measurements of both; they are on by default where the adapter has them). An
    /// adapter without them keeps the vec4 loads and stores whatever is asked.
    pub fn set_u64_pairs(&mut self, on: bool) {
        self.u64_pairs = on && self.report.u64_pairs;
    }

    /// Build the kernels from now on reading their rows of joint values as texels or from
    /// storage (for tests and measurements of both; texels are on by default where the adapter
    /// reads them faster). An adapter without them keeps storage whatever is asked.
    pub fn set_texel_loads(&mut self, on: bool) {
        self.texel_loads = on && self.report.texel_loads;
    }

    /// The format of the texels that a kernel of `file` in `precision` reads its input from,
    /// or `None` where it reads storage: f32 only, 4 or 2 scalars a texel as the file reads them
    /// ([`shaders::input_texel_scalars`]).
    pub(crate) fn input_texels(&self, file: ShaderFile, precision: Precision) -> Option<wgpu::TextureFormat> {
        if !self.texel_loads || precision != Precision::F32 {
            return None;
        }
        match shaders::input_texel_scalars(file)? {
            4 => Some(wgpu::TextureFormat::Rgba32Float),
            _ => Some(wgpu::TextureFormat::Rg32Float),
        }
    }

    /// Cap the items per chunk, to exercise the streaming of large batches on small ones.
    pub fn set_max_chunk_items(&mut self, items: Option<usize>) {
        self.max_chunk_items = items;
    }

    /// Cap the bytes of one storage binding below the adapter's, to reach the limits of a
    /// large grid or map (a sparse table, one that overflows) on a small one.
    pub fn set_max_binding_bytes(&mut self, bytes: Option<u64>) {
        self.max_binding_bytes = bytes;
    }

    /// Runs `workgroups` workgroups of `pipeline` on its two bind groups, and waits for them.
    pub(crate) fn dispatch_two_groups(
        &self,
        label: &str,
        pipeline: &wgpu::ComputePipeline,
        groups: [&wgpu::BindGroup; 2],
        workgroups: u32,
    ) -> Result<()> {
        let mut encoder =
            self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(label),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, groups[0], &[]);
            pass.set_bind_group(1, groups[1], &[]);
            pass.dispatch_workgroups(workgroups, 1, 1);
        }
        let submission = self.queue.submit([encoder.finish()]);
        self.wait(Some(submission))
    }

    /// The second bind group of the files that bind one ([`ShaderFile::has_group1`]): a uniform,
    /// two read-only and two read-write storage buffers, in binding order.
    pub(crate) fn group1(&self, label: &str, buffers: [&wgpu::Buffer; 5]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(k, b)| wgpu::BindGroupEntry { binding: k as u32, resource: b.as_entire_binding() })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.workspace_layout,
            entries: &entries,
        })
    }

    /// The most bytes one storage binding may hold: the adapter's
    /// ([`AdapterReport::max_binding_bytes`]), or less where a test capped it.
    pub(crate) fn binding_bytes(&self) -> u64 {
        let adapter = self.report.max_binding_bytes();
        self.max_binding_bytes.map_or(adapter, |cap| cap.min(adapter))
    }

    pub(crate) fn require(&self, precision: Precision) -> Result<()> {
        if precision == Precision::F64 && !self.supports_f64() {
            return Err(Error::MissingFeature {
                adapter: self.report.name.clone(),
                feature: "SHADER_F64",
                hint: ": compute in f32, or use an adapter with f64 (lavapipe and NVIDIA have it)",
            });
        }
        Ok(())
    }

    /// The pipeline of an entry point built for `shape` (see [`shaders::source_for`]).
    pub(crate) fn pipeline(
        &self,
        file: ShaderFile,
        entry: &'static str,
        precision: Precision,
        shape: &Shape,
    ) -> Result<Arc<wgpu::ComputePipeline>> {
        self.require(precision)?;
        let texel_input = self.input_texels(file, precision).is_some();
        let key = PipelineKey {
            file,
            entry,
            precision,
            shape: shape.clone(),
            u64_pairs: self.u64_pairs,
            texel_input,
        };
        if let Some(p) = self.pipelines.lock().unwrap().get(&key) {
            return Ok(p.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file.name()),
            source: wgpu::ShaderSource::Wgsl(
                shaders::source_for(file, precision, shape, key.u64_pairs, key.texel_input).into(),
            ),
        });
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(match file {
                _ if file.has_group1() => &self.workspace_pipeline_layout,
                _ if texel_input => &self.texel_pipeline_layout,
                _ => &self.pipeline_layout,
            }),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!("{} ({}) failed to compile: {e}", file.name(), precision.name())));
        }
        let pipeline = Arc::new(pipeline);
        let mut kept = self.pipelines.lock().unwrap();
        // Pipelines built for one chain are kept for the latest chains only: a caller that
        // loads robot after robot would otherwise keep every one's compiled code.
        if shape.baked.is_some()
            && kept.keys().filter(|k| k.shape.baked.is_some()).count() >= BAKED_PIPELINES_KEPT
        {
            kept.retain(|k, _| k.shape.baked.is_none());
        }
        kept.insert(key, pipeline.clone());
        Ok(pipeline)
    }

    /// Waits for `submission` (everything submitted, if `None`), then reports the first error
    /// the device raised. An error raised by the submission itself (a shader the driver could
    /// not build, say) is what a failed wait means, so it is reported rather than the wait's.
    pub(crate) fn wait(&self, submission: Option<wgpu::SubmissionIndex>) -> Result<()> {
        let waited = self.device.poll(wgpu::PollType::Wait { submission_index: submission, timeout: None });
        self.check()?;
        waited.map(drop).map_err(|e| Error::DeviceLost(e.to_string()))
    }

    /// Maps `slice` for reading and waits until it is: the synchronous read-back.
    pub(crate) fn map_read(&self, slice: wgpu::BufferSlice<'_>) -> Result<()> {
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait(None)?;
        rx.recv()
            .map_err(|_| Error::DeviceLost("the read-back was dropped".into()))?
            .map_err(|e| Error::Gpu(format!("read-back failed: {e}")))
    }

    /// The first error that the device reported since the last check.
    pub(crate) fn check(&self) -> Result<()> {
        match self.failure.lock().unwrap().take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// The adapters a study is split over (`GpuContext::open_all`), by index: the real GPUs of the
/// native APIs where there are any, else all of them.
fn spread_over(infos: &[wgpu::AdapterInfo]) -> Vec<usize> {
    let real: Vec<usize> = (0..infos.len())
        .filter(|&i| infos[i].backend != wgpu::Backend::Gl && infos[i].device_type != wgpu::DeviceType::Cpu)
        .collect();
    if real.is_empty() { (0..infos.len()).collect() } else { real }
}

/// The adapter to open.
fn choose(adapters: Vec<wgpu::Adapter>, options: &GpuOptions) -> Result<wgpu::Adapter> {
    let infos: Vec<wgpu::AdapterInfo> = adapters.iter().map(wgpu::Adapter::get_info).collect();
    Ok(adapters[choice(&infos, options)?].clone())
}

/// Ranks adapters, and gives the index of the best: by name if asked, software only with
/// `fallback`, else real GPUs first (discrete, or integrated for `LowPower`), and on a tie the
/// native APIs before GL. For example, of lavapipe, an H100 on GL and the same H100 on Vulkan,
/// the Vulkan H100 (tested below).
fn choice(infos: &[wgpu::AdapterInfo], options: &GpuOptions) -> Result<usize> {
    use wgpu::DeviceType as D;
    let names = || infos.iter().map(|info| info.name.as_str()).collect::<Vec<_>>().join(", ");
    if infos.is_empty() {
        return Err(Error::NoAdapter { detail: String::new() });
    }
    let candidates = (0..infos.len()).filter(|&i| {
        let info = &infos[i];
        let by_name =
            options.adapter.as_ref().is_none_or(|n| info.name.to_lowercase().contains(&n.to_lowercase()));
        let by_kind = !options.fallback || info.device_type == D::Cpu;
        by_name && by_kind
    });
    let low_power = options.power == Some(wgpu::PowerPreference::LowPower);
    let rank = |&i: &usize| {
        let info = &infos[i];
        let kind = match (info.device_type, low_power) {
            (D::DiscreteGpu, false) | (D::IntegratedGpu, true) => 0,
            (D::IntegratedGpu, false) | (D::DiscreteGpu, true) => 1,
            (D::VirtualGpu, _) => 2,
            (D::Other, _) => 3,
            (D::Cpu, _) => 4,
        };
        // Vulkan, Metal and DX12 run compute natively; GL last.
        (kind, info.backend == wgpu::Backend::Gl)
    };
    candidates.min_by_key(rank).ok_or_else(|| Error::NoAdapter {
        detail: match (&options.adapter, options.fallback) {
            (Some(n), _) => format!(" matching '{n}' (adapters: {})", names()),
            (None, true) => format!(" of software type (adapters: {})", names()),
            (None, false) => String::new(),
        },
    })
}

/// The sizes of a long study's dispatches, paced to about [`Pace::TARGET`] of wall time each:
/// the host hears of progress (and may stop the study) between submissions only, and a software
/// adapter (lavapipe) takes seconds over a dispatch that a GPU takes in a millisecond. The first
/// dispatch is of `floor` items; each next one is scaled by the time the last took, at most eight
/// times larger, within `floor..=ceiling` and in whole workgroups. The sizes change nothing but
/// the time: the studies' reductions do not depend on how their samples are dispatched.
///
/// ```text
/// Pace::new(4096, 1 << 20): 4096, then (at 1 ms each) 32768, 262144, 1048576, 1048576, ...
/// ```
pub(crate) struct Pace {
    count: u64,
    floor: u64,
    ceiling: u64,
}

impl Pace {
    /// The wall time a dispatch is sized for.
    pub(crate) const TARGET: std::time::Duration = std::time::Duration::from_millis(100);

    pub(crate) fn new(floor: u64, ceiling: u64) -> Self {
        let floor = floor.clamp(1, ceiling.max(1));
        Self { count: floor, floor, ceiling: ceiling.max(floor) }
    }

    /// The next dispatch's items, of `left` still to do.
    pub(crate) fn next(&self, left: u64) -> u64 {
        self.count.min(left)
    }

    /// The last dispatch took `elapsed` over `items`.
    pub(crate) fn took(&mut self, items: u64, elapsed: std::time::Duration) {
        let seconds = elapsed.as_secs_f64().max(1e-6);
        let wanted = items as f64 * Self::TARGET.as_secs_f64() / seconds;
        let wanted = (wanted.min(8.0 * self.count as f64) as u64) / WORKGROUP_ITEMS * WORKGROUP_ITEMS;
        self.count = wanted.clamp(self.floor, self.ceiling);
    }
}

/// [`Pace`]'s granularity: the kernels' workgroup.
const WORKGROUP_ITEMS: u64 = shaders::WORKGROUP as u64;

#[cfg(test)]
mod tests {
    use super::{GpuOptions, Pace, choice, mesa_major, spread_over, texel_loads, u64_pairs};
    use wgpu::{Backend, DeviceType as D, Features};

    fn info(name: &str, device_type: D, backend: Backend, driver_info: &str) -> wgpu::AdapterInfo {
        wgpu::AdapterInfo {
            name: name.into(),
            driver_info: driver_info.into(),
            ..wgpu::AdapterInfo::new(device_type, backend)
        }
    }

    /// A machine with every kind of adapter, each kind's best listed after a worse one so that
    /// the ranking, not the order, picks it: the same H100 on GL before Vulkan.
    fn machine() -> Vec<wgpu::AdapterInfo> {
        vec![
            info("llvmpipe (LLVM 15.0.6, 256 bits)", D::Cpu, Backend::Vulkan, "Mesa 22.3.6 (LLVM 15.0.6)"),
            info("Other", D::Other, Backend::Vulkan, ""),
            info("Virtio-GPU", D::VirtualGpu, Backend::Vulkan, ""),
            info("Intel(R) UHD Graphics 770", D::IntegratedGpu, Backend::Vulkan, "Mesa 24.0"),
            info("NVIDIA H100 80GB HBM3", D::DiscreteGpu, Backend::Gl, "535.104.05"),
            info("NVIDIA H100 80GB HBM3", D::DiscreteGpu, Backend::Vulkan, "535.104.05"),
            info("llvmpipe (LLVM 15.0.6, 256 bits)", D::Cpu, Backend::Gl, "4.5 (Core Profile) Mesa 22.3.6"),
        ]
    }

    fn options(adapter: Option<&str>, fallback: bool, power: Option<wgpu::PowerPreference>) -> GpuOptions {
        GpuOptions { adapter: adapter.map(String::from), fallback, power }
    }

    #[test]
    fn the_choice_ranks_real_gpus_first_and_gl_last() {
        let m = machine();
        let pick = |o: &GpuOptions, m: &[wgpu::AdapterInfo]| choice(m, o).unwrap();
        assert_eq!(pick(&options(None, false, None), &m), 5, "the Vulkan H100");
        let high = Some(wgpu::PowerPreference::HighPerformance);
        assert_eq!(pick(&options(None, false, high), &m), 5);
        let low = Some(wgpu::PowerPreference::LowPower);
        assert_eq!(pick(&options(None, false, low), &m), 3, "low power: the integrated GPU");
        assert_eq!(pick(&options(None, true, None), &m), 0, "fallback: Vulkan's lavapipe");
        assert_eq!(pick(&options(Some("LLVMPIPE"), false, None), &m), 0, "by name, any case");
        // With the real GPUs gone, virtual before other before the CPU; integrated before
        // discrete only for low power.
        assert_eq!(pick(&options(None, false, None), &m[..3]), 2);
        assert_eq!(pick(&options(None, false, None), &m[..2]), 1);
        assert_eq!(pick(&options(None, false, None), &m[..1]), 0);
        assert_eq!(pick(&options(None, false, None), &m[3..6]), 2, "discrete over integrated");
        assert_eq!(pick(&options(None, false, low), &m[4..6]), 1, "low power, no integrated: discrete");
        assert_eq!(pick(&options(None, false, low), &m[1..4]), 2, "low power: integrated first");
    }

    #[test]
    fn no_matching_adapter_is_an_error_that_lists_them() {
        let m = machine()[3..6].to_vec();
        let names = "Intel(R) UHD Graphics 770, NVIDIA H100 80GB HBM3, NVIDIA H100 80GB HBM3";
        let err = |o: GpuOptions, m: &[wgpu::AdapterInfo]| choice(m, &o).unwrap_err().to_string();
        assert!(
            err(options(Some("Radeon"), false, None), &m)
                .contains(&format!(" matching 'Radeon' (adapters: {names})"))
        );
        assert!(
            err(options(None, true, None), &m).contains(&format!(" of software type (adapters: {names})"))
        );
        assert!(err(options(Some("h100"), true, None), &m).contains("matching 'h100'"));
        let none = err(options(None, false, None), &[]);
        assert!(none.contains("no GPU adapter"), "{none}");
    }

    #[test]
    fn a_study_spreads_over_the_native_real_gpus_else_over_every_adapter() {
        let m = machine();
        assert_eq!(spread_over(&m), [1, 2, 3, 5], "real GPUs on native APIs (GL lists them again)");
        assert_eq!(spread_over(&[m[0].clone(), m[6].clone()]), [0, 1], "lavapipe and GL's llvmpipe");
        assert_eq!(spread_over(&[m[4].clone()]), [0], "a GPU on GL only");
        assert!(spread_over(&[]).is_empty());
    }

    /// The pairs are for CPU adapters with 64-bit integers; the texels for CPU adapters of Mesa
    /// before 25.
    #[test]
    fn pairs_and_texels_are_for_cpu_adapters_that_gain() {
        let m = machine();
        assert!(u64_pairs(&m[0], Features::SHADER_INT64 | Features::SHADER_F64));
        assert!(!u64_pairs(&m[0], Features::SHADER_F64), "no 64-bit integers");
        assert!(!u64_pairs(&m[5], Features::SHADER_INT64), "a real GPU");
        assert!(texel_loads(&m[0]) && texel_loads(&m[6]), "Mesa 22.3, Vulkan and GL");
        let mesa25 = info("llvmpipe", D::Cpu, Backend::Vulkan, "Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)");
        assert!(!texel_loads(&mesa25));
        let mesa24 = info("llvmpipe", D::Cpu, Backend::Vulkan, "Mesa 24.2.8");
        assert!(texel_loads(&mesa24));
        assert!(!texel_loads(&m[3]), "a real GPU of Mesa 24");
        assert!(!texel_loads(&info("SwiftShader", D::Cpu, Backend::Vulkan, "4.0.0")), "not Mesa");
    }

    /// The driver lines of the adapters measured (Vulkan's and GL's llvmpipe, a backport's
    /// version), and others that name no Mesa.
    #[test]
    fn mesa_versions_from_driver_lines() {
        assert_eq!(mesa_major("Mesa 22.3.6 (LLVM 15.0.6)"), Some(22));
        assert_eq!(mesa_major("4.5 (Core Profile) Mesa 22.3.6"), Some(22));
        assert_eq!(mesa_major("Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)"), Some(25));
        assert_eq!(mesa_major("535.104.05"), None);
        assert_eq!(mesa_major(""), None);
        assert_eq!(mesa_major("Mesa devel"), None);
    }

    /// Dispatches grow towards the target from the floor, shrink on a slow adapter, and stay
    /// within the floor and the ceiling.
    #[test]
    fn dispatches_are_paced_to_their_target() {
        use std::time::Duration;
        let mut pace = Pace::new(4096, 1 << 20);
        assert_eq!(pace.next(100), 100);
        let mut sizes = Vec::new();
        for _ in 0..5 {
            let n = pace.next(u64::MAX);
            sizes.push(n);
            pace.took(n, Duration::from_millis(1));
        }
        assert_eq!(sizes, [4096, 32768, 262144, 1 << 20, 1 << 20]);
        pace.took(1 << 20, Duration::from_secs(2)); // a software adapter
        assert_eq!(pace.next(u64::MAX), 52416);
        pace.took(52416, Duration::from_secs(100));
        assert_eq!(pace.next(u64::MAX), 4096);
    }
}
