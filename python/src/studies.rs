//! The studies (workspace, capability, shard merges) and the library's defaults.

use crate::arrays::{array, named, precision_name};
use crate::errors::{err, warn_all};
use crate::gpu::{Gpu, default_gpu_detached};
use crate::robot::Robot;
use crate::signals::Signals;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screwbatch::batch::{BackendName, IkRequest};
use screwbatch::gpu::GpuContext;
use screwbatch::layout::Precision;
use std::sync::Arc;

/// The GPU a study may take: the one held, else the default (opened once, and only if asked).
pub(crate) type StudyContext = Box<dyn FnOnce() -> screwbatch::Result<Arc<GpuContext>> + Send>;

/// Runs a study by the package's backend policy (the library's, `studies::runner`), the GIL
/// released, its progress callback hearing the signals ([`Signals`]); its note becomes a
/// warning.
pub(crate) fn run_study<R: Send>(
    py: Python<'_>,
    gpu: Option<PyRef<'_, Gpu>>,
    backend: Option<&str>,
    precision: Option<&str>,
    run: impl FnOnce(
        Option<BackendName>,
        Option<Precision>,
        StudyContext,
        &mut dyn FnMut(u64) -> screwbatch::Result<()>,
    ) -> screwbatch::Result<(R, Option<String>)>
    + Send,
) -> PyResult<R> {
    let held = gpu.as_ref().map(|g| g.context.clone());
    let context: StudyContext = Box::new(move || match held {
        Some(c) => Ok(c),
        None => default_gpu_detached(),
    });
    let precision = precision_name(precision)?;
    let name = backend.map(|b| named::<BackendName>("backend", b)).transpose()?;
    let (study, note) = py.detach(|| {
        let mut signals = Signals::new();
        run(name, precision, context, &mut |_| signals.hear()).map_err(|e| signals.error(e))
    })?;
    if let Some(note) = note {
        warn_all(py, "screwbatch", [note])?;
    }
    Ok(study)
}

/// A dict whose `summary` is a study's summary (serialised), as the CLI's summary.json holds it.
pub(crate) fn summary_dict(
    py: Python<'_>,
    summary: serde_json::Result<String>,
) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    let summary = summary.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    out.set_item("summary", py.import("json")?.call_method1("loads", (summary,))?)?;
    Ok(out)
}

/// The workspace study (`screwbatch workspace`): `samples` configurations, their tips binned in
/// voxels of `voxel` metres. `backend` None is the CLI's default: the GPU, else the fast CPU
/// path with a warning. Returns a dict: `summary` (the CLI's summary.json), `voxels` (one row per
/// occupied voxel, columns `voxel_columns`), the grid (`origin`, `voxel`, `dims`), and the maps
/// `counts` and `max_manipulability` of shape `dims`, indexed `[ix, iy, iz]`; with
/// `save_samples`, `samples` (one row per sample, columns `sample_columns`).
#[pyfunction]
#[pyo3(signature = (robot, samples, voxel, seed, sampler, sigma_threshold, save_samples, backend, gpu, precision, refine, tolerance, max_samples, shard))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn workspace<'py>(
    py: Python<'py>,
    robot: &Robot,
    samples: u64,
    voxel: f64,
    seed: u64,
    sampler: &str,
    sigma_threshold: f64,
    save_samples: bool,
    backend: Option<&str>,
    gpu: Option<PyRef<'py, Gpu>>,
    precision: Option<&str>,
    refine: bool,
    tolerance: f64,
    max_samples: Option<u64>,
    shard: Option<(u32, u32)>,
) -> PyResult<Bound<'py, PyDict>> {
    use screwbatch::sampling::Sampler;
    use screwbatch::studies::workspace::{self as ws, Options, SAMPLE_TAIL};
    let chain = &robot.chain;
    if samples == 0 {
        return Err(PyValueError::new_err("samples=0: a study needs at least one sample"));
    }
    let sampler = named::<Sampler>("sampler", sampler)?;
    let refine = match (refine, tolerance, max_samples) {
        (false, _, _) => None,
        (true, tolerance, max_samples) => Some(screwbatch::studies::refine::Refine {
            tolerance,
            max_samples: max_samples.unwrap_or(Options::default_refine(samples).max_samples),
        }),
    };
    let options = Options {
        voxel,
        seed,
        sampler,
        save_samples,
        sigma_threshold,
        refine,
        shard: match shard {
            None => None,
            Some((index, count)) => Some(
                screwbatch::studies::Shard::parse(&format!("{index}/{count}"))
                    .map_err(|e| PyValueError::new_err(format!("shard=({index}, {count}): {e}")))?,
            ),
        },
        ..Options::new(samples)
    };
    let study = run_study(py, gpu, backend, precision, |name, precision, context, progress| {
        ws::run(chain, &options, name, precision, context, progress)
    })?;
    let out = summary_dict(py, serde_json::to_string(&study.summary(chain, &options)))?;
    study_arrays(&out, &study)?;
    if let Some(rows) = study.samples {
        let width = chain.dof() + SAMPLE_TAIL.len();
        let names: Vec<String> = robot
            .chain
            .joints()
            .iter()
            .map(|j| j.name.clone())
            .chain(SAMPLE_TAIL.iter().map(|s| s.to_string()))
            .collect();
        let n = rows.len() / width;
        out.set_item("samples", array(py, rows, &[n, width])?)?;
        out.set_item("sample_columns", names)?;
    }
    Ok(out)
}

/// A workspace study's arrays into `out`: `voxels` (one row per occupied voxel, columns
/// `voxel_columns`), `voxel_sums` and `histogram` (uint64: what a merge of shards adds), the grid
/// (`origin`, `voxel`, `dims`), and the maps `counts` and `max_manipulability` of shape `dims`,
/// indexed `[ix, iy, iz]`.
pub(crate) fn study_arrays<'py>(
    out: &Bound<'py, PyDict>,
    study: &screwbatch::studies::workspace::Workspace,
) -> PyResult<()> {
    use screwbatch::studies::workspace::Workspace;
    let py = out.py();
    let table = study.voxel_table();
    let columns = Workspace::VOXEL_COLUMNS.len();
    let r = &study.reduction;
    out.set_item("voxels", array(py, table, &[r.occupied() as usize, columns])?)?;
    out.set_item("voxel_columns", Workspace::VOXEL_COLUMNS.to_vec())?;
    let sums: Vec<u64> = (0..r.counts.len()).filter(|&v| r.is_occupied(v)).map(|v| r.sum_fixed[v]).collect();
    out.set_item("voxel_sums", PyArray1::from_vec(py, sums))?;
    out.set_item("histogram", PyArray1::from_vec(py, r.histogram.clone()))?;
    let g = &study.grid;
    out.set_item("origin", g.origin.to_vec())?;
    out.set_item("voxel", g.voxel)?;
    out.set_item("dims", g.dims.to_vec())?;
    // Voxel v = ix + nx (iy + ny iz): C order (nz, ny, nx), then transposed to [ix, iy, iz].
    let [nx, ny, nz] = g.dims;
    let grid = |values: Vec<f64>| -> PyResult<Bound<'py, PyAny>> {
        array(py, values, &[nz, ny, nx])?.call_method1("transpose", ((2, 1, 0),))
    };
    out.set_item("counts", grid(r.counts.iter().map(|&c| c as f64).collect())?)?;
    out.set_item("max_manipulability", grid(r.max_manipulability.clone())?)?;
    Ok(())
}

/// One shard of a workspace study as the package passes it (`screwbatch.merge_workspace`
/// converts each part's dict): how errors name it ("part 2"); what its summary says of the
/// study (robot, tip, dof, sampler, seed, and the grid's origin, voxel and dims), its range
/// (index, count, of_samples, first, end) and its run (backend, adapter, wall_s); its
/// near-singular threshold and histogram range; its `voxels`, `voxel_sums` and `histogram`; the
/// extremes its summary holds (bounding box min and max, reach min and max, near-singular and
/// outside counts); and its summary's `refinement` as JSON text (None for a uniform study).
pub(crate) type ShardArrays<'py> = (
    String,
    (String, String, usize, String, u64, ([f64; 3], f64, [usize; 3])),
    (u32, u32, u64, u64, u64),
    (String, String, f64),
    (f64, f64),
    (numpy::PyReadonlyArray2<'py, f64>, numpy::PyReadonlyArray1<'py, u64>, numpy::PyReadonlyArray1<'py, u64>),
    ([f64; 3], [f64; 3], f64, f64, u64, u64),
    Option<String>,
);

/// The shards of one study merged by the library's one merge (`studies::workspace::merge`, the
/// command line's too), a uniform study's into the single run bit for bit: a dict of `summary`
/// (the merged summary, as `screwbatch merge` writes it but for the shards' folders) and the
/// study's arrays ([`study_arrays`]). Every check is the library's: one study, every shard once.
#[pyfunction]
pub(crate) fn merge_workspace<'py>(
    py: Python<'py>,
    parts: Vec<ShardArrays<'py>>,
) -> PyResult<Bound<'py, PyDict>> {
    use screwbatch::kinematics::reach::Grid;
    use screwbatch::studies::ShardRange;
    use screwbatch::studies::shards::{Part, ShardRun, StudyOf};
    use screwbatch::studies::workspace::{self as ws, ShardReduction, Workspace};
    let mut shards = Vec::with_capacity(parts.len());
    for (name, study, range, run, (sigma_threshold, histogram_max), arrays, extremes, refinement) in parts {
        let (robot, tip, dof, sampler, seed, (origin, voxel, dims)) = study;
        let grid = Grid { origin, voxel, dims };
        let (voxels, sums, histogram) = arrays;
        let what = format!("{name}: voxels");
        let slice_error = |e: numpy::AsSliceError| PyValueError::new_err(format!("{what}: {e}"));
        let table = voxels.as_slice().map_err(slice_error)?;
        let sums = sums.as_slice().map_err(slice_error)?;
        let histogram = histogram.as_slice().map_err(slice_error)?.to_vec();
        let mut r = Workspace::reduction_from_table(&grid, table, sums, histogram, histogram_max, &what)
            .map_err(err)?;
        (r.bbox_min, r.bbox_max, r.reach_min, r.reach_max) = (extremes.0, extremes.1, extremes.2, extremes.3);
        (r.near_singular, r.outside) = (extremes.4, extremes.5);
        let refinement = refinement
            .map(|text| serde_json::from_str(&text))
            .transpose()
            .map_err(|e| PyValueError::new_err(format!("{name}: refinement: {e}")))?;
        let (index, count, of_samples, first, end) = range;
        shards.push(Part {
            study: StudyOf { robot, tip, dof, sampler: named("sampler", &sampler)?, seed, grid },
            range: ShardRange { index, count, of_samples, first, end },
            run: ShardRun { backend: run.0, adapter: run.1, wall_s: run.2 },
            data: ShardReduction { reduction: r, sigma_threshold, refinement },
            folder: None,
            name,
        });
    }
    let (study, summary) = py.detach(|| ws::merge(shards)).map_err(err)?;
    let out = summary_dict(py, serde_json::to_string(&summary))?;
    study_arrays(&out, &study)?;
    Ok(out)
}

/// The capability map (`screwbatch capability`): per voxel of `voxel` metres, which of the
/// `orientations` cells ("DIRSxROLLS") the tool reaches, from `samples` uniform samples doubled
/// until D converges to `tolerance` or `max_samples`. Returns a dict: `summary` (the CLI's
/// summary.json), `reachability` (one row per reached voxel, columns `columns`), `bitsets`
/// (uint32, one row per reached voxel), and `index` (D on the grid, shape `dims`, indexed
/// `[ix, iy, iz]`).
#[pyfunction]
#[pyo3(signature = (robot, samples, max_samples, tolerance, voxel, orientations, seed, backend, gpu, precision))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn capability<'py>(
    py: Python<'py>,
    robot: &Robot,
    samples: u64,
    max_samples: Option<u64>,
    tolerance: f64,
    voxel: f64,
    orientations: &str,
    seed: u64,
    backend: Option<&str>,
    gpu: Option<PyRef<'py, Gpu>>,
    precision: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use screwbatch::kinematics::capability::CapabilityMap;
    use screwbatch::studies::capability::{self as cap, Options};
    let chain = &robot.chain;
    let options = Options {
        max_samples: max_samples.unwrap_or(Options::new(samples).max_samples),
        tolerance,
        voxel,
        orientations: screwbatch::kinematics::capability::Orientations::parse(orientations).map_err(err)?,
        seed,
        ..Options::new(samples)
    };
    let map = run_study(py, gpu, backend, precision, |name, precision, context, progress| {
        cap::run(chain, &options, name, precision, context, progress)
    })?;
    let out = summary_dict(py, serde_json::to_string(&map.summary(chain, &options)))?;
    let m = &map.map;
    let columns = CapabilityMap::COLUMNS.len();
    out.set_item("reachability", array(py, map.map.table(), &[m.len(), columns])?)?;
    out.set_item("columns", CapabilityMap::COLUMNS.to_vec())?;
    let bitsets =
        numpy::PyArray1::from_vec(py, map.map.bitsets()).reshape([m.len(), m.orientations.words()])?;
    out.set_item("bitsets", bitsets)?;
    let g = &m.grid;
    let [nx, ny, nz] = g.dims;
    let mut index = vec![0.0; g.len()];
    for v in m.voxels() {
        index[v as usize] = m.index(v);
    }
    out.set_item("index", array(py, index, &[nz, ny, nx])?.call_method1("transpose", ((2, 1, 0),))?)?;
    out.set_item("origin", g.origin.to_vec())?;
    out.set_item("voxel", g.voxel)?;
    out.set_item("dims", g.dims.to_vec())?;
    Ok(out)
}

/// The library's defaults, which the package's signatures take (`screwbatch.workspace`'s
/// samples, voxel, seed, sampler, threshold and tolerance; `capability`'s; `ik`'s seeds; the
/// standard gravity) rather than restate: `{"workspace": {...}, "capability": {...}, "ik":
/// {...}, "gravity": [0, 0, -9.81]}`.
pub(crate) fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use screwbatch::studies::{capability, refine, workspace};
    let (w, c, ik) = (workspace::Options::default(), capability::Options::default(), IkRequest::default());
    let study = PyDict::new(py);
    study.set_item("samples", w.samples)?;
    study.set_item("voxel", w.voxel)?;
    study.set_item("seed", w.seed)?;
    study.set_item("sampler", w.sampler.name())?;
    study.set_item("sigma_threshold", w.sigma_threshold)?;
    study.set_item("tolerance", w.refine.map_or(refine::DEFAULT_TOLERANCE, |r| r.tolerance))?;
    let map = PyDict::new(py);
    map.set_item("samples", c.samples)?;
    map.set_item("voxel", c.voxel)?;
    map.set_item("orientations", format!("{}x{}", c.orientations.directions(), c.orientations.rolls()))?;
    map.set_item("tolerance", c.tolerance)?;
    map.set_item("seed", c.seed)?;
    let solve = PyDict::new(py);
    solve.set_item("seeds", ik.seeds)?;
    solve.set_item("seed", ik.seed)?;
    let out = PyDict::new(py);
    out.set_item("workspace", study)?;
    out.set_item("capability", map)?;
    out.set_item("ik", solve)?;
    out.set_item("gravity", screwbatch::dynamics::STANDARD_GRAVITY.to_vec())?;
    Ok(out)
}
