//! The 3D view (`screwbatch view`): the page of a study's folder, or of a study's result as the
//! package returns it, by the library's one page (`io::view`).

use crate::arrays::{as_slice, read};
use crate::errors::err;
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use screwbatch::io::view::View;

fn json(text: &str, name: &str) -> PyResult<serde_json::Value> {
    serde_json::from_str(text).map_err(|e| PyValueError::new_err(format!("{name}: not JSON: {e}")))
}

fn poses(a: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<screwbatch::Pose>> {
    let a: PyReadonlyArrayDyn<'_, f64> = read(a, name)?;
    if a.shape().len() != 3 || a.shape()[1..] != [4, 4] {
        return Err(PyValueError::new_err(format!("{name}: shape {:?}, expected (N, 4, 4)", a.shape())));
    }
    let p = screwbatch::batch::Poses::new(as_slice(&a, name)?.to_vec()).map_err(err)?;
    p.check_rigid(name).map_err(err)?;
    Ok(p.iter().collect())
}

/// The page of `source`: a folder's path, or `(kind, summary_json, arrays...)` as the package
/// takes a result apart: `("capability", summary, reachability, bitsets)`, `("workspace",
/// summary, voxels)` or `("placement", summary, scores, candidates, tasks)`, `scores` the
/// fourth to sixth columns (the fraction of the tasks reached, the mean and the least D).
#[pyfunction]
#[pyo3(signature = (source, robot))]
pub(crate) fn view(
    source: &Bound<'_, PyAny>,
    robot: Option<PyRef<'_, crate::robot::Robot>>,
) -> PyResult<String> {
    let chain = robot.as_ref().map(|r| &r.chain);
    if let Ok(dir) = source.extract::<std::path::PathBuf>() {
        screwbatch::io::view::check_folder(&dir).map_err(err)?;
        return Ok(View::of_folder(&dir, chain).map_err(err)?.html());
    }
    let kind: String = source.get_item(0)?.extract()?;
    let summary_text: String = source.get_item(1)?.extract()?;
    let summary = json(&summary_text, "result['summary']")?;
    let view = match kind.as_str() {
        "capability" => {
            let table: PyReadonlyArrayDyn<'_, f64> = read(&source.get_item(2)?, "result['reachability']")?;
            let bits: PyReadonlyArrayDyn<'_, u32> = read(&source.get_item(3)?, "result['bitsets']")?;
            let names = ["result['summary']", "result['reachability']", "result['bitsets']"];
            let map = screwbatch::io::maps::capability_from_parts(
                &summary_text,
                as_slice(&table, names[1])?,
                bits.shape(),
                as_slice(&bits, names[2])?,
                names,
            )
            .map_err(err)?;
            View::of_capability(&summary, &map, chain)
        }
        "workspace" => {
            let table: PyReadonlyArrayDyn<'_, f64> = read(&source.get_item(2)?, "result['voxels']")?;
            View::of_workspace(&summary, as_slice(&table, "result['voxels']")?, chain).map_err(err)?
        }
        "placement" => {
            let scores: PyReadonlyArrayDyn<'_, f64> = read(&source.get_item(2)?, "result['scores']")?;
            let score: Vec<[f64; 3]> =
                as_slice(&scores, "result['scores']")?.chunks_exact(3).map(|r| [r[0], r[1], r[2]]).collect();
            let candidates = poses(&source.get_item(3)?, "result['candidates']")?;
            let tasks = poses(&source.get_item(4)?, "result['tasks']")?;
            View::of_placement(&summary, &candidates, &score, &tasks, chain).map_err(err)?
        }
        other => return Err(PyValueError::new_err(format!("view: a result of kind {other:?}"))),
    };
    Ok(view.html())
}
