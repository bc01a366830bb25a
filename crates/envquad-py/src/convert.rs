//! Plain data across the boundary: Python values to library types and back, and where
//! arrays are copied.
//!
//! - Into Rust: an (H, W, 3) float32 or float64 array is checked (dtype, shape, C order) and
//!   copied once into the map's pixels (the library owns them; float64 is narrowed to
//!   float32, the library's pixel type).
//! - Out of Rust: `EnvMap.pixels` is a read-only view of the map's own pixels (no copy);
//!   arrays the library makes for the call (`render`, `solid_angles`, `convert`'s map) are
//!   handed over without a copy (numpy takes the Rust vector). A rule's directions and
//!   weights are gathered from its lights (a copy of N × 8 numbers: the rule stores lights,
//!   not columns).

use crate::errors::bad_argument;
use envquad::envmap::Projection;
use envquad::sphere::UpAxis;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

/// A projection name (`latlong`, `cube`, ...), or a ValueError naming `argument`.
pub fn projection(argument: &str, name: &str) -> PyResult<Projection> {
    Projection::parse(name).map_err(|_| bad_argument(argument, format!("unknown projection '{name}' (one of: {})", Projection::names())))
}

/// An up axis (`y` or `z`), or a ValueError naming `argument`.
pub fn up_axis(argument: &str, name: &str) -> PyResult<UpAxis> {
    UpAxis::parse(name).ok_or_else(|| bad_argument(argument, format!("the up axis must be 'y' or 'z', got '{name}'")))
}

/// A finite float, or a ValueError naming `argument`.
pub fn finite(argument: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad_argument(argument, format!("must be a finite number, got {v}")))
    }
}

/// `v` (row-major, `shape` elements) as a numpy array, without a copy.
pub fn owned_array<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, v);
    Ok(flat.reshape(shape)?.into_any())
}

/// A JSON value as Python data (dicts, lists, floats...), through the `json` module.
pub fn json_to_py<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
