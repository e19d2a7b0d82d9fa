//! The workspace study: the GPU and the fast CPU path against the reference on the same
//! samples, the analytic cases, the samplers, and the errors.
//!
//! Tolerances, GPU (f32) against the f64 reference on the same configurations (both round q to
//! f32): tip position 5e-6 m, quaternion 1e-5, every measure 2e-5 (measured over 200,000 panda
//! samples: manipulability 4.4e-7, its rotational part 5.5e-6, σ_min 5.8e-7), of the measure
//! where it is above 1 (f32's error is relative: a random 32-joint arm of 26 m reach has a
//! manipulability of 540, off by 2.2e-6 of it). The GPU takes singular values by one-sided
//! Jacobi on J's rows, the CPU by nalgebra's SVD.

mod common;

use std::f64::consts::PI;

use screwbatch::model::urdf;
use screwbatch::sampling::{self, Sampler};
use screwbatch::studies::refine::{PER_VOXEL, Refine};
use screwbatch::studies::workspace::{self, Options, Plan, SAMPLE_TAIL};

/// A uniform study (no refinement), every sample kept.
fn options(samples: u64, sampler: Sampler, seed: u64) -> Options {
    Options { sampler, seed, save_samples: true, refine: None, ..Options::new(samples) }
}

/// `a` (f32: the GPU or the fast CPU path) against the reference `c` on the same samples.
fn assert_agree(
    what: &str,
    chain: &screwbatch::Chain,
    a: &workspace::Workspace,
    c: &workspace::Workspace,
    n: u64,
) {
    let (gs, cs) = (a.samples.as_ref().unwrap(), c.samples.as_ref().unwrap());
    let dof = chain.dof();
    let cols = dof + SAMPLE_TAIL.len();
    assert_eq!(gs.len(), cs.len());
    for col in 0..cols {
        let tol = match col {
            c if c < dof => 1e-6,
            c if c < dof + 3 => 5e-6,
            c if c < dof + 7 => 1e-5,
            _ => 2e-5,
        };
        // A quaternion and its negative are one rotation: at qw ≈ 0 (turns near π) the two
        // precisions may pick opposite signs, so quaternions are compared up to sign.
        let quat = dof + 3..dof + 7;
        let err = gs.chunks_exact(cols).zip(cs.chunks_exact(cols)).map(|(x, y)| {
            if quat.contains(&col) {
                let same: f64 = quat.clone().map(|k| (x[k] - y[k]).abs()).fold(0.0, f64::max);
                let flipped: f64 = quat.clone().map(|k| (x[k] + y[k]).abs()).fold(0.0, f64::max);
                if same <= flipped { (x[col] - y[col]).abs() } else { (x[col] + y[col]).abs() }
            } else if col >= dof + 7 {
                (x[col] - y[col]).abs() / y[col].abs().max(1.0)
            } else {
                (x[col] - y[col]).abs()
            }
        });
        let err = common::worst(err);
        let name = if col < dof { chain.joints()[col].name.as_str() } else { SAMPLE_TAIL[col - dof] };
        assert!(err <= tol, "{what}: column {name}: max |f32 − reference| = {err:e} > {tol:e}");
    }
    // Both keep the saved quaternion's w ≥ 0 (`sample_row`), f32 to within its 1e-5 where w ≈ 0.
    for (who, samples, slack) in [(what, gs, 1e-5), ("the reference", cs, 0.0)] {
        let below = common::worst(samples.chunks_exact(cols).map(|x| -x[dof + 3]));
        assert!(below <= slack, "{who}: a quaternion with w = {:e} < 0", -below);
    }
    // Voxel counts agree but for samples within 1e-5 m of a voxel face.
    let near_face = cs
        .chunks_exact(cols)
        .filter(|s| a.grid.face_distance(&[s[dof], s[dof + 1], s[dof + 2]]) < 1e-5)
        .count() as u64;
    let mismatched: u64 =
        a.reduction.counts.iter().zip(&c.reduction.counts).map(|(x, y)| x.abs_diff(*y)).sum();
    assert!(
        mismatched <= 2 * near_face,
        "{what}: {mismatched} voxel counts differ, {near_face} samples near faces"
    );
    assert_eq!(a.reduction.histogram.iter().sum::<u64>(), n);
    assert_eq!(
        a.reduction.counts.iter().sum::<u64>() + a.reduction.outside,
        n,
        "{what}: every sample counted once"
    );
    assert_reduction_agrees(what, a, c, dof);
    // Near-singular counts agree but for samples whose σ_min lies within the f32 tolerance of the
    // threshold (column sigma_min of SAMPLE_TAIL).
    let sigma = dof + SAMPLE_TAIL.iter().position(|c| *c == "sigma_min").unwrap();
    let threshold = workspace::DEFAULT_SIGMA_THRESHOLD;
    let borderline = cs.chunks_exact(cols).filter(|s| (s[sigma] - threshold).abs() < 2e-5).count() as u64;
    assert!(
        a.reduction.near_singular.abs_diff(c.reduction.near_singular) <= borderline,
        "{what}: near-singular counts {} vs {} ({borderline} borderline)",
        a.reduction.near_singular,
        c.reduction.near_singular
    );
    // The bounds of the reach: `a`'s are the extremes of its own samples (the same f32 tips, to
    // the bit for the box; the reach is |p| in f32, within a few of its ulps of the f64 norm of
    // those tips), and within the tips' tolerance of the reference's.
    let tips = || gs.chunks_exact(cols).map(|s| [s[dof], s[dof + 1], s[dof + 2]]);
    let norm = |p: [f64; 3]| p.iter().map(|x| x * x).sum::<f64>().sqrt();
    for k in 0..3 {
        let lo = tips().map(|p| p[k]).fold(f64::INFINITY, f64::min);
        let hi = tips().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!((a.reduction.bbox_min[k], a.reduction.bbox_max[k]), (lo, hi), "{what}: box, axis {k}");
        assert!((a.reduction.bbox_min[k] - c.reduction.bbox_min[k]).abs() < 5e-6, "{what}: box min {k}");
        assert!((a.reduction.bbox_max[k] - c.reduction.bbox_max[k]).abs() < 5e-6, "{what}: box max {k}");
    }
    let near = tips().map(norm).fold(f64::INFINITY, f64::min);
    let far = tips().map(norm).fold(0.0, f64::max);
    assert!(
        (a.reduction.reach_min - near).abs() <= 1e-6 * far,
        "{what}: reach min {} vs {near}",
        a.reduction.reach_min
    );
    assert!(
        (a.reduction.reach_max - far).abs() <= 1e-6 * far,
        "{what}: reach max {} vs {far}",
        a.reduction.reach_max
    );
    assert!((a.reduction.reach_min - c.reduction.reach_min).abs() < 5e-6, "{what}: reach min");
    assert!((a.reduction.reach_max - c.reduction.reach_max).abs() < 5e-6, "{what}: reach max");
    assert!(!a.voxel_table().is_empty() && !c.voxel_table().is_empty());
}

/// The per-voxel measures of `a` against the reference `c`, and its histogram against its own
/// samples. Each sample's manipulability and inverse condition agree within `MEASURE` (the
/// measures' column tolerance in [`assert_agree`], of the value above 1), so a voxel's maxima
/// do too, and its fixed-point sum within that and one unit of truncation per sample. Voxels
/// left out: those whose counts differ, and those where a reference sample lies within 1e-5 m
/// of a face (a tip that may have crossed it, into or out of the voxel, with another crossing
/// back).
fn assert_reduction_agrees(what: &str, a: &workspace::Workspace, c: &workspace::Workspace, dof: usize) {
    const MEASURE: f64 = 2e-5;
    let cols = dof + SAMPLE_TAIL.len();
    let column = |name: &str| dof + SAMPLE_TAIL.iter().position(|c| *c == name).unwrap();
    let w = column("manipulability");
    let cs = c.samples.as_ref().unwrap();
    let (ra, rc) = (&a.reduction, &c.reduction);
    let mut unsure = vec![false; ra.counts.len()];
    for s in cs.chunks_exact(cols) {
        let p = [s[dof], s[dof + 1], s[dof + 2]];
        if let Some(v) = c.grid.cell(&p).filter(|_| c.grid.face_distance(&p) < 1e-5) {
            unsure[v] = true;
        }
    }
    let sum = |r: &workspace::Reduction, v: usize| r.sum_fixed[v] as f64 / r.sum_scale;
    let mut compared = 0;
    for v in (0..ra.counts.len()).filter(|&v| ra.counts[v] > 0 && ra.counts[v] == rc.counts[v] && !unsure[v])
    {
        compared += 1;
        let (x, y) = (ra.max_manipulability[v], rc.max_manipulability[v]);
        assert!(
            (x - y).abs() <= MEASURE * y.max(1.0),
            "{what}: voxel {v}: maximum manipulability {x} vs {y}"
        );
        let (x, y) = (ra.max_inverse_condition[v], rc.max_inverse_condition[v]);
        assert!((x - y).abs() <= MEASURE, "{what}: voxel {v}: maximum inverse condition {x} vs {y}");
        let (x, y, k) = (sum(ra, v), sum(rc, v), ra.counts[v] as f64);
        let tol = k * (MEASURE * rc.max_manipulability[v].max(1.0) + 1.0 / ra.sum_scale);
        assert!((x - y).abs() <= tol, "{what}: voxel {v}: manipulability sum {x} vs {y} ({k} samples)");
    }
    let occupied = ra.counts.iter().filter(|&&k| k > 0).count();
    assert!(2 * compared > occupied, "{what}: {compared} of {occupied} voxels compared");

    // The histogram: `a`'s bins are those of its own samples' manipulabilities (each within
    // 2e-5 of the reference's, in assert_agree), but for a sample within 1e-6 of a bin's edge
    // (in units of bins: the kernel's f32 division, a few ulps), which may have gone either way.
    let bins = ra.histogram.len();
    let width = ra.hist_max / bins as f64;
    let (mut own, mut near_edge) = (vec![0u64; bins], 0u64);
    for s in a.samples.as_ref().unwrap().chunks_exact(cols) {
        own[ra.bin(s[w])] += 1;
        let x = s[w] / width;
        near_edge += u64::from((x - x.round()).abs() < 1e-6 * x.max(1.0));
    }
    let moved: u64 = ra.histogram.iter().zip(&own).map(|(x, y)| x.abs_diff(*y)).sum();
    assert!(
        moved <= 2 * near_edge,
        "{what}: histogram: {moved} bin counts differ from its samples', {near_edge} samples near edges"
    );
}

const CASES: [(&str, Sampler); 3] =
    [("panda", Sampler::Random), ("ur5e", Sampler::Sobol), ("iiwa14", Sampler::Random)];

#[test]
fn gpu_and_cpu_agree_on_the_same_samples() {
    let Some(ctx) = common::gpu::context() else { return };
    for (robot, sampler) in CASES {
        let chain = screwbatch::model::load(robot, None).unwrap();
        let seed = common::Rng::fresh("ws_agree").next_u64();
        let o = options(20_011, sampler, seed);
        let g = workspace::run_gpu(ctx, &chain, &o, |_| Ok(())).unwrap();
        let c = workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap();
        assert_agree(&format!("gpu {robot} {sampler:?}"), &chain, &g, &c, 20_011);
        // The kernels' own time, where the adapter has timestamps: within the wall time.
        match (ctx.adapter().timestamp_query, g.kernel_s) {
            (true, Some(k)) => assert!(k > 0.0 && k < g.wall_s, "{k} s of {} s", g.wall_s),
            (false, None) => {}
            (has, k) => panic!("timestamps {has}, kernel time {k:?}"),
        }
        assert_eq!(c.kernel_s, None);
    }
}

/// A study split over every adapter (`--adapters all`; lavapipe and GL's llvmpipe here) is the
/// one-adapter study: its samples, in index order, agree with the reference within the f32
/// tolerances (each adapter took its own part of each checkpoint's range: 30,011 samples, which
/// no part divides evenly), the volume is read at N/4, N/2 and N; where the adapters computed
/// every sample alike the reductions are the one-adapter study's to the bit, and where they
/// placed every tip alike so are the occupancy and the refined study after it.
#[test]
fn a_study_split_over_every_adapter_is_the_one_adapter_study() {
    let Some(ctx) = common::gpu::context() else { return };
    let contexts = screwbatch::gpu::GpuContext::open_all().unwrap();
    let names: Vec<String> = contexts.iter().map(|c| c.adapter().line()).collect();
    eprintln!("split over {} adapters: {names:?}", contexts.len());
    let chain = screwbatch::model::load("panda", None).unwrap();
    let seed = common::Rng::fresh("ws_split").next_u64();
    let o = options(30_011, Sampler::Random, seed);
    let split = workspace::run_gpus(&contexts, &chain, &o, |_| Ok(())).unwrap();
    let reference = workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap();
    assert_agree("split over the adapters", &chain, &split, &reference, 30_011);
    let at: Vec<u64> = split.reduction.occupied_at.iter().map(|p| p.0).collect();
    assert_eq!(at, [7_502, 15_005, 30_011]);
    assert!(split.adapter.contains(&contexts[0].adapter().name), "{}", split.adapter);
    let one = workspace::run_gpu(ctx, &chain, &o, |_| Ok(())).unwrap();
    let (a, b) = (&split.reduction, &one.reduction);
    if split.samples == one.samples {
        assert_eq!((&a.counts, &a.sum_fixed, &a.histogram), (&b.counts, &b.sum_fixed, &b.histogram));
        assert_eq!((&a.max_manipulability, a.near_singular), (&b.max_manipulability, b.near_singular));
    }
    // The occupancy is a function of the tips alone, and the refinement (on the CPU) of the
    // occupancy: where the adapters placed every tip in the same voxel, both are the same.
    if a.counts == b.counts {
        assert_eq!(a.occupied_at, b.occupied_at);
        let refined = Options { save_samples: false, ..Options::new(30_011) };
        let (s, w) = (
            workspace::run_gpus(&contexts, &chain, &refined, |_| Ok(())).unwrap(),
            workspace::run_gpu(ctx, &chain, &refined, |_| Ok(())).unwrap(),
        );
        if s.reduction.counts == w.reduction.counts {
            assert_eq!(s.reduction.refined, w.reduction.refined);
            let json = |w: &workspace::Workspace| serde_json::to_string(&w.refinement).unwrap();
            assert_eq!(json(&s), json(&w));
            assert!(s.refinement.as_ref().unwrap().refinement_samples > 0);
        }
    } else {
        eprintln!("the adapters placed some tips in other voxels: compared within tolerance only");
    }
    let cpu = workspace::run_gpus(&[], &chain, &o, |_| Ok(())).unwrap_err();
    assert!(cpu.to_string().contains("adapter"), "{cpu}");
}

/// Shards of a uniform study merge into the single run's reduction exactly, on every backend:
/// counts, fixed-point voxel sums, histogram, maxima and extremes (integers and extremes do not
/// depend on the order of the adds; the GPU's atomics sum in the same fixed point). Three
/// shards of 30,011 samples, so that no range divides the workgroup or the lanes.
#[test]
fn shards_merge_into_the_single_run_on_every_backend() {
    use screwbatch::studies::{Shard, ShardRange};
    let chain = &screwbatch::model::load("panda", None).unwrap();
    let seed = common::Rng::fresh("ws_shards").next_u64();
    let o = Options { save_samples: false, ..options(30_011, Sampler::Random, seed) };
    type Run<'a> = Box<dyn Fn(&Options) -> workspace::Workspace + 'a>;
    let mut backends: Vec<(&str, Run)> = vec![
        ("cpu-ref", Box::new(|o: &Options| workspace::run_cpu(chain, o, |_| Ok(())).unwrap())),
        ("cpu", Box::new(|o: &Options| workspace::run_fast(chain, o, |_| Ok(())).unwrap())),
    ];
    if let Some(ctx) = common::gpu::context() {
        backends.push((
            "gpu",
            Box::new(move |o: &Options| workspace::run_gpu(ctx, chain, o, |_| Ok(())).unwrap()),
        ));
    }
    for (name, run) in &backends {
        let single = run(&o).reduction;
        let mut merged: Option<workspace::Reduction> = None;
        for k in 1..=3 {
            let part = run(&Options { shard: Some(Shard { index: k, count: 3 }), ..o.clone() }).reduction;
            assert_eq!(part.occupied_at.len(), 1, "{name}: one reading, at the shard's end");
            match merged.as_mut() {
                Some(m) => m.merge(&part).unwrap(),
                None => merged = Some(part),
            }
        }
        let m = merged.unwrap();
        assert_eq!(m.counts, single.counts, "{name}: counts");
        assert_eq!(m.sum_fixed, single.sum_fixed, "{name}: voxel sums");
        assert_eq!(m.histogram, single.histogram, "{name}: histogram");
        assert_eq!(m.max_manipulability, single.max_manipulability, "{name}: maxima");
        assert_eq!(m.max_inverse_condition, single.max_inverse_condition, "{name}: maxima");
        assert_eq!((m.bbox_min, m.bbox_max), (single.bbox_min, single.bbox_max), "{name}: bounding box");
        assert_eq!((m.reach_min, m.reach_max), (single.reach_min, single.reach_max), "{name}: reach");
        assert_eq!((m.near_singular, m.outside), (single.near_singular, single.outside), "{name}");
        assert!(single.counts.iter().sum::<u64>() + single.outside == 30_011, "{name}: every sample counted");
    }

    // merge_shards: any order, every shard once; the table that a study writes reads back as
    // its reduction (the per-voxel fields; the extremes are the summary's).
    let (_, run) = &backends[1];
    let shard = |k| Options { shard: Some(Shard { index: k, count: 3 }), ..o.clone() };
    let parts: Vec<_> = [3, 1, 2]
        .map(|k| {
            let w = run(&shard(k));
            let r = w.reduction.clone();
            // A shard's summary: its own samples, [first, end), not the study's.
            let (range, summary) =
                (ShardRange::of(Shard { index: k, count: 3 }, 30_011), w.summary(chain, &shard(k)));
            let taken = (range.end - range.first) as f64;
            assert!(range.first > 0 || k == 1, "shard {k}: {range:?}");
            let singular = &summary.measures.near_singular;
            assert_eq!(singular.fraction, r.near_singular as f64 / taken, "shard {k}");
            assert_eq!(summary.run.throughput_per_s, taken / w.wall_s, "shard {k}");
            let table = w.voxel_table();
            let sums: Vec<u64> =
                (0..r.counts.len()).filter(|&v| r.is_occupied(v)).map(|v| r.sum_fixed[v]).collect();
            let mut back = workspace::Workspace::reduction_from_table(
                &w.grid,
                &table,
                &sums,
                r.histogram.clone(),
                r.hist_max,
                "voxels",
            )
            .unwrap();
            assert_eq!((&back.counts, &back.sum_fixed, &back.refined), (&r.counts, &r.sum_fixed, &r.refined));
            assert_eq!((&back.max_manipulability, &back.histogram), (&r.max_manipulability, &r.histogram));
            (back.bbox_min, back.bbox_max, back.reach_min, back.reach_max) =
                (r.bbox_min, r.bbox_max, r.reach_min, r.reach_max);
            (back.near_singular, back.outside) = (r.near_singular, r.outside);
            (range, back)
        })
        .into();
    let single = run(&o).reduction;
    let m = workspace::merge_shards(parts.clone()).unwrap();
    assert_eq!(
        (&m.counts, &m.sum_fixed, &m.histogram),
        (&single.counts, &single.sum_fixed, &single.histogram)
    );
    assert_eq!(m.occupied_at.iter().map(|p| p.0).collect::<Vec<_>>(), [10_003, 20_007, 30_011]);
    assert_eq!(m.occupied_at.last().unwrap().1, single.occupied());
    let missing = workspace::merge_shards(parts[..2].to_vec()).unwrap_err().to_string();
    assert!(missing.contains("shards [2] of 3 are missing"), "{missing}");
    let twice =
        workspace::merge_shards(vec![parts[0].clone(), parts[0].clone(), parts[1].clone()]).unwrap_err();
    assert!(twice.to_string().contains("shard 3 is given twice"), "{twice}");
    let bad =
        workspace::Workspace::reduction_from_table(&run(&o).grid, &[0.0; 10], &[0], vec![0; 4], 1.0, "v.npy");
    assert!(bad.unwrap_err().to_string().starts_with("v.npy: 10 values and 1 sums"));
    // A voxel table's rows are placed by their integer coordinates, each within the grid.
    let grid = workspace::Grid { origin: [0.0; 3], voxel: 0.5, dims: [2, 3, 4] };
    let row = |ix: [f64; 3]| [&ix[..], &[0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0]].concat();
    let table =
        |ix| workspace::Workspace::reduction_from_table(&grid, &row(ix), &[7], vec![0; 4], 1.0, "v.npy");
    let placed = table([1.0, 2.0, 3.0]).unwrap();
    assert_eq!((placed.counts[23], placed.sum_fixed[23], placed.occupied()), (5, 7, 1)); // 1 + 2 (2 + 3·3)
    for ix in [[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 4.0], [-1.0, 0.0, 0.0], [0.5, 0.0, 0.0]] {
        let e = table(ix).unwrap_err().to_string();
        assert!(e.contains(&format!("a voxel at {ix:?}, outside the grid of [2, 3, 4] voxels")), "{e}");
    }
    // Shards of another split, or none.
    let mut other = parts[0].clone(); // shard 3
    other.0.count = 4;
    let e = workspace::merge_shards(vec![parts[1].clone(), other.clone(), parts[2].clone()]).unwrap_err();
    assert!(e.to_string().contains("shard 3 of 4, beside shards of 3"), "{e}"); // the odd one out
    let e = workspace::merge_shards(vec![other, parts[1].clone()]).unwrap_err().to_string();
    assert!(e.contains("shard 1 of 3, beside shards of 4"), "{e}"); // at a tie, against the first
    let e = workspace::merge_shards(vec![]).unwrap_err().to_string();
    assert!(e.contains("none given"), "{e}");
}

#[test]
fn fast_cpu_path_and_reference_agree_on_the_same_samples() {
    for (robot, sampler) in CASES {
        let chain = screwbatch::model::load(robot, None).unwrap();
        let seed = common::Rng::fresh("ws_fast").next_u64();
        let o = options(20_011, sampler, seed);
        let f = workspace::run_fast(&chain, &o, |_| Ok(())).unwrap();
        let c = workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap();
        assert_eq!(f.backend, "cpu");
        assert_agree(&format!("cpu {robot} {sampler:?}"), &chain, &f, &c, 20_011);
    }
}

/// A chain whose mimic joint is coupled (the PR2's gripper: one coordinate drives the finger and
/// its tip), on the fast path and the GPU, against the reference on the same samples.
#[test]
fn coupled_mimic_chains_on_every_backend() {
    let path = format!("{}/tests/data/urdf/pr2.urdf", env!("CARGO_MANIFEST_DIR"));
    let chain =
        urdf::chain_from_file(std::path::Path::new(&path), Some("r_gripper_l_finger_tip_link")).unwrap();
    assert!(chain.is_coupled());
    let seed = common::Rng::fresh("ws_coupled").next_u64();
    // The torso's travel and the long arm make a wide grid: 5 cm voxels keep it small.
    let o = Options { voxel: 0.05, ..options(4_099, Sampler::Random, seed) };
    let f = workspace::run_fast(&chain, &o, |_| Ok(())).unwrap();
    let c = workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap();
    assert_agree("cpu pr2 gripper", &chain, &f, &c, 4_099);
    if let Some(ctx) = common::gpu::context() {
        let g = workspace::run_gpu(ctx, &chain, &o, |_| Ok(())).unwrap();
        assert_agree("gpu pr2 gripper", &chain, &g, &c, 4_099);
    }
}

fn planar_2r(l1: f64, l2: f64, base_yaw: bool) -> screwbatch::Chain {
    let yaw = if base_yaw {
        r#"<joint name="yaw" type="continuous"><parent link="w"/><child link="a"/><axis xyz="0 0 1"/></joint><link name="w"/>"#
    } else {
        ""
    };
    let axis = if base_yaw { "0 1 0" } else { "0 0 1" };
    let text = format!(
        r#"<robot name="2r">{yaw}<link name="a"/><link name="b"/><link name="c"/><link name="t"/>
        <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="{axis}"/></joint>
        <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="{l1} 0 0"/><axis xyz="{axis}"/></joint>
        <joint name="f" type="fixed"><parent link="c"/><child link="t"/><origin xyz="{l2} 0 0"/></joint></robot>"#
    );
    urdf::chain_from_str(&text, "2r", None).unwrap()
}

#[test]
fn planar_2r_manipulability_is_l1_l2_sin_theta2() {
    let (l1, l2) = (0.7, 0.4);
    let chain = planar_2r(l1, l2, false);
    let o = options(4_099, Sampler::Random, 7);
    let mut runs = vec![
        workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap(),
        workspace::run_fast(&chain, &o, |_| Ok(())).unwrap(),
    ];
    if let Some(ctx) = common::gpu::context() {
        runs.push(workspace::run_gpu(ctx, &chain, &o, |_| Ok(())).unwrap());
    }
    for ws in runs {
        let tol = if ws.backend == "cpu-ref" { 1e-12 } else { 2e-6 };
        let cols = 2 + SAMPLE_TAIL.len();
        for s in ws.samples.as_ref().unwrap().chunks_exact(cols) {
            let expected = l1 * l2 * s[1].sin().abs();
            let got = s[2 + 8]; // manipulability_translation
            assert!((got - expected).abs() <= tol, "{}: θ2 = {}: {got} vs {expected}", ws.backend, s[1]);
        }
    }
}

#[test]
fn shell_volume_converges() {
    let (l1, l2) = (0.7, 0.4);
    let chain = planar_2r(l1, l2, true);
    let (outer, inner) = (l1 + l2, l1 - l2);
    let exact = 4.0 / 3.0 * PI * (outer.powi(3) - inner.powi(3));
    let voxel = 0.04;
    let mut o = Options::new(400_000);
    o.voxel = voxel;
    o.refine = None;
    let ws = match common::gpu::context() {
        Some(ctx) => workspace::run_gpu(ctx, &chain, &o, |_| Ok(())).unwrap(),
        None => workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap(),
    };
    let s = ws.summary(&chain, &o);
    let v: Vec<f64> = s.measures.volume_convergence.iter().map(|c| c.reachable_volume_m3).collect();
    assert!(v[0] <= v[1] && v[1] <= v[2], "the estimate grows with samples: {v:?}");
    // Voxels that a boundary cuts count whole: the estimate may exceed the volume by at most the
    // boundary band, the surfaces' area times one voxel diagonal.
    let band = 4.0 * PI * (outer * outer + inner * inner) * voxel * 3f64.sqrt();
    let err = s.measures.reachable_volume_m3 - exact;
    eprintln!(
        "shell: estimate {:.4} m³ (N/4 {:.4}, N/2 {:.4}), exact {exact:.4} m³, band {band:.4}",
        v[2], v[0], v[1]
    );
    assert!(err.abs() <= band, "estimate {} vs exact {exact}", s.measures.reachable_volume_m3);
    assert!((v[2] - exact).abs() < (v[1] - exact).abs(), "more samples bring the estimate closer: {v:?}");
    assert!((s.measures.reach_max_m - outer).abs() < 1e-3 && (s.measures.reach_min_m - inner).abs() < 1e-2);
}

/// Whether each voxel of `grid` meets the solid shell `inner ≤ |p| ≤ outer`, to within `slack`:
/// the shell arm's reachable voxels.
fn shell_voxels(grid: &workspace::Grid, inner: f64, outer: f64, slack: f64) -> Vec<bool> {
    (0..grid.len())
        .map(|v| {
            let (ix, _) = grid.centre(v);
            let (mut near, mut far) = (0.0f64, 0.0f64);
            for a in 0..3 {
                let lo = grid.origin[a] + ix[a] as f64 * grid.voxel;
                let hi = lo + grid.voxel;
                near += (0.0f64.clamp(lo, hi)).powi(2);
                far += lo.abs().max(hi.abs()).powi(2);
            }
            near.sqrt() <= outer + slack && far.sqrt() >= inner - slack
        })
        .collect()
}

/// The shell arm's pilot: 40,000 uniform samples in 5 cm voxels (46% of the shell's voxels),
/// then `refine`.
fn shell_pilot(refine: Option<Refine>) -> Options {
    Options { voxel: 0.05, seed: 11, refine, ..Options::new(40_000) }
}

/// The shell arm (a yaw, then a planar 2R) reaches the solid shell between |l1 − l2| and
/// l1 + l2. From a pilot too small to cover it, boundary refinement reaches within 1% of the
/// shell's voxel count, adds no voxel the shell does not meet (every refinement sample is a
/// real configuration within the limits), and leaves the uniform samples' counts, histogram and
/// near-singular count as they were.
#[test]
fn refinement_converges_on_the_shell_arm_and_adds_only_reachable_voxels() {
    let (l1, l2) = (0.7, 0.4);
    let chain = planar_2r(l1, l2, true);
    let refine = Refine { tolerance: 0.0002, max_samples: 4_000_000 };
    let pilot = shell_pilot(None).samples;
    type Progress = fn(u64) -> screwbatch::Result<()>;
    type Run = fn(&screwbatch::Chain, &Options, Progress) -> screwbatch::Result<workspace::Workspace>;
    let runs: [(&str, Run); 2] =
        [("cpu", |c, o, p| workspace::run_fast(c, o, p)), ("cpu-ref", |c, o, p| workspace::run_cpu(c, o, p))];
    for (name, run) in runs {
        let uniform = shell_pilot(None);
        let refined = Options { refine: Some(refine), ..uniform.clone() };
        let (u, r) = (run(&chain, &uniform, |_| Ok(())).unwrap(), run(&chain, &refined, |_| Ok(())).unwrap());
        let reachable = shell_voxels(&r.grid, l1 - l2, l1 + l2, 1e-5);
        let exact = reachable.iter().filter(|&&x| x).count() as f64;
        let stray = (0..r.grid.len()).filter(|&v| r.reduction.is_occupied(v) && !reachable[v]).count();
        assert_eq!(stray, 0, "{name}: voxels the shell does not meet");
        let (before, after) = (u.reduction.occupied() as f64, r.reduction.occupied() as f64);
        let summary = r.summary(&chain, &refined);
        let rounds = &summary.refinement.as_ref().unwrap().rounds;
        eprintln!(
            "{name}: exact {exact} voxels, uniform {before}, refined {after} in {} rounds",
            rounds.len()
        );
        assert!(before < 0.9 * exact, "{name}: the pilot alone should leave the shell unfinished");
        assert!((after - exact).abs() <= 0.01 * exact, "{name}: refined {after} voxels of {exact}");
        assert!(summary.refinement.as_ref().unwrap().converged, "{name}");
        // The rounds' record: each draws at most PER_VOXEL per frontier voxel, and the last ends
        // on the study's samples and volume.
        let mut drawn = pilot;
        for round in rounds {
            assert!(round.samples - drawn <= PER_VOXEL * round.frontier_voxels, "{name}: {round:?}");
            drawn = round.samples;
        }
        let refinement_samples = summary.refinement.as_ref().unwrap().refinement_samples;
        assert_eq!(drawn, pilot + refinement_samples, "{name}");
        assert_eq!(
            rounds.last().unwrap().reachable_volume_m3,
            summary.measures.reachable_volume_m3,
            "{name}"
        );
        assert_eq!(u.reduction.counts, r.reduction.counts, "{name}: the uniform counts are untouched");
        assert_eq!(u.reduction.histogram, r.reduction.histogram, "{name}");
        assert_eq!(u.reduction.near_singular, r.reduction.near_singular, "{name}");
        assert_eq!(
            summary.refinement.as_ref().unwrap().uniform_volume_m3,
            u.summary(&chain, &uniform).measures.reachable_volume_m3
        );
    }
}

/// Refined shards merge: on the shell arm, three shards of the 40,000-sample pilot, each refined
/// on its own boundary within its share of the budget, merge into a map within 1% of the
/// shell's exact voxel count, with no voxel the shell does not meet, the uniform counts and
/// histogram of the uniform single run exactly, and each shard's rounds in the merged
/// refinement. A study of one shard (1/1) is the unsharded study, to the bit.
#[test]
fn refined_shards_merge_on_the_shell_arm() {
    use screwbatch::studies::{Shard, ShardRange};
    let (l1, l2) = (0.7, 0.4);
    let chain = planar_2r(l1, l2, true);
    let refine = Refine { tolerance: 0.0002, max_samples: 4_000_000 };
    let uniform = shell_pilot(None);
    let refined = Options { refine: Some(refine), ..uniform.clone() };
    let shard = |index, count| Options { shard: Some(Shard { index, count }), ..refined.clone() };
    type Progress = fn(u64) -> screwbatch::Result<()>;
    type Run = fn(&screwbatch::Chain, &Options, Progress) -> screwbatch::Result<workspace::Workspace>;
    let runs: [(&str, Run); 2] =
        [("cpu", |c, o, p| workspace::run_fast(c, o, p)), ("cpu-ref", |c, o, p| workspace::run_cpu(c, o, p))];
    for (name, run) in runs {
        let single = run(&chain, &refined, |_| Ok(())).unwrap();
        let one = run(&chain, &shard(1, 1), |_| Ok(())).unwrap();
        assert_eq!(one.reduction.refined, single.reduction.refined, "{name}: shard 1/1");
        let json = |w: &workspace::Workspace| serde_json::to_string(&w.refinement).unwrap();
        assert_eq!(json(&one), json(&single), "{name}: shard 1/1");

        let u = run(&chain, &uniform, |_| Ok(())).unwrap();
        let parts: Vec<_> = (1..=3).map(|k| (k, run(&chain, &shard(k, 3), |_| Ok(())).unwrap())).collect();
        let merged = workspace::merge_shards(
            parts
                .iter()
                .map(|(k, w)| (ShardRange::of(Shard { index: *k, count: 3 }, 40_000), w.reduction.clone()))
                .collect(),
        )
        .unwrap();
        let refinement = workspace::merge_refinements(
            &u.grid,
            &merged,
            parts.iter().map(|(k, w)| (*k, w.refinement.clone())).collect(),
        )
        .unwrap()
        .unwrap();
        assert_eq!(merged.counts, u.reduction.counts, "{name}: the uniform counts");
        assert_eq!(merged.histogram, u.reduction.histogram, "{name}: the uniform histogram");
        let reachable = shell_voxels(&u.grid, l1 - l2, l1 + l2, 1e-5);
        let exact = reachable.iter().filter(|&&x| x).count() as f64;
        let stray = (0..u.grid.len()).filter(|&v| merged.is_occupied(v) && !reachable[v]).count();
        assert_eq!(stray, 0, "{name}: voxels the shell does not meet");
        let occupied = merged.occupied() as f64;
        eprintln!("{name}: exact {exact} voxels, three refined shards merged {occupied}");
        assert!((occupied - exact).abs() <= 0.01 * exact, "{name}: merged {occupied} voxels of {exact}");
        for (k, w) in &parts {
            assert!(merged.occupied() >= w.reduction.occupied(), "{name}: shard {k}");
            let own = w.refinement.as_ref().unwrap();
            let listed = &refinement.shards[*k as usize - 1];
            assert_eq!((listed.index, listed.refinement_samples), (*k, own.refinement_samples));
            assert!(own.max_samples <= 4_000_000 / 3 + 1, "{name}: shard {k}'s share of the budget");
        }
        assert_eq!(refinement.max_samples, 4_000_000, "{name}: the shares add up to the budget");
        assert!(refinement.rounds.is_empty() && refinement.converged, "{name}");
        assert_eq!(refinement.uniform_volume_m3, u.summary(&chain, &uniform).measures.reachable_volume_m3);
        // The shards drew different perturbations: their rounds are not one another's.
        assert_ne!(json(&parts[0].1), json(&parts[1].1), "{name}");
    }
    // A uniform shard beside refined ones is another study.
    let u2 = workspace::run_fast(
        &chain,
        &Options { shard: Some(Shard { index: 2, count: 2 }), ..uniform.clone() },
        |_| Ok(()),
    )
    .unwrap();
    let r1 = workspace::run_fast(&chain, &shard(1, 2), |_| Ok(())).unwrap();
    let err = workspace::merge_refinements(&u2.grid, &u2.reduction, vec![(1, r1.refinement), (2, None)])
        .unwrap_err();
    assert!(err.to_string().contains("shard 2 is uniform"), "{err}");
}

/// A refined study is a pure function of its options: the same on one thread as on all.
#[test]
fn refinement_does_not_depend_on_the_threads() {
    let chain = screwbatch::model::load("ur5e", None).unwrap();
    let o = Options { voxel: 0.1, seed: 5, ..Options::new(20_000) };
    let all = workspace::run_fast(&chain, &o, |_| Ok(())).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let one = pool.install(|| workspace::run_fast(&chain, &o, |_| Ok(())).unwrap());
    assert_eq!(all.reduction.refined, one.reduction.refined);
    assert_eq!(all.reduction.max_manipulability, one.reduction.max_manipulability);
    let rounds = |w: &workspace::Workspace| serde_json::to_string(&w.refinement).unwrap();
    assert_eq!(rounds(&all), rounds(&one));
    assert!(all.refinement.as_ref().unwrap().refinement_samples > 0);
}

#[test]
fn sobol_points_are_stratified_and_scrambled() {
    let m = 10;
    let n = 1u32 << m;
    let directions = sampling::sobol_directions(sampling::SOBOL_MAX_DIMS);
    for seed in [0u32, 12345] {
        for dim in 0..sampling::SOBOL_MAX_DIMS as u32 {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let bits = sampling::sample_bits(Sampler::Sobol, &directions, seed, i, dim);
                let cell = (bits >> (32 - m)) as usize;
                assert!(!seen[cell], "seed {seed}, dim {dim}: two of the first {n} points in one interval");
                seen[cell] = true;
            }
        }
        // Dimensions 0 and 1 form a (0, m, 2)-net: every 2^a × 2^(m−a) box holds one point.
        for a in 0..=m {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let x =
                    sampling::sample_bits(Sampler::Sobol, &directions, seed, i, 0) >> (32 - a).min(31) as u32;
                let x = if a == 0 { 0 } else { x };
                let y = if a == m {
                    0
                } else {
                    sampling::sample_bits(Sampler::Sobol, &directions, seed, i, 1) >> (32 - (m - a))
                };
                let cell = ((x as usize) << (m - a)) | y as usize;
                assert!(!seen[cell], "seed {seed}: box {a} × {} holds two points", m - a);
                seen[cell] = true;
            }
        }
    }
    // Scrambling changes the points.
    let a = sampling::sample_bits(Sampler::Sobol, &directions, 1, 5, 3);
    let b = sampling::sample_bits(Sampler::Sobol, &directions, 2, 5, 3);
    assert_ne!(a, b);
}

#[test]
fn samples_are_pure_functions_of_seed_and_index() {
    let chain = screwbatch::model::load("panda", None).unwrap();
    let plan = Plan::new(&chain, Sampler::Random, 42).unwrap();
    assert_eq!(plan.sample(&chain, 1000).q, plan.sample(&chain, 1000).q);
    assert_ne!(plan.sample(&chain, 1000).q, plan.sample(&chain, 1001).q);
    let other = Plan::new(&chain, Sampler::Random, 43).unwrap();
    assert_ne!(plan.sample(&chain, 1000).q, other.sample(&chain, 1000).q);
    for s in (0..500).map(|i| plan.sample(&chain, i)) {
        chain.check_configuration(&s.q, "sample", 0, true).unwrap();
    }
}

/// A study in many dispatches is the study in few: with its chunks capped at 999 samples (the
/// cap stands in for a small adapter's binding, which sizes the chunks of saved samples), the
/// 20,011 Panda samples run in 23 dispatches, several to each of the checkpoints' ranges (N/4,
/// N/2, N), and give the same samples, reduction and volume readings, to the bit.
#[test]
fn a_study_in_small_chunks_is_the_study_in_large_ones() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut chunked = common::gpu::new_context().unwrap();
    chunked.set_max_chunk_items(Some(999));
    let chain = screwbatch::model::load("panda", None).unwrap();
    let o = options(20_011, Sampler::Random, common::Rng::fresh("ws_chunks").next_u64());
    let (one, many) = (
        workspace::run_gpu(ctx, &chain, &o, |_| Ok(())),
        workspace::run_gpu(&chunked, &chain, &o, |_| Ok(())),
    );
    let (one, many) = (one.unwrap(), many.unwrap());
    assert_eq!(many.samples, one.samples, "the saved samples");
    assert_eq!(format!("{:?}", many.reduction), format!("{:?}", one.reduction));
    let readings: Vec<u64> = one.reduction.occupied_at.iter().map(|r| r.0).collect();
    assert_eq!(readings, [5_002, 10_005, 20_011]);
}

/// The fused kernel takes chains of up to 32 joints (the most it unrolls and keeps in
/// registers): a random 32-joint chain's study agrees with the reference on the same samples,
/// and a 33-joint chain is refused by name, before any sample.
#[test]
fn the_gpu_study_takes_32_joints_and_refuses_33() {
    let Some(ctx) = common::gpu::context() else { return };
    let mut rng = common::Rng::fresh("ws_32_joints");
    let chain = common::random_chain(&mut rng, 32);
    // Its reach bound is 26 m: half-metre voxels keep the grid to 2e5 of them.
    let o = Options { voxel: 0.5, ..options(2_011, Sampler::Random, rng.next_u64()) };
    let g = workspace::run_gpu(ctx, &chain, &o, |_| Ok(())).unwrap();
    let c = workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap();
    assert_agree("gpu, 32 joints", &chain, &g, &c, 2_011);
    let long = common::random_chain(&mut rng, 33);
    let err = workspace::run_gpu(ctx, &long, &o, |_| Ok(())).unwrap_err().to_string();
    assert!(err.contains("up to 32 joints, not 33"), "{err}");
}

#[test]
fn bad_inputs_are_refused() {
    let chain = screwbatch::model::load("panda", None).unwrap();
    let err = workspace::run_cpu(&chain, &Options::new(0), |_| Ok(())).unwrap_err().to_string();
    assert!(err.contains("samples = 0"), "{err}");
    let mut o = Options::new(10);
    o.voxel = -1.0;
    assert!(workspace::run_cpu(&chain, &o, |_| Ok(())).unwrap_err().to_string().contains("voxel = -1"));
    if let Some(ctx) = common::gpu::context() {
        let mut o = Options::new(10);
        o.voxel = 0.002;
        let err = workspace::run_gpu(ctx, &chain, &o, |_| Ok(())).unwrap_err().to_string();
        assert!(err.contains("voxel = 0.002") && err.contains("MiB"), "{err}");
    }
}

/// The summary's measures are its samples' own: on 20,000 saved UR5e samples (fast path, no
/// refinement), each manipulability percentile lies within one histogram bin of the samples'
/// empirical quantile (the histogram interpolates within the bin that holds it; its range is
/// 1.25 times the largest of the first 2048), `max` is the largest sample, the near-singular
/// count and fraction are those of the samples whose σ_min is below the threshold, the volume
/// is read at N/4, N/2 and N and ends on the occupied voxels, the bounding box and the reach
/// are the tips' extremes, and the throughput is the samples over the wall time.
#[test]
fn the_summary_reads_its_samples() {
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let o = options(20_000, Sampler::Random, 3);
    let w = workspace::run_fast(&chain, &o, |_| Ok(())).unwrap();
    let s = w.summary(&chain, &o);
    let m = &s.measures;
    assert_eq!(m.samples_outside_grid, 0);
    let dof = chain.dof();
    let col = |name: &str| dof + SAMPLE_TAIL.iter().position(|c| *c == name).unwrap();
    let rows: Vec<&[f64]> = w.samples.as_ref().unwrap().chunks_exact(dof + SAMPLE_TAIL.len()).collect();
    assert_eq!(rows.len(), 20_000);

    let mut manipulability: Vec<f64> = rows.iter().map(|r| r[col("manipulability")]).collect();
    manipulability.sort_by(f64::total_cmp);
    let p = &m.manipulability;
    assert_eq!(p.bin_width, p.histogram_max / 256.0);
    // The histogram spans 1.25 times the largest of the first 2048 samples (the pilot, drawn by
    // the reference: within the measures' f32 tolerance, 2e-5, of the fast path's).
    let pilot = rows[..2048].iter().map(|r| r[col("manipulability")]).fold(0.0, f64::max);
    assert!((p.histogram_max - 1.25 * pilot).abs() <= 1.25 * 2e-5, "{} for {pilot}", p.histogram_max);
    for (f, got) in
        [(0.01, p.p1), (0.05, p.p5), (0.25, p.p25), (0.5, p.p50), (0.75, p.p75), (0.95, p.p95), (0.99, p.p99)]
    {
        let exact = manipulability[(f * 20_000.0) as usize];
        assert!((got - exact).abs() <= p.bin_width, "p{}: {got} against the samples' {exact}", f * 100.0);
    }
    assert_eq!(p.max, *manipulability.last().unwrap());

    let near =
        rows.iter().filter(|r| r[col("sigma_min")] < workspace::DEFAULT_SIGMA_THRESHOLD).count() as u64;
    assert!(near > 0, "some samples are near-singular");
    let n = &m.near_singular;
    assert_eq!((n.count, n.fraction, n.sigma_min_below), (near, near as f64 / 20_000.0, 1e-2));

    let cell = w.grid.voxel.powi(3);
    let at: Vec<(u64, f64)> =
        m.volume_convergence.iter().map(|v| (v.samples, v.reachable_volume_m3)).collect();
    assert_eq!(at.iter().map(|a| a.0).collect::<Vec<_>>(), [5_000, 10_000, 20_000]);
    assert!(at.windows(2).all(|a| a[0].1 <= a[1].1), "{at:?}");
    assert_eq!(m.occupied_voxels, w.reduction.occupied());
    assert_eq!(
        (at[2].1, m.reachable_volume_m3),
        (m.occupied_voxels as f64 * cell, m.occupied_voxels as f64 * cell)
    );

    for a in 0..3 {
        let tips = || rows.iter().map(|r| r[col(["x", "y", "z"][a])]);
        assert_eq!(m.bounding_box.min[a], tips().fold(f64::INFINITY, f64::min), "bounding box, axis {a}");
        assert_eq!(m.bounding_box.max[a], tips().fold(f64::NEG_INFINITY, f64::max), "bounding box, axis {a}");
    }
    let reach: Vec<f64> = rows
        .iter()
        .map(|r| (r[col("x")].powi(2) + r[col("y")].powi(2) + r[col("z")].powi(2)).sqrt())
        .collect();
    let (near_m, far_m) =
        (reach.iter().copied().fold(f64::INFINITY, f64::min), reach.iter().copied().fold(0.0, f64::max));
    assert!(
        (m.reach_min_m - near_m).abs() < 1e-12 && (m.reach_max_m - far_m).abs() < 1e-12,
        "reach {near_m}..{far_m}"
    );

    assert_eq!(s.run.throughput_per_s, 20_000.0 / w.wall_s);
    assert_eq!((s.study.samples, s.study.dof, s.study.voxel_m), (20_000, 6, 0.02));

    // The voxel table: a row per occupied voxel, its centre, and its samples' count, mean and
    // largest manipulability, from the samples whose tip the grid places in it (the mean to the
    // fixed point's unit per sample, 1 / sum_scale, 2^-31 of the histogram's range, and f32's
    // 6e-8 of the mean).
    let mut by_voxel = std::collections::HashMap::new();
    for r in &rows {
        let v = w.grid.cell(&[r[col("x")], r[col("y")], r[col("z")]]).expect("inside the grid");
        let e = by_voxel.entry(v).or_insert((0u64, 0.0, 0.0f64));
        let m = r[col("manipulability")];
        *e = (e.0 + 1, e.1 + m, e.2.max(m));
    }
    let columns = workspace::Workspace::VOXEL_COLUMNS;
    let at = |name: &str| columns.iter().position(|c| *c == name).unwrap();
    let table = w.voxel_table();
    assert_eq!(table.len(), by_voxel.len() * columns.len());
    for row in table.chunks_exact(columns.len()) {
        let centre: [f64; 3] = std::array::from_fn(|a| row[at(["x", "y", "z"][a])]);
        for a in 0..3 {
            let want = w.grid.origin[a] + (row[a] + 0.5) * w.grid.voxel;
            assert!((centre[a] - want).abs() < 1e-12, "{row:?}: axis {a}, {want}");
        }
        let (count, sum, max) = by_voxel[&w.grid.cell(&centre).unwrap()];
        assert_eq!(row[at("count")], count as f64, "{row:?}");
        let mean = sum / count as f64;
        let mean_tol = 1e-7 * mean + 1.0 / w.reduction.sum_scale;
        assert!((row[at("mean_manipulability")] - mean).abs() <= mean_tol, "{row:?}: mean {mean}");
        assert_eq!(row[at("max_manipulability")], max, "{row:?}");
        assert_eq!(row[at("refinement_count")], 0.0, "{row:?}");
    }
}

/// A budget spent before the volume settles: on the shell arm, from the 40,000-sample pilot with
/// 60,000 samples left for refinement, every round but the last draws at most half of what was
/// left (so that rounds remain), the last is thinned to what remains, the refinement stops
/// unconverged within its budget having spent most of it, and every voxel it adds is the shell's.
#[test]
fn a_spent_budget_stops_the_refinement_unconverged_and_within_it() {
    let (l1, l2) = (0.7, 0.4);
    let chain = planar_2r(l1, l2, true);
    let pilot = shell_pilot(None).samples;
    let budget = pilot + 60_000;
    let refine = Refine { tolerance: 0.0002, max_samples: budget };
    let o = shell_pilot(Some(refine));
    let w = workspace::run_fast(&chain, &o, |_| Ok(())).unwrap();
    let r = w.refinement.as_ref().unwrap();
    assert!(!r.converged, "{r:?}");
    let drawn = r.rounds.last().unwrap().samples;
    assert_eq!(drawn, pilot + r.refinement_samples);
    assert!(drawn <= budget && drawn > budget - 600, "{drawn} samples of a budget of {budget}");
    let mut before = pilot;
    for round in &r.rounds[..r.rounds.len() - 1] {
        let left = budget - before;
        assert!(round.samples - before <= (left / 2).max(round.frontier_voxels), "{round:?}, {left} left");
        before = round.samples;
    }
    assert!(r.rounds.len() >= 2, "{:?}", r.rounds);
    let reachable = shell_voxels(&w.grid, l1 - l2, l1 + l2, 1e-5);
    assert!((0..w.grid.len()).all(|v| !w.reduction.is_occupied(v) || reachable[v]));
}

/// The stopping rule: the rounds go on while each changes the occupied volume by at least the
/// tolerance, as a fraction of the volume after it, and the first round that changes it by less
/// is the last. On the shell arm at a tolerance of 1%, from the 40,000-sample pilot (46% of the
/// shell), the rounds' record bears it out, over two rounds at least.
#[test]
fn the_first_round_to_change_the_volume_less_than_the_tolerance_is_the_last() {
    let chain = planar_2r(0.7, 0.4, true);
    let refine = Refine { tolerance: 0.01, max_samples: 4_000_000 };
    let o = shell_pilot(Some(refine));
    let w = workspace::run_fast(&chain, &o, |_| Ok(())).unwrap();
    let r = w.refinement.as_ref().unwrap();
    assert!(r.converged && r.rounds.len() >= 2, "{r:?}");
    let mut before = r.uniform_volume_m3;
    for (k, round) in r.rounds.iter().enumerate() {
        let change = (round.reachable_volume_m3 - before) / round.reachable_volume_m3;
        let last = k + 1 == r.rounds.len();
        assert_eq!(change < 0.01, last, "round {k} changed the volume by {change}: {:?}", r.rounds);
        before = round.reachable_volume_m3;
    }
}

/// Every backend's progress: it hears the samples done in order, at least every 65,536 of the
/// uniform ones and through the refinement, up to all of them; and an error from it stops the
/// study at once (the same call is the last it hears), which returns that error. The split over
/// every adapter stops too: each adapter's thread at its next dispatch.
#[test]
fn progress_is_heard_as_the_study_goes_and_an_error_from_it_stops_the_study() {
    use screwbatch::Error;
    let chain = screwbatch::model::load("panda", None).unwrap();
    let o = Options {
        voxel: 0.1,
        refine: Some(Refine { tolerance: 0.001, max_samples: 600_000 }),
        ..Options::new(300_007)
    };
    type Progress<'a> = &'a mut dyn FnMut(u64) -> screwbatch::Result<()>;
    type Run<'a> = Box<dyn Fn(&Options, Progress<'_>) -> screwbatch::Result<workspace::Workspace> + 'a>;
    let chain = &chain;
    let contexts;
    let mut runs: Vec<(&str, Run)> = vec![
        ("cpu-ref", Box::new(|o, p| workspace::run_cpu(chain, o, p))),
        ("cpu", Box::new(|o, p| workspace::run_fast(chain, o, p))),
    ];
    if let Some(ctx) = common::gpu::context() {
        runs.push(("gpu", Box::new(move |o, p| workspace::run_gpu(ctx, chain, o, p))));
        contexts = screwbatch::gpu::GpuContext::open_all().unwrap();
        let contexts = &contexts;
        runs.push(("gpus", Box::new(move |o, p| workspace::run_gpus(contexts, chain, o, p))));
    }
    for (name, run) in &runs {
        let mut heard = vec![0];
        let w = run(&o, &mut |n| {
            heard.push(n);
            Ok(())
        })
        .unwrap();
        let total = o.samples + w.refinement.as_ref().unwrap().refinement_samples;
        assert!(heard.windows(2).all(|p| p[0] <= p[1]), "{name}: {heard:?}");
        let uniform: Vec<u64> = heard.iter().copied().filter(|&n| n <= o.samples).collect();
        if name.starts_with("cpu") {
            // (The GPU's dispatches are paced by time, the split's thread hears every 50 ms.)
            assert!(uniform.windows(2).all(|p| p[1] - p[0] <= 65_536), "{name}: {uniform:?}");
        }
        assert_eq!(heard.last(), Some(&total), "{name}");

        let mut calls = 0;
        let stopped = run(&o, &mut |_| {
            calls += 1;
            if calls == 2 { Err(Error::Interrupted) } else { Ok(()) }
        });
        assert!(matches!(stopped, Err(Error::Interrupted)), "{name}: {:?}", stopped.map(|_| ()));
        assert_eq!(calls, 2, "{name}: heard after it said stop");
    }
}

/// The options out of their range are refused by name, before any sample: a near-singular
/// threshold that is not a finite number ≥ 0, a histogram of no bins, a shard of no range.
#[test]
fn options_out_of_their_range_are_named() {
    use screwbatch::studies::Shard;
    let chain = screwbatch::model::load("ur5e", None).unwrap();
    let o = Options { voxel: 0.2, refine: None, ..Options::new(1_000) };
    let refused = |o: Options| {
        workspace::run_fast(&chain, &o, |_| panic!("a sample was taken")).unwrap_err().to_string()
    };
    for (sigma, shown) in [(f64::NAN, "NaN"), (-1.0, "-1"), (f64::INFINITY, "inf")] {
        let e = refused(Options { sigma_threshold: sigma, ..o.clone() });
        assert!(e.starts_with(&format!("sigma_threshold = {shown}: ")), "{e}");
    }
    assert!(refused(Options { hist_bins: 0, ..o.clone() }).starts_with("hist_bins = 0: "));
    for (index, count) in [(0, 2), (3, 2), (1, 0)] {
        let e = refused(Options { shard: Some(Shard { index, count }), ..o.clone() });
        assert!(e.starts_with(&format!("shard = {index}/{count}: ")), "{e}");
    }
    assert!(workspace::run_fast(&chain, &Options { sigma_threshold: 0.0, ..o }, |_| Ok(())).is_ok());
}
