//! NPY files written byte by byte, for the tests of what the readers make of them: any dtype
//! descriptor, C or Fortran order, and any shape in the header, whatever the payload holds.

use std::path::Path;

/// The file's bytes: the version 1.0 magic, the header padded to 64 bytes, then `payload`.
pub fn raw_npy_bytes(descr: &str, fortran: bool, shape: &[u64], payload: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = match dims.as_slice() {
        [one] => format!("({one},)"),
        _ => format!("({})", dims.join(", ")),
    };
    let order = if fortran { "True" } else { "False" };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes.extend(payload);
    bytes
}

/// [`raw_npy_bytes`] written to `path`.
pub fn raw_npy(path: &Path, descr: &str, fortran: bool, shape: &[u64], payload: &[u8]) {
    std::fs::write(path, raw_npy_bytes(descr, fortran, shape, payload)).unwrap();
}
