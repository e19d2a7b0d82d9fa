//! Files in and out: NPY arrays, written whole or not at all.

pub mod npy;
#[cfg(feature = "cli")]
pub mod plots;

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Writes a file atomically: into a temporary file beside it, then renamed over it, so that a
/// failure leaves nothing half-written.
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let mut tmp = temporary_beside(path)?;
    {
        let mut buffered = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut buffered).map_err(|e| Error::io(path, e))?;
        buffered.flush().map_err(|e| Error::io(path, e))?;
    }
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// A temporary file in the folder of `path` (the current one for a bare name), readable as an
/// output is, to be renamed over `path` once whole.
pub(crate) fn temporary_beside(path: &Path) -> Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    readable(&mut tempfile::Builder::new()).tempfile_in(dir).map_err(|e| Error::io(path, e))
}

/// Temporary files are private (0600); the files they become are ordinary outputs (0644).
pub(crate) fn readable<'a, 'b>(
    builder: &'b mut tempfile::Builder<'a, 'a>,
) -> &'b mut tempfile::Builder<'a, 'a> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    builder
}

/// Creates a folder and checks that it takes files, so that a study fails before its work
/// rather than after.
pub fn writable_folder(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))?;
    tempfile::tempfile_in(path).map_err(|e| Error::io(path, e))?;
    Ok(())
}
