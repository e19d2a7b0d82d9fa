//! The library's errors as Python's exceptions, and its warnings as Python's.

use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use screwbatch::Error;

/// Bad input is a `ValueError`, a missing adapter or a lost device a `RuntimeError`, a file
/// that cannot be read an `OSError`, a call stopped a `KeyboardInterrupt` (where [`Signals`] has
/// not kept what the signal's handler raised); the message is the CLI's.
pub(crate) fn err(e: Error) -> PyErr {
    let message = e.to_string();
    match e {
        Error::Interrupted => PyKeyboardInterrupt::new_err(message),
        Error::NoAdapter { .. }
        | Error::MissingFeature { .. }
        | Error::DeviceLost(_)
        | Error::Gpu(_)
        | Error::NotBuilt { .. } => PyRuntimeError::new_err(message),
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        Error::Io { .. } => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// `warnings.warn` for each line, as the CLI prints them on stderr.
pub(crate) fn warn_all(
    py: Python<'_>,
    source: &str,
    lines: impl IntoIterator<Item = String>,
) -> PyResult<()> {
    let warnings = py.import("warnings")?;
    for line in lines {
        warnings.call_method1(
            "warn",
            (format!("{source}: {line}"), py.get_type::<pyo3::exceptions::PyUserWarning>(), 3),
        )?;
    }
    Ok(())
}
