//! Emitter separation: compact bright emitters (a sun disc, a lamp, a small window) found
//! as connected pixel sets and given a light each, before the rest of the map is divided.
//!
//! Criterion (the constants below, and what they were measured against):
//! - **candidates** are the connected sets of pixels whose radiance ‖L‖ is at least
//!   [`EMITTER_PEAK_FRACTION`] of the map's peak — 8-connected in the pixel grid; on a
//!   lat-long map also across the ±180° seam and across each pole (row 0's pixel `x`
//!   touches row 0's pixels `x + W/2 − 1 … x + W/2 + 1` and those that touch it that way,
//!   which differ only for an odd `W`; likewise the last row). Other
//!   projections connect within the image grid only, so an emitter across a cube-face seam
//!   becomes two (each still exact).
//! - a candidate is **separated** when (a) its energy `∫‖L‖dω` is at least the share of one
//!   light of what is left, `R/(N − E)` after `E` separated ones (it would dominate a cell
//!   anyway), taken in order of decreasing energy, and (b) it is compact against a cell of
//!   area `4π/N`: its angular radius `r` (the largest angle from its centroid to one of its
//!   pixel centres) is at most [`EMITTER_COMPACTNESS`] times that cell's radius
//!   `acos(1 − 2/N)` — for a rule of equal-energy lights ([`Separation::EqualEnergy`]) `r √s`
//!   is, `s ≥ 1` the shares the emitter holds (its energy over the share of (a)); and (c)
//!   what is left can still take the `N − E` remaining lights (one lit pixel each, and at
//!   least one light when anything is lit).
//!
//! Why `√s` for equal-energy rules: one light for an emitter of `s` shares replaces the `s`
//! lights the rule would spread over it, and the shadowed renders (`envquad bench --quality`
//! on the 12 shared maps, K = 4 … 256, docs/results/shadowed.md) say the radius alone lets
//! too large an emitter through: studio_small_03's softbox (6.6°, 72% of the energy) as one
//! light of a balanced rule at K = 64 gave 6.0× the best peer's RMSE (1.8× with `√s`; 9.3×
//! → 1.1× for quad-stratified on those cells), and the sun of immenstadter_horn or
//! rooitou_park as one light of 256 left quad-stratified's draw in that cell at 3.4× and 2.0×
//! (0.84×, 0.77× with `√s`); no (map, K) got worse. A budget keeps the radius alone: there the
//! softbox as one shadowed light is what the engine needs (studio_small_03 at K = 2 and 4:
//! relative RMSE 0.043 and 0.030 against 0.162 and 0.123 with `√s`,
//! `envquad bench --quality --realtime`).
//!
//! Each emitter's light sits at its exact ‖L‖-weighted centroid (normalized `Σ ‖L‖ dω x`
//! over its pixels, exact solid angles), with weight exactly its `Σ L dω`, its own solid
//! angle, and as cone angle its angular radius as defined above (0 for one pixel). Its
//! pixels are recorded as `[row, x_begin, x_end)` runs, so the partition is reproducible.

use crate::construct::Norm;
use crate::envmap::{EnvMap, PixelGeometry, Projection};
use crate::sphere::{angle_between, Vec3};
use rayon::prelude::*;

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

/// The runs `[x_begin, x_end)` of the pixels of one row where `inside` holds, left to right.
fn row_runs(w: usize, inside: impl Fn(usize) -> bool) -> Vec<[u32; 2]> {
    let mut runs: Vec<[u32; 2]> = Vec::new();
    for x in 0..w {
        if inside(x) {
            match runs.last_mut() {
                Some(r) if r[1] as usize == x => r[1] += 1,
                _ => runs.push([x as u32, x as u32 + 1]),
            }
        }
    }
    runs
}

/// Union–find over runs, the smaller index the root, so that a component's root is its first
/// run in row-major order.
struct RunSets(Vec<u32>);

impl RunSets {
    fn root(&mut self, mut i: u32) -> u32 {
        while self.0[i as usize] != i {
            let up = self.0[self.0[i as usize] as usize];
            self.0[i as usize] = up;
            i = up;
        }
        i
    }
    fn join(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.root(a as u32), self.root(b as u32));
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        self.0[hi as usize] = lo;
    }
}

/// The 8-connected components of the pixels given as each row's runs (`rows[y]`, from
/// [`row_runs`]), with lat-long seam and pole connectivity (module doc): each component as
/// its `[row, x_begin, x_end)` runs in row-major order, the components in the row-major order
/// of their first pixels. The runs are joined, not the pixels: two runs of neighbouring rows
/// touch when their spans widened by one pixel overlap (a sweep over both rows), a run at
/// the seam touches the runs at the other end of its own and the neighbouring rows, and a run
/// of the first or last row touches that row's runs half a turn around, widened by one pixel.
/// Tested against a pixel flood fill (`tests`).
fn components(w: usize, latlong: bool, rows: &[Vec<[u32; 2]>]) -> Vec<Vec<[u32; 3]>> {
    let h = rows.len();
    let mut first = Vec::with_capacity(h + 1);
    let mut runs: Vec<[u32; 3]> = Vec::new();
    for (y, row) in rows.iter().enumerate() {
        first.push(runs.len());
        runs.extend(row.iter().map(|&[a, b]| [y as u32, a, b]));
    }
    first.push(runs.len());
    let mut sets = RunSets((0..runs.len() as u32).collect());
    let wu = w as u32;
    let seam_left = |y: usize| (first[y] < first[y + 1] && runs[first[y]][1] == 0).then_some(first[y]);
    let seam_right = |y: usize| (first[y] < first[y + 1] && runs[first[y + 1] - 1][2] == wu).then(|| first[y + 1] - 1);
    for y in 0..h {
        // Within the row, across the seam.
        if latlong {
            if let (Some(l), Some(r)) = (seam_left(y), seam_right(y)) {
                sets.join(l, r);
            }
        }
        if y + 1 < h {
            // Between rows y and y + 1: [a − 1, b + 1) against [c, d).
            let (mut i, mut j) = (first[y], first[y + 1]);
            while i < first[y + 1] && j < first[y + 2] {
                let ([_, a, b], [_, c, d]) = (runs[i], runs[j]);
                if c <= b && a <= d {
                    sets.join(i, j);
                }
                if b < d {
                    i += 1;
                } else {
                    j += 1;
                }
            }
            if latlong {
                // Pixel 0 of one row touches pixel W − 1 of the other.
                if let (Some(l), Some(r)) = (seam_left(y), seam_right(y + 1)) {
                    sets.join(l, r);
                }
                if let (Some(r), Some(l)) = (seam_right(y), seam_left(y + 1)) {
                    sets.join(r, l);
                }
            }
        }
    }
    if latlong && h > 0 {
        // Across a pole: pixel x of the row touches x + W/2 − 1 … x + W/2 + 1 of the same row.
        for y in if h == 1 { vec![0] } else { vec![0, h - 1] } {
            for i in first[y]..first[y + 1] {
                let [_, a, b] = runs[i];
                let (start, len) = ((a as i64 + w as i64 / 2 - 1).rem_euclid(w as i64), b as i64 - a as i64 + 2);
                // The touched pixels: [start, start + len) modulo W, as at most two spans.
                let spans = if len >= w as i64 { vec![(0, w as i64)] } else if start + len <= w as i64 { vec![(start, start + len)] } else { vec![(start, w as i64), (0, start + len - w as i64)] };
                for j in first[y]..first[y + 1] {
                    let [_, c, d] = runs[j];
                    if spans.iter().any(|&(s, e)| (c as i64) < e && s < d as i64) {
                        sets.join(i, j);
                    }
                }
            }
        }
    }
    let mut id = vec![u32::MAX; runs.len()];
    let mut out: Vec<Vec<[u32; 3]>> = Vec::new();
    for i in 0..runs.len() {
        let root = sets.root(i as u32) as usize;
        if id[root] == u32::MAX {
            id[root] = out.len() as u32;
            out.push(Vec::new());
        }
        out[id[root] as usize].push(runs[i]);
    }
    out
}

/// What emitters are separated for: it sets the compactness test (b) of the module doc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Separation {
    /// A rule of equal-energy lights (the balanced method): an emitter of `s` shares takes
    /// the place of the `s` lights the rule would spread over it, so its radius counts
    /// `√s` times.
    EqualEnergy,
    /// A light budget for a real-time engine ([`crate::construct::budget`]): its radius
    /// alone, as a shadowed light that takes the emitter whole is what a small budget is for.
    Budget,
}

/// The emitters of `map` to separate for a rule of `n` lights (see the module doc).
pub fn find_emitters(map: &EnvMap, n: usize, norm: Norm, separation: Separation) -> Vec<Emitter> {
    let (w, h) = (map.width(), map.height());
    let data = &map.image.data;
    let geo = PixelGeometry::new(map);
    // Per row, in parallel, added in row order: the peak ‖L‖, the mass and the lit pixels.
    let row_sums: Vec<(f64, f64, u64)> = (0..h)
        .into_par_iter()
        .map(|y| {
            let (mut peak, mut mass, mut lit) = (0.0f64, 0.0f64, 0u64);
            for x in 0..w {
                let (p, a) = (data[y * w + x], geo.solid_angle_sr(x, y));
                if a > 0.0 {
                    peak = peak.max(norm.of_f32(p));
                }
                let m = norm.of_pixel(p, a);
                if m > 0.0 {
                    mass += m;
                    lit += 1;
                }
            }
            (peak, mass, lit)
        })
        .collect();
    let peak = row_sums.iter().fold(0.0f64, |p, r| p.max(r.0));
    let (total_mass, total_lit) = row_sums.iter().fold((0.0, 0u64), |(m, l), r| (m + r.1, l + r.2));
    if peak <= 0.0 || n == 0 {
        return Vec::new();
    }
    let threshold = EMITTER_PEAK_FRACTION * peak;
    let rows: Vec<Vec<[u32; 2]>> = (0..h)
        .into_par_iter()
        .map(|y| {
            row_runs(w, |x| {
                let l = norm.of_f32(data[y * w + x]);
                l > 0.0 && l >= threshold && geo.solid_angle_sr(x, y) > 0.0
            })
        })
        .collect();
    let max_radius = EMITTER_COMPACTNESS * cell_radius_rad(n);
    // A component covering more solid angle than a cap of radius `max_radius + reach` cannot
    // have every pixel centre within `max_radius` of one direction (its pixels are disjoint
    // and each lies within `reach` of its centre), so it fails the radius test below whatever
    // its centroid: it is not measured (a bright sky band of 10⁵ pixels, say). The rule is
    // the same; only the work is saved.
    let cap_sr = 2.0 * std::f64::consts::PI * (1.0 - (max_radius + pixel_reach_rad(map)).min(std::f64::consts::PI).cos());
    let fits = |c: &Vec<[u32; 3]>| {
        let mut area = 0.0;
        for &[y, x0, x1] in c {
            for x in x0..x1 {
                area += geo.solid_angle_sr(x as usize, y as usize);
            }
            if area > cap_sr * (1.0 + 1e-9) {
                return false;
            }
        }
        true
    };
    let mut cands: Vec<Emitter> = components(w, map.projection == Projection::LatLong, &rows).into_par_iter().filter(fits).filter_map(|c| measure(map, &geo, norm, c)).collect();
    cands.sort_by(|a, b| b.mass.total_cmp(&a.mass).then(a.runs[0].cmp(&b.runs[0])));
    let (mut rest_mass, mut rest_lit) = (total_mass, total_lit);
    let mut out = Vec::new();
    for c in cands {
        let e = out.len();
        if e >= n {
            break;
        }
        let share = rest_mass / (n - e) as f64;
        let radius = match separation {
            Separation::Budget => c.radius_deg.to_radians(),
            Separation::EqualEnergy => c.radius_deg.to_radians() * (c.mass / share).sqrt(),
        };
        if c.mass < share || radius > max_radius {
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

/// The largest angle from `direction` to one of the pixel centres of `runs` (`[row, x_begin,
/// x_end)`; 0 for none), radians: the farthest centre of each run
/// ([`PixelGeometry::farthest_on_run`]), then the smallest cosine among those, so one angle is
/// computed, not one per pixel.
pub(crate) fn largest_angle_rad(geo: &PixelGeometry, direction: Vec3, runs: &[[u32; 3]]) -> f64 {
    runs.iter()
        .filter_map(|&[y, x0, x1]| geo.farthest_on_run(direction, y as usize, x0 as usize, x1 as usize))
        .min_by(|a, b| direction.dot(*a).total_cmp(&direction.dot(*b)))
        .map_or(0.0, |d| angle_between(direction, d))
}

fn measure(map: &EnvMap, geo: &PixelGeometry, norm: Norm, runs: Vec<[u32; 3]>) -> Option<Emitter> {
    let w = map.width();
    let pixels = || runs.iter().flat_map(|&[y, x0, x1]| (x0..x1).map(move |x| (x as usize, y as usize)));
    let (mut e, mut mass, mut dir, mut area, mut lit) = ([0.0f64; 3], 0.0, Vec3::ZERO, 0.0, 0u64);
    for (x, y) in pixels() {
        let d = geo.direction(x, y)?;
        let rgb = map.image.data[y * w + x];
        let a = geo.solid_angle_sr(x, y);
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
    let radius = largest_angle_rad(geo, direction, &runs);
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
    take_out(map.clone(), emitters)
}

/// [`without_emitters`] in place: `map` with the pixels of `emitters` set to 0.
pub fn take_out(mut map: EnvMap, emitters: &[Emitter]) -> EnvMap {
    let w = map.width();
    for e in emitters {
        for &[y, x0, x1] in &e.runs {
            map.image.data[y as usize * w + x0 as usize..y as usize * w + x1 as usize].fill([0.0; 3]);
        }
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs_of(w: usize, h: usize, inside: &[bool]) -> Vec<Vec<[u32; 2]>> {
        (0..h).map(|y| row_runs(w, |x| inside[y * w + x])).collect()
    }

    /// The oracle: a flood fill over the pixels, visiting the 8 neighbours of each, across the
    /// seam and the poles on a lat-long map; components in the order of their first pixel,
    /// each as runs.
    fn flood_fill(w: usize, h: usize, latlong: bool, inside: &[bool]) -> Vec<Vec<[u32; 3]>> {
        let mut label = vec![usize::MAX; w * h];
        let mut out: Vec<Vec<usize>> = Vec::new();
        for start in 0..w * h {
            if !inside[start] || label[start] != usize::MAX {
                continue;
            }
            let id = out.len();
            out.push(Vec::new());
            label[start] = id;
            let mut stack = vec![start];
            while let Some(p) = stack.pop() {
                out[id].push(p);
                let (x, y) = ((p % w) as i64, (p / w) as i64);
                for dy in -1..=1i64 {
                    for dx in -1..=1i64 {
                        let (nx, ny) = (x + dx, y + dy);
                        if (dx, dy) == (0, 0) {
                            continue;
                        }
                        let targets = if ny < 0 || ny >= h as i64 {
                            if !latlong {
                                continue;
                            }
                            // Half a turn around, both ways (the same pixels for an even W).
                            let ny = if ny < 0 { 0 } else { h as i64 - 1 };
                            [(nx + w as i64 / 2, ny), (x - dx - w as i64 / 2, ny)]
                        } else {
                            [(nx, ny), (nx, ny)]
                        };
                        for (nx, ny) in targets {
                            let nx = if latlong {
                                nx.rem_euclid(w as i64)
                            } else if nx < 0 || nx >= w as i64 {
                                continue;
                            } else {
                                nx
                            };
                            let q = ny as usize * w + nx as usize;
                            if inside[q] && label[q] == usize::MAX {
                                label[q] = id;
                                stack.push(q);
                            }
                        }
                    }
                }
            }
        }
        out.into_iter()
            .map(|mut c| {
                c.sort_unstable();
                let mut runs: Vec<[u32; 3]> = Vec::new();
                for p in c {
                    let (x, y) = ((p % w) as u32, (p / w) as u32);
                    match runs.last_mut() {
                        Some(r) if r[0] == y && r[2] == x => r[2] = x + 1,
                        _ => runs.push([y, x, x + 1]),
                    }
                }
                runs
            })
            .collect()
    }

    /// Pixels in row 0 at x and x + W/2 touch across the pole; the seam wraps.
    #[test]
    fn latlong_connectivity_wraps_and_crosses_poles() {
        let (w, h) = (8, 4);
        let mut inside = vec![false; w * h];
        inside[3] = true; // row 0, x = 3
        inside[7] = true; // row 0, x = 7 = 3 + W/2
        inside[2 * w + 7] = true; // row 2, x = 7
        inside[2 * w] = true; // row 2, x = 0: touches x = 7 across the seam
        let c = components(w, true, &runs_of(w, h, &inside));
        assert_eq!(c, vec![vec![[0, 3, 4], [0, 7, 8]], vec![[2, 0, 1], [2, 7, 8]]]);
        assert_eq!(components(w, false, &runs_of(w, h, &inside)).len(), 4);
    }

    /// The run-based components equal the pixel flood fill on random masks of every density,
    /// odd and even widths, one and two rows, with and without lat-long connectivity.
    #[test]
    fn run_components_equal_a_flood_fill() {
        let mut rng = crate::random::Pcg32::new(0x9e37_79b9, 1);
        let mut cases = 0;
        for (w, h) in [(1, 1), (2, 1), (5, 1), (4, 2), (7, 3), (8, 4), (16, 8), (13, 9), (32, 16)] {
            for density in [0.1, 0.3, 0.5, 0.7, 0.9] {
                for _ in 0..20 {
                    let inside: Vec<bool> = (0..w * h).map(|_| rng.next_f64() < density).collect();
                    for latlong in [false, true] {
                        assert_eq!(components(w, latlong, &runs_of(w, h, &inside)), flood_fill(w, h, latlong, &inside), "{w}×{h} latlong {latlong} {inside:?}");
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 9 * 5 * 20 * 2);
    }
}
