//! Base placement (`screwbatch place`): a capability map (its folder, or the parts that
//! `sb.capability` returns) scores candidate bases by the task poses they reach.

use crate::arrays::{array, as_slice, read};
use crate::errors::err;
use crate::gpu::Gpu;
use crate::studies::{run_study, summary_dict};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screwbatch::batch::Poses;
use screwbatch::kinematics::capability::placement::CandidateGrid;
use screwbatch::studies::placement::{self, Candidates};

/// `(N, 4, 4)` float64 poses, each checked rigid, named `name`.
fn poses(a: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<screwbatch::Pose>> {
    let a: PyReadonlyArrayDyn<'_, f64> = read(a, name)?;
    let shape = a.shape();
    if shape.len() != 3 || shape[1..] != [4, 4] {
        return Err(PyValueError::new_err(format!("{name}: shape {shape:?}, expected (N, 4, 4)")));
    }
    let p = Poses::new(as_slice(&a, name)?.to_vec()).map_err(err)?;
    p.check_rigid(name).map_err(err)?;
    Ok(p.iter().collect())
}

/// The map: a folder's path, or `(summary_json, reachability, bitsets)` as `sb.capability`
/// returns them (the package has made the arrays float64 and uint32, C-contiguous).
fn map_of(
    map: &Bound<'_, PyAny>,
) -> PyResult<(screwbatch::kinematics::capability::CapabilityMap, String, String)> {
    if let Ok(dir) = map.extract::<std::path::PathBuf>() {
        let (m, file) = screwbatch::io::maps::read_capability(&dir).map_err(err)?;
        let (robot, tip) = (file.text(&["robot"]).map_err(err)?, file.text(&["tip"]).map_err(err)?);
        return Ok((m, robot, tip));
    }
    let (summary, table, bits): (String, Bound<'_, PyAny>, Bound<'_, PyAny>) = map.extract()?;
    let table: PyReadonlyArrayDyn<'_, f64> = read(&table, "map['reachability']")?;
    let bits: PyReadonlyArrayDyn<'_, u32> = read(&bits, "map['bitsets']")?;
    let names = ["map['summary']", "map['reachability']", "map['bitsets']"];
    let m = screwbatch::io::maps::capability_from_parts(
        &summary,
        as_slice(&table, names[1])?,
        bits.shape(),
        as_slice(&bits, names[2])?,
        names,
    )
    .map_err(err)?;
    let json: serde_json::Value =
        serde_json::from_str(&summary).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let text = |k: &str| json.get(k).and_then(|v| v.as_str()).unwrap_or("").to_string();
    Ok((m, text("robot"), text("tip")))
}

/// A workspace study's manipulability: a folder's path, or `(summary_json, voxels)` as
/// `sb.workspace` returns them.
fn manipulability_of(w: &Bound<'_, PyAny>, map: (&str, &str)) -> PyResult<placement::ManipulabilityMap> {
    let of = |file: &screwbatch::io::summary::SummaryFile| -> PyResult<(String, String)> {
        Ok((file.text(&["robot"]).map_err(err)?, file.text(&["tip"]).map_err(err)?))
    };
    if let Ok(dir) = w.extract::<std::path::PathBuf>() {
        let (m, file) = screwbatch::io::maps::read_manipulability(&dir).map_err(err)?;
        let (robot, tip) = of(&file)?;
        placement::check_study((&robot, &tip), map, &dir.display().to_string()).map_err(err)?;
        return Ok(m);
    }
    let (summary, table): (String, Bound<'_, PyAny>) = w.extract()?;
    let json: serde_json::Value = serde_json::from_str(&summary)
        .map_err(|e| PyValueError::new_err(format!("workspace['summary']: {e}")))?;
    let file = screwbatch::io::summary::SummaryFile::of(
        std::path::Path::new("workspace['summary']"),
        json,
        "a workspace study's",
    );
    let (robot, tip) = of(&file)?;
    placement::check_study((&robot, &tip), map, "workspace").map_err(err)?;
    let grid = file.grid().and_then(|g| g.checked(size_of::<f64>())).map_err(err)?;
    let table: PyReadonlyArrayDyn<'_, f64> = read(&table, "workspace['voxels']")?;
    placement::ManipulabilityMap::from_table(
        grid,
        as_slice(&table, "workspace['voxels']")?,
        "workspace['voxels']",
    )
    .map_err(err)
}

/// The placement of `tasks` by `map`: candidates from `candidates` (poses) or the grid
/// (`area`, `step`, `yaws`, `z`; `area` None is the tasks' box widened by the map's reach).
/// Returns the dict the package documents (`screwbatch.place`).
#[pyfunction]
#[pyo3(signature = (map, tasks, area, step, yaws, z, candidates, best, backend, gpu, verify, robot, seeds, tolerance, workspace))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn place<'py>(
    py: Python<'py>,
    map: &Bound<'py, PyAny>,
    tasks: &Bound<'py, PyAny>,
    area: Option<[f64; 4]>,
    step: Option<f64>,
    yaws: u32,
    z: f64,
    candidates: Option<&Bound<'py, PyAny>>,
    best: usize,
    backend: Option<&str>,
    gpu: Option<PyRef<'py, Gpu>>,
    verify: Option<usize>,
    robot: Option<PyRef<'py, crate::robot::Robot>>,
    seeds: usize,
    tolerance: (f64, f64),
    workspace: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (map, name, tip) = map_of(map)?;
    let manipulability = workspace.map(|w| manipulability_of(w, (&name, &tip))).transpose()?;
    // The verification's robot and tolerance, checked before anything runs.
    let verifier = match verify {
        None => None,
        Some(_) => {
            let chain =
                placement::verifier(robot.as_ref().map(|r| r.chain.clone()), &name, &tip).map_err(err)?;
            Some((chain, placement::TaskTolerance::new(tolerance.0, tolerance.1).map_err(err)?))
        }
    };
    let tasks = poses(tasks, "tasks")?;
    let candidates = match candidates {
        Some(c) => Candidates::Poses(poses(c, "candidates")?),
        None => Candidates::Grid(CandidateGrid::over(area, &tasks, &map.grid, step, yaws, z).map_err(err)?),
    };
    let mut placed = run_study(py, gpu, backend, None, |name, precision, context, progress| {
        placement::run(&map, &candidates, &tasks, name, precision, context, progress)
    })?;
    if let Some(m) = &manipulability {
        placed.add_manipulability(m, &candidates, &tasks);
    }
    let mut summary = placed.summary(&candidates, &name, &tip, best);
    let verified = match (verifier, verify) {
        (Some((chain, tolerance)), Some(k)) => {
            let chosen = placed.best(k);
            let request = screwbatch::batch::IkRequest { seeds, ..Default::default() };
            Some(crate::studies::run_study(py, None, Some("cpu-ref"), None, |_, _, _, progress| {
                placement::verify(&chain, &map, &candidates, &chosen, &tasks, &request, tolerance, progress)
                    .map(|v| (v, None))
            })?)
        }
        _ => None,
    };
    summary.verified = verified.as_ref().map(placement::Verification::summary);
    let out = summary_dict(py, serde_json::to_string(&summary))?;
    if let Some(v) = verified {
        let (k, m) = (v.candidates.len(), v.tasks);
        out.set_item("ik_solved", array(py, v.solved_flags(), &[k, m])?)?;
        out.set_item("ik_solutions", array(py, v.q, &[k, m, v.dof])?)?;
    }
    let n = candidates.len();
    out.set_item("scores", array(py, placed.table(&candidates), &[n, placed.columns().len()])?)?;
    out.set_item("columns", placed.columns())?;
    let bases: Vec<screwbatch::Pose> = (0..n).map(|k| candidates.base(k)).collect();
    out.set_item("candidates", array(py, Poses::from_poses(&bases).into_vec(), &[n, 4, 4])?)?;
    out.set_item("best", placed.best(best))?;
    out.set_item("tasks", array(py, Poses::from_poses(&tasks).into_vec(), &[tasks.len(), 4, 4])?)?;
    if let (Some(grid), Candidates::Grid(g)) = (placed.best_over_yaw(&candidates), &candidates) {
        let (nx, ny) = g.dims();
        out.set_item("best_over_yaw", array(py, grid, &[ny, nx])?)?;
    }
    Ok(out)
}
