//! Emitter separation: compact bright emitters (a sun disc, a lamp, a small window) found
//! as connected pixel sets and given a light each, before the rest of the map is divided.
//!
//! Criterion (the constants below, and what they were measured against):
//! - **candidates** are the connected sets of pixels whose radiance ‖L‖ is at least
//!   [`EMITTER_PEAK_FRACTION`] of the map's peak — 8-connected in the pixel grid; on a
//!   lat-long map also across the ±180° seam and across each pole (row 0's pixel `x`
//!   touches row 0's pixels `x + W/2 − 1 … x + W/2 + 1`, likewise the last row). Other
//!   projections connect within the image grid only, so an emitter across a cube-face seam
//!   becomes two (each still exact).
//! - a candidate is **separated** when (a) its energy `∫‖L‖dω` is at least the share of one
//!   light of what is left, `R/(N − E)` after `E` separated ones (it would dominate a cell
//!   anyway), taken in order of decreasing energy, and (b) it is compact against a cell of
//!   area `4π/N`: its angular radius (the largest angle from its centroid to one of its
//!   pixel centres) is at most [`EMITTER_COMPACTNESS`] times that cell's radius
//!   `acos(1 − 2/N)`; and (c) what is left can still take the `N − E` remaining lights (one
//!   lit pixel each, and at least one light when anything is lit).
//!
//! Each emitter's light sits at its exact ‖L‖-weighted centroid (normalized `Σ ‖L‖ dω x`
//! over its pixels, exact solid angles), with weight exactly its `Σ L dω`, its own solid
//! angle, and as cone angle its angular radius as defined above (0 for one pixel). Its
//! pixels are recorded as `[row, x_begin, x_end)` runs, so the partition is reproducible.

use crate::construct::Norm;
use crate::envmap::{EnvMap, Projection};
use crate::sphere::{angle_between, Vec3};

/// Candidate pixels have at least this fraction of the peak ‖L‖. Calibration from the issue:
/// on rooitou_park_1k the connected pixels above 1% of the peak are the sun's 54 pixels with
/// 30% of the energy; measured on the 12 shared maps in docs/PERFORMANCE.md ("Emitters").
pub const EMITTER_PEAK_FRACTION: f64 = 0.01;

/// An emitter's angular radius may be at most this fraction of the radius of a cap of area
/// 4π/N: well inside one cell, so that one light at its centroid stands for it as well as a
/// whole cell's light would for its cell.
pub const EMITTER_COMPACTNESS: f64 = 0.5;

/// One separated emitter.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Emitter {
    /// Its pixels as `[row, x_begin, x_end)` runs, sorted by row then `x_begin`.
    pub runs: Vec<[u32; 3]>,
    /// Normalized `Σ ‖L‖ dω x` over its pixels, canonical frame.
    pub direction: Vec3,
    /// `Σ L dω`, RGB.
    pub energy_rgb: [f64; 3],
    /// `Σ ‖L‖ dω`.
    pub mass: f64,
    /// `Σ dω`, sr.
    pub solid_angle_sr: f64,
    /// The largest angle from `direction` to one of its pixel centres, degrees.
    pub radius_deg: f64,
    /// Lit pixels.
    pub lit_pixels: u64,
}

/// The radius of a spherical cap of area 4π/N, radians.
pub fn cell_radius_rad(n: usize) -> f64 {
    (1.0 - 2.0 / n.max(1) as f64).clamp(-1.0, 1.0).acos()
}

/// Connected components of the pixels where `inside` holds (row-major labels; each
/// component's pixels in row-major order), with lat-long seam and pole connectivity.
fn components(w: usize, h: usize, latlong: bool, inside: &[bool]) -> Vec<Vec<usize>> {
    let mut label = vec![u32::MAX; w * h];
    let mut count = 0u32;
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !inside[start] || label[start] != u32::MAX {
            continue;
        }
        let id = count;
        count += 1;
        label[start] = id;
        stack.push(start);
        while let Some(p) = stack.pop() {
            let (x, y) = ((p % w) as i64, (p / w) as i64);
            if x >= 1 && y >= 1 && x + 1 < w as i64 && y + 1 < h as i64 {
                // Away from the borders the 8 neighbours are plain offsets.
                for q in [p - w - 1, p - w, p - w + 1, p - 1, p + 1, p + w - 1, p + w, p + w + 1] {
                    if inside[q] && label[q] == u32::MAX {
                        label[q] = id;
                        stack.push(q);
                    }
                }
                continue;
            }
            let mut visit = |nx: i64, ny: i64| {
                let (nx, ny) = if ny < 0 || ny >= h as i64 {
                    if !latlong {
                        return;
                    }
                    // Across the pole: the same row, half a turn around.
                    (nx + w as i64 / 2, if ny < 0 { 0 } else { h as i64 - 1 })
                } else {
                    (nx, ny)
                };
                let nx = if latlong { nx.rem_euclid(w as i64) } else if nx < 0 || nx >= w as i64 { return } else { nx };
                let q = ny as usize * w + nx as usize;
                if inside[q] && label[q] == u32::MAX {
                    label[q] = id;
                    stack.push(q);
                }
            };
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if dx != 0 || dy != 0 {
                        visit(x + dx, y + dy);
                    }
                }
            }
        }
    }
    // Each component's pixels in row-major order: one scan of the labels.
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); count as usize];
    for (p, &l) in label.iter().enumerate() {
        if l != u32::MAX {
            out[l as usize].push(p);
        }
    }
    out
}

/// The emitters of `map` to separate for a rule of `n` lights (see the module doc).
pub fn find_emitters(map: &EnvMap, n: usize, norm: Norm) -> Vec<Emitter> {
    let (w, h) = (map.width(), map.height());
    let data = &map.image.data;
    let geo = crate::envmap::PixelGeometry::new(map);
    let mut sr = vec![0.0f64; w * h];
    let mut radiance = vec![0.0f64; w * h];
    let (mut peak, mut total_mass, mut total_lit) = (0.0f64, 0.0, 0u64);
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let a = geo.solid_angle_sr(x, y);
            sr[i] = a;
            if a > 0.0 {
                radiance[i] = norm.of_f32(data[i]);
                peak = peak.max(radiance[i]);
            }
            let m = norm.of_pixel(data[i], a);
            if m > 0.0 {
                total_mass += m;
                total_lit += 1;
            }
        }
    }
    if peak <= 0.0 || n == 0 {
        return Vec::new();
    }
    let inside: Vec<bool> = radiance.iter().map(|&l| l > 0.0 && l >= EMITTER_PEAK_FRACTION * peak).collect();
    let max_radius = EMITTER_COMPACTNESS * cell_radius_rad(n);
    // A component covering more solid angle than a cap of radius `max_radius + reach` cannot
    // have every pixel centre within `max_radius` of one direction (its pixels are disjoint
    // and each lies within `reach` of its centre), so it fails the radius test below whatever
    // its centroid: it is not measured (a bright sky band of 10⁵ pixels, say). The rule is
    // the same; only the work is saved.
    let cap_sr = 2.0 * std::f64::consts::PI * (1.0 - (max_radius + pixel_reach_rad(map)).min(std::f64::consts::PI).cos());
    let fits = |c: &Vec<usize>| c.iter().map(|&p| sr[p]).sum::<f64>() <= cap_sr * (1.0 + 1e-9);
    let mut cands: Vec<Emitter> = components(w, h, map.projection == Projection::LatLong, &inside).into_iter().filter(fits).filter_map(|c| measure(map, &geo, &sr, norm, &c)).collect();
    cands.sort_by(|a, b| b.mass.total_cmp(&a.mass).then(a.runs[0].cmp(&b.runs[0])));
    let (mut rest_mass, mut rest_lit) = (total_mass, total_lit);
    let mut out = Vec::new();
    for c in cands {
        let e = out.len();
        if e >= n || c.mass < rest_mass / (n - e) as f64 || c.radius_deg.to_radians() > max_radius {
            continue;
        }
        let (mass_after, lit_after) = (rest_mass - c.mass, rest_lit - c.lit_pixels);
        let lights_after = (n - e - 1) as u64;
        // What is left needs a light if anything is lit, and a lit pixel per light.
        let lit_left = lit_after > 0 && mass_after > 0.0;
        if (lit_left && lights_after == 0) || lit_after < lights_after {
            continue;
        }
        rest_mass = mass_after;
        rest_lit = lit_after;
        out.push(c);
    }
    out
}

/// An upper bound on the angle from a pixel's centre to any point of the pixel: for a
/// lat-long pixel half its height plus half its width at the equator, `π/(2H) + π/W` (along the
/// meridian, then along the parallel, whose angle is at most the longitude difference); π
/// (no bound) for the other projections.
fn pixel_reach_rad(map: &EnvMap) -> f64 {
    use std::f64::consts::PI;
    match map.projection {
        Projection::LatLong => PI / (2.0 * map.height() as f64) + PI / map.width() as f64,
        _ => PI,
    }
}

/// The largest angle from `direction` to one of `dirs` (0 for none), radians: found as the
/// smallest cosine, so one angle is computed, not one per direction.
pub(crate) fn largest_angle_rad(direction: Vec3, dirs: impl Iterator<Item = Vec3>) -> f64 {
    dirs.min_by(|a, b| direction.dot(*a).total_cmp(&direction.dot(*b))).map_or(0.0, |d| angle_between(direction, d))
}

fn measure(map: &EnvMap, geo: &crate::envmap::PixelGeometry, sr: &[f64], norm: Norm, pixels: &[usize]) -> Option<Emitter> {
    let w = map.width();
    let (mut e, mut mass, mut dir, mut area, mut lit) = ([0.0f64; 3], 0.0, Vec3::ZERO, 0.0, 0u64);
    for &p in pixels {
        let d = geo.direction(p % w, p / w)?;
        let rgb = map.image.data[p];
        let a = sr[p];
        let pe = [a * rgb[0] as f64, a * rgb[1] as f64, a * rgb[2] as f64];
        let m = norm.of(pe);
        for k in 0..3 {
            e[k] += pe[k];
        }
        mass += m;
        dir += d * m;
        area += a;
        lit += (m > 0.0) as u64;
    }
    let direction = dir.try_normalized()?;
    let radius = largest_angle_rad(direction, pixels.iter().filter_map(|&p| geo.direction(p % w, p / w)));
    let mut runs: Vec<[u32; 3]> = Vec::new();
    for &p in pixels {
        let (x, y) = ((p % w) as u32, (p / w) as u32);
        match runs.last_mut() {
            Some(r) if r[0] == y && r[2] == x => r[2] = x + 1,
            _ => runs.push([y, x, x + 1]),
        }
    }
    Some(Emitter { runs, direction, energy_rgb: e, mass, solid_angle_sr: area, radius_deg: radius.to_degrees(), lit_pixels: lit })
}

/// The pixels of `map` heavier than `fraction` of the equal share of `k` cells, as
/// single-pixel emitters: a pixel cannot be split, so a cell holding one heavier than the
/// share `ν` must hold at least its mass, and the cells can be equal only if that pixel is a
/// cell of its own (`fraction = 1`); with `fraction = ½` also every pixel two of which would
/// outweigh a cell. The share is water-filled ([`crate::construct::power::water_fill`]):
/// heaviest pixel first, while it outweighs `fraction · (R − taken)/(k − taken)`. At most `k − 1` are taken while anything
/// else is lit, so the rest keeps a light. Each gets the pixel's centre direction, exact
/// energy and solid angle, radius 0, heaviest first (ties: row-major order).
pub fn heavy_pixels(map: &EnvMap, k: usize, norm: Norm, fraction: f64) -> Vec<Emitter> {
    let (w, h) = (map.width(), map.height());
    let mut px: Vec<(f64, usize)> = Vec::new();
    let mut total = 0.0;
    for y in 0..h {
        for x in 0..w {
            let m = norm.of_pixel(map.image.data[y * w + x], map.pixel_solid_angle_sr(x, y));
            if m > 0.0 {
                total += m;
                px.push((m, y * w + x));
            }
        }
    }
    if k <= 1 || px.len() <= 1 {
        return Vec::new();
    }
    let top = (k - 1).min(px.len() - 1);
    px.select_nth_unstable_by(top, |a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    px[..top].sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut rest = total;
    let mut out = Vec::new();
    for &(m, p) in &px[..top] {
        if m <= fraction * rest / (k - out.len()) as f64 {
            break;
        }
        let (x, y) = (p % w, p / w);
        let Some(d) = map.pixel_direction(x, y) else { continue };
        let a = map.pixel_solid_angle_sr(x, y);
        let rgb = map.image.data[p];
        rest -= m;
        out.push(Emitter { runs: vec![[y as u32, x as u32, x as u32 + 1]], direction: d, energy_rgb: [a * rgb[0] as f64, a * rgb[1] as f64, a * rgb[2] as f64], mass: m, solid_angle_sr: a, radius_deg: 0.0, lit_pixels: 1 });
    }
    out
}

/// `map` with the pixels of `emitters` set to 0 (what the remaining lights are built on).
pub fn without_emitters(map: &EnvMap, emitters: &[Emitter]) -> EnvMap {
    let mut out = map.clone();
    let w = map.width();
    for e in emitters {
        for &[y, x0, x1] in &e.runs {
            out.image.data[y as usize * w + x0 as usize..y as usize * w + x1 as usize].fill([0.0; 3]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixels in row 0 at x and x + W/2 touch across the pole; the seam wraps.
    #[test]
    fn latlong_connectivity_wraps_and_crosses_poles() {
        let (w, h) = (8, 4);
        let mut inside = vec![false; w * h];
        inside[3] = true; // row 0, x = 3
        inside[7] = true; // row 0, x = 7 = 3 + W/2
        inside[2 * w + 7] = true; // row 2, x = 7
        inside[2 * w] = true; // row 2, x = 0: touches x = 7 across the seam
        let c = components(w, h, true, &inside);
        assert_eq!(c.len(), 2, "{c:?}");
        assert_eq!(c[0], vec![3, 7]);
        assert_eq!(c[1], vec![2 * w, 2 * w + 7]);
        assert_eq!(components(w, h, false, &inside).len(), 4);
    }
}
