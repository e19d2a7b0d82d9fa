//! The shared test GPU context: the software adapter unless SCREWBATCH_TEST_ADAPTER names
//! another, outputs poisoned with NaN. With CI=true a missing adapter fails the test.

use std::sync::OnceLock;

use screwbatch::gpu::{GpuContext, GpuOptions};

pub fn options() -> GpuOptions {
    let adapter = std::env::var("SCREWBATCH_TEST_ADAPTER").ok().filter(|s| !s.is_empty());
    GpuOptions { fallback: adapter.is_none(), adapter, power: None }
}

/// A new context (for tests that change its settings).
pub fn new_context() -> Option<GpuContext> {
    match GpuContext::new(&options()) {
        Ok(mut ctx) => {
            ctx.set_poison_outputs(true);
            Some(ctx)
        }
        Err(e) if std::env::var("CI").as_deref() == Ok("true") => {
            panic!("CI=true and no GPU adapter: {e}")
        }
        Err(e) => {
            eprintln!("SKIPPED: no adapter ({e})");
            None
        }
    }
}

/// The context shared by a test binary.
pub fn context() -> Option<&'static GpuContext> {
    static CTX: OnceLock<Option<GpuContext>> = OnceLock::new();
    CTX.get_or_init(|| {
        let ctx = new_context();
        if let Some(c) = &ctx {
            eprintln!("GPU tests on: {}", c.adapter().line());
        }
        ctx
    })
    .as_ref()
}

/// Whether `ctx` computes in f64, for a test that checks f64 where it can. Without SHADER_F64
/// the f64 part is skipped, and says so; with CI=true it fails instead (CI's lavapipe has f64),
/// unless SCREWBATCH_TEST_F64_OPTIONAL=1 says that this run's adapter is known to lack it (CI's
/// second pass on Mesa's GL driver).
pub fn has_f64(ctx: &GpuContext) -> bool {
    if ctx.supports_f64() {
        return true;
    }
    let optional = std::env::var("SCREWBATCH_TEST_F64_OPTIONAL").as_deref() == Ok("1");
    if std::env::var("CI").as_deref() == Ok("true") && !optional {
        panic!(
            "CI=true and the adapter '{}' lacks SHADER_F64: the f64 checks cannot run",
            ctx.adapter().name
        );
    }
    eprintln!("SKIPPED (f64): the adapter '{}' lacks SHADER_F64", ctx.adapter().name);
    false
}

/// Whether `ctx`'s driver rounds each f32 operation as the shader writes it, never contracting
/// a·b + c into one rounding: the software adapters, lavapipe and GL's llvmpipe (on Mesa 22.3
/// a·b + c, and even WGSL's `fma`, round twice; division and `sqrt` round correctly). There the
/// fast path's twins of a kernel (`src/fast/capability.rs`) compute the same bits.
#[allow(dead_code)]
pub fn rounds_as_written(ctx: &GpuContext) -> bool {
    ctx.adapter().device_type == "Cpu"
}
