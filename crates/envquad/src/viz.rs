//! Pictures of rules: the tone-mapped map in lat-long with the directions drawn on it and,
//! optionally, their Voronoi cells (Kollig & Keller's Figures 1 and 4).

use crate::envmap::EnvMap;
use crate::image::{luminance, RgbImage};
use crate::rule::RuleSet;
use crate::sphere::{direction_from_uv, uv_from_direction, Vec3};
use rayon::prelude::*;

/// What to draw.
#[derive(Clone, Debug)]
pub struct OverlayOptions {
    /// Output width (height is half of it).
    pub width: usize,
    /// Exposure in stops; `None` maps the median luminance to 0.18.
    pub exposure_stops: Option<f32>,
    /// Draw the Voronoi cell boundaries of the drawn directions.
    pub cells: bool,
    /// For interleaved rules: draw only rule `j` (`None` draws all, one colour per rule).
    pub only_rule: Option<usize>,
    /// Radius of a direction's dot in pixels.
    pub dot_radius: f64,
}

impl Default for OverlayOptions {
    fn default() -> Self {
        OverlayOptions { width: 1024, exposure_stops: None, cells: false, only_rule: None, dot_radius: 3.0 }
    }
}

/// Sixteen well-separated colours for the rules of an interleaved rule.
pub const PALETTE: [[u8; 3]; 16] = [
    [230, 25, 75], [60, 180, 75], [255, 225, 25], [0, 130, 200], [245, 130, 48], [145, 30, 180], [70, 240, 240], [240, 50, 230],
    [210, 245, 60], [250, 190, 212], [0, 128, 128], [220, 190, 255], [170, 110, 40], [255, 250, 200], [128, 0, 0], [170, 255, 195],
];

/// The map in the canonical lat-long frame at `width × width/2` (at least 1×1), each output
/// pixel the mean of a 3×3 grid of nearest-pixel look-ups. Panics on a zero-sized map, as
/// [`EnvMap::radiance`].
pub fn latlong_preview(map: &EnvMap, width: usize) -> RgbImage {
    let width = width.max(1);
    let height = (width / 2).max(1);
    let mut img = RgbImage::new(width, height);
    img.data.par_chunks_mut(width).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let mut acc = [0.0f32; 3];
            for sy in 0..3 {
                for sx in 0..3 {
                    let u = (x as f64 + (sx as f64 + 0.5) / 3.0) / width as f64;
                    let v = (y as f64 + (sy as f64 + 0.5) / 3.0) / height as f64;
                    let l = map.radiance(direction_from_uv(u, v));
                    for c in 0..3 {
                        acc[c] += l[c] / 9.0;
                    }
                }
            }
            *px = acc;
        }
    });
    img
}

/// For a rule of the region-splitting peers, which records its lat-long rectangles as
/// `method.regions_px = {width, height, rects: [[x0, y0, x1, y1], …]}` (one per light, see
/// `docs/FORMAT.md`): `(width, height, label of each pixel)`. `None` when there are none or
/// they are not rectangles of their grid (the rule reader refuses such a file; a [`RuleSet`]
/// made in memory may hold anything): the overlay then draws Voronoi cells.
fn region_labels(set: &RuleSet) -> Option<(usize, usize, Vec<u32>)> {
    let r = set.method.get("regions_px")?;
    let w = r.get("width")?.as_u64()? as usize;
    let h = r.get("height")?.as_u64()? as usize;
    let rects = r.get("rects")?.as_array()?;
    if w == 0 || h == 0 || w.checked_mul(h)? > 1 << 28 {
        return None;
    }
    let mut labels = vec![0u32; w * h];
    for (k, rect) in rects.iter().enumerate() {
        let c: Vec<usize> = rect.as_array()?.iter().map(|v| v.as_u64().map(|x| x as usize)).collect::<Option<_>>()?;
        let [x0, y0, x1, y1] = c[..] else { return None };
        if !(x0 <= x1 && x1 <= w && y0 <= y1 && y1 <= h) {
            return None;
        }
        for y in y0..y1 {
            labels[y * w + x0..y * w + x1].fill(k as u32);
        }
    }
    Some((w, h, labels))
}

/// Draws `set` over the tone-mapped `map`; returns `(width, height, sRGB pixels)`.
/// With `opts.cells`, the cell boundaries: Voronoi cells, or a region rule's rectangles.
pub fn rule_overlay(map: &EnvMap, set: &RuleSet, opts: &OverlayOptions) -> (usize, usize, Vec<[u8; 3]>) {
    let w = opts.width.max(16);
    let h = w / 2;
    let preview = latlong_preview(map, w);
    let exposure = opts.exposure_stops.unwrap_or_else(|| {
        let mut l: Vec<f64> = preview.data.iter().map(|&p| luminance(p)).filter(|&x| x > 0.0).collect();
        if l.is_empty() {
            return 0.0;
        }
        let mid = l.len() / 2;
        let median = *l.select_nth_unstable_by(mid, f64::total_cmp).1;
        (0.18 / median).log2() as f32
    });
    let mut px = crate::io::tonemap_to_srgb8(&preview, exposure);
    // Directions to draw, with a colour each.
    let mut dots: Vec<(Vec3, [u8; 3])> = Vec::new();
    let single = set.rules.len() == 1;
    for (j, rule) in set.rules.iter().enumerate() {
        if opts.only_rule.is_some_and(|o| o != j) {
            continue;
        }
        let colour = if single { [0, 255, 255] } else { PALETTE[j % PALETTE.len()] };
        dots.extend(rule.lights.iter().map(|l| (l.direction, colour)));
    }
    if opts.cells && !dots.is_empty() {
        let dirs: Vec<Vec3> = dots.iter().map(|d| d.0).collect();
        let regions = region_labels(set);
        let owner: Vec<u32> = (0..w * h)
            .into_par_iter()
            .map(|i| {
                let d = direction_from_uv(((i % w) as f64 + 0.5) / w as f64, ((i / w) as f64 + 0.5) / h as f64);
                if let Some((rw, rh, labels)) = &regions {
                    // A region rule (median cut, variance minimization): its rectangles in the map's frame.
                    let (u, v) = uv_from_direction(map.world_from_env.apply_inverse(d));
                    let (x, y) = (((u * *rw as f64) as usize).min(rw - 1), ((v * *rh as f64) as usize).min(rh - 1));
                    return labels[y * rw + x];
                }
                let mut best = (f64::NEG_INFINITY, 0u32);
                for (k, s) in dirs.iter().enumerate() {
                    let dd = d.dot(*s);
                    if dd > best.0 {
                        best = (dd, k as u32);
                    }
                }
                best.1
            })
            .collect();
        for y in 0..h {
            for x in 0..w {
                let o = owner[y * w + x];
                let right = owner[y * w + (x + 1) % w];
                let down = if y + 1 < h { owner[(y + 1) * w + x] } else { o };
                if o != right || o != down {
                    let p = &mut px[y * w + x];
                    for c in 0..3 {
                        p[c] = ((p[c] as u16 + 3 * 255) / 4) as u8;
                    }
                }
            }
        }
    }
    let r = opts.dot_radius.max(1.0);
    for (d, colour) in &dots {
        let (u, v) = uv_from_direction(*d);
        let (cx, cy) = (u * w as f64, v * h as f64);
        let ri = (r + 1.5).ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let (fx, fy) = (cx.floor() as i64 + dx, cy.floor() as i64 + dy);
                if fy < 0 || fy >= h as i64 {
                    continue;
                }
                let dist = ((fx as f64 + 0.5 - cx).powi(2) + (fy as f64 + 0.5 - cy).powi(2)).sqrt();
                let x = fx.rem_euclid(w as i64) as usize;
                let p = &mut px[fy as usize * w + x];
                if dist <= r {
                    *p = *colour;
                } else if dist <= r + 1.2 {
                    *p = [0, 0, 0];
                }
            }
        }
    }
    (w, h, px)
}
