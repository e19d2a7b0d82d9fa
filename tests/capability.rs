//! The capability map: the HEALPix partition against its closed forms and its equal areas, the
//! roll and its sweep against brute force, the analytic orientation set of a spherical wrist,
//! the fast path against the reference on the same samples, the query, and the errors.

mod common;

use std::collections::BTreeSet;
use std::f64::consts::PI;

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use screwbatch::kinematics::capability::{
    CapabilityMap, Orientations, RollSweep, ang2pix_ring, pix2ang_ring,
};
use screwbatch::kinematics::fk_space;
use screwbatch::lie::Pose;
use screwbatch::model::urdf;
use screwbatch::sampling::Sampler;
use screwbatch::studies::capability::{self, Options};
use screwbatch::studies::workspace::Plan;

/// Every pixel's centre maps back to the pixel, and the centres run from the north pole south,
/// ring by ring, east within a ring (the ring scheme's order), for several resolutions.
#[test]
fn healpix_centres_round_trip_in_ring_order() {
    for nside in [1, 2, 3, 4, 8, 13] {
        let npix = 12 * nside * nside;
        let mut last = (2.0, -1.0);
        for p in 0..npix {
            let (z, phi) = pix2ang_ring(nside, p);
            assert_eq!(ang2pix_ring(nside, z, phi), p, "nside {nside}: pixel {p} at z {z}, φ {phi}");
            assert!((-1.0..=1.0).contains(&z) && (0.0..2.0 * PI).contains(&phi));
            // Within a ring z is constant and φ grows; the next ring is further south.
            assert!(z < last.0 || (z == last.0 && phi > last.1), "nside {nside}: pixel {p} out of order");
            last = (z, phi);
        }
        // The closed forms' rings: 4i pixels in polar ring i, 4 nside in each of the 2 nside − 1
        // belt rings, and the poles' first pixels.
        assert_eq!(ang2pix_ring(nside, 1.0, 0.0), 0);
        assert_eq!(ang2pix_ring(nside, -1.0, 0.0), npix - 4);
    }
}

/// Uniform directions fall into the 192 pixels of nside 4 in equal numbers, to within five
/// standard deviations of the binomial count: the partition is equal-area.
#[test]
fn healpix_pixels_have_equal_areas() {
    let mut rng = common::Rng::fresh("healpix_area");
    let o = Orientations::new(192, 1).unwrap();
    let n = 960_000;
    let mut counts = vec![0u32; 192];
    for _ in 0..n {
        counts[o.direction(&rng.unit_vector()) as usize] += 1;
    }
    let p = 1.0 / 192.0;
    let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
    for (pixel, &c) in counts.iter().enumerate() {
        assert!(
            (f64::from(c) - mean).abs() < 5.0 * sd,
            "pixel {pixel}: {c} directions, expected {mean} ± {sd}"
        );
    }
}

fn turn(r: &Matrix3<f64>, axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    r * Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).into_inner()
}

/// A turn of the tool about its own z by α moves its roll by α exactly (the roll is measured
/// from the pixel's frame carried onto the tool's z), and leaves its pixel alone.
#[test]
fn turning_the_tool_about_its_z_adds_to_its_roll() {
    let mut rng = common::Rng::fresh("roll_turn");
    let o = Orientations::parse("192x12").unwrap();
    for _ in 0..2000 {
        let r = rng.pose(1.0).r;
        let alpha = rng.uniform(-PI, PI);
        let (p0, roll0) = o.pixel_and_roll(&r);
        let (p1, roll1) = o.pixel_and_roll(&turn(&r, Vector3::z(), alpha));
        assert_eq!(p0, p1);
        let d = (roll1 - roll0 - alpha).rem_euclid(2.0 * PI);
        assert!(d.min(2.0 * PI - d) < 1e-12, "roll {roll0} turned by {alpha} gave {roll1}");
    }
    // At a pixel's centre the carried frame is the centre's own: x along e_θ is roll 0, the
    // middle of the range, and so bin rolls / 2.
    let c = o.centre(57);
    let e_theta =
        Vector3::new(c.z * c.y.atan2(c.x).cos(), c.z * c.y.atan2(c.x).sin(), -(1.0 - c.z * c.z).sqrt());
    let r = Matrix3::from_columns(&[e_theta, c.cross(&e_theta), c]);
    assert_eq!(o.cell(&r), 57 * 12 + 6);
}

/// The built-in arms' flanges turn the tool about its own z; a chain whose last joint does not
/// has no sweep.
#[test]
fn roll_sweeps_of_the_builtins_and_a_chain_without_one() {
    for name in ["panda", "ur5e", "iiwa14"] {
        let chain = screwbatch::Chain::builtin(name).unwrap();
        let sweep = RollSweep::of(&chain).unwrap().unwrap_or_else(|| panic!("{name}: no sweep"));
        assert_eq!(sweep.coordinate, chain.dof() - 1);
        assert_eq!(sweep.gain.abs(), 1.0);
    }
    let chain = wrist(1.2, "0.05 0 0");
    assert_eq!(RollSweep::of(&chain).unwrap(), None, "the tool is off the last axis");
}

/// The sweep is exact: the cells of one swept sample (the Panda's, and the reversed wrist's, of
/// gain −1) are those of the same sample with its last coordinate stepped across its whole range
/// (4001 values, the limits included, far finer than a roll bin), no more and no fewer.
#[test]
fn a_swept_sample_reaches_what_its_last_joint_reaches() {
    for (chain, gain) in [(screwbatch::Chain::builtin("panda").unwrap(), 1.0), (reversed_wrist(), -1.0)] {
        let sweep = RollSweep::of(&chain).unwrap().unwrap();
        assert_eq!(sweep.gain, gain, "{}", chain.name());
        let last = chain.dof() - 1;
        let mut rng = common::Rng::fresh(&format!("sweep_exact {}", chain.name()));
        let grid = screwbatch::kinematics::reach::Grid::around(&chain, 0.05).unwrap();
        let o = Orientations::parse("192x12").unwrap();
        for _ in 0..200 {
            let mut q = rng.configuration(&chain);
            let key = CapabilityMap::key(&grid, &o, &fk_space(&chain, &q), sweep.arc(q[last]));
            let swept: BTreeSet<u32> = (0..key.span).map(|k| key.pixel * 12 + (key.roll + k) % 12).collect();
            let mut stepped = BTreeSet::new();
            for k in 0..=4000 {
                q[last] = sweep.lower + (sweep.upper - sweep.lower) * f64::from(k) / 4000.0;
                let pose = fk_space(&chain, &q);
                assert_eq!(grid.cell(&[pose.p.x, pose.p.y, pose.p.z]), Some(key.voxel as usize));
                stepped.insert(o.cell(&pose.r));
            }
            assert_eq!(swept, stepped, "{}: q = {q:?}", chain.name());
        }
    }
}

/// A spherical wrist at a point: Rz(a) Ry(b) Rz(c), with `b` in [0, beta] and the others a full
/// turn. The tool's `origin` is its offset from the wrist centre, after the last joint.
fn wrist(beta: f64, origin: &str) -> screwbatch::Chain {
    wrist_with_last(beta, origin, "0 0 1", ("-3.14159", "3.14159"))
}

/// [`wrist`] with the last joint about `axis` within `limits`.
fn wrist_with_last(beta: f64, origin: &str, axis: &str, limits: (&str, &str)) -> screwbatch::Chain {
    let (lower, upper) = limits;
    let text = format!(
        r#"<robot name="wrist"><link name="base"/><link name="w"/><link name="a"/><link name="b"/><link name="c"/><link name="tool"/>
        <joint name="at" type="fixed"><parent link="base"/><child link="w"/><origin xyz="0.013 0.007 0.011"/></joint>
        <joint name="j1" type="revolute"><parent link="w"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="0" upper="{beta}" effort="1" velocity="1"/></joint>
        <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><axis xyz="{axis}"/><limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint>
        <joint name="f" type="fixed"><parent link="c"/><child link="tool"/><origin xyz="{origin}"/></joint></robot>"#
    );
    urdf::chain_from_str(&text, "wrist", None).unwrap()
}

/// A wrist whose last joint turns the tool backwards about its z (the roll's gain −1) within
/// limits that are not symmetric, its tool 12 cm out along that axis, so that the tip sweeps
/// a cap of voxels: the sweep's arc runs from `q − upper` to `q − lower`.
fn reversed_wrist() -> screwbatch::Chain {
    wrist_with_last(1.2, "0 0 0.12", "0 0 -1", ("-0.7", "1.9"))
}

/// The spherical wrist reaches, in its one voxel, the approach directions of the cap θ ≤ β at
/// every roll, and nothing else: every pixel wholly inside the cap is reached at all 12 rolls,
/// none wholly outside it is reached (a pixel's extent is measured, not assumed). With the
/// sweep off, the same samples reach a subset of the swept cells, and nearly all of them.
#[test]
fn the_spherical_wrist_reaches_its_analytic_cap_at_every_roll() {
    let beta = 1.2;
    let chain = wrist(beta, "0 0 0");
    let o = Orientations::parse("192x12").unwrap();
    // The largest angle from a pixel's centre to a direction in it.
    let mut rng = common::Rng::fresh("wrist_cap");
    let radius = (0..200_000)
        .map(|_| {
            let d = rng.unit_vector();
            d.angle(&o.centre(o.direction(&d)))
        })
        .fold(0.0, f64::max);
    let options = Options { max_samples: 400_000, ..Options::new(400_000) };
    let swept = capability::run_cpu(&chain, &options, |_| Ok(())).unwrap();
    let plain =
        capability::run_fast(&chain, &Options { sweep: false, ..options.clone() }, |_| Ok(())).unwrap();
    let voxels = swept.map.voxels();
    assert_eq!(voxels.len(), 1, "the tip stays at the wrist centre");
    let v = voxels[0];
    let (mut inside, mut outside) = (0, 0);
    for pixel in 0..192 {
        let theta = o.centre(pixel).z.acos();
        let rolls = (0..12).filter(|&r| swept.map.reached(v, pixel * 12 + r)).count();
        if theta + radius < beta {
            assert_eq!(rolls, 12, "pixel {pixel} (θ {theta:.3}) lies inside the cap");
            inside += 1;
        } else if theta - radius > beta {
            assert_eq!(rolls, 0, "pixel {pixel} (θ {theta:.3}) lies outside the cap");
            outside += 1;
        } else {
            assert!(rolls == 0 || rolls == 12, "the wrist's last joint turns a full turn");
        }
    }
    assert!(inside >= 20 && outside >= 100, "{inside} pixels inside, {outside} outside");
    for (a, b) in plain.map.bitset(v).iter().zip(swept.map.bitset(v)) {
        assert_eq!(a & !b, 0, "a plain sample's cell lies in its swept arc");
    }
    // Plain samples, as many, reach nearly all of the same cells: the sweep adds none that
    // sampling the last joint would not reach.
    let (a, b) = (plain.map.cells_reached(v), swept.map.cells_reached(v));
    assert!(f64::from(a) >= 0.95 * f64::from(b), "plain {a} cells, swept {b}");
    assert_eq!(swept.map.count(v), swept.samples());
}

/// The fast path (f32 forward kinematics) against the reference on the same Panda samples:
/// their f32 and f64 tips differ by ~1e-6 m and rad, so a sample changes cell only within
/// ~1e-6 of a voxel face or a cell edge (voxels of 5 cm, cells ~0.3 rad wide): a few in 1e4.
/// The two maps may differ in at most 1e-3 of their bits, and D in no voxel by more than 0.01.
#[test]
fn the_fast_map_matches_the_reference_on_the_same_samples() {
    let chain = screwbatch::Chain::builtin("panda").unwrap();
    let options = Options { max_samples: 300_000, ..Options::new(300_000) };
    let fast = capability::run_fast(&chain, &options, |_| Ok(())).unwrap();
    let reference = capability::run_cpu(&chain, &options, |_| Ok(())).unwrap();
    assert_eq!(fast.samples(), reference.samples());
    let (differ, set, _) = bits_apart(&fast.map, &reference.map);
    let mut voxels = fast.map.voxels();
    voxels.extend(reference.map.voxels());
    voxels.sort_unstable();
    voxels.dedup();
    let worst = common::worst(voxels.iter().map(|&v| (fast.map.index(v) - reference.map.index(v)).abs()));
    eprintln!("fast vs reference: {differ} of {set} bits differ; worst |ΔD| {worst:e}");
    assert!(set > 1_000_000, "{set} bits: too few samples to compare");
    assert!((differ as f64) < 1e-3 * set as f64, "{differ} of {set} bits differ");
    assert!(worst <= 0.01, "D differs by {worst}");
}

/// The bits in which maps `a` and `b` differ, the bits `b` sets, and the samples by which their
/// voxels' counts differ.
fn bits_apart(a: &CapabilityMap, b: &CapabilityMap) -> (u64, u64, u64) {
    let (mut differ, mut set, mut counts) = (0u64, 0u64, 0u64);
    let mut voxels = a.voxels();
    voxels.extend(b.voxels());
    voxels.sort_unstable();
    voxels.dedup();
    for &v in &voxels {
        let (x, y) = (a.bitset(v), b.bitset(v));
        for w in 0..x.len().max(y.len()) {
            let (p, q) = (x.get(w).copied().unwrap_or(0), y.get(w).copied().unwrap_or(0));
            differ += u64::from((p ^ q).count_ones());
            set += u64::from(q.count_ones());
        }
        counts += a.count(v).abs_diff(b.count(v));
    }
    (differ, set, counts)
}

/// The GPU's fused kernel against the fast path on the same samples, at 5 cm and 192 × 12
/// cells, sizes that no chunk divides: the Panda (its roll sweep) and the UR5e by Sobol, the
/// PR2's gripper (a prismatic torso, a coupled mimic joint, no sweep) and the reversed wrist (a
/// sweep of gain −1) at random. The fast path
/// is the kernel's twin operation for operation (`src/fast/capability.rs`), so where the driver
/// rounds each f32 operation as written (lavapipe and GL's llvmpipe:
/// `common::gpu::rounds_as_written`) the maps are the same to the bit: every bit, every count,
/// every checkpoint. A driver that contracts a·b + c into one rounding (SPIR-V allows it) may
/// differ where a tip lies within f32 rounding of a voxel face or a cell edge: there 1e-4 of
/// the bits, and the counts within as many samples.
#[test]
fn the_gpu_map_is_the_fast_paths_to_the_bit_on_the_same_samples() {
    let Some(ctx) = common::gpu::context() else {
        eprintln!("no GPU adapter: skipped");
        return;
    };
    let exact = common::gpu::rounds_as_written(ctx);
    let pr2 = format!("{}/tests/data/urdf/pr2.urdf", env!("CARGO_MANIFEST_DIR"));
    let gripper =
        urdf::chain_from_file(std::path::Path::new(&pr2), Some("r_gripper_l_finger_tip_link")).unwrap();
    assert!(gripper.is_coupled());
    // Each case with the bits it sets at least, so that the comparison says something.
    let cases = [
        (screwbatch::Chain::builtin("panda").unwrap(), 300_001, Sampler::Sobol, 50_000),
        (screwbatch::Chain::builtin("ur5e").unwrap(), 99_999, Sampler::Sobol, 50_000),
        (gripper, 60_013, Sampler::Random, 50_000),
        (reversed_wrist(), 20_011, Sampler::Random, 1_000),
    ];
    for (chain, samples, sampler, bits) in cases {
        let name = chain.name().to_string();
        let seed = common::Rng::fresh(&format!("capability gpu {name}")).next_u64();
        let options = Options { max_samples: samples, sampler, seed, ..Options::new(samples) };
        let gpu = capability::run_gpu(ctx, &chain, &options, |_| Ok(())).unwrap();
        let fast = capability::run_fast(&chain, &options, |_| Ok(())).unwrap();
        assert_eq!(gpu.samples(), samples);
        let (differ, set, counts) = bits_apart(&gpu.map, &fast.map);
        eprintln!("{name}: gpu vs fast: {differ} of {set} bits differ, counts by {counts} samples");
        assert!(set > bits, "{name}: {set} bits: too few to compare");
        assert_eq!((gpu.map.outside, fast.map.outside, gpu.checkpoints.len()), (0, 0, 3));
        if exact {
            assert_eq!(
                (differ, counts),
                (0, 0),
                "{name}: the maps differ on an adapter that rounds as written"
            );
            assert_eq!(gpu.map.table(), fast.map.table(), "{name}");
            assert_eq!(format!("{:?}", gpu.checkpoints), format!("{:?}", fast.checkpoints), "{name}");
        } else {
            assert!((differ as f64) <= 1e-4 * set as f64, "{name}: {differ} of {set} bits differ");
            assert!((counts as f64) <= 1e-4 * samples as f64, "{name}: counts differ by {counts}");
            for (a, b) in gpu.checkpoints.iter().zip(&fast.checkpoints) {
                assert_eq!(a.samples, b.samples);
                assert!((a.mean_index - b.mean_index).abs() < 1e-3, "{a:?} vs {b:?}");
            }
        }
    }
}

/// Where one storage binding holds fewer slots than the grid has voxels, the device's table is
/// sparse over the voxels reached (each slot a key, a count and the bitset's words). With the
/// binding capped at 1.3 slots per voxel that the UR5e's 20,011 samples reach (the table 77%
/// full, so that probe sequences run long and wrap), the map is the uncapped table's, to the
/// bit; with room for half the voxels reached the study fails by name, giving the table's
/// slots; and a binding too small for one voxel's bitset is refused before any sample.
#[test]
fn a_table_smaller_than_the_grid_holds_the_voxels_reached_or_says_it_cannot() {
    let Some(ctx) = common::gpu::context() else {
        eprintln!("no GPU adapter: skipped");
        return;
    };
    let mut small = common::gpu::new_context().unwrap();
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let seed = common::Rng::fresh("capability sparse").next_u64();
    let options = Options { max_samples: 20_011, seed, ..Options::new(20_011) };
    let full = capability::run_gpu(ctx, &chain, &options, |_| Ok(())).unwrap();
    let reached = full.map.len() as u64;
    let slot = (options.orientations.words() as u64 + 2) * 4;
    let slots = reached * 13 / 10;
    let grid = full.map.grid.len() as u64;
    assert!(4 * slots < grid, "{reached} of {grid} voxels reached: the table is not sparse");
    small.set_max_binding_bytes(Some(slots * slot));
    let sparse = capability::run_gpu(&small, &chain, &options, |_| Ok(())).unwrap();
    assert_eq!(sparse.map.voxels(), full.map.voxels());
    assert_eq!(sparse.map.table(), full.map.table());
    assert_eq!(format!("{:?}", sparse.checkpoints), format!("{:?}", full.checkpoints));

    small.set_max_binding_bytes(Some(reached / 2 * slot));
    let e = capability::run_gpu(&small, &chain, &options, |_| Ok(())).unwrap_err().to_string();
    let table = format!("more voxels than the device's table of {} slots holds", reached / 2);
    assert!(e.contains("voxel = 0.05") && e.contains(&table), "{e}");
    small.set_max_binding_bytes(Some(slot - 1));
    let mut progress = 0;
    let e = capability::run_gpu(&small, &chain, &options, |n| {
        progress = n;
        Ok(())
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("orientations = 192x12") && e.contains("one voxel's bitset does not fit"), "{e}");
    assert_eq!(progress, 0, "refused before any sample");
}

/// The capability kernel takes chains of up to 32 joints: a random 32-joint chain's map is the
/// fast path's (to the bit where the adapter rounds as written; else as in
/// `the_gpu_map_is_the_fast_paths_to_the_bit_on_the_same_samples`), and a 33-joint chain is
/// refused by name.
#[test]
fn the_gpu_map_takes_32_joints_and_refuses_33() {
    let Some(ctx) = common::gpu::context() else {
        eprintln!("no GPU adapter: skipped");
        return;
    };
    let mut rng = common::Rng::fresh("capability 32 joints");
    let chain = common::random_chain(&mut rng, 32);
    // Its reach bound is 26 m: half-metre voxels keep the grid to 2e5 of them.
    let options = Options { max_samples: 5_003, voxel: 0.5, seed: rng.next_u64(), ..Options::new(5_003) };
    let gpu = capability::run_gpu(ctx, &chain, &options, |_| Ok(())).unwrap();
    let fast = capability::run_fast(&chain, &options, |_| Ok(())).unwrap();
    let (differ, set, counts) = bits_apart(&gpu.map, &fast.map);
    assert!(set > 4_000, "{set} bits: too few to compare");
    if common::gpu::rounds_as_written(ctx) {
        assert_eq!((differ, counts), (0, 0), "the maps differ on an adapter that rounds as written");
    } else {
        assert!((differ as f64) <= 1e-4 * set as f64 && (counts as f64) <= 1e-4 * 5_003.0);
    }
    let long = common::random_chain(&mut rng, 33);
    let e = capability::run_gpu(ctx, &long, &options, |_| Ok(())).unwrap_err().to_string();
    assert!(e.contains("up to 32 joints (33 here)"), "{e}");
}

/// A map split over every adapter (`--adapters all`; lavapipe and GL's llvmpipe here), each
/// taking its part of every range the study runs, is the one-adapter map: the very same map
/// where the adapters round as written (both software adapters do); elsewhere the same bits but
/// where a tip lies within f32 rounding of a face or an edge (as the GPU against the fast path:
/// at most 1e-4 of them); the same checkpoints' samples always.
#[test]
fn a_map_split_over_every_adapter_is_the_one_adapter_map() {
    let Some(ctx) = common::gpu::context() else {
        eprintln!("no GPU adapter: skipped");
        return;
    };
    let contexts = screwbatch::gpu::GpuContext::open_all().unwrap();
    eprintln!("split over {} adapters", contexts.len());
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let options = Options { max_samples: 99_999, ..Options::new(99_999) };
    let split = capability::run_gpus(&contexts, &chain, &options, |_| Ok(())).unwrap();
    let one = capability::run_gpu(ctx, &chain, &options, |_| Ok(())).unwrap();
    assert_eq!(split.samples(), 99_999);
    let (differ, set, counts) = bits_apart(&split.map, &one.map);
    eprintln!("split vs one adapter: {differ} of {set} bits differ, counts by {counts} samples");
    assert_eq!(split.checkpoints.iter().map(|c| c.samples).collect::<Vec<_>>(), [24_999, 49_999, 99_999]);
    if std::iter::once(ctx).chain(&contexts).all(common::gpu::rounds_as_written) {
        assert_eq!((differ, counts), (0, 0));
        assert_eq!(split.map.table(), one.map.table());
    } else {
        assert!((differ as f64) <= 1e-4 * set as f64, "{differ} of {set} bits differ");
    }
}

/// One thread and two build one map, and every sample lands in it: the voxels' counts and the
/// samples outside the grid add up to the samples drawn (the last pass, 300,000 to 600,000, is
/// longer than the fast path's 2^18-sample chunks).
#[test]
fn the_map_is_the_same_on_one_thread() {
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let options = Options { max_samples: 600_000, ..Options::new(600_000) };
    let two = capability::run_fast(&chain, &options, |_| Ok(())).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let one = pool.install(|| capability::run_fast(&chain, &options, |_| Ok(())).unwrap());
    assert_eq!(one.map.voxels(), two.map.voxels());
    for v in one.map.voxels() {
        assert_eq!(one.map.bitset(v), two.map.bitset(v));
        assert_eq!(one.map.count(v), two.map.count(v));
    }
    let counted: u64 = two.map.voxels().iter().map(|&v| two.map.count(v)).sum::<u64>() + two.map.outside;
    assert_eq!((counted, two.samples()), (600_000, 600_000));
}

/// A study whose D has settled stops at its first full pass and says it converged (a tolerance
/// of 0.5: the mean change of D, which lies in [0, 1], from N/2 to N samples is far below it);
/// its summary's measures are the voxels'.
#[test]
fn a_settled_map_stops_at_its_first_pass_and_sums_up_its_voxels() {
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let study = capability::run_fast(&chain, &Options { tolerance: 0.5, ..Options::new(20_000) }, |_| Ok(()))
        .unwrap();
    let changes: Vec<f64> = study.checkpoints.iter().map(|c| c.mean_change).collect();
    assert!(study.converged && study.samples() == 20_000, "{} samples, changes {changes:?}", study.samples());
    let voxels = study.map.voxels();
    let mean = |f: &dyn Fn(u32) -> f64| voxels.iter().map(|&v| f(v)).sum::<f64>() / voxels.len() as f64;
    let m = capability::MapMeasures::of(&study.map);
    assert!(voxels.len() > 100 && m.reached_voxels == voxels.len() as u64, "{m:?}");
    assert!((m.reachable_volume_m3 - voxels.len() as f64 * study.map.grid.voxel.powi(3)).abs() < 1e-12);
    assert!((m.mean_index - mean(&|v| study.map.index(v))).abs() < 1e-12, "{m:?}");
    assert!((m.mean_direction_coverage - mean(&|v| study.map.direction_coverage(v))).abs() < 1e-12, "{m:?}");
}

/// Study maps merge: two halves' maps, merged, are the map of the whole.
#[test]
fn maps_of_halves_merge_into_the_whole() {
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let grid = screwbatch::kinematics::reach::Grid::around(&chain, 0.05).unwrap();
    let o = Orientations::parse("48x6").unwrap();
    let plan = Plan::new(&chain, screwbatch::sampling::Sampler::Random, 3).unwrap();
    let sweep = RollSweep::of(&chain).unwrap().unwrap();
    let mut q = vec![0.0; 6];
    let mut key = |i: u32| {
        plan.configuration(i, &mut q);
        CapabilityMap::key(&grid, &o, &fk_space(&chain, &q), sweep.arc(q[5]))
    };
    let (mut whole, mut first, mut second) = (
        CapabilityMap::new(grid, o.clone()),
        CapabilityMap::new(grid, o.clone()),
        CapabilityMap::new(grid, o.clone()),
    );
    for i in 0..20_000 {
        let k = key(i);
        whole.add(k);
        if i % 3 == 0 { first.add(k) } else { second.add(k) }
    }
    first.merge(&second).unwrap();
    assert_eq!(first.voxels(), whole.voxels());
    for v in whole.voxels() {
        assert_eq!((first.bitset(v), first.count(v)), (whole.bitset(v), whole.count(v)));
    }
    let other = CapabilityMap::new(grid, Orientations::parse("48x12").unwrap());
    assert!(first.merge(&other).is_err(), "maps of other cells do not merge");
}

/// The query of a map: the reference's own samples are reached with their voxel's D; a pose
/// off the map is (0, 0); the wrist's tool pointing down, outside its cap, is (0, D).
#[test]
fn the_query_answers_from_the_map() {
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let options = Options { max_samples: 20_000, ..Options::new(20_000) };
    let map = capability::run_cpu(&chain, &options, |_| Ok(())).unwrap().map;
    let plan = Plan::new(&chain, options.sampler, options.seed).unwrap();
    let mut q = vec![0.0; 6];
    let poses: Vec<Pose> = (0..500)
        .map(|i| {
            plan.configuration(i, &mut q);
            fk_space(&chain, &q)
        })
        .collect();
    for (pose, answer) in poses.iter().zip(capability::query(&map, &poses)) {
        let v = map.grid.cell(&[pose.p.x, pose.p.y, pose.p.z]).unwrap() as u32;
        assert_eq!(answer, [1.0, map.index(v)]);
        assert!(answer[1] > 0.0);
    }
    let far = Pose { r: Matrix3::identity(), p: Vector3::new(50.0, 0.0, 0.0) };
    assert_eq!(capability::query(&map, &[far]), vec![[0.0, 0.0]]);

    let chain = wrist(1.2, "0 0 0");
    let map = capability::run_cpu(&chain, &Options { max_samples: 4_000, ..Options::new(4_000) }, |_| Ok(()))
        .unwrap()
        .map;
    let down = Pose { r: turn(&Matrix3::identity(), Vector3::x(), PI), p: Vector3::new(0.013, 0.007, 0.011) };
    let [reached, d] = capability::query(&map, &[down])[0];
    assert_eq!(reached, 0.0);
    assert!(d > 0.0 && d < 0.5, "D {d}");
}

/// Bad options are errors that name them.
#[test]
fn bad_options_are_named() {
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    for text in ["100x12", "192x0", "192", "ax12", "192x400"] {
        let e = Orientations::parse(text).unwrap_err().to_string();
        assert!(e.contains("orientations"), "{text}: {e}");
    }
    let cases: [(Options, &str); 4] = [
        (Options::new(2), "samples"),
        (Options { max_samples: 10, ..Options::new(100) }, "max_samples"),
        (Options { tolerance: 0.0, ..Options::new(100) }, "tolerance"),
        (Options { voxel: -1.0, ..Options::new(100) }, "voxel"),
    ];
    for (options, name) in cases {
        let e = capability::run_fast(&chain, &options, |_| Ok(())).unwrap_err();
        assert!(matches!(&e, screwbatch::Error::Parameter { name: n, .. } if *n == name), "{name}: {e}");
    }
    let no_gpu = || Err(screwbatch::Error::NoAdapter { detail: String::new() });
    let gpu = Some(screwbatch::batch::BackendName::Gpu);
    let f64 = Some(screwbatch::layout::Precision::F64);
    let e = capability::run(&chain, &Options::new(100), gpu, f64, no_gpu, |_| Ok(())).unwrap_err();
    assert!(matches!(&e, screwbatch::Error::Parameter { name: "precision", .. }), "{e}");
}

/// A map that has not settled doubles its samples from the first pass on, until D's mean change
/// from one checkpoint to the next is below the tolerance or the next doubling would pass
/// `max_samples`. On the UR5e from 20,000 samples, in 25 cm voxels of 24 cells (so that the map
/// fills within the doublings: D's mean change falls from 0.15 at N/2 to 0.05 at 8 N), with a
/// tolerance out of reach (1e-9), the checkpoints are N/4, N/2, N and each doubling to 160,000,
/// unconverged; at a tolerance between two changes the study is the same up to the first
/// doubling whose change is below it, and stops there, converged. Each checkpoint's change is its map's against the one before (mean and largest
/// over the voxels reached, from the maps after 20,000 and 40,000 samples). A shard takes its
/// range once: its checkpoints count its own samples, and it does not double.
#[test]
fn an_unsettled_map_doubles_its_samples_until_its_change_is_below_the_tolerance() {
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let coarse = |samples| Options {
        voxel: 0.25,
        orientations: Orientations::parse("12x2").unwrap(),
        ..Options::new(samples)
    };
    let study = |samples, max_samples, tolerance| {
        let options = Options { max_samples, tolerance, ..coarse(samples) };
        capability::run_fast(&chain, &options, |_| Ok(())).unwrap()
    };
    let long = study(20_000, 160_000, 1e-9);
    let at: Vec<u64> = long.checkpoints.iter().map(|c| c.samples).collect();
    assert_eq!(at, [5_000, 10_000, 20_000, 40_000, 80_000, 160_000]);
    assert!(!long.converged);
    let changes: Vec<f64> = long.checkpoints.iter().map(|c| c.mean_change).collect();
    assert!(changes[0].is_nan() && changes[1..].iter().all(|c| *c > 0.0), "{changes:?}");
    // The first doubling whose change is below every one before it from N on.
    let k = (3..changes.len()).find(|&k| changes[k] < changes[2..k].iter().copied().fold(1.0, f64::min));
    let k = k.unwrap_or_else(|| panic!("D's change never fell: {changes:?}"));
    let tolerance = 0.5 * (changes[k] + changes[2..k].iter().copied().fold(1.0, f64::min));
    let short = study(20_000, 160_000, tolerance);
    assert!(short.converged, "tolerance {tolerance}, changes {changes:?}");
    assert_eq!(format!("{:?}", short.checkpoints), format!("{:?}", &long.checkpoints[..=k]));

    // The change at 40,000 against the maps themselves.
    let (before, after) = (study(20_000, 20_000, 1e-9), study(20_000, 40_000, 1e-9));
    assert_eq!(before.samples(), 20_000);
    assert_eq!(format!("{:?}", after.checkpoints[3]), format!("{:?}", long.checkpoints[3]));
    let cells = f64::from(after.map.orientations.cells());
    let change = |v: u32| f64::from(after.map.cells_reached(v) - before.map.cells_reached(v)) / cells;
    let voxels = after.map.voxels();
    let mean = voxels.iter().map(|&v| change(v)).sum::<f64>() / voxels.len() as f64;
    let max = voxels.iter().map(|&v| change(v)).fold(0.0, f64::max);
    let c = &after.checkpoints[3];
    assert!((c.mean_change - mean).abs() < 1e-12 && c.max_change == max, "{c:?}: mean {mean}, max {max}");
    assert!(c.max_change > c.mean_change, "{c:?}");

    let shard = Options {
        max_samples: 160_000,
        tolerance: 1e-9,
        shard: Some(screwbatch::studies::Shard { index: 2, count: 2 }),
        ..coarse(20_000)
    };
    let shard = capability::run_fast(&chain, &shard, |_| Ok(())).unwrap();
    let at: Vec<u64> = shard.checkpoints.iter().map(|c| c.samples).collect();
    assert_eq!((at, shard.converged), (vec![2_500, 5_000, 10_000], false));
}

/// Every backend's progress: it hears the samples done in order, up to all of them, and an
/// error from it stops the map at once (the same call is the last it hears), which returns it.
#[test]
fn progress_is_heard_as_the_map_goes_and_an_error_from_it_stops_the_map() {
    use screwbatch::Error;
    let chain = screwbatch::model::load("ur5e", None).unwrap();
    let options = Options { voxel: 0.1, max_samples: 2_000_000, ..Options::new(600_000) };
    type Progress<'a> = &'a mut dyn FnMut(u64) -> screwbatch::Result<()>;
    type Run<'a> = Box<dyn Fn(&Options, Progress<'_>) -> screwbatch::Result<capability::Capability> + 'a>;
    let chain = &chain;
    let contexts;
    let mut runs: Vec<(&str, Run)> = vec![
        ("cpu-ref", Box::new(|o, p| capability::run_cpu(chain, o, p))),
        ("cpu", Box::new(|o, p| capability::run_fast(chain, o, p))),
    ];
    if let Some(ctx) = common::gpu::context() {
        runs.push(("gpu", Box::new(move |o, p| capability::run_gpu(ctx, chain, o, p))));
        contexts = screwbatch::gpu::GpuContext::open_all().unwrap();
        let contexts = &contexts;
        runs.push(("gpus", Box::new(move |o, p| capability::run_gpus(contexts, chain, o, p))));
    }
    for (name, run) in &runs {
        let mut heard = vec![0];
        let map = run(&options, &mut |n| {
            heard.push(n);
            Ok(())
        })
        .unwrap();
        assert!(heard.windows(2).all(|p| p[0] <= p[1]), "{name}: {heard:?}");
        assert!(heard.len() > 4, "{name}: {heard:?}");
        assert_eq!(heard.last(), Some(&map.samples()), "{name}");

        let mut calls = 0;
        let stopped = run(&options, &mut |_| {
            calls += 1;
            if calls == 2 { Err(Error::Interrupted) } else { Ok(()) }
        });
        assert!(matches!(stopped, Err(Error::Interrupted)), "{name}: {:?}", stopped.map(|_| ()));
        assert_eq!(calls, 2, "{name}: heard after it said stop");
    }
}
