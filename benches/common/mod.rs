//! What the criterion benches share.

use screwbatch::gpu::{GpuContext, GpuOptions};

/// The adapter the GPU benches run on (the software one unless `WGPU_ADAPTER_NAME` names
/// another), or `None`, said on stderr, where none opens.
pub fn gpu_context() -> Option<GpuContext> {
    let options =
        GpuOptions { fallback: std::env::var("WGPU_ADAPTER_NAME").is_err(), ..GpuOptions::from_env() };
    let Ok(ctx) = GpuContext::new(&options) else {
        eprintln!("no GPU adapter: GPU benches skipped");
        return None;
    };
    eprintln!("GPU benches on {}", ctx.adapter().line());
    Some(ctx)
}
