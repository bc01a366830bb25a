//! The rendering methods of `envquad render` and the estimators they stand for.

use super::lighting::{DirectLighting, EngineLighting, QuadratureLighting, QuadratureMode, RqmcLighting, RqmcSampling, StratifiedLighting};
use crate::construct::budget::{build_budget, BudgetParams};
use crate::construct::{build, BuildParams, Method};
use crate::envmap::EnvMap;
use crate::error::{Error, Result};
use crate::rule::RuleSet;

/// Shadow rays per eye ray of [`RenderMethod::Reference`] unless asked otherwise.
pub const REFERENCE_SHADOW_RAYS: usize = 256;

/// Separate rules of an interleaved rule built on the fly (the paper's Figure 6: M = 16).
pub const DEFAULT_INTERLEAVED_RULES: usize = 16;

/// A way to compute the direct illumination of each eye ray.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderMethod {
    /// `quad`: one quadrature rule, Eq. (2).
    Quad,
    /// `quad-perturbed`: a randomly perturbed rule, §4.1.
    QuadPerturbed,
    /// `quad-interleaved`: an interleaved rule, eye ray `j` using rule `j mod M`, §4.2.
    QuadInterleaved,
    /// `quad-stratified`: one shadow ray per cell of the rule (of rule `j mod M` for an
    /// interleaved rule), drawn proportionally to the luminance inside the cell and weighted
    /// by `L / p`: unbiased ([`StratifiedLighting`]).
    QuadStratified,
    /// `rqmc`: Eq. (1) with Owen-scrambled Sobol points (the paper's baseline).
    Rqmc,
    /// `reference`: `rqmc` with env sampling and [`REFERENCE_SHADOW_RAYS`] shadow rays per
    /// eye ray, for error measurement. Its scrambles are independent of an `rqmc` render's
    /// at the same seed (otherwise its first points would be the `rqmc` image's own), while
    /// the eye rays are the same.
    Reference,
    /// `engine`: what a real-time engine does with a budgeted rule — its `K` lights shadowed
    /// plus its residual's windowed SH irradiance unshadowed ([`EngineLighting`]). A rule
    /// without a residual gives its lights alone.
    Engine,
}

impl RenderMethod {
    /// Every method, in the order of the paper's Figure 6 and then the reference.
    pub const ALL: [RenderMethod; 7] = [RenderMethod::Rqmc, RenderMethod::Quad, RenderMethod::QuadPerturbed, RenderMethod::QuadInterleaved, RenderMethod::QuadStratified, RenderMethod::Reference, RenderMethod::Engine];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            RenderMethod::Quad => "quad",
            RenderMethod::QuadPerturbed => "quad-perturbed",
            RenderMethod::QuadInterleaved => "quad-interleaved",
            RenderMethod::QuadStratified => "quad-stratified",
            RenderMethod::Rqmc => "rqmc",
            RenderMethod::Reference => "reference",
            RenderMethod::Engine => "engine",
        }
    }
    /// Parses a name written by [`RenderMethod::name`].
    pub fn parse(s: &str) -> Result<RenderMethod> {
        RenderMethod::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| {
            Error::invalid_argument(format!("unknown method '{s}' (expected quad, quad-perturbed, quad-interleaved, quad-stratified, rqmc, reference or engine)"))
        })
    }
    /// True for the methods that use a rule: the `quad*` methods and `engine`.
    pub fn uses_rule(self) -> bool {
        self.quadrature_mode().is_some() || matches!(self, RenderMethod::QuadStratified | RenderMethod::Engine)
    }
    /// The quadrature mode of the `quad*` methods that put each weight in its light's
    /// direction (not `quad-stratified`).
    pub fn quadrature_mode(self) -> Option<QuadratureMode> {
        match self {
            RenderMethod::Quad => Some(QuadratureMode::Single),
            RenderMethod::QuadPerturbed => Some(QuadratureMode::Perturbed),
            RenderMethod::QuadInterleaved => Some(QuadratureMode::Interleaved),
            _ => None,
        }
    }
}

impl RqmcSampling {
    /// Parses `"cosine"` or `"env"`.
    pub fn parse(s: &str) -> Result<RqmcSampling> {
        match s {
            "cosine" => Ok(RqmcSampling::Cosine),
            "env" => Ok(RqmcSampling::Env),
            _ => Err(Error::invalid_argument(format!("unknown sampling '{s}' (expected cosine or env)"))),
        }
    }
}

/// Builds the rule a quadrature method needs when none is given: an incremental rule of
/// `n` lights for `quad` and `quad-perturbed`, an interleaved rule of `m` × `n` lights for
/// `quad-interleaved` (with [`BuildParams`]'s defaults otherwise); `quad-stratified`
/// stratifies by the cells of an incremental rule of `n` lights; `engine` uses a budgeted
/// rule of `K = n` lights with [`BudgetParams`]'s defaults.
pub fn build_rule_for(method: RenderMethod, map: &EnvMap, n: usize, m: usize, seed: u64) -> Result<RuleSet> {
    if !method.uses_rule() {
        return Err(Error::invalid_argument(format!("method {} uses no rule", method.name())));
    }
    if method == RenderMethod::Engine {
        return Ok(build_budget(map, &BudgetParams { k: n, ..Default::default() })?.rules);
    }
    let mode = method.quadrature_mode().unwrap_or(QuadratureMode::Single);
    let params = BuildParams {
        method: if mode == QuadratureMode::Interleaved { Method::Interleaved } else { Method::Incremental },
        n,
        m: if mode == QuadratureMode::Interleaved { m } else { 1 },
        seed,
        ..BuildParams::default()
    };
    Ok(build(map, &params, None)?.rules)
}

/// The estimator for `method`: quadrature methods need `rules`; `rqmc` and `reference`
/// sample `map` (`reference` always with env sampling); `quad-stratified` needs `rules` and
/// the map they were built for. `shadow_rays` is `S` for the
/// Monte Carlo methods and ignored by the quadrature methods (their `N` is the rule's).
///
/// A rule with a residual (a budgeted rule) stands for the map only with its residual:
/// `quad` renders it as `engine` does, and the other quadrature methods refuse it
/// ([`Error::InvalidInput`]) rather than drop the residual.
pub fn make_lighting<'a>(
    method: RenderMethod,
    rules: Option<&RuleSet>,
    map: &'a EnvMap,
    sampling: RqmcSampling,
    shadow_rays: usize,
    seed: u64,
) -> Result<Box<dyn DirectLighting + 'a>> {
    let budgeted = rules.is_some_and(|s| s.residual.is_some());
    if method == RenderMethod::Engine || (method == RenderMethod::Quad && budgeted) {
        let set = rules.ok_or_else(|| Error::invalid_argument(format!("method {} needs a rule", method.name())))?;
        return Ok(Box::new(EngineLighting::from_rule_set(set)?));
    }
    if budgeted && method.uses_rule() {
        return Err(Error::invalid_input(
            "rule",
            format!("this rule has a residual (a budgeted rule: K lights plus the rest unshadowed), which {} cannot render; use --method engine (or quad)", method.name()),
        ));
    }
    if method == RenderMethod::QuadStratified {
        let set = rules.ok_or_else(|| Error::invalid_argument(format!("method {} needs a rule", method.name())))?;
        return Ok(Box::new(StratifiedLighting::new(map, set)?));
    }
    match method.quadrature_mode() {
        Some(mode) => {
            let set = rules.ok_or_else(|| Error::invalid_argument(format!("method {} needs a rule", method.name())))?;
            Ok(Box::new(QuadratureLighting::from_rule_set(set, mode)?))
        }
        None => {
            let (sampling, seed) = if method == RenderMethod::Reference {
                (RqmcSampling::Env, crate::random::splitmix64(seed ^ 0x7265_6665_7265_6e63))
            } else {
                (sampling, seed)
            };
            Ok(Box::new(RqmcLighting::new(map, sampling, shadow_rays, seed)?))
        }
    }
}
