//! An NPY file's header, read and checked before any of its data: the magic string, a header of
//! bounded size, a shape whose size can be counted, the dtype the caller takes, and, for a
//! regular file, a length that is what the header implies. Only then is memory for the data
//! allocated, and never more than the header declares; an allocation that fails is an error
//! that says so, not an abort. A FIFO or a device (whose length is unknown) is read the same
//! way, its data then checked to be whole as it is read.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use crate::error::{Error, Result};

/// NPY's magic string, at the start of every file.
const MAGIC: &[u8; 6] = b"\x93NUMPY";

/// The longest header read: NumPy writes ours in 128 bytes, and refuses to read one past
/// 10,000 bytes unless told to.
const MAX_HEADER: u64 = 1 << 16;

/// A file's header, read and checked, and the reader at the start of its data.
pub(super) struct Opened {
    pub header: npyz::NpyHeader,
    pub shape: Vec<usize>,
    pub reader: BufReader<File>,
    /// `(N, 7) float64`, for messages.
    pub what: String,
}

impl Opened {
    /// The number of values the header declares.
    pub fn values(&self) -> usize {
        self.shape.iter().product()
    }
}

/// As many bytes as `reader` gives into `buf`, up to its length: fewer only at the end.
fn fill(reader: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match reader.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// `n` bytes, with its size in GiB where it is large.
pub(super) fn bytes(n: u64) -> String {
    if n >= 1 << 30 {
        format!("{n} bytes ({:.1} GiB)", n as f64 / (1u64 << 30) as f64)
    } else {
        format!("{n} bytes")
    }
}

/// A shape as NumPy writes it: `(1000, 7)`, `(5,)`, `()`.
pub(super) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// The name of a `descr`: `float64` for `'<f8'`.
fn dtype_name(descr: &str) -> String {
    let bare = descr.trim_matches('\'');
    match bare.trim_start_matches(['<', '>', '=', '|']) {
        "f8" => "float64".into(),
        "f4" => "float32".into(),
        "u4" => "uint32".into(),
        "u8" => "uint64".into(),
        _ => format!("dtype {bare}"),
    }
}

/// The shape a header's text declares (`'shape': (3, 4)`), before the header is parsed (whose
/// parser multiplies the dimensions without a check); `None` where it is not a tuple or list of
/// non-negative integers.
fn declared_shape(text: &str) -> Option<Vec<u64>> {
    let at = text.find("'shape'").or_else(|| text.find("\"shape\""))?;
    let rest = text[at + 7..].trim_start().strip_prefix(':')?.trim_start();
    let close = match rest.chars().next()? {
        '(' => ')',
        '[' => ']',
        _ => return None,
    };
    let inner = &rest[1..rest.find(close)?];
    inner
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| d.trim_end_matches(['L', 'l']).parse::<u64>().ok())
        .collect()
}

/// Opens `path` and reads its header, checked as the module says; `accept` checks the `descr`
/// (`'<f8'`), saying why it is refused.
pub(super) fn open(
    path: &Path,
    accept: impl FnOnce(&str) -> std::result::Result<(), String>,
) -> Result<Opened> {
    let bad = |message: String| Error::Format { path: path.into(), message };
    let io = |e: std::io::Error| Error::io(path, e);
    let file = File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if meta.is_dir() {
        return Err(bad("a folder, not an NPY file".into()));
    }
    // A regular file's length is known: the header's claims are checked against it.
    let length = meta.is_file().then(|| meta.len());
    let mut reader = BufReader::with_capacity(1 << 20, file);

    let mut pre = [0u8; 8];
    let got = fill(&mut reader, &mut pre).map_err(io)?;
    if got < 6 || pre[..6] != MAGIC[..] {
        return Err(bad(match got {
            0 => "not an NPY file: it is empty".into(),
            _ => "not an NPY file: it does not begin with NPY's magic string (\\x93NUMPY)".into(),
        }));
    }
    if got < 8 {
        return Err(bad(format!("truncated: {got} bytes, which end inside the NPY header")));
    }
    let (major, minor) = (pre[6], pre[7]);
    let width = match major {
        1 => 2,
        2 | 3 => 4,
        _ => return Err(bad(format!("NPY format version {major}.{minor}: only 1.0, 2.0 and 3.0 exist"))),
    };
    let mut len_bytes = [0u8; 4];
    if fill(&mut reader, &mut len_bytes[..width]).map_err(io)? < width {
        return Err(bad("truncated: the file ends inside the NPY header".into()));
    }
    let header_len = u32::from_le_bytes(len_bytes) as u64;
    if header_len > MAX_HEADER {
        return Err(bad(format!(
            "its header claims {}: NPY headers here are at most {} (NumPy's are under 10,000 bytes)",
            bytes(header_len),
            bytes(MAX_HEADER)
        )));
    }
    let offset = 8 + width as u64 + header_len;
    let mut text = vec![0u8; header_len as usize];
    let got = fill(&mut reader, &mut text).map_err(io)?;
    if got < text.len() {
        return Err(bad(format!(
            "truncated: its header claims {header_len} bytes, but the file ends {got} bytes into it"
        )));
    }
    let declared = std::str::from_utf8(&text).ok().and_then(declared_shape).ok_or_else(|| {
        bad(format!(
            "its header has no shape of non-negative integers: {}",
            String::from_utf8_lossy(&text).trim()
        ))
    })?;
    // Zero dimensions aside (an empty array of any shape), the size must be countable.
    if declared.iter().filter(|&&d| d != 0).try_fold(1u64, |n, &d| n.checked_mul(d)).is_none() {
        return Err(bad(format!(
            "its header declares a shape {declared:?} of more values than can be counted"
        )));
    }
    let whole: Vec<u8> = pre.iter().chain(&len_bytes[..width]).chain(&text).copied().collect();
    let header = npyz::NpyHeader::from_reader(&whole[..])
        .map_err(|e| bad(format!("its NPY header cannot be read: {e}")))?;
    let descr = header.dtype().descr();
    accept(&descr).map_err(bad)?;
    let too_many =
        || bad(format!("its header declares a shape {declared:?} of more values than memory holds"));
    let shape: Vec<usize> =
        declared.iter().map(|&d| usize::try_from(d).map_err(|_| too_many())).collect::<Result<_>>()?;
    let what = format!("{} {}", shape_text(&shape), dtype_name(&descr));
    let item = header.dtype().num_bytes().ok_or_else(too_many)? as u64;
    let values = shape.iter().try_fold(1u64, |n, &d| n.checked_mul(d as u64)).ok_or_else(too_many)?;
    let data = values.checked_mul(item).ok_or_else(too_many)?;
    if let Some(length) = length {
        let implied = offset.saturating_add(data);
        if length < implied {
            return Err(bad(format!(
                "truncated: its header ({what}) implies {} of data after {offset} bytes of header, {} in all, but the file holds {}",
                bytes(data),
                bytes(implied),
                bytes(length)
            )));
        }
        if length > implied {
            return Err(bad(format!(
                "{} past the data its header ({what}) implies, {} in all: not one NPY array",
                bytes(length - implied),
                bytes(implied)
            )));
        }
    }
    Ok(Opened { header, shape, reader, what })
}

/// Room for `n` values, or an error that says the header's size does not fit in memory.
pub(super) fn allocate<T>(path: &Path, n: usize, what: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| Error::Format {
        path: path.into(),
        message: format!(
            "its header declares {what}: {} in memory, more than can be allocated here",
            bytes((n as u64).saturating_mul(std::mem::size_of::<T>() as u64))
        ),
    })?;
    Ok(v)
}

/// The error for data that ends after `got` of the `want` values the header declares.
pub(super) fn ended(path: &Path, what: &str, got: u64, want: u64) -> Error {
    Error::Format {
        path: path.into(),
        message: format!(
            "truncated: its header ({what}) declares {want} values, but the data ends after {got}"
        ),
    }
}

/// Every value of the file, in its order, each converted by `into`, into memory allocated once
/// for the header's count.
pub(super) fn read_all<T: npyz::Deserialize, U>(
    path: &Path,
    opened: Opened,
    into: impl Fn(T) -> U,
) -> Result<Vec<U>> {
    let n = opened.values();
    let mut out = allocate::<U>(path, n, &opened.what)?;
    let what = opened.what;
    let npy = npyz::NpyFile::with_header(opened.header, opened.reader);
    let items = npy.data::<T>().map_err(|e| Error::Format { path: path.into(), message: e.to_string() })?;
    for item in items {
        match item {
            Ok(x) => out.push(into(x)),
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                return Err(ended(path, &what, out.len() as u64, n as u64));
            }
            Err(e) => return Err(Error::io(path, e)),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::declared_shape;

    /// NumPy writes `(5,)` and `(5, 7)`; Python also reads `(5, 7,)`, lists, and Python 2's `5L`.
    #[test]
    fn declared_shapes_as_python_writes_them() {
        let shape = |t: &str| declared_shape(&format!("{{'descr': '<f8', 'shape': {t}, }}"));
        assert_eq!(shape("(5,)"), Some(vec![5]));
        assert_eq!(shape("(5, 7)"), Some(vec![5, 7]));
        assert_eq!(shape("(5, 7,)"), Some(vec![5, 7]));
        assert_eq!(shape("[3, 4]"), Some(vec![3, 4]));
        assert_eq!(shape("(2L, 3)"), Some(vec![2, 3]));
        assert_eq!(shape("()"), Some(vec![]));
        assert_eq!(shape("(-1, 3)"), None);
        assert_eq!(shape("5"), None);
    }
}
