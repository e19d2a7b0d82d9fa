//! NPY arrays through the `npyz` crate: float64 or float32 in, either byte order, C or Fortran
//! order; float64 out, C order.

use std::path::Path;

use npyz::WriterBuilder;

use super::write_atomic;
use crate::error::{Error, Result};

/// The scalar type a file held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    F32,
    F64,
}

/// A dense C-order array of f64, and the dtype it was read from.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
    pub dtype: Dtype,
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

/// Reads a float64 or float32 NPY file, little- or big-endian, in C or Fortran order (as
/// NumPy's `q.T` or `q[:, perm]` give); the data comes back in C order.
pub fn read(path: &Path) -> Result<Array> {
    let bad = |message: String| Error::Format { path: path.into(), message };
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(|e| bad(format!("not an NPY file: {e}")))?;
    let fortran = npy.order() == npyz::Order::Fortran;
    let shape: Vec<usize> = npy.shape().iter().map(|&d| d as usize).collect();
    let descr = npy.dtype().descr();
    let (data, dtype): (Vec<f64>, Dtype) = match descr.trim_matches('\'').trim_start_matches(['<', '>', '='])
    {
        "f8" => (npy.into_vec::<f64>().map_err(|e| bad(e.to_string()))?, Dtype::F64),
        "f4" => (
            npy.into_vec::<f32>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect(),
            Dtype::F32,
        ),
        _ => return Err(bad(format!("dtype {descr} is not supported: use float64 or float32"))),
    };
    let data = if fortran { fortran_to_c(&shape, &data) } else { data };
    Ok(Array { shape, data, dtype })
}

/// Reorders column-major (Fortran) data of `shape` into row-major (C) order.
fn fortran_to_c(shape: &[usize], data: &[f64]) -> Vec<f64> {
    if shape.len() < 2 {
        return data.to_vec();
    }
    // C strides of each axis; walk the Fortran order, axis 0 fastest.
    let mut strides = vec![1; shape.len()];
    for k in (0..shape.len() - 1).rev() {
        strides[k] = strides[k + 1] * shape[k + 1];
    }
    let mut out = vec![0.0; data.len()];
    let mut index = vec![0; shape.len()];
    for &x in data {
        out[index.iter().zip(&strides).map(|(i, s)| i * s).sum::<usize>()] = x;
        for (i, &d) in index.iter_mut().zip(shape) {
            *i += 1;
            if *i < d {
                break;
            }
            *i = 0;
        }
    }
    out
}

/// Writes a float64 NPY file of the given shape, atomically.
pub fn write(path: &Path, shape: &[usize], data: &[f64]) -> Result<()> {
    write_as(path, shape, data)
}

/// Writes a uint32 NPY file of the given shape, atomically (the bitsets of a capability map).
pub fn write_u32(path: &Path, shape: &[usize], data: &[u32]) -> Result<()> {
    write_as(path, shape, data)
}

fn write_as<T: npyz::AutoSerialize + Copy>(path: &Path, shape: &[usize], data: &[T]) -> Result<()> {
    assert_eq!(shape.iter().product::<usize>(), data.len(), "shape does not match data");
    let shape: Vec<u64> = shape.iter().map(|&d| d as u64).collect();
    write_atomic(path, |w| {
        let mut writer = npyz::WriteOptions::new().default_dtype().shape(&shape).writer(w).begin_nd()?;
        writer.extend(data.iter().copied())?;
        writer.finish()
    })
}

/// Writes a uint64 NPY file of the given shape, atomically (a workspace study's histogram and
/// fixed-point voxel sums).
pub fn write_u64(path: &Path, shape: &[usize], data: &[u64]) -> Result<()> {
    write_as(path, shape, data)
}

/// Reads a little-endian uint32 NPY file in C order (the files that [`write_u32`] writes): its
/// shape and data.
pub fn read_u32(path: &Path) -> Result<(Vec<usize>, Vec<u32>)> {
    read_as(path, "<u4", "uint32")
}

/// Reads a little-endian uint64 NPY file in C order (the files that [`write_u64`] writes).
pub fn read_u64(path: &Path) -> Result<(Vec<usize>, Vec<u64>)> {
    read_as(path, "<u8", "uint64")
}

fn read_as<T: npyz::Deserialize>(path: &Path, descr: &str, name: &str) -> Result<(Vec<usize>, Vec<T>)> {
    let bad = |message: String| Error::Format { path: path.into(), message };
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(|e| bad(format!("not an NPY file: {e}")))?;
    if npy.order() == npyz::Order::Fortran {
        return Err(bad(format!("a {name} file of ours is in C order; this one is in Fortran order")));
    }
    let shape: Vec<usize> = npy.shape().iter().map(|&d| d as usize).collect();
    let found = npy.dtype().descr();
    if found.trim_matches('\'') != descr {
        return Err(bad(format!("dtype {found}: expected little-endian {name}")));
    }
    Ok((shape, npy.into_vec::<T>().map_err(|e| bad(e.to_string()))?))
}
