//! `K` median-cut lights plus ambient: Debevec's median cut
//! ([`crate::construct::peers::median_cut`]) divides the map into `F·K` regions of nearly
//! equal energy; the `K` heaviest (largest `Σ ‖L‖ dω`, ties by index) become lights at their
//! exact centroids with their exact energy, owning their pixels, and the SH2 of the map
//! without them is the residual — the same budget split as a budgeted rule's cells
//! ([`crate::construct::budget::cells`]), with median-cut rectangles for cells and energy
//! for the ranking.

use super::baseline_set;
use crate::construct::budget::cells::{cells_of, finish};
use crate::construct::budget::residual::project_sh2;
use crate::construct::emitters::without_emitters;
use crate::construct::partition::pixel_owners;
use crate::construct::{build, BuildParams, Method, Norm};
use crate::envmap::EnvMap;
use crate::error::Result;
use crate::rule::{Light, RuleSet};
use serde_json::json;

/// The method name in the rule set.
pub const NAME: &str = "median-cut-ambient";

/// The median-cut rule of `k` lights out of `f·k` regions of `map` (module doc). Errors as
/// [`crate::construct::build`]'s for `map`.
pub fn median_cut_ambient(map: &EnvMap, k: usize, f: usize) -> Result<RuleSet> {
    let norm = Norm::Luminance;
    let (w, h) = (map.width(), map.height());
    let lit = (0..w * h).filter(|&i| norm.of_pixel(map.image.data[i], map.pixel_solid_angle_sr(i % w, i / w)) > 0.0).count();
    let m = k.saturating_mul(f).min(lit).max(1);
    let built = build(map, &BuildParams { method: Method::MedianCut, n: m, norm, ..Default::default() }, None)?;
    let owners = pixel_owners(map, &built.rules, 0)?;
    let (mut cells, first) = cells_of(map, &owners, m, norm);
    let mut order: Vec<usize> = (0..m).filter(|&i| cells[i].mass > 0.0 && first[i].length() > 0.0).collect();
    order.sort_by(|&a, &b| cells[b].mass.total_cmp(&cells[a].mass).then(a.cmp(&b)));
    order.truncate(k);
    let lit: Vec<_> = order.into_iter().map(|i| finish(map, std::mem::take(&mut cells[i]), first[i])).collect();
    let rest = without_emitters(map, &lit);
    let (res_total, sh2) = project_sh2(&rest);
    let lights: Vec<Light> = lit
        .iter()
        .map(|e| Light { direction: e.direction, weight_rgb: e.energy_rgb, solid_angle_sr: e.solid_angle_sr, cone_angle_deg: e.radius_deg, power_offset: 0.0, power_site: None, emitter_px: Some(e.runs.clone()) })
        .collect();
    Ok(baseline_set(map, NAME, lights, res_total, sh2, &[("k", json!(k)), ("cells_per_light", json!(f))]))
}
