//! `envquad.EnvMap` and `envquad.load_map`: an environment map, from a file or an array.

use crate::convert::{finite, json_to_py, owned_array, up_axis};
use crate::errors::{bad_argument, IntoPy};
use envquad::envmap::{EnvMap, LoadOptions};
use envquad::image::RgbImage;
use envquad::io::{ColorSpace, NonFinitePolicy, ReadOptions, RgbeConvention};
use envquad::sphere::WorldFromEnv;
use numpy::ndarray::ArrayView3;
use numpy::{dtype, PyArray3, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// An HDR environment map: linear RGB radiance over the sphere in some projection, placed in
/// envquad's canonical frame (+Y up) by its up axis and rotation.
#[pyclass(frozen, name = "EnvMap", module = "envquad")]
pub struct PyEnvMap {
    pub inner: EnvMap,
}

fn rgbe(argument: &str, name: &str) -> PyResult<RgbeConvention> {
    match name {
        "radiance" => Ok(RgbeConvention::Radiance),
        "truncate" => Ok(RgbeConvention::Truncate),
        _ => Err(bad_argument(argument, format!("the RGBE decoding must be 'radiance' or 'truncate', got '{name}'"))),
    }
}

/// Reads an environment map (OpenEXR, Radiance .hdr, PFM, PNG; lat-long, cube layouts,
/// angular or mirror ball), as `envquad build MAP` reads it.
#[pyfunction]
#[pyo3(signature = (path, projection=None, up="y", rotate_deg=0.0, rgbe="radiance", zero_nonfinite=false, color_space="rec709"))]
#[allow(clippy::too_many_arguments)]
pub fn load_map(py: Python<'_>, path: PathBuf, projection: Option<&str>, up: &str, rotate_deg: f64, rgbe: &str, zero_nonfinite: bool, color_space: &str) -> PyResult<PyEnvMap> {
    let color = ColorSpace::parse(color_space).ok_or_else(|| {
        let names: Vec<&str> = ColorSpace::ALL.iter().map(|c| c.name()).collect();
        bad_argument("color_space", format!("the working colour space must be one of {}, got '{color_space}'", names.join(", ")))
    })?;
    let opts = LoadOptions {
        projection: projection.map(|p| crate::convert::projection("projection", p)).transpose()?,
        up: up_axis("up", up)?,
        rotate_deg: finite("rotate_deg", rotate_deg)?,
        read: ReadOptions { nonfinite: if zero_nonfinite { NonFinitePolicy::Zero } else { NonFinitePolicy::Error }, rgbe: self::rgbe("rgbe", rgbe)?, color },
    };
    let inner = py.allow_threads(|| envquad::envmap::load(&path, &opts)).py()?;
    Ok(PyEnvMap { inner })
}

/// The pixels of an (H, W, 3) float32/float64 C-contiguous array, or a ValueError naming `argument`.
fn pixels_of(arr: &Bound<'_, PyAny>, argument: &str) -> PyResult<RgbImage> {
    let py = arr.py();
    let a = arr.downcast::<PyUntypedArray>().map_err(|_| bad_argument(argument, format!("expected a numpy array of shape (H, W, 3), got {}", arr.get_type())))?;
    let shape = a.shape().to_vec();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(bad_argument(argument, format!("expected shape (H, W, 3) (RGB), got {shape:?}")));
    }
    let (h, w) = (shape[0], shape[1]);
    if !a.is_c_contiguous() {
        return Err(bad_argument(argument, "the array is not C-contiguous (row-major); pass numpy.ascontiguousarray(arr)"));
    }
    let dt = a.dtype();
    let data: Vec<[f32; 3]> = if dt.is_equiv_to(&dtype::<f32>(py)) {
        let a = a.downcast::<PyArray3<f32>>()?.readonly();
        a.as_slice()?.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect()
    } else if dt.is_equiv_to(&dtype::<f64>(py)) {
        let a = a.downcast::<PyArray3<f64>>()?.readonly();
        a.as_slice()?.chunks_exact(3).map(|p| [p[0] as f32, p[1] as f32, p[2] as f32]).collect()
    } else {
        return Err(bad_argument(argument, format!("expected dtype float32 or float64, got {dt}")));
    };
    if let Some(i) = data.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        let n = data.iter().filter(|p| p.iter().any(|v| !v.is_finite())).count();
        let what = if n == 1 { "pixel is" } else { "pixels are" };
        return Err(bad_argument(argument, format!("{n} {what} NaN or infinite (float64 values beyond float32's range count as infinite); the first is at row {}, column {}", i / w.max(1), i % w.max(1))));
    }
    Ok(RgbImage { width: w, height: h, data })
}

#[pymethods]
impl PyEnvMap {
    /// A map from an (H, W, 3) float32 or float64 C-contiguous array of linear RGB radiance
    /// (finite, non-negative), checked as the file readers check files. The pixels are copied.
    #[staticmethod]
    #[pyo3(signature = (arr, projection="latlong", up="y", rotate_deg=0.0))]
    fn from_array(arr: &Bound<'_, PyAny>, projection: &str, up: &str, rotate_deg: f64) -> PyResult<PyEnvMap> {
        let proj = crate::convert::projection("projection", projection)?;
        let up = up_axis("up", up)?;
        let rot = finite("rotate_deg", rotate_deg)?;
        let image = pixels_of(arr, "arr")?;
        let mut inner = EnvMap::try_new(image, proj, "arr").py()?;
        inner.world_from_env = WorldFromEnv::try_new(up, rot).py()?;
        Ok(PyEnvMap { inner })
    }

    /// The pixels, (H, W, 3) float32: a read-only view of the map's own memory (no copy).
    #[getter]
    fn pixels<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let img = &slf.get().inner.image;
        let view = ArrayView3::from_shape((img.height, img.width, 3), img.data.as_flattened()).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        // SAFETY: the view borrows the map's pixels, which live as long as `slf` (the array's
        // base object) and are never mutated (the class is frozen, the array read-only).
        let arr = unsafe { PyArray3::borrow_from_array(&view, slf.clone().into_any()) };
        let kw = PyDict::new(slf.py());
        kw.set_item("write", false)?;
        arr.call_method("setflags", (), Some(&kw))?;
        Ok(arr.into_any())
    }

    /// Width in pixels.
    #[getter]
    fn width(&self) -> usize {
        self.inner.width()
    }

    /// Height in pixels.
    #[getter]
    fn height(&self) -> usize {
        self.inner.height()
    }

    /// The projection's name (`latlong`, `cube`, ...).
    #[getter]
    fn projection(&self) -> &'static str {
        self.inner.projection.name()
    }

    /// The up axis of the map's own frame (`y` or `z`).
    #[getter]
    fn up(&self) -> &'static str {
        self.inner.world_from_env.up.name()
    }

    /// The rotation about +Y applied after the up axis, degrees.
    #[getter]
    fn rotate_deg(&self) -> f64 {
        self.inner.world_from_env.rotate_deg
    }

    /// Each pixel's exact solid angle in sr, (H, W) float64 (0 off the sphere).
    fn solid_angles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = py.allow_threads(|| self.inner.solid_angle_table());
        owned_array(py, t.sr, &[t.height, t.width])
    }

    /// ∫ L dω over the sphere, RGB (map units × sr).
    fn total(&self) -> (f64, f64, f64) {
        let [r, g, b] = self.inner.total_rgb();
        (r, g, b)
    }

    /// What `envquad info` reports: size, projection, luminance statistics, totals, source.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = py.allow_threads(|| envquad::envmap::stats(&self.inner));
        let d = json_to_py(py, &s)?;
        d.set_item("source", json_to_py(py, &self.inner.source)?)?;
        Ok(d)
    }

    /// Writes the map (format by extension: .exr, .hdr, .pfm), atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.allow_threads(|| envquad::envmap::write_map(&path, &self.inner)).py()
    }

    fn __repr__(&self) -> String {
        format!("EnvMap({}x{}, {}, source={:?})", self.inner.width(), self.inner.height(), self.inner.projection.name(), self.inner.source.file)
    }
}
