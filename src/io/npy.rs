//! NPY arrays through the `npyz` crate: float64 or float32 in, float64 out, C order.

use std::path::Path;

use npyz::WriterBuilder;

use super::write_atomic;
use crate::error::{Error, Result};

/// A dense C-order array of f64.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

impl Array {
    /// The rows of a 2-D array, checking that it is 2-D with `columns` columns (if given).
    pub fn expect_2d(&self, path: &Path, what: &str, columns: Option<usize>) -> Result<(usize, usize)> {
        match (self.shape.as_slice(), columns) {
            ([n, c], None) => Ok((*n, *c)),
            ([n, c], Some(want)) if *c == want => Ok((*n, *c)),
            (shape, want) => Err(Error::Shape {
                input: path.display().to_string(),
                message: format!(
                    "expected {what} of shape (N, {}), got {shape:?}",
                    want.map_or("dof".to_string(), |w| w.to_string())
                ),
            }),
        }
    }
}

/// Reads a float64 or float32 NPY file in C order.
pub fn read(path: &Path) -> Result<Array> {
    let bad = |message: String| Error::Format { path: path.into(), message };
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(|e| bad(format!("not an NPY file: {e}")))?;
    if npy.order() != npyz::Order::C {
        return Err(bad("Fortran-order arrays are not supported; save with np.ascontiguousarray".into()));
    }
    let shape: Vec<usize> = npy.shape().iter().map(|&d| d as usize).collect();
    let dtype = npy.dtype().descr();
    let data: Vec<f64> = match dtype.as_str() {
        "'<f8'" | "'>f8'" => npy.into_vec::<f64>().map_err(|e| bad(e.to_string()))?,
        "'<f4'" | "'>f4'" => {
            npy.into_vec::<f32>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect()
        }
        other => {
            return Err(bad(format!("dtype {other} is not supported: use float64 or float32")));
        }
    };
    Ok(Array { shape, data })
}

/// Writes a float64 NPY file of the given shape, atomically.
pub fn write(path: &Path, shape: &[usize], data: &[f64]) -> Result<()> {
    assert_eq!(shape.iter().product::<usize>(), data.len(), "shape does not match data");
    let shape: Vec<u64> = shape.iter().map(|&d| d as u64).collect();
    write_atomic(path, |w| {
        let mut writer = npyz::WriteOptions::new().default_dtype().shape(&shape).writer(w).begin_nd()?;
        writer.extend(data.iter().copied())?;
        writer.finish()
    })
}
