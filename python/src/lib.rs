//! The Python module `screwbatch._screwbatch`: a thin layer over the batched API
//! (`screwbatch::batch`). It takes C-contiguous float64 arrays, and float32 ones for forward
//! kinematics and Jacobians (the Python package, `screwbatch/__init__.py`, converts whatever
//! it is given once), reads them without a copy, releases the GIL while the kernels run, and
//! hands the results to NumPy without a copy (float32 results of the f64-only calls are
//! narrowed once). Long calls hear the interpreter's signals as they go ([`Signals`]): Ctrl-C
//! stops them within a block of work and raises `KeyboardInterrupt`.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screwbatch::batch::{Backend, BackendName, IkRequest, Joints, Poses, Robot as Batched};
use screwbatch::dynamics::Algorithm;
use screwbatch::error::Named;
use screwbatch::gpu::{GpuContext, GpuOptions};
use screwbatch::layout::{Precision, Real};
use screwbatch::{Chain, Error, Frame};

/// Bad input is a `ValueError`, a missing adapter or a lost device a `RuntimeError`, a file
/// that cannot be read an `OSError`, a call stopped a `KeyboardInterrupt` (where [`Signals`] has
/// not kept what the signal's handler raised); the message is the CLI's.
fn err(e: Error) -> PyErr {
    let message = e.to_string();
    match e {
        Error::Interrupted => PyKeyboardInterrupt::new_err(message),
        Error::NoAdapter { .. }
        | Error::MissingFeature { .. }
        | Error::DeviceLost(_)
        | Error::Gpu(_)
        | Error::NotBuilt { .. } => PyRuntimeError::new_err(message),
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        Error::Io { .. } => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// How often a long call runs the interpreter's signal handlers, at most.
const HEAR_EVERY: Duration = Duration::from_millis(100);

/// Ctrl-C in a long call. The calls compute with the GIL released, and the interpreter runs a
/// signal's Python handler (SIGINT's raises `KeyboardInterrupt`) only when its main thread asks
/// for it; so a long call asks between its blocks of work (a study's progress callback, a
/// batch's blocks, [`in_blocks`]), at most every [`HEAR_EVERY`]. An exception from a handler
/// stops the call ([`Error::Interrupted`]) and is what the call raises.
struct Signals {
    last: Instant,
    raised: Option<PyErr>,
}

impl Signals {
    fn new() -> Self {
        Self { last: Instant::now(), raised: None }
    }

    /// Runs the handlers of the signals that came, if [`HEAR_EVERY`] has passed since the last
    /// time; what one raised is kept, and the call is told to stop.
    fn hear(&mut self) -> screwbatch::Result<()> {
        if self.raised.is_some() {
            return Err(Error::Interrupted);
        }
        if self.last.elapsed() < HEAR_EVERY {
            return Ok(());
        }
        self.last = Instant::now();
        Python::attach(|py| py.check_signals()).map_err(|raised| {
            self.raised = Some(raised);
            Error::Interrupted
        })
    }

    /// The call's error as Python raises it: a stopped call's, what the handler raised.
    fn error(&mut self, e: Error) -> PyErr {
        match (e, self.raised.take()) {
            (Error::Interrupted, Some(raised)) => raised,
            (e, _) => err(e),
        }
    }
}

/// The rows of a long batch call's first block; each next one is sized by the time the last one
/// took, to about [`BLOCK_TIME`] (at most eight times the last, in whole multiples of
/// [`BLOCK_ROWS`]). A small batch is one block.
const FIRST_BLOCK: usize = 16_384;
const BLOCK_ROWS: usize = 64;
const BLOCK_TIME: Duration = Duration::from_millis(100);

/// Runs `call` over the rows `0..n` of a batch in blocks (one, for a batch of up to `first`
/// rows), the GIL released, hearing the signals between blocks ([`Signals`]); a block's error
/// about one of its rows names the batch's row.
fn in_blocks(
    py: Python<'_>,
    n: usize,
    first: usize,
    mut call: impl FnMut(Range<usize>) -> screwbatch::Result<()> + Send,
) -> PyResult<()> {
    py.detach(|| {
        let mut signals = Signals::new();
        let mut size = first.max(BLOCK_ROWS);
        let mut start = 0;
        let outcome = (|| loop {
            let end = (start + size).min(n);
            let started = Instant::now();
            call(start..end).map_err(|e| e.in_batch_from(start))?;
            if end == n {
                return Ok(());
            }
            let wanted =
                (end - start) as f64 * BLOCK_TIME.as_secs_f64() / started.elapsed().as_secs_f64().max(1e-6);
            size = (wanted.min(8.0 * size as f64) as usize / BLOCK_ROWS * BLOCK_ROWS).max(BLOCK_ROWS);
            start = end;
            signals.hear()?;
        })();
        outcome.map_err(|e| signals.error(e))
    })
}

/// The rows `r` of a batch of `dof` values per row.
fn rows_of<'a, T: Real>(x: &'a [T], r: &Range<usize>, dof: usize) -> screwbatch::Result<Joints<'a, T>> {
    Joints::borrowed(&x[r.start * dof..r.end * dof], dof)
}

/// A block's results after those of the blocks before, of `total` in all: the first block's are
/// kept as they are (a batch of one block is never copied).
fn gather<T>(out: &mut Vec<T>, mut block: Vec<T>, total: usize) {
    if out.is_empty() {
        *out = block;
        out.reserve(total.saturating_sub(out.len()));
    } else {
        out.append(&mut block);
    }
}

/// A GPU: the adapter and its device, with the compiled pipelines, made once and shared by every
/// call that names it.
#[pyclass(frozen, module = "screwbatch._screwbatch")]
struct Gpu {
    context: Arc<GpuContext>,
}

#[pymethods]
impl Gpu {
    #[new]
    #[pyo3(signature = (adapter=None, fallback=false))]
    fn new(py: Python<'_>, adapter: Option<String>, fallback: bool) -> PyResult<Self> {
        let mut options = GpuOptions::from_env();
        if adapter.is_some() {
            options.adapter = adapter;
        }
        options.fallback = fallback;
        let context = py.detach(|| GpuContext::new(&options)).map_err(err)?;
        Ok(Self { context: Arc::new(context) })
    }

    /// The adapter's name.
    #[getter]
    fn name(&self) -> String {
        self.context.adapter().name.clone()
    }

    /// Whether the adapter computes in f64 (SHADER_F64).
    #[getter]
    fn supports_f64(&self) -> bool {
        self.context.supports_f64()
    }

    fn __repr__(&self) -> String {
        format!("Gpu({})", self.context.adapter().line())
    }
}

/// The GPU that `backend="gpu"` means without a `Gpu` object: the environment's choice
/// (`WGPU_ADAPTER_NAME`, `WGPU_BACKEND`), opened at the first call that needs it.
fn default_gpu(py: Python<'_>) -> screwbatch::Result<Arc<GpuContext>> {
    py.detach(default_gpu_detached)
}

/// [`default_gpu`], for a caller that has released the GIL.
fn default_gpu_detached() -> screwbatch::Result<Arc<GpuContext>> {
    static DEFAULT: OnceLock<Arc<GpuContext>> = OnceLock::new();
    if let Some(c) = DEFAULT.get() {
        return Ok(c.clone());
    }
    let context = GpuContext::new(&GpuOptions::from_env())?;
    Ok(DEFAULT.get_or_init(|| Arc::new(context)).clone())
}

/// Which backend a call asked for, as the key of a robot's cache.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Kind {
    Reference,
    Fast,
    /// The context's address: one cache entry per `Gpu`.
    Gpu(usize, Precision),
}

/// A chain, and its kernels on each backend it has been called on (the GPU's with the chain
/// uploaded once).
#[pyclass(frozen, module = "screwbatch._screwbatch")]
struct Robot {
    chain: Chain,
    backends: Mutex<HashMap<Kind, Arc<Batched>>>,
    /// The inertia warnings, shown once at the first dynamics call.
    inertia_checked: OnceLock<()>,
}

fn as_slice<'a, T: numpy::Element>(a: &'a PyReadonlyArrayDyn<'_, T>, name: &str) -> PyResult<&'a [T]> {
    a.as_slice().map_err(|_| PyValueError::new_err(format!("{name}: expected a C-contiguous float array")))
}

/// `a` as a NumPy array of `T` (the package has converted it: a C-contiguous float32 or float64
/// array in the machine's byte order), or a `ValueError` that names it.
fn read<'py, T: numpy::Element>(a: &Bound<'py, PyAny>, name: &str) -> PyResult<PyReadonlyArrayDyn<'py, T>> {
    a.extract::<PyReadonlyArrayDyn<'py, T>>().map_err(|e| {
        PyValueError::new_err(format!(
            "{name}: {e}: expected a float32 or float64 array of this machine's byte order"
        ))
    })
}

fn joints<'a, T: numpy::Element + Real>(
    a: &'a PyReadonlyArrayDyn<'_, T>,
    name: &str,
    dof: usize,
) -> PyResult<Joints<'a, T>> {
    let shape = a.shape();
    if shape.len() != 2 {
        return Err(PyValueError::new_err(format!(
            "{name}: shape {shape:?}, expected (N, {dof}) or ({dof},)"
        )));
    }
    if shape[1] != dof {
        return Err(PyValueError::new_err(format!(
            "{name}: shape {shape:?}, but the robot has {dof} coordinates: expected (N, {dof})"
        )));
    }
    Joints::borrowed(as_slice(a, name)?, dof).map_err(err)
}

/// A new NumPy array of `shape`, from `data` without a copy.
fn array<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape(shape)?.into_any())
}

/// `text`, the value of the argument `argument` (a backend, a frame, a precision, a sampler),
/// read by the library's one spelling table ([`Named`]); else a `ValueError` that names the
/// argument and the values: "backend='gpus': the backends are 'cpu-ref', 'cpu' and 'gpu'".
fn named<T: Named>(argument: &str, text: &str) -> PyResult<T> {
    T::parse_name(text).map_err(|_| PyValueError::new_err(format!("{argument}='{text}': {}", T::accepted())))
}

/// `precision=`: "f32", "f64", or None (the input's dtype).
fn precision_name(precision: Option<&str>) -> PyResult<Option<Precision>> {
    precision
        .map(|text| {
            Precision::parse_name(text).map_err(|_| {
                PyValueError::new_err(format!(
                    "precision='{text}': {}, or None (the input's dtype)",
                    Precision::accepted()
                ))
            })
        })
        .transpose()
}

impl Robot {
    fn from_chain(py: Python<'_>, chain: Chain) -> PyResult<Self> {
        warn_all(py, chain.name(), chain.warnings().iter().map(|w| w.to_string()))?;
        Ok(Self { chain, backends: Mutex::new(HashMap::new()), inertia_checked: OnceLock::new() })
    }

    /// The kernels for `backend` ("cpu-ref", "cpu", "gpu"), `gpu` (a `Gpu`, for "gpu") and
    /// `precision` ("f32", "f64", or None: the input's dtype), by the library's one policy, the
    /// CLI's too (`Backend::choose`); its note is a `UserWarning`. Cached per backend.
    fn kernels(
        &self,
        py: Python<'_>,
        backend: &str,
        gpu: Option<&Gpu>,
        precision: Option<&str>,
        input_f32: bool,
    ) -> PyResult<Arc<Batched>> {
        let asked = precision_name(precision)?;
        let name = named::<BackendName>("backend", backend)?;
        let input = if input_f32 { Precision::F32 } else { Precision::F64 };
        let context = || match gpu {
            Some(g) => Ok(g.context.clone()),
            None => default_gpu(py),
        };
        let (backend, note) = Backend::choose(name, asked, input, context).map_err(err)?;
        if let Some(note) = note {
            warn_all(
                py,
                "screwbatch",
                [format!("{note} (pass precision='f32' to silence this, or backend='cpu' for f64)")],
            )?;
        }
        let kind = match &backend {
            Backend::Reference => Kind::Reference,
            Backend::Fast => Kind::Fast,
            Backend::Gpu { context, precision } => Kind::Gpu(Arc::as_ptr(context) as usize, *precision),
        };
        if let Some(robot) = self.backends.lock().unwrap().get(&kind) {
            return Ok(robot.clone());
        }
        let robot = Arc::new(py.detach(|| Batched::new(&self.chain, &backend)).map_err(err)?);
        Ok(self.backends.lock().unwrap().entry(kind).or_insert(robot).clone())
    }

    /// [`Chain::bounds`], with ±inf where there are no limits (the chain's ±1e30 are for the
    /// f32 solvers' clamps).
    fn bounds(&self) -> impl Iterator<Item = (f64, f64)> {
        let open = |x: f64| if x.abs() >= 1e30 { x.signum() * f64::INFINITY } else { x };
        self.chain.bounds().into_iter().map(move |(lo, hi)| (open(lo), open(hi)))
    }

    /// The inertia warnings, once; with `strict`, a non-physical inertia is an error.
    fn check_inertias(&self, py: Python<'_>, strict: bool) -> PyResult<()> {
        let notes = self.chain.check_inertias(strict).map_err(err)?;
        if self.inertia_checked.set(()).is_ok() {
            let lines = notes.iter().map(|n| format!("{n} (used as given; strict_inertia=True refuses it)"));
            warn_all(py, self.chain.name(), lines)?;
        }
        Ok(())
    }
}

/// `warnings.warn` for each line, as the CLI prints them on stderr.
fn warn_all(py: Python<'_>, source: &str, lines: impl IntoIterator<Item = String>) -> PyResult<()> {
    let warnings = py.import("warnings")?;
    for line in lines {
        warnings.call_method1(
            "warn",
            (format!("{source}: {line}"), py.get_type::<pyo3::exceptions::PyUserWarning>(), 3),
        )?;
    }
    Ok(())
}

#[pymethods]
impl Robot {
    /// A built-in robot, cut at `tip` (by default its tool link).
    #[new]
    #[pyo3(signature = (name, tip=None))]
    fn new(py: Python<'_>, name: &str, tip: Option<&str>) -> PyResult<Self> {
        let chain = match tip {
            None => Chain::builtin(name),
            Some(tip) => match screwbatch::model::builtin::urdf_source(name) {
                Some(text) => Chain::from_urdf_str(text, name, Some(tip)),
                None => Chain::builtin(name),
            },
        };
        Self::from_chain(py, chain.map_err(err)?)
    }

    /// A URDF file, cut at `tip` (by default the file's single leaf).
    #[staticmethod]
    #[pyo3(signature = (path, tip=None))]
    fn from_urdf(py: Python<'_>, path: std::path::PathBuf, tip: Option<&str>) -> PyResult<Self> {
        Self::from_chain(py, Chain::from_urdf_file(&path, tip).map_err(err)?)
    }

    /// URDF text, cut at `tip`.
    #[staticmethod]
    #[pyo3(signature = (text, tip=None, name="urdf"))]
    fn from_urdf_string(py: Python<'_>, text: &str, tip: Option<&str>, name: &str) -> PyResult<Self> {
        Self::from_chain(py, Chain::from_urdf_str(text, name, tip).map_err(err)?)
    }

    #[getter]
    fn name(&self) -> String {
        self.chain.name().to_string()
    }
    #[getter]
    fn base(&self) -> String {
        self.chain.base_link().to_string()
    }
    #[getter]
    fn tip(&self) -> String {
        self.chain.tip_link().to_string()
    }
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joints().iter().map(|j| j.name.clone()).collect()
    }
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.bounds().map(|b| b.0).collect())
    }
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.bounds().map(|b| b.1).collect())
    }
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.chain.home().to_matrix().transpose();
        array(py, m.as_slice().to_vec(), &[4, 4])
    }
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.chain.warnings().to_vec()
    }
    #[getter]
    fn is_coupled(&self) -> bool {
        self.chain.is_coupled()
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot('{}', {} → {}, dof={})",
            self.chain.name(),
            self.chain.base_link(),
            self.chain.tip_link(),
            self.chain.dof()
        )
    }

    /// `q`: a C-contiguous float32 or float64 array `(N, dof)`; the poses come back in its
    /// dtype, computed as the backend computes (an f32 batch on the fast path is read and
    /// written as f32).
    #[pyo3(signature = (q, backend, gpu, precision))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        fn run<'py, T: numpy::Element + Real>(
            this: &Robot,
            robot: &Batched,
            q: &PyReadonlyArrayDyn<'py, T>,
        ) -> PyResult<Bound<'py, PyAny>> {
            let (py, dof) = (q.py(), this.chain.dof());
            let q = joints(q, "q", dof)?;
            let (n, rows) = (q.len(), q.as_slice());
            let mut poses = Vec::new();
            in_blocks(py, n, FIRST_BLOCK, |r| {
                gather(&mut poses, robot.fk(&rows_of(rows, &r, dof)?)?.into_vec(), 16 * n);
                Ok(())
            })?;
            Ok(PyArray1::from_vec(py, poses).reshape([n, 4, 4])?.into_any())
        }
        let q32 = q.extract::<PyReadonlyArrayDyn<'py, f32>>().ok();
        let robot = self.kernels(py, backend, gpu.as_deref(), precision, q32.is_some())?;
        match q32 {
            Some(q32) => run(self, &robot, &q32),
            None => run(self, &robot, &read::<f64>(q, "q")?),
        }
    }

    /// As [`Robot::fk`], with the Jacobians in `frame`.
    #[pyo3(signature = (q, frame, backend, gpu, precision))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        fn run<'py, T: numpy::Element + Real>(
            this: &Robot,
            robot: &Batched,
            q: &PyReadonlyArrayDyn<'py, T>,
            frame: Frame,
        ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
            let (py, dof) = (q.py(), this.chain.dof());
            let q = joints(q, "q", dof)?;
            let (n, rows) = (q.len(), q.as_slice());
            let (mut poses, mut jacobians) = (Vec::new(), Vec::new());
            in_blocks(py, n, FIRST_BLOCK, |r| {
                let (t, j) = robot.jacobian(&rows_of(rows, &r, dof)?, frame)?;
                gather(&mut poses, t.into_vec(), 16 * n);
                gather(&mut jacobians, j.into_vec(), 6 * dof * n);
                Ok(())
            })?;
            Ok((
                PyArray1::from_vec(py, poses).reshape([n, 4, 4])?.into_any(),
                PyArray1::from_vec(py, jacobians).reshape([n, 6, dof])?.into_any(),
            ))
        }
        let frame = named::<Frame>("jacobian", frame)?;
        let q32 = q.extract::<PyReadonlyArrayDyn<'py, f32>>().ok();
        let robot = self.kernels(py, backend, gpu.as_deref(), precision, q32.is_some())?;
        match q32 {
            Some(q32) => run(self, &robot, &q32, frame),
            None => run(self, &robot, &read::<f64>(q, "q")?, frame),
        }
    }

    /// `algo` is "rnea" (x = q̈), "aba" (x = τ) or "crba" (qd and x unused). `q`, `qd` and
    /// `x`: C-contiguous arrays `(N, dof)`, all float32 or all float64; the result comes back in
    /// that dtype (a float32 batch on the fast path is read and written as f32).
    #[pyo3(signature = (algo, q, qd, x, gravity, backend, gpu, precision, strict_inertia))]
    #[allow(clippy::too_many_arguments)]
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        algo: &str,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        gravity: [f64; 3],
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
        strict_inertia: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        #[allow(clippy::too_many_arguments)]
        fn run<'py, T: numpy::Element + Real>(
            this: &Robot,
            robot: &Batched,
            algo: Algorithm,
            q: &Bound<'py, PyAny>,
            qd: &Bound<'py, PyAny>,
            x: &Bound<'py, PyAny>,
            gravity: [f64; 3],
        ) -> PyResult<Bound<'py, PyAny>> {
            let (py, dof) = (q.py(), this.chain.dof());
            let q = read::<T>(q, "q")?;
            let q = joints(&q, "q", dof)?;
            let (n, rows) = (q.len(), q.as_slice());
            let g = nalgebra::Vector3::from(gravity);
            let block = |x, r: &Range<usize>| rows_of(x, r, dof);
            let mut out = Vec::new();
            let shape = match algo {
                Algorithm::Crba => {
                    in_blocks(py, n, FIRST_BLOCK, |r| {
                        gather(&mut out, robot.crba(&block(rows, &r)?)?.into_vec(), dof * dof * n);
                        Ok(())
                    })?;
                    vec![n, dof, dof]
                }
                Algorithm::Rnea | Algorithm::Aba => {
                    let x_name = if algo == Algorithm::Rnea { "qdd" } else { "tau" };
                    let (qd, x) = (read::<T>(qd, "qd")?, read::<T>(x, x_name)?);
                    let (qd, x) = (joints(&qd, "qd", dof)?, joints(&x, x_name, dof)?);
                    for (input, other) in [("qd", &qd), (x_name, &x)] {
                        if other.len() != n {
                            let message = format!("{} rows, but q has {n}", other.len());
                            return Err(err(Error::Shape { input: input.into(), message }));
                        }
                    }
                    let (qd, x) = (qd.as_slice(), x.as_slice());
                    in_blocks(py, n, FIRST_BLOCK, |r| {
                        let (q, qd, x) = (block(rows, &r)?, block(qd, &r)?, block(x, &r)?);
                        let tau = if algo == Algorithm::Rnea {
                            robot.rnea(&q, &qd, &x, &g)
                        } else {
                            robot.aba(&q, &qd, &x, &g)
                        };
                        gather(&mut out, tau?.into_vec(), dof * n);
                        Ok(())
                    })?;
                    vec![n, dof]
                }
            };
            Ok(PyArray1::from_vec(py, out).reshape(shape)?.into_any())
        }
        let algo = named::<Algorithm>("algo", algo)?;
        self.check_inertias(py, strict_inertia)?;
        let f32_in = q.extract::<PyReadonlyArrayDyn<'py, f32>>().is_ok();
        let robot = self.kernels(py, backend, gpu.as_deref(), precision, f32_in)?;
        if f32_in {
            run::<f32>(self, &robot, algo, q, qd, x, gravity)
        } else {
            run::<f64>(self, &robot, algo, q, qd, x, gravity)
        }
    }

    /// Targets `(N, 4, 4)`, C-contiguous float32 or float64; returns `(q, converged,
    /// iterations, position_error, orientation_error)`, `q` in the targets' dtype.
    #[pyo3(signature = (targets, seeds, seed, polish, backend, gpu, precision))]
    #[allow(clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        seeds: usize,
        seed: u64,
        polish: bool,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        fn run<'py, T: numpy::Element + Real>(
            robot: &Batched,
            targets: &Bound<'py, PyAny>,
            request: &IkRequest,
        ) -> PyResult<Bound<'py, PyDict>> {
            let py = targets.py();
            let targets = read::<T>(targets, "targets")?;
            let shape = targets.shape();
            if shape.len() != 3 || shape[1] != 4 || shape[2] != 4 {
                return Err(PyValueError::new_err(format!(
                    "targets: shape {shape:?}, expected (N, 4, 4) or (4, 4)"
                )));
            }
            let targets = Poses::new(as_slice(&targets, "targets")?.to_vec()).map_err(err)?;
            let found = py.detach(|| {
                let mut signals = Signals::new();
                robot.ik_with_progress(&targets, request, |_| signals.hear()).map_err(|e| signals.error(e))
            })?;
            let out = PyDict::new(py);
            let shape = found.q.shape();
            out.set_item("q", PyArray1::from_vec(py, found.q.into_vec()).reshape(shape)?)?;
            out.set_item("converged", PyArray1::from_vec(py, found.converged))?;
            out.set_item(
                "iterations",
                PyArray1::from_vec(py, found.iterations.iter().map(|&i| i as u32).collect()),
            )?;
            out.set_item("position_error", PyArray1::from_vec(py, found.position_error))?;
            out.set_item("orientation_error", PyArray1::from_vec(py, found.orientation_error))?;
            Ok(out)
        }
        let f32_in = targets.extract::<PyReadonlyArrayDyn<'py, f32>>().is_ok();
        let robot = self.kernels(py, backend, gpu.as_deref(), precision, f32_in)?;
        let request = IkRequest { seeds, seed, options: None, polish };
        if f32_in { run::<f32>(&robot, targets, &request) } else { run::<f64>(&robot, targets, &request) }
    }

    /// Which backend a call with these arguments runs on: "cpu (f32 avx2, 16 threads)".
    #[pyo3(signature = (backend, gpu, precision, f32_in))]
    fn describe<'py>(
        &self,
        py: Python<'py>,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
        f32_in: bool,
    ) -> PyResult<String> {
        Ok(self.kernels(py, backend, gpu.as_deref(), precision, f32_in)?.describe())
    }
}

/// Every adapter wgpu finds, as dicts.
#[pyfunction]
fn adapters(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    py.detach(GpuContext::adapters)
        .into_iter()
        .map(|a| {
            let d = PyDict::new(py);
            d.set_item("name", a.name)?;
            d.set_item("backend", a.backend)?;
            d.set_item("device_type", a.device_type)?;
            d.set_item("driver", a.driver)?;
            d.set_item("shader_f64", a.shader_f64)?;
            d.set_item("timestamp_query", a.timestamp_query)?;
            d.set_item("u64_pairs", a.u64_pairs)?;
            d.set_item("texel_loads", a.texel_loads)?;
            d.set_item("max_storage_buffer_binding_size", a.max_storage_buffer_binding_size)?;
            Ok(d)
        })
        .collect()
}

/// The GPU a study may take: the one held, else the default (opened once, and only if asked).
type StudyContext = Box<dyn FnOnce() -> screwbatch::Result<Arc<GpuContext>> + Send>;

/// Runs a study by the package's backend policy (the library's, `studies::runner`), the GIL
/// released, its progress callback hearing the signals ([`Signals`]); its note becomes a
/// warning.
fn run_study<R: Send>(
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
fn summary_dict(py: Python<'_>, summary: serde_json::Result<String>) -> PyResult<Bound<'_, PyDict>> {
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
fn workspace<'py>(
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
fn study_arrays<'py>(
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
type ShardArrays<'py> = (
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
fn merge_workspace<'py>(py: Python<'py>, parts: Vec<ShardArrays<'py>>) -> PyResult<Bound<'py, PyDict>> {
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
fn capability<'py>(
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
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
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

/// The built-in robots' names.
#[pyfunction]
fn builtins() -> Vec<&'static str> {
    screwbatch::model::builtin::NAMES.to_vec()
}

#[pymodule]
fn _screwbatch(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<Gpu>()?;
    m.add_function(wrap_pyfunction!(adapters, m)?)?;
    m.add_function(wrap_pyfunction!(builtins, m)?)?;
    m.add_function(wrap_pyfunction!(workspace, m)?)?;
    m.add_function(wrap_pyfunction!(merge_workspace, m)?)?;
    m.add_function(wrap_pyfunction!(capability, m)?)?;
    m.add("DEFAULTS", defaults(m.py())?)?;
    Ok(())
}
