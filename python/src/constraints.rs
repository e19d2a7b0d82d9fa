//! Ideal constraints (section 2.3.3) on a chain's tool or on links of a whole tree, over batches:
//! the projector of eq. (2.25) and the constrained forward dynamics
//! (`screwbatch::batch::Robot::constraint_projector`, `constrained_aba`, and `TreeRobot`'s), in
//! blocks as the robot's other calls.

use crate::arrays::{array, as_slice, joints, read, same_rows};
use crate::blocks::{FIRST_BLOCK, gather, in_blocks, rows_of};
use crate::errors::err;
use crate::gpu::Gpu;
use crate::robot::Robot;
use crate::tree::{Tree, block_row, in_precision, room, same_rows as tree_rows};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use screwbatch::Error;
use screwbatch::batch::WrenchBases;
use screwbatch::layout::Real;
use std::ops::Range;

/// `z` (float64, `(1 or n, k, 6)`) as the rows `r` of a batch of `n`: one contact stands for
/// every row.
struct ContactRows<'a> {
    data: &'a [f64],
    k: usize,
    one: bool,
}

impl<'a> ContactRows<'a> {
    fn read(z: &'a PyReadonlyArrayDyn<'_, f64>, n: usize) -> PyResult<Self> {
        let shape = z.shape();
        if shape.len() != 3 || shape[2] != 6 {
            return Err(PyValueError::new_err(format!("Z: shape {shape:?}, expected (N, k, 6) or (k, 6)")));
        }
        if shape[0] != n && shape[0] != 1 {
            let message =
                format!("{} contacts for {n} configurations (give one, or one per configuration)", shape[0]);
            return Err(err(Error::Shape { input: "Z".into(), message }));
        }
        Ok(Self { data: as_slice(z, "Z")?, k: shape[1], one: shape[0] == 1 })
    }

    fn rows(&self, r: &Range<usize>) -> screwbatch::Result<WrenchBases> {
        let width = 6 * self.k;
        let data = if self.one { self.data } else { &self.data[r.start * width..r.end * width] };
        // A bad value's row is the block's, and `in_blocks` makes it the batch's.
        WrenchBases::new(data.to_vec(), self.k)
    }
}

/// `(P, forces)`, each `(N, dof, dof)`, in `q`'s dtype.
#[pyfunction]
#[pyo3(signature = (robot, q, z, backend, gpu, precision))]
pub(crate) fn constraint_projector<'py>(
    py: Python<'py>,
    robot: PyRef<'py, Robot>,
    q: &Bound<'py, PyAny>,
    z: &Bound<'py, PyAny>,
    backend: &str,
    gpu: Option<PyRef<'py, Gpu>>,
    precision: Option<&str>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    fn run<'py, T: numpy::Element + Real>(
        this: &Robot,
        kernels: &screwbatch::batch::Robot,
        q: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let (py, dof) = (q.py(), this.chain.dof());
        let q = read::<T>(q, "q")?;
        let q = joints(&q, "q", dof)?;
        let (n, rows) = (q.len(), q.as_slice());
        let z = read::<f64>(z, "Z")?;
        let contacts = ContactRows::read(&z, n)?;
        let (mut p, mut forces) = (Vec::new(), Vec::new());
        in_blocks(py, n, FIRST_BLOCK, |r| {
            let (pb, fb) = kernels.constraint_projector(&rows_of(rows, &r, dof)?, &contacts.rows(&r)?)?;
            gather(&mut p, pb.into_vec(), dof * dof * n);
            gather(&mut forces, fb.into_vec(), dof * dof * n);
            Ok(())
        })?;
        Ok((
            PyArray1::from_vec(py, p).reshape([n, dof, dof])?.into_any(),
            PyArray1::from_vec(py, forces).reshape([n, dof, dof])?.into_any(),
        ))
    }
    let f32_in = q.extract::<PyReadonlyArrayDyn<'py, f32>>().is_ok();
    robot.check_inertias(py, false)?;
    let kernels = robot.kernels(py, backend, gpu.as_deref(), precision, f32_in)?;
    if f32_in { run::<f32>(&robot, &kernels, q, z) } else { run::<f64>(&robot, &kernels, q, z) }
}

/// `(q̈ (N, dof), λ (N, k))`, in `q`'s dtype; `qd` and `tau` in it too.
#[pyfunction]
#[pyo3(signature = (robot, q, qd, tau, z, gravity, backend, gpu, precision, strict_inertia))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn constrained_aba<'py>(
    py: Python<'py>,
    robot: PyRef<'py, Robot>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    z: &Bound<'py, PyAny>,
    gravity: [f64; 3],
    backend: &str,
    gpu: Option<PyRef<'py, Gpu>>,
    precision: Option<&str>,
    strict_inertia: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    #[allow(clippy::too_many_arguments)]
    fn run<'py, T: numpy::Element + Real>(
        this: &Robot,
        kernels: &screwbatch::batch::Robot,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
        gravity: [f64; 3],
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let (py, dof) = (q.py(), this.chain.dof());
        let q = read::<T>(q, "q")?;
        let q = joints(&q, "q", dof)?;
        let (n, rows) = (q.len(), q.as_slice());
        let (qd, tau) = (read::<T>(qd, "qd")?, read::<T>(tau, "tau")?);
        let (qd, tau) = (joints(&qd, "qd", dof)?, joints(&tau, "tau", dof)?);
        same_rows(n, &[("qd", &qd), ("tau", &tau)])?;
        let z = read::<f64>(z, "Z")?;
        let contacts = ContactRows::read(&z, n)?;
        let g = nalgebra::Vector3::from(gravity);
        let (qd, tau) = (qd.as_slice(), tau.as_slice());
        let (mut qdd, mut lambda) = (Vec::new(), Vec::new());
        in_blocks(py, n, FIRST_BLOCK, |r| {
            let (q, qd, tau) = (rows_of(rows, &r, dof)?, rows_of(qd, &r, dof)?, rows_of(tau, &r, dof)?);
            let (a, l) = kernels.constrained_aba(&q, &qd, &tau, &contacts.rows(&r)?, &g)?;
            gather(&mut qdd, a.into_vec(), dof * n);
            gather(&mut lambda, l.into_vec(), contacts.k * n);
            Ok(())
        })?;
        Ok((
            PyArray1::from_vec(py, qdd).reshape([n, dof])?.into_any(),
            PyArray1::from_vec(py, lambda).reshape([n, contacts.k])?.into_any(),
        ))
    }
    robot.check_inertias(py, strict_inertia)?;
    let f32_in = q.extract::<PyReadonlyArrayDyn<'py, f32>>().is_ok();
    let kernels = robot.kernels(py, backend, gpu.as_deref(), precision, f32_in)?;
    if f32_in {
        run::<f32>(&robot, &kernels, q, qd, tau, z, gravity)
    } else {
        run::<f64>(&robot, &kernels, q, qd, tau, z, gravity)
    }
}

/// The contacts on a tree's links: `tools` (link names) and `zs` (float64 `(1 or n, k, 6)` each,
/// one per tool), each block's as the library takes them.
struct TreeContacts<'a> {
    frames: Vec<usize>,
    rows: Vec<ContactRows<'a>>,
}

impl<'a> TreeContacts<'a> {
    fn read(
        tree: &Tree,
        tools: &[String],
        zs: &'a [PyReadonlyArrayDyn<'_, f64>],
        n: usize,
    ) -> PyResult<Self> {
        if tools.is_empty() || tools.len() != zs.len() {
            return Err(PyValueError::new_err(format!(
                "tool: {} links for {} contacts Z: give one link per contact",
                tools.len(),
                zs.len()
            )));
        }
        let frames = tree.model().frames_named(tools).map_err(|e| err(e.renamed("tool")))?;
        let rows = zs.iter().map(|z| ContactRows::read(z, n)).collect::<PyResult<Vec<_>>>()?;
        Ok(Self { frames, rows })
    }

    fn k(&self) -> usize {
        self.rows.iter().map(|c| c.k).sum()
    }

    fn block(&self, r: &Range<usize>) -> screwbatch::Result<Vec<(usize, WrenchBases)>> {
        self.frames.iter().zip(&self.rows).map(|(&f, c)| Ok((f, c.rows(r)?))).collect()
    }
}

/// On a whole tree, the links `tools` held by the contacts `zs`: `(P, forces)`, each `(N, nv,
/// nv)`, float32 where the kernels computed in f32.
#[pyfunction]
#[pyo3(signature = (tree, q, tools, zs, backend, gpu, precision, input_f32))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn tree_constraint_projector<'py>(
    py: Python<'py>,
    tree: PyRef<'py, Tree>,
    q: &Bound<'py, PyAny>,
    tools: Vec<String>,
    zs: Vec<Bound<'py, PyAny>>,
    backend: &str,
    gpu: Option<PyRef<'py, Gpu>>,
    precision: Option<&str>,
    input_f32: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let (robot, f32) = tree.kernels(py, &(backend, gpu, precision, input_f32))?;
    let (nq, nv) = (tree.model().nq(), tree.model().nv());
    let qa = read::<f64>(q, "q")?;
    let q = joints(&qa, "q", nq)?;
    let (n, rows) = (q.len(), q.as_slice());
    let zs = zs.iter().map(|z| read::<f64>(z, "Z")).collect::<PyResult<Vec<_>>>()?;
    let contacts = TreeContacts::read(&tree, &tools, &zs, n)?;
    room(n, 2 * nv * nv)?;
    let (mut p, mut forces) = (Vec::new(), Vec::new());
    in_blocks(py, n, FIRST_BLOCK, |r| {
        let (pb, fb) = robot
            .constraint_projector(&rows_of(rows, &r, nq)?, &contacts.block(&r)?)
            .map_err(|e| block_row(e, &r))?;
        gather(&mut p, pb.into_vec(), nv * nv * n);
        gather(&mut forces, fb.into_vec(), nv * nv * n);
        Ok(())
    })?;
    Ok((
        in_precision(array(py, p, &[n, nv, nv])?, f32)?,
        in_precision(array(py, forces, &[n, nv, nv])?, f32)?,
    ))
}

/// On a whole tree, `(v̇ (N, nv), λ (N, Σk))` with the links `tools` held by the contacts `zs`.
#[pyfunction]
#[pyo3(signature = (tree, q, v, tau, tools, zs, gravity, backend, gpu, precision, input_f32))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn tree_constrained_aba<'py>(
    py: Python<'py>,
    tree: PyRef<'py, Tree>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    tools: Vec<String>,
    zs: Vec<Bound<'py, PyAny>>,
    gravity: [f64; 3],
    backend: &str,
    gpu: Option<PyRef<'py, Gpu>>,
    precision: Option<&str>,
    input_f32: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let (robot, f32) = tree.kernels(py, &(backend, gpu, precision, input_f32))?;
    let (nq, nv) = (tree.model().nq(), tree.model().nv());
    let (qa, va, ta) = (read::<f64>(q, "q")?, read::<f64>(v, "v")?, read::<f64>(tau, "tau")?);
    let (q, v, tau) = (joints(&qa, "q", nq)?, joints(&va, "v", nv)?, joints(&ta, "tau", nv)?);
    let (n, rows) = (q.len(), q.as_slice());
    tree_rows(&[("v", v.len()), ("tau", tau.len())], n)?;
    let zs = zs.iter().map(|z| read::<f64>(z, "Z")).collect::<PyResult<Vec<_>>>()?;
    let contacts = TreeContacts::read(&tree, &tools, &zs, n)?;
    let k = contacts.k();
    room(n, nv + k)?;
    let g = nalgebra::Vector3::from(gravity);
    let (v, tau) = (v.as_slice(), tau.as_slice());
    let (mut a, mut lambda) = (Vec::new(), Vec::new());
    in_blocks(py, n, FIRST_BLOCK, |r| {
        let (q, v, tau) = (rows_of(rows, &r, nq)?, rows_of(v, &r, nv)?, rows_of(tau, &r, nv)?);
        let (ab, lb) =
            robot.constrained_aba(&q, &v, &tau, &contacts.block(&r)?, &g).map_err(|e| block_row(e, &r))?;
        gather(&mut a, ab.into_vec(), nv * n);
        gather(&mut lambda, lb.into_vec(), k * n);
        Ok(())
    })?;
    Ok((in_precision(array(py, a, &[n, nv])?, f32)?, in_precision(array(py, lambda, &[n, k])?, f32)?))
}
