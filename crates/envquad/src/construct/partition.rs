//! The cells of a rule as its builder defines them: which light owns each pixel of the map.
//!
//! A quadrature rule's weight is the integral of the map over its light's cell,
//! `B_i = ∫_{Ω_i} L dω` (Kollig & Keller, Eq. 3). A renderer that samples inside the cells
//! (`render::lighting::StratifiedLighting`) needs those cells exactly, pixel by pixel:
//!
//! - **Voronoi rules** (`incremental`, `lloyd`, `interleaved`; and a rule made in memory
//!   that records no method): a pixel belongs to the direction with the largest dot product
//!   with the pixel's centre direction, ties to the lowest index — the builder's rule
//!   (`voronoi/cell.rs`) and the test oracle's (`tests/common/mod.rs`). Computed top-down on
//!   the moment pyramid (`voronoi::ownership::Ownership::from_sites`): a node keeps only the
//!   directions whose upper dot-product bound over its cap reaches the best lower bound, so
//!   a pixel is compared with the few directions that may own it, never with all N.
//! - **The peers' rectangles** (`median-cut`, `variance-min`): `method.regions_px`
//!   (docs/FORMAT.md), half-open pixel rectangles of the map's lat-long grid, one per light.
//!   They are rectangles of the map itself only for a lat-long map of the recorded size; a
//!   map in another projection was resampled by the builder, and is refused here (convert it
//!   to lat-long first, `envquad convert --to latlong`).
//!
//! - **Balanced rules** (`balanced`, `balanced-interleaved`): each separated emitter owns the
//!   pixel runs its light records (`emitter_runs`), every other pixel the power-diagram cell
//!   `x·s_i + ψ_i` (s_i the light's `power_site`, else its direction; ψ_i its
//!   `power_offset`) that wins at its centre
//!   ([`crate::construct::balanced::rule_pixel_owners`]). The runs are pixels of the map the
//!   rule was built on, so the map must have the recorded size.
//!
//! [`cell_kind`] decides which by a `match` on the recorded method, so that a new kind of
//! cell is one more arm.

use super::voronoi::ownership::Ownership;
use super::{Method, Norm, PixelField};
use crate::envmap::{EnvMap, Projection};
use crate::error::{Error, Result};
use crate::rule::RuleSet;
use serde_json::Value;

/// The owner of a pixel that belongs to no cell (off the sphere).
pub const NO_OWNER: u32 = u32::MAX;

/// How a rule's cells are defined.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CellKind {
    /// Spherical Voronoi cells of the rule's directions over pixel centres.
    Voronoi,
    /// Half-open rectangles `[x0, x1) × [y0, y1)` of a `width × height` lat-long grid, one per light.
    Rectangles {
        /// Width of the grid (the map's, pixels).
        width: usize,
        /// Height of the grid.
        height: usize,
        /// `[x0, y0, x1, y1]` of light `i`'s rectangle.
        rects: Vec<[usize; 4]>,
    },
    /// Power-diagram cells of the lights' sites and `power_offset`s, after the separated
    /// emitters' own pixels.
    Power,
}

impl CellKind {
    /// Whether the partition is found on a moment pyramid over the map (Voronoi and power
    /// cells), built once and shared by every rule of a set.
    fn needs_field(&self) -> bool {
        matches!(self, CellKind::Voronoi | CellKind::Power)
    }
}

/// The kind of cell of `rules`, from its recorded method. [`Error::InvalidInput`] for an
/// unknown method name or a peer's rule without valid `method.regions_px`.
pub fn cell_kind(rules: &RuleSet) -> Result<CellKind> {
    let name = rules.method_name();
    if name.is_empty() {
        // A rule set made in memory (tests, bindings): its directions define Voronoi cells.
        return Ok(CellKind::Voronoi);
    }
    let method = Method::parse(name).ok_or_else(|| Error::invalid_input("rule", format!("unknown method '{name}': its cells are not known")))?;
    match method {
        Method::Lloyd | Method::Incremental | Method::Interleaved => Ok(CellKind::Voronoi),
        Method::MedianCut | Method::VarianceMin => rectangles(rules),
        Method::Balanced | Method::BalancedInterleaved => Ok(CellKind::Power),
    }
}

/// The peers' `method.regions_px`, checked against the number of lights.
fn rectangles(rules: &RuleSet) -> Result<CellKind> {
    let bad = |m: String| Error::invalid_input("rule", format!("{} rule: method.regions_px: {m}", rules.method_name()));
    let r = rules.method.get("regions_px").ok_or_else(|| bad("missing (the rule's rectangles are needed to sample inside its cells)".into()))?;
    let dim = |k: &str| r.get(k).and_then(Value::as_u64).filter(|&v| v > 0).map(|v| v as usize).ok_or_else(|| bad(format!("{k} missing or not a positive integer")));
    let (width, height) = (dim("width")?, dim("height")?);
    let list = r.get("rects").and_then(Value::as_array).ok_or_else(|| bad("rects missing".into()))?;
    let mut rects = Vec::with_capacity(list.len());
    for (k, v) in list.iter().enumerate() {
        let c: Option<Vec<usize>> = v.as_array().map(|a| a.iter().filter_map(|x| x.as_u64().map(|x| x as usize)).collect());
        match c.as_deref() {
            Some(&[x0, y0, x1, y1]) if x0 < x1 && x1 <= width && y0 < y1 && y1 <= height => rects.push([x0, y0, x1, y1]),
            _ => return Err(bad(format!("rects[{k}] is not a rectangle of the {width}x{height} grid"))),
        }
    }
    let n = rules.rules.first().map_or(0, |r| r.lights.len());
    if rects.len() != n {
        return Err(bad(format!("{} rectangles for {n} lights", rects.len())));
    }
    Ok(CellKind::Rectangles { width, height, rects })
}

/// The owner (light index) of every pixel of `map` for rule `rule_index` of `rules`,
/// row-major (`y · W + x`), [`NO_OWNER`] off the sphere. See the module docs for the cells.
///
/// Errors ([`Error::InvalidInput`]): `rule_index` out of range, an unknown method, a peer's
/// rule whose rectangles are not of `map`'s lat-long grid.
pub fn pixel_owners(map: &EnvMap, rules: &RuleSet, rule_index: usize) -> Result<Vec<u32>> {
    let kind = cell_kind(rules)?;
    let field = kind.needs_field().then(|| PixelField::new(map, Norm::Luminance));
    owners_of(map, rules, rule_index, &kind, field.as_ref())
}

/// [`pixel_owners`] of every rule of `rules` (an interleaved rule's `M`), sharing one
/// pyramid over the map.
pub fn all_pixel_owners(map: &EnvMap, rules: &RuleSet) -> Result<Vec<Vec<u32>>> {
    map.check_shape()?;
    let kind = cell_kind(rules)?;
    let field = kind.needs_field().then(|| PixelField::new(map, Norm::Luminance));
    (0..rules.rules.len()).map(|j| owners_of(map, rules, j, &kind, field.as_ref())).collect()
}

fn owners_of(map: &EnvMap, rules: &RuleSet, rule_index: usize, kind: &CellKind, field: Option<&PixelField>) -> Result<Vec<u32>> {
    let rule = rules.rules.get(rule_index).ok_or_else(|| Error::invalid_input("rule", format!("rule {rule_index} asked for, the file holds {}", rules.rules.len())))?;
    let (w, h) = (map.width(), map.height());
    match kind {
        CellKind::Voronoi => {
            let field = field.expect("a Voronoi partition has its pyramid (CellKind::needs_field)");
            if rule.lights.is_empty() {
                return Ok(vec![NO_OWNER; w * h]);
            }
            let sites: Vec<_> = rule.lights.iter().map(|l| l.direction).collect();
            Ok(Ownership::from_sites(field, &sites).pixel_owners(field))
        }
        CellKind::Rectangles { width, height, rects } => {
            if map.projection != Projection::LatLong || (*width, *height) != (w, h) {
                return Err(Error::invalid_input(
                    map.error_context(),
                    format!(
                        "the {} rule's rectangles are cells of a {width}x{height} lat-long grid, the map is a {w}x{h} {} map (convert it with `envquad convert --to latlong --width {width}`)",
                        rules.method_name(),
                        map.projection.name()
                    ),
                ));
            }
            let mut out = vec![NO_OWNER; w * h];
            for (k, &[x0, y0, x1, y1]) in rects.iter().enumerate() {
                for y in y0..y1 {
                    out[y * w + x0..y * w + x1].fill(k as u32);
                }
            }
            Ok(out)
        }
        CellKind::Power => {
            let (rw, rh) = (rules.source.width, rules.source.height);
            if (rw, rh) != (w, h) {
                return Err(Error::invalid_input(
                    map.error_context(),
                    format!("the {} rule's cells are pixels of the {rw}x{rh} map it was built on, this map is {w}x{h}", rules.method_name()),
                ));
            }
            Ok(super::balanced::rule_pixel_owners(field.expect("a power partition has its pyramid"), rule))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::{build, BuildParams};
    use crate::image::RgbImage;
    use crate::sphere::{UpAxis, Vec3, WorldFromEnv};

    fn map(w: usize) -> EnvMap {
        let h = w / 2;
        let data = (0..w * h).map(|i| [1.0 + (i % 7) as f32, 0.5, 0.25 + (i % 3) as f32]).collect();
        EnvMap::new(RgbImage::from_data(w, h, data), Projection::LatLong)
    }

    /// The brute-force assignment over all pixels × all directions.
    fn brute(map: &EnvMap, dirs: &[Vec3]) -> Vec<u32> {
        let field = PixelField::new(map, Norm::Luminance);
        let mut out = vec![NO_OWNER; map.width() * map.height()];
        for y in 0..map.height() {
            for x in 0..map.width() {
                let Some(d) = field.direction(x, y) else { continue };
                let mut best = (0u32, f64::NEG_INFINITY);
                for (i, s) in dirs.iter().enumerate() {
                    if d.dot(*s) > best.1 {
                        best = (i as u32, d.dot(*s));
                    }
                }
                out[y * map.width() + x] = best.0;
            }
        }
        out
    }

    #[test]
    fn voronoi_owners_equal_brute_force_also_rotated_and_with_ties() {
        for rotate in [0.0, 37.0] {
            let mut m = map(128);
            m.world_from_env = WorldFromEnv::new(UpAxis::Y, rotate);
            let mut rules = build(&m, &BuildParams { n: 40, m: 3, method: Method::Interleaved, ..Default::default() }, None).unwrap().rules;
            // Two equal directions: every pixel ties, the lower index wins.
            let d = rules.rules[0].lights[3].direction;
            rules.rules[0].lights[7].direction = d;
            let all = all_pixel_owners(&m, &rules).unwrap();
            for (j, owners) in all.iter().enumerate() {
                let dirs: Vec<Vec3> = rules.rules[j].lights.iter().map(|l| l.direction).collect();
                assert_eq!(owners, &brute(&m, &dirs), "rule {j}, rotated {rotate}°");
                assert_eq!(owners, &pixel_owners(&m, &rules, j).unwrap());
            }
            assert!(!all[0].contains(&7), "the later of two equal directions owns nothing");
        }
    }

    #[test]
    fn rectangles_come_from_the_rule_and_must_fit_the_map() {
        let m = map(64);
        let rules = build(&m, &BuildParams { n: 9, method: Method::MedianCut, ..Default::default() }, None).unwrap().rules;
        let owners = pixel_owners(&m, &rules, 0).unwrap();
        assert!(owners.iter().all(|&o| o < 9), "the rectangles tile the map");
        // Each light's weight is the integral over its rectangle.
        let mut b = [0.0f64; 9];
        for y in 0..32 {
            for x in 0..64 {
                b[owners[y * 64 + x] as usize] += m.image.get(x, y)[0] as f64 * m.pixel_solid_angle_sr(x, y);
            }
        }
        for (i, l) in rules.rules[0].lights.iter().enumerate() {
            assert!((b[i] - l.weight_rgb[0]).abs() <= 1e-9 * l.weight_rgb[0], "light {i}: {} vs {}", b[i], l.weight_rgb[0]);
        }
        let err = pixel_owners(&map(32), &rules, 0).unwrap_err().to_string();
        assert!(err.contains("64x32 lat-long grid") && err.contains("32x16"), "{err}");
        assert!(pixel_owners(&m, &rules, 1).unwrap_err().to_string().contains("rule 1 asked for"));
    }
}
