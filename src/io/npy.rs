//! NPY arrays through the `npyz` crate: float64 or float32 in, either byte order, C or Fortran
//! order; float64 out, C order.

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::{Path, PathBuf};

use npyz::WriterBuilder;

use crate::error::{Error, Result};

mod header;

/// The scalar type a file held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    F32,
    F64,
}

/// The precision a file's dtype asks for, where nothing else is asked.
///
/// ```
/// use screwbatch::io::npy::Dtype;
/// use screwbatch::layout::Precision;
/// assert_eq!(Precision::from(Dtype::F32), Precision::F32);
/// ```
impl From<Dtype> for crate::layout::Precision {
    fn from(d: Dtype) -> Self {
        match d {
            Dtype::F32 => crate::layout::Precision::F32,
            Dtype::F64 => crate::layout::Precision::F64,
        }
    }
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
        expect_2d(&self.shape, path, what, columns)
    }
}

/// The rows and columns of `shape`, checking that it is 2-D with `columns` columns (if given):
/// [`Array::expect_2d`] of a shape alone, as [`read_checked`] gives it before the data.
pub fn expect_2d(shape: &[usize], path: &Path, what: &str, columns: Option<usize>) -> Result<(usize, usize)> {
    match (shape, columns) {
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

/// The dtype of a float64 or float32 file, from its `descr`, or why not.
fn dtype_of(descr: &str) -> std::result::Result<Dtype, String> {
    match descr.trim_matches('\'').trim_start_matches(['<', '>', '=']) {
        "f8" => Ok(Dtype::F64),
        "f4" => Ok(Dtype::F32),
        _ => Err(format!("dtype {descr} is not supported: use float64 or float32")),
    }
}

/// Reads a float64 or float32 NPY file, little- or big-endian, in C or Fortran order (as
/// NumPy's `q.T` or `q[:, perm]` give); the data comes back in C order. The header is read and
/// checked first (`header`): a file that is not NPY, or whose length is not what its header
/// implies, is refused before any memory is allocated for its data.
pub fn read(path: &Path) -> Result<Array> {
    read_checked(path, |_| Ok(()))
}

/// [`read`], the shape first checked by `check`, from the header, before any data is read.
///
/// ```
/// # let dir = tempfile::tempdir()?;
/// use screwbatch::io::npy;
/// let path = dir.path().join("x.npy");
/// npy::write(&path, &[2, 3], &[0.0; 6])?;
/// let not_square = |shape: &[usize]| match shape {
///     [n, m] if n == m => Ok(()),
///     _ => Err(screwbatch::Error::Usage(format!("{shape:?} is not square"))),
/// };
/// assert!(npy::read_checked(&path, not_square).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_checked(path: &Path, check: impl FnOnce(&[usize]) -> Result<()>) -> Result<Array> {
    let mut dtype = Dtype::F64;
    let opened = header::open(path, |descr| dtype_of(descr).map(|d| dtype = d))?;
    check(&opened.shape)?;
    let (fortran, shape) = (opened.header.order() == npyz::Order::Fortran, opened.shape.clone());
    let data = match dtype {
        Dtype::F64 => header::read_all(path, opened, |x: f64| x)?,
        Dtype::F32 => header::read_all(path, opened, |x: f32| f64::from(x))?,
    };
    let data = if fortran { fortran_to_c(path, &shape, &data)? } else { data };
    Ok(Array { shape, data, dtype })
}

/// Reorders column-major (Fortran) data of `shape` into row-major (C) order.
fn fortran_to_c(path: &Path, shape: &[usize], data: &[f64]) -> Result<Vec<f64>> {
    if shape.len() < 2 {
        return Ok(data.to_vec());
    }
    // C strides of each axis; walk the Fortran order, axis 0 fastest.
    let mut strides = vec![1; shape.len()];
    for k in (0..shape.len() - 1).rev() {
        strides[k] = strides[k + 1] * shape[k + 1];
    }
    let mut out = header::allocate(path, data.len(), "a Fortran-order array")?;
    out.resize(data.len(), 0.0);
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
    Ok(out)
}

/// Writes a float64 NPY file of the given shape, whole ([`Writer`]).
pub fn write(path: &Path, shape: &[usize], data: &[f64]) -> Result<()> {
    write_as(path, shape, data)
}

/// Writes a uint32 NPY file of the given shape, whole ([`Writer`]; the bitsets of a capability map).
pub fn write_u32(path: &Path, shape: &[usize], data: &[u32]) -> Result<()> {
    write_as(path, shape, data)
}

fn write_as<T: npyz::AutoSerialize + Copy>(path: &Path, shape: &[usize], data: &[T]) -> Result<()> {
    assert_eq!(shape.iter().product::<usize>(), data.len(), "shape does not match data");
    let mut out = Writer::create(path, shape)?;
    out.write(data)?;
    out.finish()
}

/// Writes a uint64 NPY file of the given shape, whole ([`Writer`]; a workspace study's histogram and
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
    let accept = |found: &str| match found.trim_matches('\'') == descr {
        true => Ok(()),
        false => Err(format!("dtype {found}: expected little-endian {name}")),
    };
    let opened = header::open(path, accept)?;
    if opened.header.order() == npyz::Order::Fortran {
        return Err(Error::Format {
            path: path.into(),
            message: format!("a {name} file of ours is in C order; this one is in Fortran order"),
        });
    }
    let shape = opened.shape.clone();
    Ok((shape, header::read_all(path, opened, |x: T| x)?))
}

/// An `(N, columns)` float64 or float32 NPY file read a block of rows at a time, in C or
/// Fortran order, so that memory stays bounded at any N (the rows come back in C order, as
/// f64, as [`read`] gives them). Its header is checked as [`read`] checks it, when it is
/// opened. A file of more dimensions, `(N, 4, 4)` poses, is read a block of its first axis at a
/// time, each row its other axes in C order.
///
/// ```
/// # let dir = tempfile::tempdir()?;
/// use screwbatch::io::npy;
/// let path = dir.path().join("q.npy");
/// npy::write(&path, &[3, 2], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0])?;
/// let mut rows = npy::RowReader::open(&path)?;
/// assert_eq!(rows.expect_2d("pairs", Some(2))?, (3, 2));
/// assert_eq!(rows.read(2)?, [1.0, 2.0, 3.0, 4.0]);
/// assert_eq!(rows.read(2)?, [5.0, 6.0]); // what is left
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct RowReader {
    path: PathBuf,
    data: Scalars,
    shape: Vec<usize>,
    dtype: Dtype,
    /// In a Fortran-order file, where each of a row's values (in C order) starts, in units of
    /// the rows: value k of row i is item `i + n · fortran[k]` of the file.
    fortran: Option<Vec<usize>>,
    /// `(N, 4, 4) float64`, for messages.
    what: String,
    /// The next row to read.
    next: usize,
}

enum Scalars {
    F64(npyz::NpyReader<f64, BufReader<File>>),
    F32(npyz::NpyReader<f32, BufReader<File>>),
}

impl RowReader {
    /// Reads and checks the header; the data is read by [`RowReader::read`].
    pub fn open(path: &Path) -> Result<Self> {
        let bad = |message: String| Error::Format { path: path.into(), message };
        let mut dtype = Dtype::F64;
        let opened = header::open(path, |descr| dtype_of(descr).map(|d| dtype = d))?;
        if opened.shape.is_empty() {
            return Err(bad(format!("a single value ({}), not rows", opened.what)));
        }
        let shape = opened.shape.clone();
        // Value (a, b, …) of a row is at a + d_a (b + d_b (…)) in the file, in units of rows.
        let fortran = (opened.header.order() == npyz::Order::Fortran).then(|| {
            let inner = &shape[1..];
            (0..inner.iter().product())
                .map(|mut k: usize| {
                    // The digits of k in C order (the last axis fastest), weighed in Fortran's
                    // (the first axis fastest).
                    let mut digits = vec![0; inner.len()];
                    for (digit, &d) in digits.iter_mut().zip(inner).rev() {
                        *digit = k % d;
                        k /= d;
                    }
                    let (mut at, mut stride) = (0, 1);
                    for (digit, &d) in digits.iter().zip(inner) {
                        at += digit * stride;
                        stride *= d;
                    }
                    at
                })
                .collect()
        });
        let what = opened.what.clone();
        let npy = npyz::NpyFile::with_header(opened.header, opened.reader);
        let data = match dtype {
            Dtype::F64 => Scalars::F64(npy.data::<f64>().map_err(|e| bad(e.to_string()))?),
            Dtype::F32 => Scalars::F32(npy.data::<f32>().map_err(|e| bad(e.to_string()))?),
        };
        Ok(Self { path: path.into(), data, shape, dtype, fortran, what, next: 0 })
    }

    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    pub fn dtype(&self) -> Dtype {
        self.dtype
    }

    /// Its rows and columns, checking that it is 2-D with `columns` columns (if given).
    pub fn expect_2d(&self, what: &str, columns: Option<usize>) -> Result<(usize, usize)> {
        expect_2d(&self.shape, &self.path, what, columns)
    }

    /// Its rows, checking that each is of shape `item`: `(N, 4, 4)` poses for `item = [4, 4]`.
    pub fn expect_items(&self, what: &str, item: &[usize]) -> Result<usize> {
        if self.shape.len() != item.len() + 1 || self.shape[1..] != *item {
            let want: Vec<String> =
                std::iter::once("N".to_string()).chain(item.iter().map(|d| d.to_string())).collect();
            return Err(Error::Shape {
                input: self.path.display().to_string(),
                message: format!("shape {:?}, expected ({}) {what}", self.shape, want.join(", ")),
            });
        }
        Ok(self.shape[0])
    }

    /// The next `count` rows (fewer at the end of the file, none past it), in C order.
    pub fn read(&mut self, count: usize) -> Result<Vec<f64>> {
        let n = self.shape[0];
        let columns: usize = self.shape[1..].iter().product();
        let count = count.min(n - self.next);
        let mut out = header::allocate(&self.path, count * columns, &self.what)?;
        out.resize(count * columns, 0.0);
        let (path, what) = (&self.path, &self.what);
        let total = self.shape.iter().product::<usize>() as u64;
        let failed = |e: std::io::Error, at: u64| match e.kind() {
            std::io::ErrorKind::UnexpectedEof => header::ended(path, what, at, total),
            _ => Error::Format { path: path.clone(), message: e.to_string() },
        };
        match &self.fortran {
            Some(offsets) => {
                // Value k of rows [next, next + count) is items n offsets[k] + next .. in the file.
                for (k, &offset) in offsets.iter().enumerate() {
                    let at = (offset * n + self.next) as u64;
                    let column = out.iter_mut().skip(k).step_by(columns.max(1));
                    self.data.read_into(at, column).map_err(|(e, at)| failed(e, at))?;
                }
            }
            None => {
                let at = (self.next * columns) as u64;
                self.data.read_into(at, out.iter_mut()).map_err(|(e, at)| failed(e, at))?;
            }
        }
        self.next += count;
        Ok(out)
    }
}

impl Scalars {
    /// Reads from item `at` (in the file's order) into each of `out` in turn; a failure comes
    /// with the item it failed at.
    fn read_into<'a>(
        &mut self,
        at: u64,
        out: impl Iterator<Item = &'a mut f64>,
    ) -> std::result::Result<(), (std::io::Error, u64)> {
        fn go<'a, T: npyz::Deserialize + Into<f64>>(
            r: &mut npyz::NpyReader<T, BufReader<File>>,
            at: u64,
            out: impl Iterator<Item = &'a mut f64>,
        ) -> std::result::Result<(), (std::io::Error, u64)> {
            r.seek_to(at).map_err(|e| (e, at))?;
            for (k, o) in out.enumerate() {
                let item = at + k as u64;
                *o = r
                    .next()
                    .ok_or((std::io::ErrorKind::UnexpectedEof.into(), item))?
                    .map_err(|e| (e, item))?
                    .into();
            }
            Ok(())
        }
        match self {
            Scalars::F64(r) => go(r, at, out),
            Scalars::F32(r) => go(r, at, out),
        }
    }
}

/// An NPY file of a known shape written a block at a time: into a temporary file beside it,
/// which becomes it at [`Writer::finish`] (a FIFO or a device is written in place:
/// [`super::output`]). A failure, or a writer dropped unfinished, leaves nothing behind;
/// finishing with fewer or more values than the shape holds is an error.
///
/// ```
/// # let dir = tempfile::tempdir()?;
/// use screwbatch::io::npy;
/// let path = dir.path().join("x.npy");
/// let mut out = npy::Writer::<f64>::create(&path, &[2, 2])?;
/// out.write(&[1.0, 2.0])?;
/// assert!(!path.exists()); // not yet
/// out.write(&[3.0, 4.0])?;
/// out.finish()?;
/// assert_eq!(npy::read(&path)?.data, [1.0, 2.0, 3.0, 4.0]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Writer<T: npyz::AutoSerialize> {
    path: PathBuf,
    // Declared before `output`, so that it is dropped (and flushes) before the file is removed.
    writer: npyz::NpyWriter<T, BufWriter<File>>,
    output: super::output::Output,
}

impl<T: npyz::AutoSerialize + Copy> Writer<T> {
    pub fn create(path: &Path, shape: &[usize]) -> Result<Self> {
        let mut output = super::output::Output::create(path)?;
        let file = output.file().try_clone().map_err(|e| Error::io(path, e))?;
        let shape: Vec<u64> = shape.iter().map(|&d| d as u64).collect();
        let writer = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&shape)
            .writer(BufWriter::with_capacity(1 << 20, file))
            .begin_nd()
            .map_err(|e| Error::io(path, e))?;
        Ok(Self { path: path.into(), writer, output })
    }

    /// Appends values in C order.
    pub fn write(&mut self, data: &[T]) -> Result<()> {
        self.writer.extend(data.iter().copied()).map_err(|e| Error::io(&self.path, e))
    }

    /// Checks that the shape is full, flushes, and puts the file in its place.
    pub fn finish(self) -> Result<()> {
        let Self { path, writer, output } = self;
        writer.finish().map_err(|e| Error::io(&path, e))?;
        output.finish()
    }
}

/// All of a file's `(N, 4, 4)` poses, each checked rigid
/// ([`crate::batch::Poses::check_rigid`]), an error naming the file and the pose where one is
/// not. `what` names them in a shape error ("task poses").
pub fn read_poses(path: &Path, what: &str) -> Result<crate::batch::Poses> {
    let mut rows = RowReader::open(path)?;
    let n = rows.expect_items(what, &[4, 4])?;
    let poses = crate::batch::Poses::new(rows.read(n)?)?;
    poses.check_rigid(&path.display().to_string())?;
    Ok(poses)
}
