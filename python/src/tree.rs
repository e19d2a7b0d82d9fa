//! The `Tree` class: a robot's whole kinematic tree on its base, and its kernels on each backend
//! it has been called on, for the package's `Robot` to call where a call names frames or the
//! robot is a tree.

use crate::arrays::{array, as_slice, joints, named, read};
use crate::blocks::{FIRST_BLOCK, gather, in_blocks, rows_of};
use crate::errors::{err, warn_all};
use crate::gpu::Gpu;
use crate::robot::{Kind, Robot, chosen};
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use screwbatch::batch::{Backend, Joints, TreeRobot};
use screwbatch::dynamics::Algorithm;
use screwbatch::layout::Precision;
use screwbatch::model::{Base, Tree as Model};
use screwbatch::{Error, Frame};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

#[pyclass(frozen, module = "screwbatch._screwbatch")]
pub(crate) struct Tree {
    /// The f64 reference's kernels.
    robot: TreeRobot,
    /// The kernels on each other backend a call has named.
    backends: Mutex<HashMap<Kind, Arc<TreeRobot>>>,
}

/// A call's backend as its arguments give it: `backend` ("cpu-ref", "cpu", "gpu"), `gpu` (a
/// `Gpu`, for "gpu"), `precision` ("f32", "f64", or None: the input's dtype) and whether the
/// input was float32.
pub(crate) type Asked<'a> = (&'a str, Option<PyRef<'a, Gpu>>, Option<&'a str>, bool);

/// A robot by the library's one rule ([`screwbatch::model::load_source`]): the chain to a tip
/// on a fixed base, with its tree beside it for the calls that name frames; or the whole tree
/// alone. `kind` says what `source` is: "builtin" (a name), "file" (a path) or "text" (URDF,
/// named `name`).
#[pyfunction]
#[pyo3(signature = (source, kind, name, tip, base))]
pub(crate) fn load_model(
    py: Python<'_>,
    source: &str,
    kind: &str,
    name: &str,
    tip: Option<&str>,
    base: &str,
) -> PyResult<(Option<Robot>, Tree)> {
    use screwbatch::model::{Loaded, Source, load_source};
    let base = named::<Base>("base", base)?;
    let path = std::path::Path::new(source);
    let source = match kind {
        "builtin" => Source::Builtin(source),
        "file" => Source::File(path),
        _ => Source::Text { text: source, name },
    };
    match load_source(source, tip, base).map_err(err)? {
        Loaded::Tree(tree) => Ok((None, Tree::from_model(py, tree, true)?)),
        Loaded::Chain(chain) => {
            // Its tree, on the same fixed base, for the calls that name frames; its warnings are
            // the chain's, shown once.
            let tree = Model::from_source(source, Base::Fixed);
            let tree = Tree::from_model(py, tree.map_err(err)?, false)?;
            Ok((Some(Robot::from_chain(py, chain)?), tree))
        }
    }
}

impl Tree {
    fn from_model(py: Python<'_>, tree: Model, warn: bool) -> PyResult<Self> {
        if warn {
            warn_all(py, tree.name(), tree.warnings().iter().cloned())?;
        }
        let robot = TreeRobot::new(&tree, &Backend::Reference).map_err(err)?;
        Ok(Self { robot, backends: Mutex::new(HashMap::new()) })
    }

    pub(crate) fn model(&self) -> &Model {
        self.robot.tree()
    }

    /// The kernels a call asked for ([`chosen`]), and whether they compute in f32 (the result
    /// then comes back in float32). Cached per backend.
    pub(crate) fn kernels(&self, py: Python<'_>, asked: &Asked<'_>) -> PyResult<(Arc<TreeRobot>, bool)> {
        let (backend, gpu, precision, input_f32) = asked;
        let (backend, kind) = chosen(py, backend, gpu.as_deref(), *precision, *input_f32)?;
        let f32 = match &backend {
            Backend::Reference => false,
            Backend::Fast => true,
            Backend::Gpu { precision, .. } => *precision == Precision::F32,
        };
        if let Some(robot) = self.backends.lock().unwrap().get(&kind) {
            return Ok((robot.clone(), f32));
        }
        let robot = Arc::new(py.detach(|| TreeRobot::new(self.model(), &backend)).map_err(err)?);
        Ok((self.backends.lock().unwrap().entry(kind).or_insert(robot).clone(), f32))
    }

    /// `frames`: "all", names separated by commas, or a list of names (each a link's exact
    /// name: a list has no "all", and its names no commas).
    pub(crate) fn frames_of(&self, frames: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
        if let Ok(spec) = frames.extract::<String>() {
            return self.model().select_frames(&spec).map_err(err);
        }
        let names = frames.extract::<Vec<String>>().map_err(|_| {
            PyValueError::new_err(format!("frames={frames}: give 'all', a link's name or a list of them"))
        })?;
        self.model().frames_named(&names).map_err(err)
    }

    /// `x` as rows of `width` float64 values.
    fn rows<'a>(
        x: &'a numpy::PyReadonlyArrayDyn<'_, f64>,
        name: &str,
        width: usize,
    ) -> PyResult<Joints<'a, f64>> {
        joints(x, name, width)
    }
}

#[pymethods]
impl Tree {
    /// Where a call with these arguments runs.
    #[pyo3(signature = (backend, gpu, precision, input_f32))]
    fn describe(
        &self,
        py: Python<'_>,
        backend: &str,
        gpu: Option<PyRef<'_, Gpu>>,
        precision: Option<&str>,
        input_f32: bool,
    ) -> PyResult<String> {
        Ok(self.kernels(py, &(backend, gpu, precision, input_f32))?.0.describe())
    }
    #[getter]
    fn name(&self) -> String {
        self.model().name().to_string()
    }
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model().warnings().to_vec()
    }
    #[getter]
    fn base(&self) -> &'static str {
        self.model().base().name()
    }
    #[getter]
    fn nq(&self) -> usize {
        self.model().nq()
    }
    #[getter]
    fn nv(&self) -> usize {
        self.model().nv()
    }
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.model().frames().iter().map(|f| f.name.clone()).collect()
    }
    #[getter]
    fn leaves(&self) -> Vec<String> {
        self.model().leaves().into_iter().map(String::from).collect()
    }
    /// One name per coordinate of q: the joint's, `joint.component` for a free or planar one.
    #[getter]
    fn q_names(&self) -> Vec<String> {
        let (q, _) = self.model().coordinates();
        q.into_iter().map(|(j, c)| c.map_or(j.to_string(), |c| format!("{j}.{c}"))).collect()
    }
    #[getter]
    fn v_names(&self) -> Vec<String> {
        let (_, v) = self.model().coordinates();
        v.into_iter().map(|(j, c)| c.map_or(j.to_string(), |c| format!("{j}.{c}"))).collect()
    }

    fn neutral<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.model().neutral(), &[self.model().nq()])
    }

    /// `n` configurations of the stream `seed`: `(n, nq)`.
    fn random<'py>(&self, py: Python<'py>, n: usize, seed: u64) -> PyResult<Bound<'py, PyAny>> {
        let tree = self.model();
        let count =
            u32::try_from(n).map_err(|_| PyValueError::new_err(format!("n={n}: at most {}", u32::MAX)))?;
        screwbatch::memory::fits(n as u128 * tree.nq() as u128 * 8)
            .map_err(|why| PyValueError::new_err(format!("n={n}: {n} configurations need {why}")))?;
        let mut q = Vec::new();
        in_blocks(py, count as usize, FIRST_BLOCK, |r| {
            let mut block = Vec::with_capacity(r.len() * tree.nq());
            for i in r {
                block.extend(tree.random(seed, i as u32)?);
            }
            gather(&mut q, block, n * tree.nq());
            Ok(())
        })?;
        array(py, q, &[n, tree.nq()])
    }

    /// `q ⊕ v dt` row by row, `(N, nq)` and `(N, nv)`.
    fn integrate<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let tree = self.model();
        let (qa, va) = (read::<f64>(q, "q")?, read::<f64>(v, "v")?);
        let (q, v) = (Self::rows(&qa, "q", tree.nq())?, Self::rows(&va, "v", tree.nv())?);
        same_rows(&[("v", v.len())], q.len())?;
        if !dt.is_finite() {
            return Err(err(Error::parameter("dt", dt, "give a finite step")));
        }
        tree.check_rows(q.as_slice(), "q", false).map_err(err)?;
        finite(v.as_slice(), "v", tree.nv())?;
        let out: Vec<f64> = q.rows().zip(v.rows()).flat_map(|(q, v)| tree.integrate(q, v, dt)).collect();
        results_finite(tree, &out, false, "integrate(q, v, dt)", "v · dt")?;
        array(qa.py(), out, &[q.len(), tree.nq()])
    }

    /// `q1 ⊖ q0` row by row: `(N, nv)`.
    fn difference<'py>(&self, q0: &Bound<'py, PyAny>, q1: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let tree = self.model();
        let (a, b) = (read::<f64>(q0, "q0")?, read::<f64>(q1, "q1")?);
        let (q0, q1) = (Self::rows(&a, "q0", tree.nq())?, Self::rows(&b, "q1", tree.nq())?);
        same_rows(&[("q1", q1.len())], q0.len())?;
        tree.check_rows(q0.as_slice(), "q0", false).map_err(err)?;
        tree.check_rows(q1.as_slice(), "q1", false).map_err(err)?;
        let out: Vec<f64> = q0.rows().zip(q1.rows()).flat_map(|(a, b)| tree.difference(a, b)).collect();
        results_finite(tree, &out, true, "difference(q0, q1)", "q1 − q0")?;
        array(a.py(), out, &[q0.len(), tree.nv()])
    }

    /// The poses `(N, F, 4, 4)` of `frames`.
    #[pyo3(signature = (q, frames, backend, gpu, precision, input_f32))]
    fn fk<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        frames: &Bound<'py, PyAny>,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
        input_f32: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, f32) = self.kernels(q.py(), &(backend, gpu, precision, input_f32))?;
        let frames = self.frames_of(frames)?;
        let qa = read::<f64>(q, "q")?;
        let nq = self.model().nq();
        let q = Self::rows(&qa, "q", nq)?;
        let (n, rows, per) = (q.len(), q.as_slice(), 16 * frames.len());
        room(n, per)?;
        let mut out = Vec::new();
        in_blocks(qa.py(), n, FIRST_BLOCK, |r| {
            let poses = robot.fk(&rows_of(rows, &r, nq)?, &frames).map_err(|e| block_row(e, &r))?;
            gather(&mut out, poses.into_vec(), per * n);
            Ok(())
        })?;
        in_precision(array(qa.py(), out, &[n, frames.len(), 4, 4])?, f32)
    }

    /// The Jacobians `(N, F, 6, nv)` of `frames` in `frame`.
    #[pyo3(signature = (q, frames, frame, backend, gpu, precision, input_f32))]
    #[allow(clippy::too_many_arguments)]
    fn jacobian<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        frames: &Bound<'py, PyAny>,
        frame: &str,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
        input_f32: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, f32) = self.kernels(q.py(), &(backend, gpu, precision, input_f32))?;
        let frames = self.frames_of(frames)?;
        let frame = named::<Frame>("frame", frame)?;
        let qa = read::<f64>(q, "q")?;
        let (nq, nv) = (self.model().nq(), self.model().nv());
        let q = Self::rows(&qa, "q", nq)?;
        let (n, rows, per) = (q.len(), q.as_slice(), 6 * nv * frames.len());
        // The Jacobians, and each block's poses beside them.
        room(n, per)?;
        let mut out = Vec::new();
        in_blocks(qa.py(), n, FIRST_BLOCK, |r| {
            let (_, j) =
                robot.jacobian(&rows_of(rows, &r, nq)?, &frames, frame).map_err(|e| block_row(e, &r))?;
            gather(&mut out, j.into_vec(), per * n);
            Ok(())
        })?;
        in_precision(array(qa.py(), out, &[n, frames.len(), 6, nv])?, f32)
    }

    /// `algo` "rnea" (x = v̇), "aba" (x = τ) or "crba"; `fext` None or `(N, links, 6)`.
    #[pyo3(signature = (algo, q, v, x, gravity, fext, backend, gpu, precision, input_f32))]
    #[allow(clippy::too_many_arguments)]
    fn dynamics<'py>(
        &self,
        algo: &str,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        gravity: [f64; 3],
        fext: Option<&Bound<'py, PyAny>>,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
        input_f32: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, f32) = self.kernels(q.py(), &(backend, gpu, precision, input_f32))?;
        let algo = named::<Algorithm>("algo", algo)?;
        let tree = self.model();
        let (nq, nv, links) = (tree.nq(), tree.nv(), tree.frames().len());
        let qa = read::<f64>(q, "q")?;
        let py = qa.py();
        let q = Self::rows(&qa, "q", nq)?;
        let (n, rows) = (q.len(), q.as_slice());
        let mut out = Vec::new();
        if algo == Algorithm::Crba {
            room(n, nv * nv)?;
            in_blocks(py, n, FIRST_BLOCK, |r| {
                let m = robot.crba(&rows_of(rows, &r, nq)?).map_err(|e| block_row(e, &r))?;
                gather(&mut out, m.into_vec(), nv * nv * n);
                Ok(())
            })?;
            return in_precision(array(py, out, &[n, nv, nv])?, f32);
        }
        let x_name = if algo == Algorithm::Rnea { "a" } else { "tau" };
        let (va, xa) = (read::<f64>(v, "v")?, read::<f64>(x, x_name)?);
        let (v, x) = (Self::rows(&va, "v", nv)?, Self::rows(&xa, x_name, nv)?);
        same_rows(&[("v", v.len()), (x_name, x.len())], n)?;
        let fa = fext.map(|f| read::<f64>(f, "fext")).transpose()?;
        let fext = match &fa {
            None => None,
            Some(f) => {
                let shape = f.shape();
                if shape.len() != 3 || shape[1] != links || shape[2] != 6 {
                    return Err(PyValueError::new_err(format!(
                        "fext: shape {shape:?}, expected (N, {links}, 6): one (m, f) per link of robot.frames, in its frame"
                    )));
                }
                same_rows(&[("fext", shape[0])], n)?;
                Some(as_slice(f, "fext")?)
            }
        };
        let g = nalgebra::Vector3::from(gravity);
        let (v, x) = (v.as_slice(), x.as_slice());
        room(n, nv)?;
        in_blocks(py, n, FIRST_BLOCK, |r| {
            let (q, v, x) = (rows_of(rows, &r, nq)?, rows_of(v, &r, nv)?, rows_of(x, &r, nv)?);
            let f = fext.map(|f| rows_of(f, &r, 6 * links)).transpose()?;
            let result = match algo {
                Algorithm::Rnea => robot.rnea(&q, &v, &x, &g, f.as_ref()),
                _ => robot.aba(&q, &v, &x, &g, f.as_ref()),
            }
            .map_err(|e| block_row(e, &r))?;
            gather(&mut out, result.into_vec(), nv * n);
            Ok(())
        })?;
        in_precision(array(py, out, &[n, nv])?, f32)
    }

    /// Targets `(N, F, 4, 4)` of `frames`, solved together; returns the dict of the chain's
    /// `ik` (`q` `(N, nq)`).
    #[pyo3(signature = (targets, frames, seeds, seed, weights))]
    fn ik<'py>(
        &self,
        targets: &Bound<'py, PyAny>,
        frames: &Bound<'py, PyAny>,
        seeds: usize,
        seed: u64,
        weights: Option<Vec<(f64, f64)>>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        use numpy::PyArray1;
        use screwbatch::batch::{Poses, TreeIkRequest};
        use screwbatch::kinematics::tree_ik::FrameWeight;
        let frames = self.frames_of(frames)?;
        let ta = read::<f64>(targets, "targets")?;
        let py = ta.py();
        let shape = ta.shape();
        let f = frames.len();
        if shape.len() != 4 || shape[1] != f || shape[2] != 4 || shape[3] != 4 {
            return Err(PyValueError::new_err(format!(
                "targets: shape {shape:?}, expected (N, {f}, 4, 4): a pose per frame named"
            )));
        }
        let targets = Poses::new(as_slice(&ta, "targets")?.to_vec()).map_err(err)?;
        let weights = weights
            .unwrap_or_default()
            .into_iter()
            .map(|(position, orientation)| FrameWeight { position, orientation })
            .collect();
        let n = shape[0];
        let nq = self.model().nq();
        room(n, nq + 3)?;
        let (mut q, mut converged, mut iterations, mut pe, mut oe) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let all = targets.as_slice();
        in_blocks(py, n, 256, |r| {
            let block = Poses::new(all[16 * f * r.start..16 * f * r.end].to_vec())?;
            let request = TreeIkRequest {
                seeds,
                seed,
                weights: Vec::clone(&weights),
                first: r.start,
                ..Default::default()
            };
            let found = self.robot.ik(&frames, &block, &request).map_err(|e| block_row(e, &r))?;
            gather(&mut q, found.q.into_vec(), n * nq);
            converged.extend(found.converged);
            iterations.extend(found.iterations.iter().map(|&i| i as u32));
            pe.extend(found.position_error);
            oe.extend(found.orientation_error);
            Ok(())
        })?;
        let out = pyo3::types::PyDict::new(py);
        out.set_item("q", array(py, q, &[n, nq])?)?;
        out.set_item("converged", PyArray1::from_vec(py, converged))?;
        out.set_item("iterations", PyArray1::from_vec(py, iterations))?;
        out.set_item("position_error", PyArray1::from_vec(py, pe))?;
        out.set_item("orientation_error", PyArray1::from_vec(py, oe))?;
        Ok(out)
    }
}

pub(crate) fn same_rows(others: &[(&str, usize)], n: usize) -> PyResult<()> {
    match others.iter().find(|(_, rows)| *rows != n) {
        Some((name, rows)) => {
            Err(err(Error::Shape { input: (*name).into(), message: format!("{rows} rows, but q has {n}") }))
        }
        None => Ok(()),
    }
}

fn finite(x: &[f64], name: &str, width: usize) -> PyResult<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(err(Error::Shape {
            input: name.into(),
            message: format!("row {}, column {}: {} is not finite", k / width, k % width, x[k]),
        })),
        None => Ok(()),
    }
}

/// A block's error as the batch's for the tree's errors that [`Error::in_batch_from`] (which
/// [`in_blocks`] applies) leaves as they are ([`TreeRobot::rows_from`]).
pub(crate) fn block_row(e: Error, rows: &std::ops::Range<usize>) -> Error {
    TreeRobot::rows_from(e, rows.start, &[])
}

/// Room for `n` rows of `per_row` float64 results, refused by name before the first block is
/// computed (the results of every block are gathered into one array).
pub(crate) fn room(n: usize, per_row: usize) -> PyResult<()> {
    screwbatch::memory::fits(n as u128 * per_row as u128 * 8).map_err(|why| {
        err(Error::Shape { input: "q".into(), message: format!("the results of its {n} rows need {why}") })
    })
}

/// Refuses results of `call` that are not finite (inputs of magnitudes that overflow f64),
/// naming the row and the coordinate (q's, or with `velocities` v's).
fn results_finite(tree: &Model, out: &[f64], velocities: bool, call: &str, what: &str) -> PyResult<()> {
    let Some(k) = out.iter().position(|x| !x.is_finite()) else { return Ok(()) };
    let (q, v) = tree.coordinates();
    let names = if velocities { v } else { q };
    let width = names.len();
    let name = match names[k % width] {
        (joint, Some(component)) => format!("{joint}.{component}"),
        (joint, None) => joint.to_string(),
    };
    Err(err(Error::Shape {
        input: call.into(),
        message: format!("row {}, '{name}': {} is not finite: {what} overflows f64 here", k / width, out[k]),
    }))
}

/// A result as float32 where its kernels computed in f32, else as it is (float64).
pub(crate) fn in_precision(a: Bound<'_, PyAny>, f32: bool) -> PyResult<Bound<'_, PyAny>> {
    if f32 { a.call_method1("astype", ("float32",)) } else { Ok(a) }
}
