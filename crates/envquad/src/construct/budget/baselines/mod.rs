//! The baselines of the real-time quality measure (`envquad bench --realtime`, docs/results/
//! budget.md): what engines and classic samplers give an engine instead of a budgeted rule —
//! a few shadowed lights plus an unshadowed SH2 ambient, each a [`RuleSet`] with a residual
//! so that it renders exactly as a budget does ([`crate::render::EngineLighting`]) and
//! `Σ B_i + residual.total = ∫ L dω` per channel.
//!
//! - [`eevee_sun`]: Blender EEVEE's world sun extraction ("Sun Threshold", Blender 4.2+), one light.
//! - [`filament`]: SH of the whole map with Filament's dominant-direction light, one light.
//! - [`median_cut`]: the `K` heaviest of `F·K` median-cut regions, the rest as SH2.

pub mod eevee_sun;
pub mod filament;
pub mod median_cut;

use crate::envmap::EnvMap;
use crate::rule::{Light, Residual, ResidualKind, Rule, RuleSet, RuleSource};
use crate::sphere::sh2::Sh2Rgb;
use serde_json::{json, Map, Value};

/// A one-rule set named `name` with `lights` and an SH2 residual of total `res_total` and
/// coefficients `sh2`; `extra` goes into `method`.
pub(crate) fn baseline_set(map: &EnvMap, name: &str, lights: Vec<Light>, res_total: [f64; 3], sh2: Sh2Rgb, extra: &[(&str, Value)]) -> RuleSet {
    let mut method = Map::new();
    method.insert("name".into(), json!(name));
    method.insert("n".into(), json!(lights.len()));
    method.insert("m".into(), json!(1));
    for (k, v) in extra {
        method.insert((*k).into(), v.clone());
    }
    RuleSet {
        source: RuleSource::of_map(map),
        method,
        total_rgb: map.total_rgb(),
        rules: vec![Rule { lights }],
        composite: None,
        residual: Some(Residual::new(ResidualKind::Sh2, res_total, sh2, None)),
        stats: Map::new(),
    }
}

/// A light at `direction` of weight `weight_rgb` that owns no pixels.
pub(crate) fn light(direction: crate::sphere::Vec3, weight_rgb: [f64; 3], solid_angle_sr: f64) -> Light {
    Light { direction, weight_rgb, solid_angle_sr, cone_angle_deg: 0.0, power_offset: 0.0, power_site: None, emitter_px: None }
}
