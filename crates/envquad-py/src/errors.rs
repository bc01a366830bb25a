//! The one place where library errors become Python exceptions (issue 22).
//!
//! | [`envquad::Error`] | Python |
//! |---|---|
//! | `Io` (file not found) | `FileNotFoundError` |
//! | `Io` (permission denied) | `PermissionError` |
//! | `Io` (other) | `OSError` |
//! | `Format`, `Unsupported` (a malformed or unsupported file) | `envquad.FormatError` (a `ValueError`) |
//! | `InvalidInput`, `InvalidArgument` (bad data, bad arguments) | `ValueError` |
//! | `Cancelled` | `KeyboardInterrupt` |
//!
//! The message is the library's one line, which names the file or the data and the problem.
//! A panic inside a call becomes a `RuntimeError` (crate::run::run_released), never a
//! `pyo3_runtime.PanicException` that would escape `except Exception`.

use envquad::Error;
use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyPermissionError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use std::io::ErrorKind;

pyo3::create_exception!(envquad, FormatError, PyValueError, "A file envquad cannot read: malformed, truncated, or in an unsupported variant of its format. The message names the file and the problem.");

/// The Python exception for a library error.
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match &e {
        Error::Io { source, .. } => match source.kind() {
            ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
            ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
            _ => PyOSError::new_err(msg),
        },
        Error::Format { .. } | Error::Unsupported { .. } => FormatError::new_err(msg),
        Error::InvalidInput { .. } | Error::InvalidArgument(_) => PyValueError::new_err(msg),
        Error::Cancelled => PyKeyboardInterrupt::new_err(msg),
    }
}

/// A `ValueError` about an argument of a Python call (`argument` named in the message).
pub fn bad_argument(argument: &str, problem: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{argument}: {problem}"))
}

/// The `RuntimeError` for a panic caught at the boundary (a bug in envquad: please report it).
pub fn from_panic(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    PyRuntimeError::new_err(format!("internal error in envquad (a bug, please report it): {what}"))
}

/// Shorthand: a library result as a Python result.
pub trait IntoPy<T> {
    /// Maps the error with [`to_py`].
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPy<T> for envquad::Result<T> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}
