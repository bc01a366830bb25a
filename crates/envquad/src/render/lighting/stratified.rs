//! `quad-stratified`: an unbiased estimator stratified by the cells of a quadrature rule.
//!
//! A rule's cells `Ω_i` partition the sphere and its weights are their integrals,
//! `B_i = ∫_{Ω_i} L dω` (Kollig & Keller, Eq. 3). Instead of putting all of `B_i` in the
//! light's one direction `ω_i` (Eq. 2, biased: banded shadows), this estimator draws per eye
//! ray one direction in every cell, with density proportional to the luminance ‖L‖ inside
//! the cell, and weights it by `L(ω) / p_i(ω)`: one sample per stratum, unbiased for
//! `∫ L V f_r cos` whatever the rule (stratified sampling, e.g. Owen, *Monte Carlo theory,
//! methods and examples*, §8.4; Pharr, Jakob & Humphreys, *PBR* 4th ed., §2.2.3). A cell
//! of one bright pixel (a sun) then gets a sample exactly where the sun is, every time.
//!
//! The draw in cell `i`, exactly:
//! 1. a pixel `k` of the cell with probability `P_k = Y_k Ω_k / M_i`, `Y_k` the luminance
//!    of the pixel, `Ω_k` its exact solid angle, `M_i = Σ_{k ∈ Ω_i} Y_k Ω_k`: its row by the
//!    first number (the CDF of the cell's rows), the pixel in the row by the second (the row's
//!    CDF), so that points stratified in the unit square stay stratified over the cell's two
//!    dimensions (an alias table is O(1) a draw but scatters its strata over the cell: on
//!    `envquad demo` it left the RMSE at 2.7× this one's);
//! 2. a point in the pixel by the third and fourth: on lat-long maps uniformly in solid angle — `φ` uniform over the
//!    pixel's span, `cos θ` uniform over its band — so `p_i(ω) = P_k / Ω_k = Y_k / M_i`,
//!    and the weight is `L_k M_i / Y_k`; on other projections uniformly in the pixel square,
//!    mapped through the projection, so `p_i(ω) = P_k / J(p)` with `J` the projection's
//!    solid-angle density at the point (`Projection::solid_angle_density`, whose integral
//!    over the pixel is `Ω_k`), and the weight `L_k J(p) M_i / (Y_k Ω_k)`; a point that
//!    falls off the sphere (rim pixels of disc projections, whose `Ω_k` counts only their
//!    part on the sphere) contributes nothing, which keeps the estimate unbiased.
//!
//! Cells of no luminance hold no light and get no shadow ray. The cells are those of the
//! rule's builder ([`crate::construct::partition`]); an interleaved rule's eye ray `j` uses
//! the cells of separate rule `j mod M`.
//!
//! The four numbers of a cell's draw are stratified across the eye rays of a pixel: eye ray
//! `j` takes point `⌊j/M⌋` of a 4-D Sobol sequence Owen-scrambled per (render seed, pixel,
//! rule, cell) (Owen 1995; the padded replications of Kollig & Keller 2002, "Efficient
//! multidimensional sampling"), so the pixel's draws in the sun's cell spread over the disc
//! and those in a sky cell over the cell. Each point is uniform on its own, so the estimator
//! stays unbiased; the stratification is what lowers its variance (`envquad demo` on
//! rooitou_park, RMSE less the reference's noise: 5.00e-3 with independent draws, 3.32e-3
//! with stratified draws through an alias table, 1.24e-3 by inversion, against rqmc's
//! 6.55e-3; docs/results/shadowed.md). A render depends only on its seed.

use super::{DirectLighting, LightSample, ShadingPoint};
use crate::construct::partition::{all_pixel_owners, NO_OWNER};
use crate::envmap::{EnvMap, Projection};
use crate::error::{Error, Result};
use crate::image::luminance;
use crate::random::Pcg32;
use crate::render::sampling::{hash_combine, owen_point_from_reversed, sobol_reversed_u32};
use crate::rule::RuleSet;
use crate::sphere::Vec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// One non-empty cell: its pixels are `entries[start..end]` of its rule's table.
#[derive(Clone, Copy, Debug)]
struct Cell {
    start: u32,
    end: u32,
    /// Its rows are `segments[first_segment..end_segment]` of its rule's table.
    first_segment: u32,
    end_segment: u32,
    /// `M_i = Σ Y_k Ω_k` over the cell's pixels (luminance × sr).
    mass: f64,
    /// The light's index in its rule.
    #[cfg_attr(not(test), allow(dead_code))]
    light: u32,
}

/// The entries `entries[start..end]` of one cell in one image row, with `Σ Y Ω` of the
/// cell's rows before it (`before`) and of its own (`mass`), and its entry of the guide table
/// of its cell's rows ([`invert_from`]).
#[derive(Clone, Copy, Debug, Default)]
struct Segment {
    start: u32,
    end: u32,
    before: f64,
    mass: f64,
    guide: u32,
}

/// One pixel of a cell: `y · W + x`, `Σ Y Ω` of its row segment up to it (inclusive), and
/// its entry of the segment's guide table.
#[derive(Clone, Copy, Debug)]
struct Entry {
    cdf: f64,
    pixel: u32,
    guide: u32,
}

/// The cells of one rule, their pixels grouped by cell.
#[derive(Clone, Debug, Default)]
struct CellTable {
    /// The pixels of positive luminance, grouped by cell, row-major within it, each with what
    /// a draw reads of it (one cache line, not three arrays: a sky cell's table is far larger
    /// than the caches).
    entries: Vec<Entry>,
    /// The cells' rows: each a run of `entries` in one image row.
    segments: Vec<Segment>,
    cells: Vec<Cell>,
    /// Per light, its index in `cells` (`u32::MAX` for an empty cell).
    cell_of_light: Vec<u32>,
    /// Per pixel, its light (the partition), for [`StratifiedLighting::pdf`].
    owners: Vec<u32>,
}

/// Stratified sampling of the cells of a rule: see the module docs.
#[derive(Clone, Debug)]
pub struct StratifiedLighting<'a> {
    map: &'a EnvMap,
    tables: Vec<CellTable>,
    /// Lat-long only: per row `(cos θ₀, cos θ₁)` of its edges.
    rows: Vec<(f64, f64)>,
    /// Lat-long only: per column `(sin φ₀, cos φ₀)` of its left edge `φ₀ = 2π x / W`.
    cols: Vec<(f64, f64)>,
}

impl<'a> StratifiedLighting<'a> {
    /// The estimator for `rules` (one rule, or the `M` of an interleaved rule) over `map`, the
    /// map they were built for. Errors: those of [`all_pixel_owners`]; [`Error::InvalidInput`]
    /// for a rule set without rules or a black map.
    pub fn new(map: &'a EnvMap, rules: &RuleSet) -> Result<Self> {
        if rules.rules.is_empty() {
            return Err(Error::invalid_input("rule", "the rule file holds no rule"));
        }
        let owners = all_pixel_owners(map, rules)?;
        let (w, h) = (map.width(), map.height());
        // Y Ω of every pixel, shared by the rules.
        let mut mass = vec![0.0f64; w * h];
        mass.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
            for (x, m) in row.iter_mut().enumerate() {
                *m = luminance(map.image.get(x, y)) * map.pixel_solid_angle_sr(x, y);
            }
        });
        if !mass.iter().any(|&m| m > 0.0) {
            return Err(Error::invalid_input(map.error_context(), "the map is black: nothing to sample"));
        }
        let tables = owners.into_par_iter().zip(rules.rules.par_iter()).map(|(o, r)| table(o, &mass, r.lights.len(), w)).collect();
        let rows = if map.projection == Projection::LatLong {
            (0..h).map(|y| ((PI * y as f64 / h as f64).cos(), (PI * (y + 1) as f64 / h as f64).cos())).collect()
        } else {
            Vec::new()
        };
        let cols = if map.projection == Projection::LatLong { (0..w).map(|x| (2.0 * PI * x as f64 / w as f64).sin_cos()).collect() } else { Vec::new() };
        Ok(StratifiedLighting { map, tables, rows, cols })
    }

    /// Number of separate rules (1 unless interleaved).
    pub fn rule_count(&self) -> usize {
        self.tables.len()
    }

    /// The density in solid angle, sr⁻¹, with which the sample of light `light`'s cell in
    /// rule `rule` lands on world direction `d` (0 outside the cell); integrates to 1 over
    /// the sphere for every cell with light.
    pub fn pdf(&self, rule: usize, light: usize, d: Vec3) -> f64 {
        let t = &self.tables[rule];
        let Some(&ci) = t.cell_of_light.get(light).filter(|&&c| c != u32::MAX) else { return 0.0 };
        let (x, y) = self.map.pixel_of_direction(d);
        let (w, h) = (self.map.width(), self.map.height());
        if t.owners[y * w + x] != light as u32 {
            return 0.0;
        }
        let y_k = luminance(self.map.image.get(x, y));
        let m = t.cells[ci as usize].mass;
        if self.map.projection == Projection::LatLong {
            return y_k / m;
        }
        let (px, py) = self.map.projection.direction_to_pixel(w, h, self.map.world_from_env.apply_inverse(d));
        let omega = self.map.pixel_solid_angle_sr(x, y);
        if omega <= 0.0 {
            return 0.0;
        }
        y_k * omega / m / self.map.projection.solid_angle_density(w, h, px, py).max(f64::MIN_POSITIVE)
    }

    /// The sample of one cell for the uniform numbers `u`: direction (world frame) and
    /// weight `L / p`, or `None` off the sphere, by the five steps of [`Draw`], which
    /// [`DirectLighting::samples`] takes for many cells at once.
    #[cfg(test)]
    fn sample_cell(&self, t: &CellTable, c: &Cell, u: [f64; 4]) -> Option<LightSample> {
        let d = Draw::start(t, c, Draw::row_guess(t, c, u[0]), [u[0], u[1]]);
        let guess = d.guess(t);
        let pixel = d.pixel(t, guess);
        self.point_in_pixel(c, pixel, self.map.image.data[pixel], [u[2], u[3]])
    }

    /// Step 5 of a draw: a point in pixel `pix` of cell `c`, of radiance `rgb`, by `u`, its
    /// direction (world frame) and weight `L / p`; `None` off the sphere.
    #[inline]
    fn point_in_pixel(&self, c: &Cell, pix: usize, rgb: [f32; 3], u: [f64; 2]) -> Option<LightSample> {
        let (w, h) = (self.map.width(), self.map.height());
        let (x, y) = (pix % w, pix / w);
        let y_k = luminance(rgb);
        let (dir_env, scale) = if let Some(&(c0, c1)) = self.rows.get(y) {
            // Uniform in solid angle over the pixel: p = Y_k / M_i.
            let cos_t = (c0 + u[1] * (c1 - c0)).clamp(-1.0, 1.0);
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let (sin_p, cos_p) = turned(self.cols[x], 2.0 * PI * u[0] / w as f64);
            (Vec3::new(sin_p * sin_t, cos_t, -cos_p * sin_t), c.mass / y_k)
        } else {
            let (px, py) = (x as f64 + u[0], y as f64 + u[1]);
            let d = self.map.projection.pixel_direction(w, h, px, py)?;
            let j = self.map.projection.solid_angle_density(w, h, px, py);
            if !(j > 0.0) {
                return None;
            }
            (d, j * c.mass / (y_k * self.map.pixel_solid_angle_sr(x, y)))
        };
        Some(LightSample { direction: self.map.world_from_env.apply(dir_env), weight_rgb: rgb.map(|v| v as f64 * scale) })
    }
}

/// A draw in one cell between its steps: the row chosen, the number that picks the pixel in
/// it. The steps are split so that [`DirectLighting::samples`] can take each for all cells
/// before the next: the table reads of different cells, far apart in memory, then overlap
/// instead of waiting on each other (as [`PiecewiseConstant2D::sample_many`] does for
/// rqmc).
///
/// [`PiecewiseConstant2D::sample_many`]: crate::render::sampling::distribution::PiecewiseConstant2D::sample_many
#[derive(Clone, Copy, Debug, Default)]
struct Draw {
    /// The chosen row's segment.
    segment: Segment,
    /// The number that picks the pixel in the row, `u₁`.
    u: f64,
}

impl Draw {
    /// Step 1: the guide-table entry of cell `c`'s rows for `u₀`.
    #[inline]
    fn row_guess(t: &CellTable, c: &Cell, u0: f64) -> usize {
        let segs = &t.segments[c.first_segment as usize..c.end_segment as usize];
        guess(segs.len(), u0, |j| segs[j].guide)
    }
    /// Step 2: the row by `u₀` (the CDF of the cell's rows), from its guide's entry
    /// `row_guess`; the pixel in it by `u₁` (the row's CDF) follows, so stratified points
    /// stay stratified in the cell's two dimensions.
    #[inline]
    fn start(t: &CellTable, c: &Cell, row_guess: usize, u: [f64; 2]) -> Draw {
        let segs = &t.segments[c.first_segment as usize..c.end_segment as usize];
        let segment = segs[invert_from(segs.len(), |i| segs[i].before + segs[i].mass, row_guess, c.mass, u[0])];
        Draw { segment, u: u[1] }
    }
    /// Step 3: the row's guide-table entry for `u₁` (one read of the table).
    #[inline]
    fn guess(&self, t: &CellTable) -> usize {
        let es = &t.entries[self.segment.start as usize..self.segment.end as usize];
        guess(es.len(), self.u, |j| es[j].guide)
    }
    /// Step 4: the pixel, by the inversion from the guide's entry `guess`.
    #[inline]
    fn pixel(&self, t: &CellTable, guess: usize) -> usize {
        let es = &t.entries[self.segment.start as usize..self.segment.end as usize];
        es[invert_from(es.len(), |i| es[i].cdf, guess, self.segment.mass, self.u)].pixel as usize
    }
}

/// `(sin(φ₀ + δ), cos(φ₀ + δ))` from `(sin φ₀, cos φ₀)` and `0 ≤ δ < 2π/W`: the angle-sum
/// formulas with `sin δ`, `cos δ` from their Taylor series, which for `δ ≤ 2π/64` stop below
/// 1e-19 after the `δ⁹` and `δ¹⁰` terms (cheaper than a `sin_cos` per sample); larger `δ`
/// (maps narrower than 64 pixels) take `sin_cos`.
#[inline]
fn turned((s0, c0): (f64, f64), delta: f64) -> (f64, f64) {
    let (sd, cd) = if delta <= 2.0 * PI / 64.0 {
        let d2 = delta * delta;
        let sd = delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))));
        let cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0))));
        (sd, cd)
    } else {
        delta.sin_cos()
    };
    (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
}

/// The index `k` of a discrete distribution of `n` entries drawn by `u ∈ [0, 1)`: the first
/// `k` with `cdf(k) > u · total` (the last one if rounding leaves none), `cdf` its inclusive
/// cumulative sums (`cdf(n − 1) = total`): the inversion method, which keeps stratified `u`
/// stratified. `guide(j)` (from [`guide_table`]) is the answer for `u = j/n`, so the scan
/// from it is short (Chen & Asau 1974's guide table); it is corrected both ways, so the
/// result is the binary search's whatever the rounding.
#[cfg(test)]
fn invert(n: usize, cdf: impl Fn(usize) -> f64, guide: impl Fn(usize) -> u32, total: f64, u: f64) -> usize {
    invert_from(n, cdf, guess(n, u, guide), total, u)
}

/// The guide table's entry for `u` among `n` entries: where [`invert_from`] starts.
#[inline]
fn guess(n: usize, u: f64, guide: impl Fn(usize) -> u32) -> usize {
    guide(((u * n as f64) as usize).min(n - 1)) as usize
}

/// [`invert`] from the guide's entry `k` ([`guess`]).
#[inline]
fn invert_from(n: usize, cdf: impl Fn(usize) -> f64, mut k: usize, total: f64, u: f64) -> usize {
    let target = u * total;
    while k > 0 && cdf(k - 1) > target {
        k -= 1;
    }
    while k + 1 < n && cdf(k) <= target {
        k += 1;
    }
    k
}

/// The guide table of [`invert`] for `n` entries of inclusive cumulative sums `cdf`:
/// entry `j` is the first `k` with `cdf(k) > (j/n) · total` (capped at `n − 1`).
fn guide_table(n: usize, cdf: impl Fn(usize) -> f64, total: f64) -> Vec<u32> {
    let mut k = 0;
    (0..n)
        .map(|j| {
            let t = j as f64 / n as f64 * total;
            while k + 1 < n && cdf(k) <= t {
                k += 1;
            }
            k as u32
        })
        .collect()
}

/// The cell table of one rule of `lights` lights from its pixel owners and the pixels' `Y Ω`.
fn table(owners: Vec<u32>, mass: &[f64], lights: usize, w: usize) -> CellTable {
    let mut count = vec![0u32; lights];
    for (&o, &m) in owners.iter().zip(mass) {
        if o != NO_OWNER && m > 0.0 {
            count[o as usize] += 1;
        }
    }
    let mut offset = Vec::with_capacity(lights + 1);
    let mut acc = 0u32;
    for &c in &count {
        offset.push(acc);
        acc += c;
    }
    offset.push(acc);
    let mut pixels = vec![0u32; acc as usize];
    let mut next = offset.clone();
    for (i, (&o, &m)) in owners.iter().zip(mass).enumerate() {
        if o != NO_OWNER && m > 0.0 {
            pixels[next[o as usize] as usize] = i as u32;
            next[o as usize] += 1;
        }
    }
    let mut cells = Vec::new();
    let mut cell_of_light = vec![u32::MAX; lights];
    for l in 0..lights {
        let (s, e) = (offset[l] as usize, offset[l + 1] as usize);
        let sum: f64 = pixels[s..e].iter().map(|&p| mass[p as usize]).sum();
        if e > s && sum > 0.0 {
            cell_of_light[l] = cells.len() as u32;
            cells.push(Cell { start: s as u32, end: e as u32, first_segment: 0, end_segment: 0, mass: sum, light: l as u32 });
        }
    }
    // Each cell's rows (its entries are in row-major order), the CDF within each row, and the
    // guide tables of the rows' pixels and of the cell's rows.
    let mut entries: Vec<Entry> = pixels.iter().map(|&pixel| Entry { cdf: 0.0, pixel, guide: 0 }).collect();
    let mut segments = Vec::new();
    for c in cells.iter_mut() {
        c.first_segment = segments.len() as u32;
        let mut before = 0.0;
        let mut k = c.start as usize;
        while k < c.end as usize {
            let (start, y) = (k, pixels[k] as usize / w);
            let mut run = 0.0;
            while k < c.end as usize && pixels[k] as usize / w == y {
                run += mass[pixels[k] as usize];
                entries[k].cdf = run;
                k += 1;
            }
            let row = &mut entries[start..k];
            let guides = guide_table(row.len(), |i| row[i].cdf, run);
            for (e, g) in row.iter_mut().zip(guides) {
                e.guide = g;
            }
            segments.push(Segment { start: start as u32, end: k as u32, before, mass: run, guide: 0 });
            before += run;
        }
        c.end_segment = segments.len() as u32;
        let segs = &mut segments[c.first_segment as usize..];
        let guides = guide_table(segs.len(), |i| segs[i].before + segs[i].mass, c.mass);
        for (g, guide) in segs.iter_mut().zip(guides) {
            g.guide = guide;
        }
    }
    CellTable { entries, segments, cells, cell_of_light, owners }
}

/// The scramble of the eye rays of `point`'s pixel that use separate rule `rule`: cell `i`'s
/// points are those of `OwenSobol::new(hash_combine(base, i))`.
fn scramble_base(point: &ShadingPoint, rule: usize) -> u32 {
    hash_combine(hash_combine(hash_combine(point.seed as u32, (point.seed >> 32) as u32), point.pixel_key()), rule as u32)
}

impl DirectLighting for StratifiedLighting<'_> {
    fn samples<'s>(&'s self, point: &ShadingPoint, _rng: &mut Pcg32, out: &'s mut Vec<LightSample>) -> &'s [LightSample] {
        let m = self.tables.len();
        let rule = point.eye_index % m;
        let t = &self.tables[rule];
        // Per cell, the eye rays of a pixel that use this rule draw the successive points of
        // one Owen-scrambled Sobol sequence, scrambled per (render seed, pixel, rule, cell).
        let base = scramble_base(point, rule);
        let index = (point.eye_index / m) as u32;
        let reversed = [sobol_reversed_u32(index, 0), sobol_reversed_u32(index, 1), sobol_reversed_u32(index, 2), sobol_reversed_u32(index, 3)];
        // The cells in chunks, each step of a draw for the whole chunk before the next
        // ([`Draw`]): the reads of the cells' tables overlap. Folding the row guide into the
        // row step and the radiance read into the last one costs 15–25% of the render
        // (venice_sunset, 320×240, one thread: 7.2–8.1 s against 6.0–6.4 s).
        const CHUNK: usize = 32;
        let mut draws = [Draw::default(); CHUNK];
        let mut us = [[0.0f64; 4]; CHUNK];
        let mut found = [0usize; CHUNK];
        let mut radiance = [[0.0f32; 3]; CHUNK];
        for (chunk, cells) in t.cells.chunks(CHUNK).enumerate() {
            for (k, c) in cells.iter().enumerate() {
                // = OwenSobol::new(hash_combine(base, i)).point::<4>(index).
                us[k] = owen_point_from_reversed(&reversed, hash_combine(base, (chunk * CHUNK + k) as u32));
                found[k] = Draw::row_guess(t, c, us[k][0]);
            }
            for (k, c) in cells.iter().enumerate() {
                draws[k] = Draw::start(t, c, found[k], [us[k][0], us[k][1]]);
            }
            for (f, d) in found.iter_mut().zip(&draws[..cells.len()]) {
                *f = d.guess(t);
            }
            for (f, d) in found.iter_mut().zip(&draws[..cells.len()]) {
                *f = d.pixel(t, *f);
            }
            for (l, &f) in radiance.iter_mut().zip(&found[..cells.len()]) {
                *l = self.map.image.data[f];
            }
            for (k, c) in cells.iter().enumerate() {
                if let Some(s) = self.point_in_pixel(c, found[k], radiance[k], [us[k][2], us[k][3]]) {
                    out.push(s);
                }
            }
        }
        out
    }
    fn samples_per_evaluation(&self) -> usize {
        self.tables.iter().map(|t| t.cells.len()).max().unwrap_or(0)
    }
    fn describe(&self) -> String {
        let n = self.tables.iter().map(|t| t.cell_of_light.len()).max().unwrap_or(0);
        if self.tables.len() > 1 {
            format!("stratified by the cells of an interleaved rule, M = {}, N = {n}", self.tables.len())
        } else {
            format!("stratified by the cells of a rule, N = {n}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::{build, BuildParams, Method};
    use crate::image::RgbImage;
    use crate::sphere::{UpAxis, WorldFromEnv};

    fn map(w: usize) -> EnvMap {
        let h = w / 2;
        let mut data: Vec<[f32; 3]> = (0..w * h).map(|i| [0.2 + (i % 5) as f32, 0.3, 0.1 + (i % 3) as f32 * 0.5]).collect();
        data[w * h / 4 + w / 3] = [500.0, 400.0, 300.0];
        // A black pixel: never drawn.
        data[7] = [0.0; 3];
        EnvMap::new(RgbImage::from_data(w, h, data), Projection::LatLong)
    }

    fn uniform_sphere(u: f64, v: f64) -> Vec3 {
        let z = 1.0 - 2.0 * u;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let (s, c) = (2.0 * PI * v).sin_cos();
        Vec3::new(r * c, r * s, z)
    }

    /// Every cell's density integrates to 1 (Monte Carlo over the sphere, 4π E[p]), the
    /// weight of every draw is L / p with p the density at the drawn direction, each draw
    /// lies in its own cell, and the mean weight of a cell is its light's B_i.
    #[test]
    fn densities_integrate_to_one_and_weights_are_radiance_over_density() {
        for (method, rotate) in [(Method::Incremental, 0.0), (Method::Interleaved, 25.0), (Method::MedianCut, 0.0)] {
            let mut m = map(64);
            m.world_from_env = WorldFromEnv::new(UpAxis::Y, rotate);
            let rules = build(&m, &BuildParams { n: 12, m: 2, method, ..Default::default() }, None).unwrap().rules;
            let st = StratifiedLighting::new(&m, &rules).unwrap();
            let mut rng = Pcg32::new(5, 9);
            for (j, t) in st.tables.iter().enumerate() {
                for c in &t.cells {
                    let l = c.light as usize;
                    // ∫ p dω by uniform directions on the sphere; the density is at most
                    // max Y / M_i, so the relative error is bounded.
                    let n = 100_000;
                    let (mut sum, mut sum2) = (0.0, 0.0);
                    for _ in 0..n {
                        let v = 4.0 * PI * st.pdf(j, l, uniform_sphere(rng.next_f64(), rng.next_f64()));
                        sum += v;
                        sum2 += v * v;
                    }
                    let integral = sum / n as f64;
                    let se = ((sum2 / n as f64 - integral * integral).max(0.0) / n as f64).sqrt();
                    assert!((integral - 1.0).abs() < 5.0 * se + 1e-9, "{method:?} rule {j} light {l}: ∫ p = {integral} ± {se}");
                    // Exactly: Σ over the cell's pixels of p Ω = 1 (lat-long: p constant per pixel).
                    let exact: f64 = (t.start_end(c)).map(|k| {
                        let pix = t.entries[k].pixel as usize;
                        let (x, y) = (pix % 64, pix / 64);
                        st.pdf(j, l, m.pixel_direction(x, y).unwrap()) * m.pixel_solid_angle_sr(x, y)
                    }).sum();
                    assert!((exact - 1.0).abs() < 1e-9, "Σ p Ω = {exact}");
                    let draws = 4000;
                    let mut mean = 0.0;
                    for _ in 0..draws {
                        let s = st.sample_cell(t, c, [rng.next_f64(), rng.next_f64(), rng.next_f64(), rng.next_f64()]).unwrap();
                        let p = st.pdf(j, l, s.direction);
                        let lr = m.radiance(s.direction);
                        assert!(p > 0.0, "a draw lies outside its cell");
                        for ch in 0..3 {
                            assert!((s.weight_rgb[ch] * p - lr[ch] as f64).abs() <= 1e-9 * (lr[ch] as f64).max(1e-3), "W p = {} vs L = {}", s.weight_rgb[ch] * p, lr[ch]);
                        }
                        mean += s.weight_rgb[1] / draws as f64;
                    }
                    let b = rules.rules[j].lights[l].weight_rgb[1];
                    assert!((mean - b).abs() < 0.05 * b + 1e-12, "{method:?}: mean weight {mean} vs B = {b}");
                }
            }
        }
    }

    /// The staged draws of [`DirectLighting::samples`] (each step for a chunk of cells
    /// before the next) are the one-at-a-time draws of [`StratifiedLighting::sample_cell`],
    /// bit for bit, with more cells than one chunk holds, on a lat-long and a cross map.
    #[test]
    fn staged_draws_are_the_single_draws() {
        let cross = crate::envmap::convert(&map(64), Projection::HorizontalCross, 64).unwrap();
        for m in [map(64), cross] {
            let rules = build(&m, &BuildParams { n: 70, method: Method::Incremental, ..Default::default() }, None).unwrap().rules;
            let st = StratifiedLighting::new(&m, &rules).unwrap();
            let t = &st.tables[0];
            assert!(t.cells.len() > 64, "{} cells: fewer than two chunks", t.cells.len());
            for (pixel_index, eye_index, seed) in [(0u64, 0usize, 1u64), (12345, 3, 7), (u64::MAX - 5, 17, 1 << 40)] {
                let point = ShadingPoint { position: Vec3::new(0.0, 0.0, 0.0), normal: Vec3::new(0.0, 1.0, 0.0), pixel_index, eye_index, seed };
                let mut out = Vec::new();
                let staged = st.samples(&point, &mut Pcg32::new(1, 1), &mut out).to_vec();
                let base = scramble_base(&point, 0);
                let single: Vec<LightSample> = t
                    .cells
                    .iter()
                    .enumerate()
                    .filter_map(|(i, c)| st.sample_cell(t, c, crate::render::sampling::OwenSobol::new(hash_combine(base, i as u32)).point::<4>(eye_index as u32)))
                    .collect();
                assert_eq!(staged.len(), single.len());
                for (a, b) in staged.iter().zip(&single) {
                    assert_eq!((a.direction, a.weight_rgb), (b.direction, b.weight_rgb));
                }
            }
        }
    }

    /// The guided inversion is the binary search's, for every `u` of a fine grid and its
    /// neighbours, on distributions with zero-width gaps, one heavy entry and one entry.
    #[test]
    fn guided_inversion_is_the_binary_search() {
        for masses in [vec![1.0], vec![0.5, 0.5], vec![1e-9, 5.0, 1e-9, 1e-9, 3.0], vec![0.1; 37], (1..200).map(|i| ((i * 7919) % 13) as f64 + 0.01).collect::<Vec<_>>()] {
            let mut cdf = Vec::new();
            let mut run = 0.0;
            for m in &masses {
                run += m;
                cdf.push(run);
            }
            let total = run;
            let guide = guide_table(cdf.len(), |i| cdf[i], total);
            for i in 0..=4000 {
                for u in [i as f64 / 4000.0, (i as f64 / 4000.0 - 1e-12).max(0.0), (i as f64 / 4000.0 + 1e-12).min(0.999_999_999)] {
                    let u = u.min(0.999_999_999_999);
                    let want = cdf.partition_point(|&c| c <= u * total).min(cdf.len() - 1);
                    assert_eq!(invert(cdf.len(), |k| cdf[k], |j| guide[j], total, u), want, "{masses:?} u {u}");
                }
            }
        }
    }

    /// `turned` gives `sin_cos` of the sum to 1e-15 (a few ulps), on both sides of its switch.
    #[test]
    fn turned_is_the_sine_and_cosine_of_the_sum() {
        for w in [8usize, 63, 64, 65, 1024, 8192] {
            for x in [0, 1, w / 3, w / 2, w - 1] {
                let phi0 = 2.0 * PI * x as f64 / w as f64;
                for u in [0.0, 1e-9, 0.25, 0.5, 0.999_999] {
                    let delta = 2.0 * PI * u / w as f64;
                    let (s, c) = turned(phi0.sin_cos(), delta);
                    let (ws, wc) = (phi0 + delta).sin_cos();
                    assert!((s - ws).abs() < 1e-15 && (c - wc).abs() < 1e-15, "w {w} x {x} u {u}: {s} {c} vs {ws} {wc}");
                }
            }
        }
    }

    impl CellTable {
        fn start_end(&self, c: &Cell) -> std::ops::Range<usize> {
            c.start as usize..c.end as usize
        }
    }
}
