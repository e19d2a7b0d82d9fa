//! Ideal constraints on a chain's tool (section 2.3.3), over batches: the projector of eq.
//! (2.25) and the constrained forward dynamics (`screwbatch::batch::Robot::constraint_projector`,
//! `constrained_aba`), in blocks as the robot's other calls.

use crate::arrays::{as_slice, joints, read, same_rows};
use crate::blocks::{FIRST_BLOCK, gather, in_blocks, rows_of};
use crate::errors::err;
use crate::gpu::Gpu;
use crate::robot::Robot;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use screwbatch::Error;
use screwbatch::batch::WrenchBases;
use screwbatch::layout::Real;
use std::ops::Range;

/// `z` (float64, `(1 or n, k, 6)`) as the rows `r` of a batch of `n`: one contact stands for
/// every row.
struct Contacts<'a> {
    data: &'a [f64],
    k: usize,
    one: bool,
}

impl<'a> Contacts<'a> {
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
        let contacts = Contacts::read(&z, n)?;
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
        let contacts = Contacts::read(&z, n)?;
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
