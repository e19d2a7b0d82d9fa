//! The `Robot` class: a chain and its kernels on each backend it has been called on.

use crate::arrays::{array, as_slice, joints, named, precision_name, read, same_rows};
use crate::blocks::{FIRST_BLOCK, gather, in_blocks, rows_of};
use crate::errors::{err, warn_all};
use crate::gpu::{Gpu, default_gpu};
use crate::signals::Signals;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screwbatch::batch::{Backend, BackendName, IkRequest, Poses, Robot as Batched};
use screwbatch::dynamics::Algorithm;
use screwbatch::layout::{Precision, Real};
use screwbatch::{Chain, Frame};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::{Arc, Mutex, OnceLock};

/// Which backend a call asked for, as the key of a robot's cache.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Kind {
    Reference,
    Fast,
    /// The context's address: one cache entry per `Gpu`.
    Gpu(usize, Precision),
}

/// The backend a call asked for, by the library's one policy, the CLI's too (`Backend::choose`):
/// `backend` ("cpu-ref", "cpu", "gpu"), `gpu` (a `Gpu`, for "gpu"), `precision` ("f32", "f64",
/// or None: the input's dtype, float32 where `input_f32`). Its note is a `UserWarning`. With the
/// key that caches its kernels.
pub(crate) fn chosen(
    py: Python<'_>,
    backend: &str,
    gpu: Option<&Gpu>,
    precision: Option<&str>,
    input_f32: bool,
) -> PyResult<(Backend, Kind)> {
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
    Ok((backend, kind))
}

/// A chain, and its kernels on each backend it has been called on (the GPU's with the chain
/// uploaded once).
#[pyclass(frozen, module = "screwbatch._screwbatch")]
pub(crate) struct Robot {
    pub(crate) chain: Chain,
    backends: Mutex<HashMap<Kind, Arc<Batched>>>,
    /// The inertia warnings, shown once at the first dynamics call.
    inertia_checked: OnceLock<()>,
}

impl Robot {
    pub(crate) fn from_chain(py: Python<'_>, chain: Chain) -> PyResult<Self> {
        warn_all(py, chain.name(), chain.warnings().iter().map(|w| w.to_string()))?;
        Ok(Self { chain, backends: Mutex::new(HashMap::new()), inertia_checked: OnceLock::new() })
    }

    /// The kernels for `backend` ("cpu-ref", "cpu", "gpu"), `gpu` (a `Gpu`, for "gpu") and
    /// `precision` ("f32", "f64", or None: the input's dtype), by [`chosen`]. Cached per backend.
    pub(crate) fn kernels(
        &self,
        py: Python<'_>,
        backend: &str,
        gpu: Option<&Gpu>,
        precision: Option<&str>,
        input_f32: bool,
    ) -> PyResult<Arc<Batched>> {
        let (backend, kind) = chosen(py, backend, gpu, precision, input_f32)?;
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
    pub(crate) fn check_inertias(&self, py: Python<'_>, strict: bool) -> PyResult<()> {
        let notes = self.chain.check_inertias(strict).map_err(err)?;
        if self.inertia_checked.set(()).is_ok() {
            let lines = notes.iter().map(|n| format!("{n} (used as given; strict_inertia=True refuses it)"));
            warn_all(py, self.chain.name(), lines)?;
        }
        Ok(())
    }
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
                    same_rows(n, &[("qd", &qd), (x_name, &x)])?;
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
