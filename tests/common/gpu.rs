//! The shared test GPU context: the software adapter unless SCREWBATCH_TEST_ADAPTER names
//! another, outputs poisoned with NaN. A missing adapter fails the test, with how to get one
//! ([`missing`]), unless SCREWBATCH_TEST_SKIP_GPU=1 says to skip the GPU tests; with CI=true it
//! fails regardless.

use std::sync::{Arc, OnceLock};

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
        Err(e) => {
            missing(&format!("no GPU adapter ({e})"), "install mesa-vulkan-drivers for lavapipe");
            None
        }
    }
}

/// What a GPU test does without the adapter it needs (`what` says which, and why not): it fails,
/// saying how to get one (`get`), since a skip that only the captured output records would leave
/// a run without a GPU looking green; with SCREWBATCH_TEST_SKIP_GPU=1 it returns, for the caller
/// to skip, and says so; with CI=true (CI's machines have lavapipe) it fails regardless.
#[allow(dead_code)]
pub fn missing(what: &str, get: &str) {
    let ci = std::env::var("CI").as_deref() == Ok("true");
    let skip = std::env::var("SCREWBATCH_TEST_SKIP_GPU").as_deref() == Ok("1");
    if ci {
        panic!("CI=true and {what}: the GPU tests must run here");
    }
    if !skip {
        panic!("{what}: {get}, or set SCREWBATCH_TEST_SKIP_GPU=1 to skip the GPU tests");
    }
    eprintln!("SKIPPED (SCREWBATCH_TEST_SKIP_GPU=1): {what}");
}

/// The context shared by a test binary.
pub fn context() -> Option<&'static GpuContext> {
    shared().map(|c| &**c)
}

/// The shared context as a handle, for a `Backend::Gpu`.
pub fn shared() -> Option<&'static Arc<GpuContext>> {
    static CTX: OnceLock<Option<Arc<GpuContext>>> = OnceLock::new();
    CTX.get_or_init(|| {
        let ctx = new_context();
        if let Some(c) = &ctx {
            eprintln!("GPU tests on: {}", c.adapter().line());
        }
        ctx.map(Arc::new)
    })
    .as_ref()
}

/// Whether `ctx` computes in f64, for a test that checks f64 where it can. Without SHADER_F64
/// the test fails, as a missing adapter does, unless SCREWBATCH_TEST_F64_OPTIONAL=1 says that
/// this run's adapter is known to lack it (CI's second pass on Mesa's GL driver, or a GPU
/// without f64): then the f64 part is skipped, and says so.
pub fn has_f64(ctx: &GpuContext) -> bool {
    if ctx.supports_f64() {
        return true;
    }
    let name = &ctx.adapter().name;
    if std::env::var("SCREWBATCH_TEST_F64_OPTIONAL").as_deref() != Ok("1") {
        panic!(
            "the adapter '{name}' lacks SHADER_F64, so the f64 checks cannot run: use lavapipe (mesa-vulkan-drivers), or set SCREWBATCH_TEST_F64_OPTIONAL=1 to skip them"
        );
    }
    eprintln!("SKIPPED (f64, SCREWBATCH_TEST_F64_OPTIONAL=1): the adapter '{name}' lacks SHADER_F64");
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

/// The read and write modes of the adapter (`AdapterReport::texel_loads`, `u64_pairs`) give the
/// bits of the plain vec4 and scalar loads and stores: `run`'s results in the adapter's own
/// modes, then without texels, then without pairs, each against the last, every entry written.
/// Where the adapter has neither mode, the three calls agree trivially, so this says so and runs
/// nothing.
///
/// The context is a handle, so that `run` can put a `Backend::Gpu` on it; between the runs this
/// must be its only one.
#[allow(dead_code)]
pub fn modes_give_the_plain_bits<R: AsRef<[f64]>>(
    ctx: &mut Arc<GpuContext>,
    run: impl Fn(&Arc<GpuContext>) -> Vec<R>,
) {
    if !ctx.adapter().u64_pairs && !ctx.adapter().texel_loads {
        eprintln!("{}: neither texels nor u64 pairs to compare", ctx.adapter().name);
        return;
    }
    let only = "the modes change on the context's only handle";
    let own = run(ctx);
    Arc::get_mut(ctx).expect(only).set_texel_loads(false);
    let paired = run(ctx);
    Arc::get_mut(ctx).expect(only).set_u64_pairs(false);
    let plain = run(ctx);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (a, b) in own.iter().chain(&paired).zip(plain.iter().chain(&plain)) {
        assert!(a.as_ref().iter().all(|x| x.is_finite()), "every entry written");
        assert_eq!(bits(a.as_ref()), bits(b.as_ref()));
    }
}

/// The precisions to check on `ctx`, each with its pose and Jacobian tolerances (those of
/// `tests/gpu_kernels.rs`: f32 5e-6 and 1e-5, f64 1e-12).
pub fn precisions(ctx: &GpuContext) -> Vec<(screwbatch::layout::Precision, f64, f64)> {
    let mut p = vec![(screwbatch::layout::Precision::F32, 5e-6, 1e-5)];
    if has_f64(ctx) {
        p.push((screwbatch::layout::Precision::F64, 1e-12, 1e-12));
    }
    p
}
