//! Budgeted rules for real-time engines: `K` shadow-casting lights and the exact rest of
//! `∫ L dω` as an unshadowed residual ([`crate::rule::Residual`]).
//!
//! An engine affords `K = 1…16` shadow-mapped directional lights plus unshadowed image-based
//! light. [`build_budget`] gives the lights the part of the map whose shadows matter most and
//! the residual exactly the rest:
//!
//! 1. **Emitters** ([`crate::construct::emitters::find_emitters`] for a rule of `N = F·K`
//!    lights, at most `K` of them, heaviest first): the compact bright emitters (sun disc,
//!    lamps, small windows) that would dominate a cell of that finer rule and fit well
//!    inside one, each a light at its exact centroid with its exact energy. `N = K` would
//!    keep a sun with 30% of the energy out of a budget of 1 (it must outweigh `R/K`), and
//!    the residual, not a light, takes what is left.
//! 2. **Compact regions** ([`cells`]): the map without them is divided into
//!    `F·(K − E)` centroidal Voronoi cells of nearly equal energy (the incremental scheme, or
//!    median-cut rectangles, [`CellMethod`]; `F` = [`BudgetParams::cells_per_light`], by
//!    default [`cells_per_light_for`]`(K)`: about 16 cells whatever `K`), and the `K − E` cells with the largest
//!    `‖Σ ‖L‖ dω x‖` (energy × the mean resultant length of their directions: energy ×
//!    compactness, the part of a cell's light that has a direction) become lights.
//! 3. **Residual** ([`residual`]): the map with every light's pixels set to 0 — so nothing
//!    counts twice — and its order-2 SH, integrated pixel by pixel with exact solid angles.
//!
//! Every light owns its pixels (`emitter_runs` in the rule file), so
//! `Σ B_i + residual = ∫ L dω` holds to rounding, and the residual map plus the lights'
//! pixels is the map.

pub mod baselines;
pub mod cells;
pub mod residual;

use crate::construct::emitters::{find_emitters, take_out, without_emitters, Emitter, Separation};
use crate::construct::{BuildParams, Norm};
use crate::envmap::EnvMap;
use crate::error::{Error, Result};
use crate::rule::{Light, Residual, ResidualKind, Rule, RuleSet, RuleSource};
use serde_json::{json, Map};

/// The rule file's `method.name` of a budgeted rule.
pub const METHOD_NAME: &str = "budget";

/// The number of cells `M ≈ F·K` the default `F` aims at ([`cells_per_light_for`]).
pub const DEFAULT_TOTAL_CELLS: usize = 16;

/// The largest default `F`.
pub const MAX_DEFAULT_CELLS_PER_LIGHT: usize = 8;

/// The default cells per light `F` for a budget of `k`: `round(16 / K)` within `[1, 8]`
/// (K = 1, 2 → 8, K = 4 → 4, K = 8 → 2, K ≥ 11 → 1), so that about 16 cells are built
/// whatever `K`. Chosen by the real-time quality measure (`envquad bench --quality
/// --realtime`, docs/RESULTS.md "Budgeted rules"): engine-style renders against the converged
/// shadowed reference on the 12 shared maps, where the best fixed `F` falls from 8 at K = 1
/// to 1 at K = 16 and this schedule's geometric-mean relative RMSE over K = 1…16 is 0.076
/// against 0.090 for the best fixed `F` (4).
pub fn cells_per_light_for(k: usize) -> usize {
    ((DEFAULT_TOTAL_CELLS as f64 / k.max(1) as f64).round() as usize).clamp(1, MAX_DEFAULT_CELLS_PER_LIGHT)
}

/// How the rest of the map is divided into cells ([`cells`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CellMethod {
    /// Centroidal Voronoi cells of nearly equal energy (the incremental scheme, Kollig &
    /// Keller §3).
    #[default]
    Incremental,
    /// Debevec's median-cut rectangles ([`crate::construct::peers::median_cut`]): nearly equal
    /// energy, built from summed-area tables.
    MedianCut,
}

impl CellMethod {
    /// `"incremental"` or `"median-cut"`.
    pub fn name(self) -> &'static str {
        match self {
            CellMethod::Incremental => "incremental",
            CellMethod::MedianCut => "median-cut",
        }
    }
    /// Parses a name written by [`CellMethod::name`].
    pub fn parse(s: &str) -> Result<CellMethod> {
        match s {
            "incremental" => Ok(CellMethod::Incremental),
            "median-cut" => Ok(CellMethod::MedianCut),
            _ => Err(Error::invalid_argument(format!("unknown cell method '{s}' (expected incremental or median-cut)"))),
        }
    }
}

/// What a budgeted build is asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct BudgetParams {
    /// The light budget `K ≥ 1`.
    pub k: usize,
    /// How the residual is handed on (the rule records its SH and total whichever).
    pub residual: ResidualKind,
    /// `F`: the rest is divided into `F·(K − E)` cells, of which `K − E` become lights;
    /// `None`: [`cells_per_light_for`]`(k)`.
    pub cells_per_light: Option<usize>,
    /// How the cells are built.
    pub cells: CellMethod,
    /// Norm of RGB for emitters, centroids and the ranking.
    pub norm: Norm,
    /// Worker threads (results do not depend on it); `None`: all cores.
    pub threads: Option<usize>,
}

impl Default for BudgetParams {
    fn default() -> Self {
        BudgetParams { k: 4, residual: ResidualKind::Sh2, cells_per_light: None, cells: CellMethod::Incremental, norm: Norm::Luminance, threads: None }
    }
}

/// A budgeted rule and its residual map.
#[derive(Clone, Debug)]
pub struct BudgetOutput {
    /// The rule: one rule of at most `K` lights (fewer when the map has fewer lit pixels
    /// outside its emitters), with `residual` set.
    pub rules: RuleSet,
    /// The map with the lights' pixels set to 0 (same size, projection and orientation).
    pub residual_map: EnvMap,
}

/// Builds a budgeted rule of `p.k` lights for `map` (module doc).
///
/// Errors: [`Error::InvalidArgument`] for `K = 0` or `F = 0`; [`Error::InvalidInput`] naming
/// the map as [`crate::construct::build`] does (a size that does not fit its projection, a
/// total that is not finite, a black map).
pub fn build_budget(map: &EnvMap, p: &BudgetParams) -> Result<BudgetOutput> {
    if p.k == 0 {
        return Err(Error::invalid_argument("the light budget K must be at least 1"));
    }
    if p.cells_per_light == Some(0) {
        return Err(Error::invalid_argument("cells per light must be at least 1"));
    }
    if p.threads == Some(0) {
        return Err(Error::invalid_argument("threads must be at least 1"));
    }
    map.check_shape()?;
    crate::threads::with_threads(p.threads, || run(map, p))?
}

fn run(map: &EnvMap, p: &BudgetParams) -> Result<BudgetOutput> {
    let t0 = std::time::Instant::now();
    let total_rgb = map.total_rgb();
    crate::construct::check_finite_total(map, total_rgb)?;
    // Only a black map is refused: K above the lit pixels gives fewer lights.
    let probe = BuildParams { n: 1, norm: p.norm, ..Default::default() };
    crate::construct::check_counts(map, &probe, p.norm.of(total_rgb), u64::from(total_rgb.iter().any(|&t| t > 0.0)))?;
    let f = p.cells_per_light.unwrap_or_else(|| cells_per_light_for(p.k));
    let mut emitters = find_emitters(map, p.k.saturating_mul(f), p.norm, Separation::Budget);
    emitters.truncate(p.k);
    let rest = without_emitters(map, &emitters);
    let wanted = p.k - emitters.len();
    let t_emitters = t0.elapsed().as_secs_f64();
    let (regions, cells_built) = if wanted > 0 { cells::compact_regions(&rest, wanted, f, p.cells, p.norm)? } else { (Vec::new(), 0) };
    let mut lit: Vec<Emitter> = emitters.clone();
    lit.extend(regions.iter().cloned());
    let t_cells = t0.elapsed().as_secs_f64();
    // The rest without the regions' pixels (`rest` has no emitters' pixels already).
    let residual_map = take_out(rest, &regions);
    let (res_total, sh2) = residual::project_sh2(&residual_map);
    let lights: Vec<Light> = lit
        .iter()
        .map(|e| Light { direction: e.direction, weight_rgb: e.energy_rgb, solid_angle_sr: e.solid_angle_sr, cone_angle_deg: e.radius_deg, power_offset: 0.0, power_site: None, emitter_px: Some(e.runs.clone()) })
        .collect();
    let lights_total = Rule { lights: lights.clone() }.total_rgb();
    let mut method = Map::new();
    method.insert("name".into(), json!(METHOD_NAME));
    method.insert("n".into(), json!(lights.len()));
    method.insert("m".into(), json!(1));
    method.insert("k".into(), json!(p.k));
    method.insert("cells_per_light".into(), json!(f));
    method.insert("cells".into(), json!(p.cells.name()));
    method.insert("norm".into(), json!(p.norm.name()));
    method.insert("residual".into(), json!(p.residual.name()));
    let lum = |c: [f64; 3]| Norm::Luminance.of(c);
    let mut stats = Map::new();
    stats.insert("emitters".into(), json!(emitters.len()));
    stats.insert("regions".into(), json!(regions.len()));
    stats.insert("cells".into(), json!(cells_built));
    stats.insert("lights_luminance_fraction".into(), json!(if lum(total_rgb) > 0.0 { lum(lights_total) / lum(total_rgb) } else { 0.0 }));
    stats.insert("emitters_seconds".into(), json!(t_emitters));
    stats.insert("regions_seconds".into(), json!(t_cells - t_emitters));
    stats.insert("build_seconds".into(), json!(t0.elapsed().as_secs_f64()));
    let rules = RuleSet {
        source: RuleSource::of_map(map),
        method,
        total_rgb,
        rules: vec![Rule { lights }],
        composite: None,
        residual: Some(Residual::new(p.residual, res_total, sh2, None)),
        stats,
    };
    Ok(BudgetOutput { rules, residual_map })
}

/// True for a budgeted rule (its method is [`METHOD_NAME`] and it has a residual). A
/// budget is not a [`crate::construct::Method`]: its lights do not stand for the whole map.
pub fn is_budgeted(rules: &RuleSet) -> bool {
    rules.method_name() == METHOD_NAME && rules.residual.is_some()
}
