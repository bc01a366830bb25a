//! Pictures of rules: the tone-mapped map in lat-long with the directions drawn on it and,
//! optionally, their Voronoi cells (Kollig & Keller's Figures 1 and 4), with a legend
//! strip below the map saying what the dots, colours and lines are.
//!
//! Cell boundaries are a light line over a dark one a pixel wider on each side, so they
//! stay visible over a bright sky as over a dark ground; directions are anti-aliased
//! disks with a dark ring. Dots and legend are SVG rendered by `resvg` with the embedded
//! DejaVu Sans (`crate::text`).

use crate::envmap::EnvMap;
use crate::image::{luminance, RgbImage};
use crate::rule::RuleSet;
use crate::sphere::{direction_from_uv, uv_from_direction, Vec3};
use rayon::prelude::*;

/// What to draw.
#[derive(Clone, Debug)]
pub struct OverlayOptions {
    /// Output width; the map is drawn `width × width/2`, the legend (if any) below it.
    pub width: usize,
    /// Exposure in stops; `None` maps the median luminance to 0.18.
    pub exposure_stops: Option<f32>,
    /// Draw the Voronoi cell boundaries of the drawn directions.
    pub cells: bool,
    /// For interleaved rules: draw only rule `j` (`None` draws all, one colour per rule).
    pub only_rule: Option<usize>,
    /// Radius of a direction's dot in pixels.
    pub dot_radius: f64,
    /// Draw the legend strip below the map (on pictures at least [`MIN_LEGEND_WIDTH`]
    /// wide; narrower ones have no room for its text).
    pub legend: bool,
}

impl Default for OverlayOptions {
    fn default() -> Self {
        OverlayOptions { width: 1024, exposure_stops: None, cells: false, only_rule: None, dot_radius: 3.0, legend: true }
    }
}

/// Pictures narrower than this (pixels) get no legend strip.
pub const MIN_LEGEND_WIDTH: usize = 320;
/// The legend strip's height on a 1024-pixel-wide picture; it scales with the width (from
/// 0.7 to 2 times this, so that its text stays readable on small pictures).
const LEGEND_HEIGHT_1024: f64 = 36.0;
const LEGEND_BACKGROUND: [u8; 3] = [32, 32, 32];
/// The colour of a single rule's directions.
const SINGLE_RULE_COLOUR: [u8; 3] = [0, 255, 255];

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

/// Draws `set` over the tone-mapped `map`; returns `(width, height, sRGB pixels)`: the map
/// in its top `width × width/2` pixels, then the legend strip (with `opts.legend`).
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
        let colour = if single { SINGLE_RULE_COLOUR } else { PALETTE[j % PALETTE.len()] };
        dots.extend(rule.lights.iter().map(|l| (l.direction, colour)));
    }
    let regions = region_labels(set);
    let cells = opts.cells && !dots.is_empty();
    if cells {
        let dirs: Vec<Vec3> = dots.iter().map(|d| d.0).collect();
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
        draw_boundaries(&mut px, w, h, &owner);
    }
    let legend_h = if opts.legend && w >= MIN_LEGEND_WIDTH { (LEGEND_HEIGHT_1024 * (w as f64 / 1024.0).clamp(0.7, 2.0)).round() as usize } else { 0 };
    px.resize(w * (h + legend_h), LEGEND_BACKGROUND);
    let mut svg = String::new();
    dots_svg(&mut svg, &dots, w, h, opts.dot_radius.max(1.0));
    if legend_h > 0 {
        let what = Legend { set, drawn: opts.only_rule, lights: dots.len(), cells: cells.then_some(regions.is_some()), exposure };
        legend_svg(&mut svg, &what, w, h, legend_h);
    }
    let document = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{}\" font-family=\"{}\">\n{svg}</svg>\n", h + legend_h, crate::text::SVG_FONT_FAMILY);
    // The document is made here from numbers and escaped text: it always parses.
    crate::text::render_svg_over(&document, w, h + legend_h, &mut px).expect("the overlay's SVG parses and fits its pixels");
    (w, h + legend_h, px)
}

/// Marks the pixels where `owner` changes to the right or below: a light line (3/4 white)
/// over a dark one (the neighbours within a pixel, at half their brightness), so that boundaries show
/// on bright and dark parts of the map alike.
fn draw_boundaries(px: &mut [[u8; 3]], w: usize, h: usize, owner: &[u32]) {
    let edge: Vec<bool> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let o = owner[i];
            o != owner[y * w + (x + 1) % w] || (y + 1 < h && o != owner[(y + 1) * w + x])
        })
        .collect();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let p = &mut px[i];
            if edge[i] {
                *p = p.map(|c| ((c as u16 + 3 * 255) / 4) as u8);
                continue;
            }
            let near = (-1i64..=1).any(|dy| {
                let yy = y as i64 + dy;
                (0..h as i64).contains(&yy) && (-1i64..=1).any(|dx| edge[yy as usize * w + (x as i64 + dx).rem_euclid(w as i64) as usize])
            });
            if near {
                *p = p.map(|c| c / 2);
            }
        }
    }
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Each direction as a disk of radius `r` with a dark ring, drawn again across the left or
/// right edge where it wraps around.
fn dots_svg(svg: &mut String, dots: &[(Vec3, [u8; 3])], w: usize, h: usize, r: f64) {
    use std::fmt::Write;
    let ring = 1.2;
    let _ = writeln!(svg, "<g stroke=\"#000000\" stroke-width=\"{ring}\">");
    for (d, colour) in dots {
        let (u, v) = uv_from_direction(*d);
        let (cx, cy) = (u * w as f64, v * h as f64);
        for shift in [-(w as f64), 0.0, w as f64] {
            let x = cx + shift;
            if x + r + ring >= 0.0 && x - r - ring <= w as f64 {
                let _ = writeln!(svg, "<circle cx=\"{x:.2}\" cy=\"{cy:.2}\" r=\"{:.2}\" fill=\"{}\"/>", r + 0.5 * ring, hex(*colour));
            }
        }
    }
    svg.push_str("</g>\n");
}

/// What the legend describes.
struct Legend<'a> {
    set: &'a RuleSet,
    /// `--rule J`: the one rule drawn.
    drawn: Option<usize>,
    /// Directions drawn.
    lights: usize,
    /// Cell boundaries drawn: `Some(true)` for a region rule's rectangles, `Some(false)` for Voronoi cells.
    cells: Option<bool>,
    exposure: f32,
}

/// The legend strip, `legend_h` pixels high below the `w × h` map: a sample and a line of
/// text per entry, left to right, white on dark grey; the exposure at the right end where
/// it fits.
fn legend_svg(svg: &mut String, what: &Legend, w: usize, h: usize, legend_h: usize) {
    use std::fmt::Write;
    let esc = crate::xml::escape;
    let scale = legend_h as f64 / LEGEND_HEIGHT_1024;
    let size = 14.0 * scale;
    let (mid, gap) = (h as f64 + legend_h as f64 / 2.0, 10.0 * scale);
    let baseline = mid + 0.5 * crate::text::CAP_HEIGHT * size;
    let r = 4.0 * scale;
    let m = what.set.rules.len();
    let per_rule = what.set.rules.first().map_or(0, |r| r.lights.len());
    let method = what.set.method_name();
    let mut x = 12.0 * scale;
    let text = |svg: &mut String, x: &mut f64, t: &str| {
        let _ = writeln!(svg, "<text x=\"{:.1}\" y=\"{baseline:.1}\" font-size=\"{size:.1}\" fill=\"#ffffff\">{}</text>", *x, esc(t));
        *x += crate::text::text_width(t, size) + 2.5 * gap;
    };
    let dot = |svg: &mut String, x: f64, colour: [u8; 3]| {
        let _ = writeln!(svg, "<circle cx=\"{:.1}\" cy=\"{mid:.1}\" r=\"{:.1}\" fill=\"{}\" stroke=\"#000000\" stroke-width=\"{:.1}\"/>", x + r, r, hex(colour), 1.2 * scale);
    };
    // The directions: one colour, or a swatch of the rules' colours.
    if m == 1 || what.drawn.is_some() {
        let colour = if m == 1 { SINGLE_RULE_COLOUR } else { PALETTE[what.drawn.unwrap_or(0) % PALETTE.len()] };
        dot(svg, x, colour);
        x += 2.0 * r + gap;
        let t = match what.drawn {
            Some(j) if m > 1 => format!("direction of a light: rule {j} of {m} ({method}), {} lights", what.lights),
            _ => format!("direction of a light ({method}, {} lights)", what.lights),
        };
        text(svg, &mut x, &t);
    } else {
        for j in 0..m.min(PALETTE.len()) {
            dot(svg, x, PALETTE[j]);
            x += 2.0 * r + 0.4 * gap;
        }
        x += 0.6 * gap;
        let reuse = if m > PALETTE.len() { format!(", colours repeat after {}", PALETTE.len()) } else { String::new() };
        text(svg, &mut x, &format!("one colour per rule: {m} rules × {per_rule} lights ({method}){reuse}"));
    }
    if let Some(regions) = what.cells {
        let (x0, x1) = (x, x + 22.0 * scale);
        let _ = writeln!(svg, "<line x1=\"{x0:.1}\" y1=\"{mid:.1}\" x2=\"{x1:.1}\" y2=\"{mid:.1}\" stroke=\"#000000\" stroke-width=\"{:.1}\"/>", 3.0 * scale.max(1.0));
        let _ = writeln!(svg, "<line x1=\"{x0:.1}\" y1=\"{mid:.1}\" x2=\"{x1:.1}\" y2=\"{mid:.1}\" stroke=\"#ffffff\" stroke-width=\"{:.1}\"/>", scale.max(1.0));
        x = x1 + gap;
        text(svg, &mut x, if regions { "boundary of a region (the rule's rectangles)" } else { "boundary of a Voronoi cell" });
    }
    let exposure = format!("exposure {:+.1} stops", what.exposure);
    let ew = crate::text::text_width(&exposure, size);
    if x + ew + 12.0 * scale <= w as f64 {
        let _ = writeln!(svg, "<text x=\"{:.1}\" y=\"{baseline:.1}\" font-size=\"{size:.1}\" fill=\"#b4b4b4\" text-anchor=\"end\">{}</text>", w as f64 - 12.0 * scale, esc(&exposure));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::{build, BuildParams, Method};
    use crate::envmap::Projection;
    use crate::image::RgbImage;

    /// A uniform map bright enough that tone mapping saturates it: a white sky everywhere.
    fn white_map() -> EnvMap {
        EnvMap::new(RgbImage::from_data(64, 32, vec![[1.0; 3]; 64 * 32]), Projection::LatLong)
    }

    #[test]
    fn cell_lines_show_over_white_and_the_legend_sits_below_the_map() {
        let map = white_map();
        let set = build(&map, &BuildParams { method: Method::Incremental, n: 8, ..Default::default() }, None).unwrap().rules;
        let opts = OverlayOptions { width: 512, cells: true, exposure_stops: Some(8.0), ..Default::default() };
        let (w, h, px) = rule_overlay(&map, &set, &opts);
        let map_h = w / 2;
        assert_eq!((w, px.len()), (512, w * h));
        assert_eq!(h, map_h + (LEGEND_HEIGHT_1024 * 0.7).round() as usize, "legend strip below the 512x256 map");
        // The map saturates to white, so visible boundaries must be dark: the halo under the
        // light line. Most rows (all but the polar caps) cross a cell boundary.
        let dark_rows = (0..map_h).filter(|&y| px[y * w..(y + 1) * w].iter().any(|p| p[0] < 140)).count();
        assert!(dark_rows > map_h * 3 / 4, "{dark_rows} of {map_h} rows show a boundary");
        // The legend strip holds white text on its dark background.
        let strip = &px[map_h * w..];
        assert!(strip.iter().filter(|p| p[0] > 200 && p[1] > 200 && p[2] > 200).count() > 100);
        assert!(strip.iter().filter(|p| **p == LEGEND_BACKGROUND).count() > strip.len() / 2);
        // Without the legend, or too narrow for it: the map alone.
        let bare = rule_overlay(&map, &set, &OverlayOptions { legend: false, ..opts.clone() });
        assert_eq!((bare.0, bare.1), (512, 256));
        assert_eq!(bare.2[..], px[..w * map_h]);
        let narrow = rule_overlay(&map, &set, &OverlayOptions { width: MIN_LEGEND_WIDTH - 1, ..opts });
        assert_eq!(narrow.1, (MIN_LEGEND_WIDTH - 1) / 2);
    }

    #[test]
    fn the_legend_says_what_dots_colours_and_lines_mean() {
        let map = white_map();
        let single = build(&map, &BuildParams { method: Method::Incremental, n: 8, ..Default::default() }, None).unwrap().rules;
        let mut svg = String::new();
        legend_svg(&mut svg, &Legend { set: &single, drawn: None, lights: 8, cells: Some(false), exposure: 1.5 }, 1024, 512, 36);
        assert!(svg.contains(">direction of a light (incremental, 8 lights)</text>"), "{svg}");
        assert!(svg.contains(">boundary of a Voronoi cell</text>") && svg.contains(">exposure +1.5 stops</text>"), "{svg}");
        let inter = build(&map, &BuildParams { method: Method::Interleaved, n: 4, m: 3, ..Default::default() }, None).unwrap().rules;
        let mut svg = String::new();
        legend_svg(&mut svg, &Legend { set: &inter, drawn: None, lights: 12, cells: None, exposure: 0.0 }, 1024, 512, 36);
        assert!(svg.contains("one colour per rule: 3 rules × 4 lights (interleaved)"), "{svg}");
        assert_eq!(svg.matches("<circle").count(), 3, "a swatch per rule: {svg}");
        assert!(!svg.contains("boundary"));
        let mut svg = String::new();
        legend_svg(&mut svg, &Legend { set: &inter, drawn: Some(2), lights: 4, cells: Some(true), exposure: 0.0 }, 1024, 512, 36);
        assert!(svg.contains("rule 2 of 3 (interleaved), 4 lights") && svg.contains("boundary of a region"), "{svg}");
    }
}
