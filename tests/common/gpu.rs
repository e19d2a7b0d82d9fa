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

/// The read and write modes of the adapter (`AdapterReport::texel_loads`, `u64_pairs`) give the
/// bits of the plain vec4 and scalar loads and stores: `run`'s results in the adapter's own
/// modes, then without texels, then without pairs, each against the last, every entry written.
/// Where the adapter has neither mode, the three calls agree trivially, so this says so and runs
/// nothing.
#[allow(dead_code)]
pub fn modes_give_the_plain_bits<R: AsRef<[f64]>>(ctx: &mut GpuContext, run: impl Fn(&GpuContext) -> Vec<R>) {
    if !ctx.adapter().u64_pairs && !ctx.adapter().texel_loads {
        eprintln!("{}: neither texels nor u64 pairs to compare", ctx.adapter().name);
        return;
    }
    let own = run(ctx);
    ctx.set_texel_loads(false);
    let paired = run(ctx);
    ctx.set_u64_pairs(false);
    let plain = run(ctx);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (a, b) in own.iter().chain(&paired).zip(plain.iter().chain(&plain)) {
        assert!(a.as_ref().iter().all(|x| x.is_finite()), "every entry written");
        assert_eq!(bits(a.as_ref()), bits(b.as_ref()));
    }
}
