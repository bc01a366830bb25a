//! What a build is asked for: the [`Method`], its [`BuildParams`], and the knobs of the
//! paper's incremental scheme ([`Schedule`], [`Steering`]).

use crate::construct::kollig_keller::incremental;
use crate::construct::Norm;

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
    /// Emitters separated, the rest in equal-energy compact power cells
    /// ([`crate::construct::balanced`]).
    Balanced,
    /// `M` balanced rules from perturbed initial rules, with an equal-energy composite.
    #[serde(rename = "balanced-interleaved")]
    BalancedInterleaved,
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
            Method::Balanced => "balanced",
            Method::BalancedInterleaved => "balanced-interleaved",
        }
    }
    /// Every method, in the order of the CLI's help.
    pub const ALL: [Method; 7] = [Method::Incremental, Method::Lloyd, Method::Interleaved, Method::MedianCut, Method::VarianceMin, Method::Balanced, Method::BalancedInterleaved];
    /// Parses [`Method::name`].
    pub fn parse(s: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == s)
    }
    /// True for the Voronoi methods of the paper (weights over Voronoi cells, decentration
    /// and θ_T apply); false for the region-splitting peers.
    pub fn is_voronoi(self) -> bool {
        matches!(self, Method::Lloyd | Method::Incremental | Method::Interleaved)
    }
    /// True for the methods of [`crate::construct::balanced`].
    pub fn is_balanced(self) -> bool {
        matches!(self, Method::Balanced | Method::BalancedInterleaved)
    }
    /// True for the methods that build `M` rules (`-m`).
    pub fn is_interleaved(self) -> bool {
        matches!(self, Method::Interleaved | Method::BalancedInterleaved)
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
    /// Set from another thread to stop the build ([`crate::Error::Cancelled`]); `None`: never.
    pub cancel: Option<crate::cancel::CancelFlag>,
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
    /// [`crate::construct::kollig_keller::steering_levels::HALVINGS_MIN_N`] the first half of the insertions steered on halvings
    /// of the map ([`crate::construct::kollig_keller::steering_levels`]): on the shared 1024×512 maps 1.4–2.7× faster at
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
/// insertions with exact steering (`voronoi/ownership.rs`). Chosen on 2026-12-15 by the constant
/// map's max/min weight (θ_T = 0.05°), averaged over N = 48, 56, 60, 62, 64, 66, 68, 72, 80,
/// 96 — factor 1.0: 1.220, 1.3: 1.222, 1.5: 1.219, **1.6: 1.192**, 1.7: 1.209, 1.8: 1.204
/// (whole-cell Jacobi steps at 1.5: 1.202); which Lloyd fixed point a path ends in varies
/// from N to N by ±0.05. On the shared maps 1.6 and 1.7 give the same ratios at N = 256
/// (within 0.02) and times (within 5%); 1.0 needs twice the moves.
pub const OWNED_OVER_RELAXATION: f64 = 1.6;

impl BuildParams {
    /// Whether [`BuildParams::cancel`] is set.
    pub fn cancelled(&self) -> bool {
        crate::cancel::is_cancelled(&self.cancel)
    }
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
            cancel: None,
        }
    }
}
