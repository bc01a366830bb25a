//! Python bindings of envquad (issue 22): the module `envquad._envquad`, re-exported by the
//! pure-Python package `envquad` (python/envquad/). Thin over the library: each function
//! calls what the CLI's command calls.
//!
//! - [`errors`]: the one mapping of library errors to Python exceptions.
//! - [`convert`]: Python values to library types and back, and where arrays are copied.
//! - [`run`]: long calls without the GIL, stoppable by Ctrl-C, with a progress callable.
//! - [`map`], [`rules`]: the `EnvMap`, `RuleSet` and `Rule` classes.
//! - [`calls`]: `build`, `evaluate`, `convert`, `render`, `export`.

mod calls;
mod convert;
mod errors;
mod map;
mod rules;
mod run;

use pyo3::prelude::*;

#[pymodule]
fn _envquad(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FormatError", m.py().get_type::<errors::FormatError>())?;
    m.add_class::<map::PyEnvMap>()?;
    m.add_class::<rules::PyRuleSet>()?;
    m.add_class::<rules::PyRule>()?;
    m.add_function(wrap_pyfunction!(map::load_map, m)?)?;
    m.add_function(wrap_pyfunction!(calls::build, m)?)?;
    m.add_function(wrap_pyfunction!(calls::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(calls::convert, m)?)?;
    m.add_function(wrap_pyfunction!(calls::render, m)?)?;
    m.add_function(wrap_pyfunction!(calls::export, m)?)?;
    m.add_function(wrap_pyfunction!(calls::methods, m)?)?;
    Ok(())
}
