//! Criterion benches of the dynamics, rigid-body and IK kernels on `panda`: the f64 reference
//! per call (as Pinocchio's figures are taken), and the fast CPU path and the GPU per batch end
//! to end. For regression tracking; `screwbatch bench` gives the side-by-side table.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use screwbatch::Chain;
use screwbatch::dynamics::rigid::{self, BodyState, Integrator, Loads, Steps};
use screwbatch::dynamics::{Algorithm, Batch, Model, STANDARD_GRAVITY, aba, crba, rnea};
use screwbatch::gpu::{self, GpuChain, GpuDynamics, Precision};
use screwbatch::kinematics::fk_space;
use screwbatch::kinematics::ik::{IkOptions, seeds, solve};
use screwbatch::lie::{Pose, SpatialInertia, Wrench};
use screwbatch::model::configurations::Counter;

fn cpu_reference(c: &mut Criterion) {
    let chain = screwbatch::model::load("panda", None).unwrap();
    let model = Model::new(&chain);
    let g = Vector3::from(STANDARD_GRAVITY);
    let q = Counter::new(1).configurations(&chain, 1024).unwrap();
    let v = Counter::new(2).configurations(&chain, 1024).unwrap();
    let mut group = c.benchmark_group("cpu-ref panda (per call)");
    group.throughput(Throughput::Elements(1));
    let mut i = 0;
    let mut next = || {
        i = (i + 1) % 1024;
        i * 7..i * 7 + 7
    };
    group.bench_function("rnea", |b| {
        b.iter(|| {
            let r = next();
            rnea(&model, &q[r.clone()], &v[r.clone()], &v[r], &g)
        })
    });
    group.bench_function("crba", |b| b.iter(|| crba(&model, &q[next()])));
    group.bench_function("aba", |b| {
        b.iter(|| {
            let r = next();
            aba(&model, &q[r.clone()], &v[r.clone()], &v[r], &g)
        })
    });
    let (bodies, states) = rigid::random_bodies(1, 0).expect("one body fits");
    for integrator in Integrator::ALL {
        group.bench_function(format!("body step {}", integrator.name()), |b| {
            b.iter(|| {
                rigid::simulate(&bodies[0], &states[0], &Loads::none(), integrator, 1e-3, 1, 0).unwrap()
            })
        });
    }
    let target = fk_space(&chain, &q[..7]);
    let s = seeds(&chain, 9, 0, 64).unwrap();
    let mut k = 0;
    group.bench_function("ik solve (one seed)", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            solve(&chain, &target, &s[k], &IkOptions::f64())
        })
    });
    group.finish();
}

/// One backend's batched kernels, end to end.
struct Backend<'a> {
    dynamics: &'a dyn Fn(Algorithm, &Batch) -> Vec<f64>,
    /// Bodies, states, body wrenches, steps (no gravity).
    bodies: &'a dyn Fn(&[SpatialInertia], &[BodyState], &[Wrench], &Steps),
    /// 1000 targets, 16 seeds each.
    ik: &'a dyn Fn(&[Pose]),
}

fn batches(c: &mut Criterion, name: &str, chain: &Chain, backend: &Backend) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for n in [1_000usize, 10_000, 100_000] {
        let q = Counter::new(3).configurations(chain, n).unwrap();
        let v = Counter::new(4).configurations(chain, n).unwrap();
        let batch = Batch { q: &q, qd: &v, qdd_or_tau: &v };
        group.throughput(Throughput::Elements(n as u64));
        for algo in [Algorithm::Rnea, Algorithm::Crba, Algorithm::Aba] {
            group.bench_function(BenchmarkId::new(algo.name(), n), |b| {
                b.iter(|| (backend.dynamics)(algo, &batch))
            });
        }
        let (bodies, states) = rigid::random_bodies(n, 0).expect("the bench's bodies fit in memory");
        let zero = vec![Wrench::zero(); n];
        let steps = Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: 10, record_every: 0 };
        group.bench_function(BenchmarkId::new("bodies x10 midpoint steps", n), |b| {
            b.iter(|| (backend.bodies)(&bodies, &states, &zero, &steps))
        });
    }
    let q = Counter::new(5).configurations(chain, 1000).unwrap();
    let targets: Vec<_> = q.chunks_exact(7).map(|qi| fk_space(chain, qi)).collect();
    group.throughput(Throughput::Elements(1000));
    group.bench_function("ik 1000 targets x16 seeds", |b| b.iter(|| (backend.ik)(&targets)));
    group.finish();
}

fn cpu_fast_batches(c: &mut Criterion) {
    use screwbatch::fast;
    let chain = screwbatch::model::load("panda", None).unwrap();
    let model = fast::dynamics::FastModel::new(&chain, &Vector3::from(STANDARD_GRAVITY));
    let backend = Backend {
        dynamics: &|algo, batch| fast::dynamics::run(&model, algo, batch).unwrap(),
        bodies: &|b, s, w, steps| drop(fast::bodies::simulate(b, s, w, &Vector3::zeros(), steps).unwrap()),
        ik: &|targets| drop(fast::ik::solve_batch(&chain, targets, 16, 99, &IkOptions::f32()).unwrap()),
    };
    batches(c, "cpu fast panda f32 (end to end)", &chain, &backend);
}

fn gpu_batches(c: &mut Criterion) {
    let Some(ctx) = common::gpu_context() else { return };
    let chain = screwbatch::model::load("panda", None).unwrap();
    let gd = GpuDynamics::new(&ctx, &chain, &Vector3::from(STANDARD_GRAVITY), Precision::F32).unwrap();
    let gc = GpuChain::new(&ctx, &chain, Precision::F32).unwrap();
    let ik = gpu::ik::GpuIkOptions::for_precision(Precision::F32);
    let backend = Backend {
        dynamics: &|algo, batch| gpu::dynamics::run(&ctx, &gd, algo, batch).unwrap(),
        bodies: &|b, s, w, steps| {
            drop(gpu::bodies::simulate(&ctx, Precision::F32, b, s, w, &Vector3::zeros(), steps).unwrap())
        },
        ik: &|targets| drop(gpu::ik::solve_batch(&ctx, &gc, targets, 16, 99, &ik).unwrap()),
    };
    batches(c, "gpu panda f32 (end to end)", &chain, &backend);
}

criterion_group!(benches, cpu_reference, cpu_fast_batches, gpu_batches);
criterion_main!(benches);
