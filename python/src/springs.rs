//! The `Spring` class: the library's spatial spring (`screwbatch::lie::Spring`) over batches of
//! relative poses, on any backend (`Backend::spring`).

use crate::arrays::{as_slice, read};
use crate::errors::err;
use crate::gpu::Gpu;
use crate::robot::chosen;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use screwbatch::batch::{Backend, Poses};
use screwbatch::layout::Real;
use screwbatch::lie::Spring as Stiffnesses;

/// A geometric spring of stiffnesses `K_o`, `K_t`, `K_c` (row-major 3x3s, checked by the
/// library: finite, symmetric).
#[pyclass(frozen, module = "screwbatch._screwbatch")]
pub(crate) struct Spring {
    spring: Stiffnesses,
}

fn matrix(name: &str, rows: Vec<f64>) -> PyResult<nalgebra::Matrix3<f64>> {
    if rows.len() != 9 {
        return Err(PyValueError::new_err(format!("{name}: {} values, expected a 3x3 matrix", rows.len())));
    }
    Ok(nalgebra::Matrix3::from_row_slice(&rows))
}

#[pymethods]
impl Spring {
    #[new]
    fn new(k_o: Vec<f64>, k_t: Vec<f64>, k_c: Vec<f64>) -> PyResult<Self> {
        let spring = Stiffnesses::new(matrix("K_o", k_o)?, matrix("K_t", k_t)?, matrix("K_c", k_c)?)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { spring })
    }

    /// `(energy (N,), wrench (N, 6))` at the relative poses `poses` `(N, 4, 4)`, in the input's
    /// dtype, on `backend`.
    #[pyo3(signature = (poses, backend, gpu=None, precision=None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        backend: &str,
        gpu: Option<PyRef<'py, Gpu>>,
        precision: Option<&str>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        fn run<'py, T: numpy::Element + Real>(
            spring: &Stiffnesses,
            backend: &Backend,
            poses: &Bound<'py, PyAny>,
        ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
            let py = poses.py();
            let poses = read::<T>(poses, "poses")?;
            let shape = poses.shape();
            if shape.len() != 3 || shape[1] != 4 || shape[2] != 4 {
                return Err(PyValueError::new_err(format!(
                    "poses: shape {shape:?}, expected (N, 4, 4) or (4, 4)"
                )));
            }
            let n = shape[0];
            let poses = Poses::new(as_slice(&poses, "poses")?.to_vec()).map_err(err)?;
            let (energy, wrench) = py.detach(|| backend.spring(spring, &poses)).map_err(err)?;
            Ok((
                PyArray1::from_vec(py, energy).into_any(),
                PyArray1::from_vec(py, wrench.into_vec()).reshape([n, 6])?.into_any(),
            ))
        }
        let f32_in = poses.extract::<PyReadonlyArrayDyn<'py, f32>>().is_ok();
        let (backend, _) = chosen(py, backend, gpu.as_deref(), precision, f32_in)?;
        if f32_in {
            run::<f32>(&self.spring, &backend, poses)
        } else {
            run::<f64>(&self.spring, &backend, poses)
        }
    }
}
