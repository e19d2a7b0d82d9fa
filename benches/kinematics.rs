//! Criterion benches of forward kinematics, Jacobians and the fused workspace study on `panda`:
//! the f64 CPU reference per call, the fast CPU path and the GPU per batch through the batched
//! API (`Robot`), end to end (upload and read-back included) and kernel-only
//! (`Robot::resident`). For regression tracking; `screwbatch bench` gives the side-by-side table.

mod common;

use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use screwbatch::batch::{Backend, Jacobians, Joints, Operation, Poses, Robot};
use screwbatch::gpu::Precision;
use screwbatch::kinematics::{Frame, fk_space, jacobian};
use screwbatch::model::configurations::Counter;

fn cpu_reference(c: &mut Criterion) {
    let chain = screwbatch::model::load("panda", None).unwrap();
    let q = Counter::new(1).configurations(&chain, 1024).unwrap();
    let mut group = c.benchmark_group("cpu-ref panda (per configuration)");
    group.throughput(Throughput::Elements(1));
    let mut i = 0;
    group.bench_function("fk", |b| {
        b.iter(|| {
            i = (i + 1) % 1024;
            fk_space(&chain, &q[i * 7..i * 7 + 7])
        })
    });
    for frame in Frame::ALL {
        group.bench_function(format!("jacobian {}", frame.name()), |b| {
            b.iter(|| {
                i = (i + 1) % 1024;
                jacobian(&chain, &q[i * 7..i * 7 + 7], frame)
            })
        });
    }
    group.finish();
}

/// The fast path writing the caller's batches, reused from call to call (`Robot::fk_into`,
/// `Robot::jacobian_into`): f64 in and out, f32 inside, a row-major 4x4 per pose and a
/// row-major 6 × 7 per Jacobian.
fn cpu_fast_batches(c: &mut Criterion) {
    let chain = screwbatch::model::load("panda", None).unwrap();
    let robot = Robot::new(&chain, &Backend::Fast).unwrap();
    let mut group = c.benchmark_group("cpu fast panda f32 (reused output)");
    group.sample_size(10);
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let q = Joints::new(Counter::new(3).configurations(&chain, n).unwrap(), 7).unwrap();
        group.throughput(Throughput::Elements(n as u64));
        let mut out = Poses::zeros(n);
        group.bench_function(BenchmarkId::new("fk", n), |b| b.iter(|| robot.fk_into(&q, &mut out).unwrap()));
        let (mut poses, mut jacobians) = (Poses::zeros(n), Jacobians::zeros(n, 7).unwrap());
        group.bench_function(BenchmarkId::new("jacobian world-aligned", n), |b| {
            b.iter(|| robot.jacobian_into(&q, Frame::WorldAligned, &mut poses, &mut jacobians).unwrap())
        });
    }
    group.finish();
}

fn gpu_batches(c: &mut Criterion) {
    let Some(ctx) = common::gpu_context() else { return };
    let ctx = Arc::new(ctx);
    let chain = screwbatch::model::load("panda", None).unwrap();
    let robot =
        Robot::new(&chain, &Backend::Gpu { context: ctx.clone(), precision: Precision::F32 }).unwrap();
    let mut group = c.benchmark_group(format!("gpu panda f32 ({})", ctx.adapter().name));
    group.sample_size(10);
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let q = Joints::new(Counter::new(2).configurations(&chain, n).unwrap(), 7).unwrap();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("fk end-to-end", n), &q, |b, q| {
            b.iter(|| robot.fk(q).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("jacobian end-to-end", n), &q, |b, q| {
            b.iter(|| robot.jacobian(q, Frame::WorldAligned).unwrap())
        });
        // The kernel alone: the batch resident on the device, each run one submission.
        let mut fk = robot.resident(Operation::Fk { q: &q }).unwrap().expect("a GPU kernel alone");
        group.bench_function(BenchmarkId::new("fk kernel-only", n), |b| b.iter(|| fk.run().unwrap()));
        let mut jac = robot
            .resident(Operation::Jacobian { q: &q, frame: Frame::WorldAligned })
            .unwrap()
            .expect("a GPU kernel alone");
        group.bench_function(BenchmarkId::new("jacobian kernel-only", n), |b| b.iter(|| jac.run().unwrap()));
    }
    group.finish();
}

/// The workspace study (sampling, forward kinematics, Jacobian, manipulability and the voxel
/// grid, fused) on each backend, as `screwbatch bench --kernels workspace` runs it.
fn workspace(c: &mut Criterion) {
    use screwbatch::studies::workspace::{Options, run_cpu, run_fast, run_gpu};
    let chain = screwbatch::model::load("panda", None).unwrap();
    let ctx = common::gpu_context();
    let mut group = c.benchmark_group("workspace panda (samples)");
    group.sample_size(10);
    for n in [10_000u64, 100_000, 1_000_000] {
        // The fused uniform study, without the boundary refinement.
        let options = Options { refine: None, ..Options::new(n) };
        group.throughput(Throughput::Elements(n));
        if n <= 100_000 {
            group.bench_function(BenchmarkId::new("cpu-ref", n), |b| {
                b.iter(|| run_cpu(&chain, &options, |_| Ok(())).unwrap())
            });
        }
        group.bench_function(BenchmarkId::new("cpu", n), |b| {
            b.iter(|| run_fast(&chain, &options, |_| Ok(())).unwrap())
        });
        if let Some(ctx) = &ctx {
            group.bench_function(BenchmarkId::new("gpu", n), |b| {
                b.iter(|| run_gpu(ctx, &chain, &options, |_| Ok(())).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, cpu_reference, cpu_fast_batches, gpu_batches, workspace);
criterion_main!(benches);
