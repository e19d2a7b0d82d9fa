//! NumPy arrays in (C-contiguous, without a copy) and out, and the names arguments take.

use crate::errors::err;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use screwbatch::batch::Joints;
use screwbatch::layout::{Precision, Real};
use screwbatch::names::Named;

pub(crate) fn as_slice<'a, T: numpy::Element>(
    a: &'a PyReadonlyArrayDyn<'_, T>,
    name: &str,
) -> PyResult<&'a [T]> {
    a.as_slice().map_err(|_| PyValueError::new_err(format!("{name}: expected a C-contiguous float array")))
}

/// `a` as a NumPy array of `T` (the package has converted it: a C-contiguous float32 or float64
/// array in the machine's byte order), or a `ValueError` that names it.
pub(crate) fn read<'py, T: numpy::Element>(
    a: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, T>> {
    a.extract::<PyReadonlyArrayDyn<'py, T>>().map_err(|e| {
        PyValueError::new_err(format!(
            "{name}: {e}: expected a float32 or float64 array of this machine's byte order"
        ))
    })
}

pub(crate) fn joints<'a, T: numpy::Element + Real>(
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

/// Each of `others` has `n` rows, as `q` has; else a `ValueError` that names it.
pub(crate) fn same_rows<T: Real>(n: usize, others: &[(&str, &Joints<'_, T>)]) -> PyResult<()> {
    for (input, other) in others {
        if other.len() != n {
            let message = format!("{} rows, but q has {n}", other.len());
            return Err(err(screwbatch::Error::Shape { input: (*input).into(), message }));
        }
    }
    Ok(())
}

/// A new NumPy array of `shape`, from `data` without a copy.
pub(crate) fn array<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape(shape)?.into_any())
}

/// `text`, the value of the argument `argument` (a backend, a frame, a precision, a sampler),
/// read by the library's one spelling table ([`Named`]); else a `ValueError` that names the
/// argument and the values: "backend='gpus': the backends are 'cpu-ref', 'cpu' and 'gpu'".
pub(crate) fn named<T: Named>(argument: &str, text: &str) -> PyResult<T> {
    T::parse_name(text).map_err(|_| PyValueError::new_err(format!("{argument}='{text}': {}", T::accepted())))
}

/// `precision=`: "f32", "f64", or None (the input's dtype).
pub(crate) fn precision_name(precision: Option<&str>) -> PyResult<Option<Precision>> {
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
