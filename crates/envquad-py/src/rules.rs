//! `envquad.RuleSet` and `envquad.Rule`: a built or read rule file, and views of its rules.

use crate::convert::{json_to_py, owned_array};
use crate::errors::IntoPy;
use envquad::rule::{Rule, RuleSet};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A rule file's contents: one rule, or the M separate rules of an interleaved rule with
/// their composite. `directions`, `weights`, `solid_angles` and `cone_angles_deg` are those
/// of the lights that stand in for the whole map (the composite of an interleaved rule, else
/// the only rule), in the canonical frame (+Y up, from the scene toward the light).
#[pyclass(frozen, name = "RuleSet", module = "envquad")]
pub struct PyRuleSet {
    pub inner: Arc<RuleSet>,
}

/// Which rule of a set a [`PyRule`] views.
#[derive(Clone, Copy)]
enum Which {
    Separate(usize),
    Composite,
}

/// One rule of a [`PyRuleSet`]: N lights (M·N for the composite).
#[pyclass(frozen, name = "Rule", module = "envquad")]
pub struct PyRule {
    set: Arc<RuleSet>,
    which: Which,
}

fn rule_of(set: &RuleSet, which: Which) -> &Rule {
    match which {
        Which::Separate(j) => &set.rules[j],
        Which::Composite => set.composite.as_ref().unwrap_or(&set.rules[0]),
    }
}

/// The default lights: the composite of an interleaved rule, else the only rule.
fn default_which(set: &RuleSet) -> Which {
    if set.is_interleaved() && set.composite.is_some() {
        Which::Composite
    } else {
        Which::Separate(0)
    }
}

fn columns<'py>(py: Python<'py>, rule: &Rule, f: impl Fn(&envquad::rule::Light) -> Vec<f64>, width: usize) -> PyResult<Bound<'py, PyAny>> {
    let v: Vec<f64> = rule.lights.iter().flat_map(f).collect();
    if width == 1 {
        owned_array(py, v, &[rule.lights.len()])
    } else {
        owned_array(py, v, &[rule.lights.len(), width])
    }
}

/// The `#[pymethods]` block of a class with a `rule()` accessor: the light arrays, then `$extra`.
macro_rules! light_class {
    ($t:ty, { $($extra:tt)* }) => {
        #[pymethods]
        impl $t {
        /// Unit directions toward the lights, (N, 3) float64, canonical frame (+Y up).
        #[getter]
        fn directions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            columns(py, self.rule(), |l| l.direction.to_array().to_vec(), 3)
        }
        /// RGB weights B_i = ∫ over the light's Voronoi cell of L dω, (N, 3) float64 (map units × sr).
        #[getter]
        fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            columns(py, self.rule(), |l| l.weight_rgb.to_vec(), 3)
        }
        /// Solid angles of the lights' Voronoi cells, (N,) float64, sr.
        #[getter]
        fn solid_angles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            columns(py, self.rule(), |l| vec![l.solid_angle_sr], 1)
        }
        /// Half-angles of the largest caps around the lights inside their cells, (N,) float64, degrees.
        #[getter]
        fn cone_angles_deg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            columns(py, self.rule(), |l| vec![l.cone_angle_deg], 1)
        }
        fn __len__(&self) -> usize {
            self.rule().lights.len()
        }
        $($extra)*
        }
    };
}

impl PyRuleSet {
    fn rule(&self) -> &Rule {
        rule_of(&self.inner, default_which(&self.inner))
    }
}

impl PyRule {
    fn rule(&self) -> &Rule {
        rule_of(&self.set, self.which)
    }
}

light_class!(PyRule, {

    /// `Σ B_i`, RGB.
    fn total(&self) -> (f64, f64, f64) {
        let [r, g, b] = self.rule().total_rgb();
        (r, g, b)
    }

    fn __repr__(&self) -> String {
        match self.which {
            Which::Separate(j) => format!("Rule(rule {j}, {} lights)", self.rule().lights.len()),
            Which::Composite => format!("Rule(composite, {} lights)", self.rule().lights.len()),
        }
    }
});

light_class!(PyRuleSet, {

    /// The separate rules: one for a single rule, M for an interleaved rule (views, no copy).
    #[getter]
    fn rules(&self) -> Vec<PyRule> {
        (0..self.inner.rules.len()).map(|j| PyRule { set: self.inner.clone(), which: Which::Separate(j) }).collect()
    }

    /// The composite rule of an interleaved rule (M·N lights with composite weights), else None.
    #[getter]
    fn composite(&self) -> Option<PyRule> {
        self.inner.composite.as_ref().map(|_| PyRule { set: self.inner.clone(), which: Which::Composite })
    }

    /// The method's name (`incremental`, `interleaved`, ...).
    #[getter]
    fn method(&self) -> &str {
        self.inner.method_name()
    }

    /// The method and its parameters as recorded in the file (a dict).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.inner.method)
    }

    /// The map the rule was built for (file, size, projection, rotation, up axis, ...), a dict.
    #[getter]
    fn source<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.inner.source)
    }

    /// Construction statistics (timings, max weight, decentration, ...), a dict.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.inner.stats)
    }

    /// The map's ∫ L dω, RGB.
    fn total(&self) -> (f64, f64, f64) {
        let [r, g, b] = self.inner.total_rgb;
        (r, g, b)
    }

    /// True for an interleaved rule (more than one separate rule).
    #[getter]
    fn interleaved(&self) -> bool {
        self.inner.is_interleaved()
    }

    /// The rule file's JSON text (docs/FORMAT.md), as `envquad build` writes it.
    fn to_json(&self) -> String {
        envquad::rule::rule_to_json(&self.inner)
    }

    /// A rule set from rule-file JSON text (FormatError when it is not one).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<PyRuleSet> {
        let set = envquad::rule::rule_from_json(text, Path::new("<json text>")).py()?;
        Ok(PyRuleSet { inner: Arc::new(set) })
    }

    /// Writes the rule file (JSON) atomically: the file `envquad build -o PATH` writes.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.allow_threads(|| envquad::rule::write_rule_file(&path, &self.inner)).py()
    }

    /// Reads a rule file (JSON), or the rule embedded in an OpenEXR map (`envquad embed`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyRuleSet> {
        let set = py.allow_threads(|| envquad::export::read_rule_or_embedded(&path)).py()?;
        Ok(PyRuleSet { inner: Arc::new(set) })
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        let n = s.rules.first().map_or(0, |r| r.lights.len());
        if s.is_interleaved() {
            format!("RuleSet({}, {} rules x {n} lights)", s.method_name(), s.rules.len())
        } else {
            format!("RuleSet({}, {n} lights)", s.method_name())
        }
    }
});
