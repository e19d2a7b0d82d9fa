//! Base placement: tasks made by forward kinematics from a known base are all reached there and
//! fewer away from it, none out of reach; the fast path and the GPU against the f64 reference;
//! the candidate grid; and the errors.

mod common;

use screwbatch::Chain;
use screwbatch::batch::BackendName;
use screwbatch::kinematics::capability::placement::{self, CandidateGrid, Tally, base};
use screwbatch::kinematics::capability::{CapabilityMap, Orientations};
use screwbatch::kinematics::fk_space;
use screwbatch::kinematics::reach::Grid;
use screwbatch::lie::Pose;
use screwbatch::studies::capability::{self, Options};
use screwbatch::studies::placement::{Candidates, Placement, run};

/// The placement of `tasks` from `candidates` on one backend (`None`: the GPU's shared test
/// context), or `None` where the GPU test is skipped.
fn place(
    map: &CapabilityMap,
    candidates: &Candidates,
    tasks: &[Pose],
    on: Option<BackendName>,
) -> Option<Placement> {
    let (name, context) = match on {
        Some(b) => (Some(b), None),
        None => (Some(BackendName::Gpu), Some(common::gpu::shared()?.clone())),
    };
    let context = || Ok(context.expect("the GPU's context"));
    Some(run(map, candidates, tasks, name, None, context, |_| Ok(())).unwrap().0)
}

/// A UR5e's map at 10 cm, 48 × 8 cells, from the f64 keys of `samples` tip poses, and the
/// configurations it was made from.
fn map_of_samples(rng: &mut common::Rng, samples: usize) -> (CapabilityMap, Vec<Pose>) {
    let chain = Chain::builtin("ur5e").unwrap();
    let grid = Grid::around(&chain, 0.1).unwrap();
    let o = Orientations::new(48, 8).unwrap();
    let mut map = CapabilityMap::new(grid, o.clone());
    let tips: Vec<Pose> = (0..samples).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
    for tip in &tips {
        map.add(CapabilityMap::key(&grid, &o, tip, (0.0, 0.0)));
    }
    (map, tips)
}

/// From the base the tasks were made from, every task is in a reached cell, and the mean D is
/// the tasks' voxels' (as `reach` reads them). Moved half a metre or turned half a turn the
/// base reaches fewer; ten metres away, none, and D is 0. The fast path and the GPU agree with
/// the reference on each: every task from the true base (its f32 pose within rounding of a cell
/// edge may fall either side, so 1% may differ), and out of reach exactly.
#[test]
fn tasks_from_a_base_are_all_reached_there_and_fewer_away() {
    let mut rng = common::Rng::fresh("placement_from_a_known_base");
    let (map, tips) = map_of_samples(&mut rng, 20_000);
    let truth = base(1.3, -0.4, 0.2, 0.7);
    let tasks: Vec<Pose> = tips[..300].iter().map(|t| truth * *t).collect();
    let candidates = Candidates::Poses(vec![
        truth,
        base(1.8, -0.4, 0.2, 0.7),
        base(1.3, -0.4, 0.2, 0.7 + std::f64::consts::PI),
        base(11.3, -0.4, 0.2, 0.7),
    ]);
    let reference = place(&map, &candidates, &tasks, Some(BackendName::Reference)).unwrap();
    let cells = f64::from(map.orientations.cells());
    let mean: f64 =
        tips[..300].iter().map(|t| f64::from(map.lookup(t).unwrap().1) / cells).sum::<f64>() / 300.0;
    let [reached, mean_d, _] = reference.scores(0);
    assert_eq!(reached, 1.0);
    assert!((mean_d - mean).abs() < 1e-15, "mean D {mean_d}, the voxels' {mean}");
    for k in [1, 2] {
        assert!(reference.scores(k)[0] < 0.9, "candidate {k}: {:?}", reference.scores(k));
    }
    assert_eq!(reference.scores(3), [0.0, 0.0, 0.0]);
    assert_eq!(reference.best(1), vec![0]);
    for (name, on) in [("fast", Some(BackendName::Cpu)), ("gpu", None)] {
        let Some(p) = place(&map, &candidates, &tasks, on) else { continue };
        let got = p.scores(0)[0];
        assert!(got >= 0.99, "{name}: {got} of the tasks from the true base");
        assert_eq!(p.scores(3), [0.0, 0.0, 0.0], "{name}");
        for k in 0..3 {
            let differ = reference.tallies[k].reached.abs_diff(p.tallies[k].reached);
            assert!(differ <= 3, "{name}: candidate {k}: {differ} tasks differ");
        }
    }
}

/// On a map made by the capability study's fast path and random tasks, over a grid of
/// candidates whose count divides neither the SIMD lanes nor the GPU's workgroups: the GPU's
/// tallies are the fast path's where the driver rounds f32 as written (the software adapters;
/// `common::gpu::rounds_as_written`) but for a rare lookup (about one in ten million, measured),
/// and both are the reference's but where an f32 pose lies within rounding of a voxel face or a
/// cell edge: a lookup in ten thousand at most (measured: none in half a million).
#[test]
fn the_fast_path_and_the_gpu_score_as_the_reference() {
    let mut rng = common::Rng::fresh("placement_backends");
    let chain = Chain::builtin("ur5e").unwrap();
    let options = Options {
        voxel: 0.1,
        orientations: Orientations::new(48, 8).unwrap(),
        max_samples: 400_000,
        seed: rng.next_u64(),
        ..Options::new(400_000)
    };
    let map = capability::run_fast(&chain, &options, |_| Ok(())).unwrap().map;
    let at = base(0.4, 0.3, 0.0, 0.0);
    let tasks: Vec<Pose> = (0..157).map(|_| at * fk_space(&chain, &rng.configuration(&chain))).collect();
    let grid = CandidateGrid::new([-1.0, 1.9, -1.1, 1.6], 0.13, 7, 0.05).unwrap();
    assert!(!grid.len().is_multiple_of(64) && !grid.len().is_multiple_of(8), "{} candidates", grid.len());
    let candidates = Candidates::Grid(grid);
    let reference = place(&map, &candidates, &tasks, Some(BackendName::Reference)).unwrap();
    let fast = place(&map, &candidates, &tasks, Some(BackendName::Cpu)).unwrap();
    let lookups = (grid.len() * tasks.len()) as f64;
    let apart = |a: &[Tally], b: &[Tally]| -> u64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| u64::from(x.reached.abs_diff(y.reached)) + u64::from(x.cells != y.cells))
            .sum()
    };
    let differ = apart(&reference.tallies, &fast.tallies);
    eprintln!("fast vs reference: {differ} differences in {lookups} lookups");
    assert!((differ as f64) < 1e-4 * lookups, "{differ} of {lookups}");
    let most = reference.tallies.iter().map(|t| t.reached).max().unwrap();
    eprintln!("the best candidate reaches {most} of {} tasks", tasks.len());
    assert!(f64::from(most) > 0.8 * tasks.len() as f64, "the best candidate reaches {most} tasks");
    assert!(reference.tallies.iter().any(|t| t.reached == 0), "every candidate reaches a task");
    let Some(gpu) = place(&map, &candidates, &tasks, None) else { return };
    let ctx = common::gpu::context().unwrap();
    // On the software adapters the twins round alike but for a rare lookup (measured: 18
    // candidates of 103,243 differ by one task, in 1e8 lookups on llvmpipe), elsewhere as the
    // reference does.
    let differ = apart(&gpu.tallies, &fast.tallies);
    let bound = if common::gpu::rounds_as_written(ctx) { 2.0 } else { 1e-4 * lookups };
    assert!((differ as f64) <= bound, "gpu vs fast: {differ} of {lookups}");
    // The table's rows: the base, then the scores.
    let table = gpu.table(&candidates);
    assert_eq!(table.len(), 6 * grid.len());
    let k = gpu.best(1)[0];
    let b = grid.base(k);
    assert_eq!(&table[6 * k..6 * k + 3], &[b.p.x, b.p.y, placement::yaw_of(&b)]);
    assert_eq!(table[6 * k + 3..6 * k + 6], gpu.scores(k));
}

/// The grid's candidates: every position and yaw, the far ends kept where the step divides the
/// side; `around` covers every base from which the map reaches a task.
#[test]
fn the_candidate_grid_covers_the_area() {
    let g = CandidateGrid::new([-0.5, 0.5, 0.0, 0.3], 0.1, 4, 0.25).unwrap();
    assert_eq!((g.dims(), g.len()), ((11, 4), 176));
    let bases = g.bases();
    let last = bases.last().unwrap();
    assert!((last.p.x - 0.5).abs() < 1e-12 && (last.p.y - 0.3).abs() < 1e-12 && last.p.z == 0.25);
    assert!(
        (placement::yaw_of(last) - 1.5 * std::f64::consts::PI).abs() < 1e-12
            || (placement::yaw_of(last) + 0.5 * std::f64::consts::PI).abs() < 1e-12
    );
    for b in &bases {
        assert!(screwbatch::lie::so3::is_rotation(&b.r, 1e-12));
    }
    let map = Grid { origin: [-1.2; 3], voxel: 0.1, dims: [24; 3] };
    let tasks = [Pose::from_translation([3.0, 1.0, 0.4].into())];
    let g = CandidateGrid::around(&tasks, &map, None, 1, 0.0).unwrap();
    // Every base within the map's reach of the task, in x and in y, is a candidate.
    assert!(g.area[0] <= 3.0 - 1.1 && g.area[1] >= 3.0 + 1.1 && g.area[2] <= 1.0 - 1.1, "{:?}", g.area);
}

/// Bad placements are named: an empty candidate set, no tasks, a grid that is not one.
#[test]
fn bad_placements_are_named() {
    let grid = Grid { origin: [-1.0; 3], voxel: 0.5, dims: [4, 4, 4] };
    let map = CapabilityMap::new(grid, Orientations::new(12, 1).unwrap());
    let task = [Pose::identity()];
    let cpu = Some(BackendName::Cpu);
    let err = |c: &Candidates, t: &[Pose]| {
        run(&map, c, t, cpu, None, || unreachable!(), |_| Ok(())).unwrap_err().to_string()
    };
    assert!(err(&Candidates::Poses(vec![]), &task).contains("no candidate bases"));
    assert!(err(&Candidates::Poses(vec![Pose::identity()]), &[]).contains("no task poses"));
    let e = |r: screwbatch::Result<CandidateGrid>| r.unwrap_err().to_string();
    assert!(e(CandidateGrid::new([1.0, 0.0, 0.0, 1.0], 0.1, 1, 0.0)).contains("area ="));
    assert!(e(CandidateGrid::new([0.0, f64::NAN, 0.0, 1.0], 0.1, 1, 0.0)).contains("area ="));
    assert!(e(CandidateGrid::new([0.0, 1.0, 0.0, 1.0], 0.0, 1, 0.0)).contains("step ="));
    assert!(e(CandidateGrid::new([0.0, 1.0, 0.0, 1.0], 0.1, 0, 0.0)).contains("yaws ="));
    assert!(e(CandidateGrid::new([0.0, 1.0, 0.0, 1.0], 0.1, 1, f64::INFINITY)).contains("z ="));
    assert!(
        e(CandidateGrid::new([0.0, 1e6, 0.0, 1e6], 1e-3, 8, 0.0)).contains("candidates a placement scores")
    );
    assert!(e(CandidateGrid::around(&[], &grid, None, 1, 0.0)).contains("no task poses"));
    // Stopping: an error from the progress callback ends the placement with it.
    let stop = run(
        &map,
        &Candidates::Poses(vec![Pose::identity()]),
        &task,
        cpu,
        None,
        || unreachable!(),
        |_| Err(screwbatch::Error::Interrupted),
    );
    assert!(matches!(stop, Err(screwbatch::Error::Interrupted)));
}

/// IK agrees with the map on a built case, the tasks made by forward kinematics from the true
/// base: the map reaches each, and IK solves each. It disagrees where the map's cells are
/// coarser than the task's tolerance: a pose in a reached voxel and cell of a 0.5 m map, but
/// 5 cm past the arm's proven reach ([`reach_bound`]), which the map counts and IK cannot solve.
///
/// [`reach_bound`]: screwbatch::kinematics::reach::reach_bound
#[test]
fn ik_agrees_with_the_map_on_a_built_case_and_not_where_its_cells_are_coarse() {
    use screwbatch::batch::IkRequest;
    use screwbatch::studies::placement::{TaskTolerance, verify};
    let mut rng = common::Rng::fresh("placement_verified");
    let chain = Chain::builtin("ur5e").unwrap();
    let (map, tips) = map_of_samples(&mut rng, 20_000);
    let truth = base(1.3, -0.4, 0.2, 0.7);
    let tasks: Vec<Pose> = tips[..24].iter().map(|t| truth * *t).collect();
    let candidates = Candidates::Poses(vec![truth, base(-8.7, -0.4, 0.2, 0.7)]); // and 10 m away
    let request = IkRequest { seeds: 16, ..IkRequest::default() };
    let tolerance = TaskTolerance::default();
    let v = verify(&chain, &map, &candidates, &[0, 1], &tasks, &request, tolerance, |_| Ok(())).unwrap();
    let s = v.summary();
    assert_eq!((s.candidates[0].map_reachable, s.candidates[0].ik_reachable), (1.0, 1.0), "{s:?}");
    assert_eq!((s.candidates[1].map_reachable, s.candidates[1].ik_reachable), (0.0, 0.0), "{s:?}");
    assert_eq!((s.both, s.map_only, s.ik_only, s.neither), (24, 0, 0, 24));
    assert_eq!(v.q.len(), 2 * 24 * 6);
    // A solved task's solution reaches it, from its candidate.
    let reached = truth * fk_space(&chain, &v.q[..6]);
    assert!((reached.p - tasks[0].p).norm() <= tolerance.position_m);

    let coarse_grid = Grid::around(&chain, 0.5).unwrap();
    let o = Orientations::new(12, 1).unwrap();
    let mut coarse = CapabilityMap::new(coarse_grid, o.clone());
    for t in &tips {
        coarse.add(CapabilityMap::key(&coarse_grid, &o, t, (0.0, 0.0)));
    }
    let past = screwbatch::kinematics::reach::reach_bound(&chain).unwrap() + 0.05;
    let beyond = tips
        .iter()
        .map(|t| Pose::new(t.r, t.p * (past / t.p.norm())))
        .find(|h| coarse.lookup(h).is_some_and(|(reached, _)| reached))
        .expect("a reached cell of the coarse map past the arm's reach");
    let v = verify(
        &chain,
        &coarse,
        &Candidates::Poses(vec![Pose::identity()]),
        &[0],
        &[beyond],
        &request,
        tolerance,
        |_| Ok(()),
    )
    .unwrap();
    assert_eq!((v.map[0], v.solved[0]), (true, false), "the map counts it, IK cannot reach it");
    assert!(v.position_error[0] >= 0.05 - 1e-9, "IK's best is {} m off", v.position_error[0]);
    assert_eq!(v.summary().map_only, 1);

    // Verified with another robot than the map's: refused, naming both.
    let panda = Chain::builtin("panda").unwrap();
    let e = screwbatch::studies::placement::check_robot(&panda, "ur5e", chain.tip_link())
        .unwrap_err()
        .to_string();
    assert!(e.contains("panda") && e.contains("the map is of ur5e"), "{e}");
}

/// With a workspace study, each candidate's seventh column is the mean over the tasks of the
/// largest manipulability in their voxels, seen from the candidate (0 off the study's grid); a
/// table row off the grid is refused, naming the table and the row.
#[test]
fn the_manipulability_column_is_the_studys_at_each_task() {
    use screwbatch::studies::placement::ManipulabilityMap;
    use screwbatch::studies::workspace::Workspace;
    let grid = Grid { origin: [-1.0; 3], voxel: 0.5, dims: [4, 4, 4] };
    let cols = Workspace::VOXEL_COLUMNS.len();
    let at = Workspace::VOXEL_COLUMNS.iter().position(|c| *c == "max_manipulability").unwrap();
    let mut table = Vec::new();
    for (ix, m) in [([2.0, 2.0, 2.0], 0.03), ([3.0, 2.0, 2.0], 0.05)] {
        let mut row = vec![0.0; cols];
        row[..3].copy_from_slice(&ix);
        row[at] = m;
        table.extend(row);
    }
    let study = ManipulabilityMap::from_table(grid, &table, "voxels.npy").unwrap();
    // Voxel (2, 2, 2) spans [0, 0.5)³ and (3, 2, 2) x in [0.5, 1): tasks there, and one off.
    let tasks = [
        Pose::from_translation([0.2, 0.2, 0.2].into()),
        Pose::from_translation([0.7, 0.2, 0.2].into()),
        Pose::from_translation([5.0, 0.2, 0.2].into()),
    ];
    let map = CapabilityMap::new(grid, Orientations::new(12, 1).unwrap());
    let candidates = Candidates::Poses(vec![Pose::identity(), base(0.5, 0.0, 0.0, 0.0)]);
    let mut p = place(&map, &candidates, &tasks, Some(BackendName::Reference)).unwrap();
    p.add_manipulability(&study, &candidates, &tasks);
    let m = p.manipulability.as_ref().unwrap();
    assert!((m[0] - (0.03 + 0.05) / 3.0).abs() < 1e-15, "{m:?}");
    assert!(
        (m[1] - 0.03 / 3.0).abs() < 1e-15,
        "from x = 0.5 the second task alone lands, in (2, 2, 2): {m:?}"
    );
    assert_eq!(p.columns().last(), Some(&"mean_manipulability"));
    assert_eq!(p.table(&candidates).len(), 2 * 7);
    table[0] = 4.0; // ix past the grid's 4
    let e = ManipulabilityMap::from_table(grid, &table, "voxels.npy").unwrap_err().to_string();
    assert!(e.contains("voxels.npy") && e.contains("row 0"), "{e}");
}
