//! Rule construction (Kollig & Keller §2–3 and §4.2).
//!
//! [`build`] turns an [`EnvMap`] into a [`RuleSet`] with one of three [`Method`]s:
//! - [`Method::Lloyd`]: random initial directions, Lloyd relaxation until the largest
//!   decentration is below θ_T (§3, first algorithm).
//! - [`Method::Incremental`]: the paper's improved scheme — one direction, relax, split
//!   the heaviest cell, relax, … until N (§3, second algorithm; see [`incremental`]).
//! - [`Method::Interleaved`]: M jointly relaxed rules of N lights (§4.2).
//!
//! Every weight is the exact integral of the map over the direction's spherical Voronoi
//! cell, summed over every pixel with its exact solid angle ([`pyramid`], [`cell`]).
//!
//! Two peers go through the same interface for comparison (`envquad compare`): they cut
//! the lat-long image into rectangles instead of Voronoi cells, each light carrying the
//! exact integral of its rectangle ([`regions`]):
//! - [`Method::MedianCut`]: Debevec 2005 ([`median_cut`]).
//! - [`Method::VarianceMin`]: Viriyothai & Debevec 2009 ([`variance_min`]).

mod cap_rows;
pub mod cell;
pub mod incremental;
pub mod interleaved;
mod latlong_tables;
pub mod lloyd;
mod max_tree;
pub mod median_cut;
pub mod norm;
mod output;
mod ownership;
mod polygon;
mod polygon_rows;
pub mod pyramid;
pub mod regions;
mod relax;
mod sat;
mod site_grid;
pub mod steering_levels;
pub mod variance_min;

pub use norm::Norm;
pub(crate) use relax::exact_cells;
pub use pyramid::{Moments, PixelField};

use crate::envmap::EnvMap;
use crate::error::{Error, Result};
use crate::rule::RuleSet;

/// The construction method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Plain Lloyd relaxation from random directions.
    Lloyd,
    /// The paper's incremental scheme (default).
    Incremental,
    /// Interleaved rules (§4.2).
    Interleaved,
    /// Peer: median cut (Debevec 2005), lights at the energy centroids of rectangles.
    #[serde(rename = "median-cut")]
    MedianCut,
    /// Peer: variance minimization (Viriyothai & Debevec 2009).
    #[serde(rename = "variance-min")]
    VarianceMin,
}

impl Method {
    /// Name for the command line and the rule file.
    pub fn name(self) -> &'static str {
        match self {
            Method::Lloyd => "lloyd",
            Method::Incremental => "incremental",
            Method::Interleaved => "interleaved",
            Method::MedianCut => "median-cut",
            Method::VarianceMin => "variance-min",
        }
    }
    /// Every method, in the order of the CLI's help.
    pub const ALL: [Method; 5] = [Method::Incremental, Method::Lloyd, Method::Interleaved, Method::MedianCut, Method::VarianceMin];
    /// Parses [`Method::name`].
    pub fn parse(s: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == s)
    }
    /// True for the Voronoi methods of the paper (weights over Voronoi cells, decentration
    /// and θ_T apply); false for the region-splitting peers.
    pub fn is_voronoi(self) -> bool {
        matches!(self, Method::Lloyd | Method::Incremental | Method::Interleaved)
    }
}

/// Parameters of [`build`].
#[derive(Clone, Debug, PartialEq)]
pub struct BuildParams {
    /// The method.
    pub method: Method,
    /// Lights per rule, N ≥ 1.
    pub n: usize,
    /// Number of separate rules for [`Method::Interleaved`], M ≥ 1 (ignored otherwise).
    pub m: usize,
    /// Termination threshold θ_T on the largest decentration, degrees. `None` (the default)
    /// uses one tenth of the angular radius of a cell of area 4π/N, see [`BuildParams::threshold_rad`].
    pub threshold_deg: Option<f64>,
    /// Seed of the random initial directions and perturbations.
    pub seed: u64,
    /// Cap on Lloyd iterations: for [`Method::Lloyd`] the global iterations, for the
    /// incremental scheme the local rounds after each insertion and the final global polish.
    pub max_iterations: usize,
    /// Rounds k of alternating separate/composite Lloyd steps for [`Method::Interleaved`] (paper: 4).
    pub interleave_rounds: usize,
    /// Perturbation cone half-angle α for the initial copies of [`Method::Interleaved`], radians
    /// in (0, π/2] (paper: 0.01).
    pub interleave_alpha_rad: f64,
    /// Scalar norm of RGB radiance.
    pub norm: Norm,
    /// Worker threads; `None` uses rayon's default. Results do not depend on it.
    pub threads: Option<usize>,
    /// How the incremental scheme's intermediate Lloyd steps integrate cells ([`Steering`];
    /// final weights and the convergence test are exact either way).
    pub steering: Steering,
    /// The tolerance the incremental scheme relaxes to after each insertion ([`Schedule`];
    /// the final rule meets θ_T either way).
    pub schedule: Schedule,
}

/// The tolerance of the local Lloyd rounds after the incremental scheme's insertion of its
/// `n`-th of `N` directions (and of an interleaved rule's initial rule). The final pass
/// relaxes every cell globally until its decentration is ≤ θ_T whatever is chosen, so the
/// rule meets θ_T either way; the schedule decides how much work goes into the intermediate
/// rules, which later insertions disturb again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Schedule {
    /// `θ_T` after every insertion: the paper's algorithm read literally (its step 4 uses one
    /// threshold for every n).
    #[default]
    Fixed,
    /// `θ_T · √(N/n)`: each intermediate rule is relaxed to the tolerance *relative to its
    /// own cell size* that the final rule gets (with the default θ_T, a tenth of the radius
    /// of a cap of area 4π/n, the paper's criterion at every n). On the shared 1024×512 maps
    /// 1.6–3.4× fewer cell evaluations at N = 3000 (docs/PERFORMANCE.md); a rotated map gives
    /// the rotated rule as with [`Schedule::Fixed`]. Not the default: the final rules are
    /// other, equally converged configurations with somewhat less equal weights — the
    /// constant-map test's max/min at N = 64 rises from 1.19 to 1.24 (the issue asks ≤ 1.2),
    /// st_fagans_interior's max-weight ratio at N = 256 from 1.75 to 1.90.
    Scaled,
}

impl Schedule {
    /// Name for the command line.
    pub fn name(self) -> &'static str {
        match self {
            Schedule::Scaled => "scaled",
            Schedule::Fixed => "fixed",
        }
    }
    /// Parses [`Schedule::name`].
    pub fn parse(s: &str) -> Option<Schedule> {
        [Schedule::Scaled, Schedule::Fixed].into_iter().find(|m| m.name() == s)
    }
    /// The tolerance after inserting the `n`-th of `target` directions, for the final θ_T `theta_t`.
    pub fn threshold_at(self, theta_t: f64, n: usize, target: usize) -> f64 {
        match self {
            Schedule::Scaled => theta_t * (target.max(1) as f64 / n.max(1) as f64).sqrt().max(1.0),
            Schedule::Fixed => theta_t,
        }
    }
}

/// How the Lloyd steps *between* insertions of the incremental scheme (and of an
/// interleaved rule's initial rule) integrate their cells. The final pass always recomputes
/// every cell exactly and continues with exact Lloyd steps until every decentration is
/// ≤ θ_T, so the weights and the convergence test are exact whatever is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Steering {
    /// [`Steering::Coarse`] on maps above [`incremental::COARSE_STEERING_MIN_PIXELS`]; below
    /// (every shared 1k map), [`Steering::Exact`]'s steps, but for N ≥
    /// [`steering_levels::HALVINGS_MIN_N`] the first half of the insertions steered on halvings
    /// of the map ([`steering_levels`]): on the shared 1024×512 maps 1.4–2.7× faster at
    /// N = 256 and 1.0–1.7× at N = 3000 than `Exact` (docs/PERFORMANCE.md), with max-weight
    /// ratios 1.2% higher on average over N = 128…1024 (1.195 against 1.181 on five maps).
    #[default]
    Auto,
    /// Exact cells of the map itself throughout: rotating the map rotates the rule to about 1e-6 rad.
    Exact,
    /// Coarse cells between insertions on any map (see
    /// [`incremental::COARSE_STEERING_MIN_PIXELS`]): about 2× faster on 1024×512 maps at
    /// N = 256 at the same quality (docs/PERFORMANCE.md). Each coarse cell takes a continuous
    /// share of the pyramid nodes it does not open, so the relaxation's path is continuous in
    /// its input: a rotated map gives the rotated rule to about 1e-3 rad (the final exact
    /// iterations stop at a discrete test). Not the default on small maps because the
    /// relaxation then ends in other, equally converged configurations: on a constant map
    /// the max/min weight ratio at N = 64 came out 1.202 instead of 1.19, and an interleaved
    /// rule's composite was worse on st_fagans_interior.
    Coarse,
}

impl Steering {
    /// Name for the command line.
    pub fn name(self) -> &'static str {
        match self {
            Steering::Auto => "auto",
            Steering::Exact => "exact",
            Steering::Coarse => "coarse",
        }
    }
    /// Parses [`Steering::name`].
    pub fn parse(s: &str) -> Option<Steering> {
        [Steering::Auto, Steering::Exact, Steering::Coarse].into_iter().find(|m| m.name() == s)
    }
    /// Whether a map of `pixels` pixels is steered on coarse cells.
    pub fn is_coarse_for(self, pixels: usize) -> bool {
        match self {
            Steering::Auto => pixels > incremental::COARSE_STEERING_MIN_PIXELS,
            Steering::Exact => false,
            Steering::Coarse => true,
        }
    }
}

/// Over-relaxation factor of the local Lloyd rounds after an insertion when they recompute
/// whole cells (coarse steering): a direction moves 1.5 times the way to its centroid. It
/// cuts the cell evaluations of the incremental scheme by about a quarter on the shared maps
/// at equal quality; the final exact pass uses plain Lloyd steps (factor 1), so convergence
/// is judged on ordinary centroids.
pub const LOCAL_OVER_RELAXATION: f64 = 1.5;

/// Over-relaxation factor of the one-site-at-a-time (Gauss–Seidel) Lloyd steps between
/// insertions with exact steering (`build/ownership.rs`). Chosen on 2026-12-15 by the constant
/// map's max/min weight (θ_T = 0.05°), averaged over N = 48, 56, 60, 62, 64, 66, 68, 72, 80,
/// 96 — factor 1.0: 1.220, 1.3: 1.222, 1.5: 1.219, **1.6: 1.192**, 1.7: 1.209, 1.8: 1.204
/// (whole-cell Jacobi steps at 1.5: 1.202); which Lloyd fixed point a path ends in varies
/// from N to N by ±0.05. On the shared maps 1.6 and 1.7 give the same ratios at N = 256
/// (within 0.02) and times (within 5%); 1.0 needs twice the moves.
pub const OWNED_OVER_RELAXATION: f64 = 1.6;

impl BuildParams {
    /// θ_T in radians: the given threshold, or by default `0.1 · √(4/N)` — a tenth of the
    /// radius of a spherical cap of area 4π/N (0.72° at N = 256, 0.21° at N = 3000).
    pub fn threshold_rad(&self) -> f64 {
        match self.threshold_deg {
            Some(d) => d.to_radians(),
            None => 0.1 * (4.0 / self.n.max(1) as f64).sqrt(),
        }
    }
}

impl Default for BuildParams {
    fn default() -> Self {
        BuildParams {
            method: Method::Incremental,
            n: 64,
            m: 1,
            threshold_deg: None,
            seed: 1,
            max_iterations: 200,
            interleave_rounds: 4,
            interleave_alpha_rad: 0.01,
            norm: Norm::Luminance,
            threads: None,
            steering: Steering::Auto,
            schedule: Schedule::Fixed,
        }
    }
}

/// What the builder reports while it runs: lights placed so far, the target, the current
/// largest ‖B_i‖.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Directions placed so far.
    pub n: usize,
    /// Target N (M·N for interleaved rules counts the initial rule only).
    pub target: usize,
    /// Largest ‖B_i‖ of the current rule.
    pub max_weight: f64,
}

/// One row of the construction history: the data of the paper's Figures 3 and 5.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct HistoryRow {
    /// Number of directions (per rule).
    pub n: usize,
    /// Lloyd rounds spent at this n (incremental), the iteration (Lloyd), or the round k
    /// of alternating steps (interleaved).
    pub iteration: usize,
    /// Largest ‖B_i‖ (interleaved: over all separate rules).
    pub max_weight: f64,
    /// Largest decentration, degrees (interleaved: over all separate rules).
    pub max_decentration_deg: f64,
    /// Interleaved only: largest composite weight ‖B̃_{j,i}‖.
    pub composite_max_weight: Option<f64>,
    /// Interleaved only: largest decentration in the composite tessellation, degrees.
    pub composite_max_decentration_deg: Option<f64>,
    /// The map the row was measured on: 0 for the map itself, ℓ for the map halved ℓ times
    /// (the incremental scheme steers its early insertions on halvings, see
    /// [`steering_levels::STEERING_PIXELS_PER_CELL`]).
    pub steering_level: u32,
}

impl HistoryRow {
    /// CSV header matching [`HistoryRow::csv`].
    pub const CSV_HEADER: &'static str = "n,iteration,max_weight,max_decentration_deg,composite_max_weight,composite_max_decentration_deg,steering_level";
    /// One CSV line (no newline).
    pub fn csv(&self) -> String {
        let opt = |v: Option<f64>| v.map(|x| format!("{x:.9e}")).unwrap_or_default();
        format!(
            "{},{},{:.9e},{:.9e},{},{},{}",
            self.n,
            self.iteration,
            self.max_weight,
            self.max_decentration_deg,
            opt(self.composite_max_weight),
            opt(self.composite_max_decentration_deg),
            self.steering_level
        )
    }
}

/// A built rule set and its construction history.
#[derive(Clone, Debug)]
pub struct BuildOutput {
    /// The rules, ready to write.
    pub rules: RuleSet,
    /// Per-n history (incremental and Lloyd: one row per n reached; interleaved: one row per round).
    pub history: Vec<HistoryRow>,
}

/// Builds a rule set for `map`. `progress` is called as directions are placed.
///
/// Errors: [`Error::InvalidArgument`] for out-of-range parameters; [`Error::InvalidInput`]
/// naming the map when its size does not fit its projection, when its total ∫ L dω is not
/// finite (NaN or infinite pixels in a map made with [`EnvMap::new`]; [`EnvMap::try_new`]
/// and the file readers refuse them), when it is black, or when `N` exceeds its lit pixels.
pub fn build(map: &EnvMap, params: &BuildParams, progress: Option<&(dyn Fn(Progress) + Sync)>) -> Result<BuildOutput> {
    validate(params)?;
    map.check_shape()?;
    let run = || -> Result<BuildOutput> {
        let t0 = std::time::Instant::now();
        let mut out = if params.method.is_voronoi() {
            let field = PixelField::new(map, params.norm);
            let prep_s = t0.elapsed().as_secs_f64();
            check_finite_total(map, field.total.energy_rgb)?;
            check_counts(map, params, field.total.mass, field.total.lit_pixels)?;
            let mut out = match params.method {
                Method::Lloyd => lloyd::build_lloyd(&field, params, progress),
                Method::Incremental => incremental::build_incremental(&field, params, progress),
                _ => interleaved::build_interleaved(&field, params, progress),
            }?;
            out.rules.stats.insert("prepare_seconds".into(), prep_s.into());
            out
        } else {
            regions::build_by_regions(map, params)?
        };
        out.rules.stats.insert("build_seconds".into(), t0.elapsed().as_secs_f64().into());
        Ok(out)
    };
    crate::threads::with_threads(params.threads, run)?
}

fn validate(p: &BuildParams) -> Result<()> {
    if p.n == 0 {
        return Err(Error::invalid_argument("N must be at least 1"));
    }
    if p.method == Method::Interleaved && p.m == 0 {
        return Err(Error::invalid_argument("M must be at least 1"));
    }
    if let Some(t) = p.threshold_deg {
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::invalid_argument(format!("threshold must be a positive number of degrees, got {t}")));
        }
    }
    if !(p.interleave_alpha_rad > 0.0 && p.interleave_alpha_rad <= std::f64::consts::FRAC_PI_2) {
        return Err(Error::invalid_argument(format!("the perturbation cone's half-angle α must be in (0, π/2] radians, got {}", p.interleave_alpha_rad)));
    }
    if p.threads == Some(0) {
        return Err(Error::invalid_argument("threads must be at least 1"));
    }
    Ok(())
}

/// Refuses a map whose total mass is not finite, a black map and `N` above the number of
/// lit pixels (every light needs one). Public so that callers running many builds
/// (`envquad compare`, `bench`) can refuse such a map before the first output; `total_mass`
/// and `lit_pixels` are a [`PixelField`]'s totals.
pub fn check_counts(map: &EnvMap, p: &BuildParams, total_mass: f64, lit_pixels: u64) -> Result<()> {
    let ctx = || map.error_context();
    if !total_mass.is_finite() {
        return Err(Error::invalid_input(ctx(), format!("its total {} ∫ ‖L‖ dω is {total_mass}, not a finite number: {NON_FINITE_PIXELS}", p.norm.name())));
    }
    if total_mass <= 0.0 {
        return Err(Error::invalid_input(ctx(), format!("the map is black (no pixel has positive {}); there is no light to place", p.norm.name())));
    }
    if p.n as u64 > lit_pixels {
        return Err(Error::invalid_input(ctx(), format!("N = {} is larger than the number of lit pixels ({}); every light needs at least one", p.n, lit_pixels)));
    }
    Ok(())
}

/// Why a map made in memory can have a total that is not finite.
const NON_FINITE_PIXELS: &str = "some pixels are NaN or infinite (EnvMap::try_new refuses such an image, the file readers refuse or zero them)";

/// Refuses a map whose total ∫ L dω (`energy_rgb`, summed by the caller) is not finite: the
/// cheap check that keeps a map made with [`EnvMap::new`] from NaN pixels from giving NaN
/// weights, for [`build`] and [`crate::eval::evaluate`].
pub(crate) fn check_finite_total(map: &EnvMap, energy_rgb: [f64; 3]) -> Result<()> {
    if energy_rgb.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    let [r, g, b] = energy_rgb;
    Err(Error::invalid_input(map.error_context(), format!("its total ∫ L dω [{r}, {g}, {b}] is not finite: {NON_FINITE_PIXELS}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_reader_knows_every_method() {
        // `rule` sits below `build` and keeps its own list of the names a file may record.
        assert_eq!(Method::ALL.map(Method::name), crate::rule::METHOD_NAMES);
    }

    #[test]
    fn schedule_thresholds() {
        let t = 0.01;
        assert_eq!(Schedule::Fixed.threshold_at(t, 7, 100), t);
        assert!((Schedule::Scaled.threshold_at(t, 25, 100) - 2.0 * t).abs() < 1e-15);
        assert_eq!(Schedule::Scaled.threshold_at(t, 100, 100), t);
        // Never below θ_T, also past the target (the final pass).
        assert_eq!(Schedule::Scaled.threshold_at(t, 120, 100), t);
        for s in [Schedule::Fixed, Schedule::Scaled] {
            assert_eq!(Schedule::parse(s.name()), Some(s));
        }
        assert_eq!(Schedule::parse("loose"), None);
    }
}
