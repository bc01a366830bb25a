//! The compact regions of a budgeted rule: the heaviest-and-most-compact cells of the map
//! without its emitters.
//!
//! The rest is divided into `M = F·R` cells of nearly equal energy — by the incremental scheme
//! ([`crate::construct::build`], Kollig & Keller §3: centroidal Voronoi cells, their sites
//! placed on a halving of the map, [`COARSE_LIT_PIXELS_PER_CELL`], the cells integrated on the
//! map itself, [`voronoi_owners`]) or by median
//! cut (rectangles, [`CellMethod::MedianCut`]) — and each cell `C` is scored by `‖Σ_{p∈C} ‖L_p‖ dω_p x_p‖` — its energy times the
//! mean resultant length of its directions (1 for a point, 0 for a uniform sphere). With
//! equal energies the score ranks cells by compactness, that is by brightness: the lamps,
//! windows and bright sky patches whose shadows a viewer sees. The `R` best become lights at
//! their exact centroids with their exact energy; the others stay in the residual.
//! `F = 1` gives all the energy to lights (K Kollig–Keller lights, no residual); larger `F`
//! gives fewer, more compact lights and more residual (docs/RESULTS.md, "Budgeted rules").

use super::CellMethod;
use crate::construct::emitters::{largest_angle_rad, Emitter};
use crate::construct::kollig_keller::steering_levels::halve;
use crate::construct::partition::{pixel_owners, NO_OWNER};
use rayon::prelude::*;
use crate::construct::{build, BuildParams, Method, Norm};
use crate::envmap::{EnvMap, PixelGeometry};
use crate::error::Result;
use crate::sphere::{angle_between, Vec3};

/// The `r` best cells of `rest` out of `f·r` (at most its lit pixels) as emitters (their
/// pixels, centroid, energy, solid angle, and as radius the largest angle from the centroid
/// to one of their pixel centres), best first; and the number of cells built. None when
/// `rest` is black.
pub fn compact_regions(rest: &EnvMap, r: usize, f: usize, cells: CellMethod, norm: Norm) -> Result<(Vec<Emitter>, usize)> {
    let (w, h) = (rest.width(), rest.height());
    let geo = PixelGeometry::new(rest);
    let lit: usize = (0..h).into_par_iter().map(|y| (0..w).filter(|&x| norm.of_pixel(rest.image.data[y * w + x], geo.solid_angle_sr(x, y)) > 0.0).count()).sum();
    let m = r.saturating_mul(f).min(lit);
    if m == 0 {
        return Ok((Vec::new(), 0));
    }
    let method = match cells {
        CellMethod::Incremental => Method::Incremental,
        CellMethod::MedianCut => Method::MedianCut,
    };
    let params = BuildParams { method, n: m, norm, threads: None, ..Default::default() };
    let owners = match cells {
        CellMethod::Incremental => {
            // The sites come from the coarsest halving that keeps enough lit pixels per cell;
            // the cells themselves are the sites' Voronoi cells on the map, pixel by pixel.
            let levels = halvings(rest, m, norm);
            let built = build(levels.last().unwrap_or(rest), &params, None)?;
            let sites: Vec<Vec3> = built.rules.rules[0].lights.iter().map(|l| l.direction).collect();
            voronoi_owners(rest, &sites)
        }
        CellMethod::MedianCut => pixel_owners(rest, &build(rest, &params, None)?.rules, 0)?,
    };
    let (mut cells, first) = cells_of(rest, &owners, m, norm);
    let mut order: Vec<usize> = (0..m).filter(|&i| cells[i].mass > 0.0 && first[i].length() > 0.0).collect();
    order.sort_by(|&a, &b| first[b].length().total_cmp(&first[a].length()).then(a.cmp(&b)));
    order.truncate(r);
    let chosen: Vec<(Emitter, Vec3)> = order.into_iter().map(|i| (std::mem::take(&mut cells[i]), first[i])).collect();
    Ok((chosen.into_par_iter().map(|(c, f)| finish(rest, c, f)).collect(), m))
}

/// The incremental cells' sites are placed on a 2×2 halving of the map
/// ([`crate::construct::kollig_keller::steering_levels`]: each block's energy exact) with at
/// least this many lit pixels per cell. The budget's 16 or so cells are hundreds of pixels
/// wide even on a 256×128 halving of a 1024×512 map, so the sites barely move on the map
/// itself (their cells are integrated there, exactly, [`voronoi_owners`]), at a
/// sixteenth of the cost (docs/RESULTS.md, "Budgeted rules": build speed and the quality
/// measure with and without).
pub const COARSE_LIT_PIXELS_PER_CELL: usize = 1024;

/// The halvings of `map`, finest first, down to the coarsest with at least
/// [`COARSE_LIT_PIXELS_PER_CELL`] lit pixels per cell of `m` (none for a map that is not
/// lat-long with even sides).
fn halvings(map: &EnvMap, m: usize, norm: Norm) -> Vec<EnvMap> {
    let lit = |level: &EnvMap| level.image.data.par_iter().filter(|p| norm.of_f32(**p) > 0.0).count();
    let mut out: Vec<EnvMap> = Vec::new();
    while let Some(next) = halve(out.last().unwrap_or(map)).filter(|l| lit(l) >= COARSE_LIT_PIXELS_PER_CELL.saturating_mul(m)) {
        out.push(next);
    }
    out
}

/// Side of the square blocks of pixels [`voronoi_owners`] decides at once.
const OWNER_BLOCK: usize = 8;

/// Each pixel of `map` given to its nearest site (largest `x · s`; the lowest index on a
/// tie): the sites' spherical Voronoi cells, exact per pixel centre, as
/// [`crate::construct::partition::pixel_owners`] gives them for a Voronoi rule. Pixels
/// without a direction get [`NO_OWNER`].
///
/// Decided by blocks of [`OWNER_BLOCK`]² pixels: with `c` the block's mean direction, `r`
/// the largest angle from `c` to one of its pixels and `a_i` the angle from `c` to site `i`,
/// only the sites with `a_i ≤ min a + 2r` can be nearest to a pixel of the block (the
/// triangle inequality: a pixel is within `min a + r` of the nearest site to `c` and farther
/// than `a_j − r` from site `j`); a block with one such site is wholly its, the others are
/// decided pixel by pixel among those sites. Parallel over bands of rows; the result does
/// not depend on the threads. Tested against the brute-force argmax (`tests/budget.rs`).
pub fn voronoi_owners(map: &EnvMap, sites: &[Vec3]) -> Vec<u32> {
    let (w, h) = (map.width(), map.height());
    let geo = PixelGeometry::new(map);
    let mut owners = vec![NO_OWNER; w * h];
    if sites.is_empty() || w == 0 {
        return owners;
    }
    // Angles are compared with this slack, far above acos's rounding near 0 and π.
    const SLACK_RAD: f64 = 1e-6;
    owners.par_chunks_mut(w * OWNER_BLOCK).enumerate().for_each(|(band, out)| {
        let y0 = band * OWNER_BLOCK;
        let rows = out.len() / w;
        let mut dirs: Vec<Option<Vec3>> = Vec::with_capacity(OWNER_BLOCK * OWNER_BLOCK);
        let mut near: Vec<usize> = Vec::with_capacity(sites.len());
        for x0 in (0..w).step_by(OWNER_BLOCK) {
            let cols = OWNER_BLOCK.min(w - x0);
            dirs.clear();
            let mut sum = Vec3::ZERO;
            for dy in 0..rows {
                for dx in 0..cols {
                    let d = geo.direction(x0 + dx, y0 + dy);
                    if let Some(d) = d {
                        sum += d;
                    }
                    dirs.push(d);
                }
            }
            let Some(c) = sum.try_normalized() else {
                // Directions that cancel (or none): every pixel on its own.
                near.clear();
                near.extend(0..sites.len());
                assign(out, w, x0, cols, &dirs, sites, &near);
                continue;
            };
            let r = dirs.iter().flatten().map(|&d| c.dot(d)).fold(1.0, f64::min).clamp(-1.0, 1.0).acos();
            let angles: Vec<f64> = sites.iter().map(|&s| angle_between(c, s)).collect();
            let closest = angles.iter().copied().fold(f64::INFINITY, f64::min);
            near.clear();
            near.extend((0..sites.len()).filter(|&i| angles[i] <= closest + 2.0 * r + SLACK_RAD));
            assign(out, w, x0, cols, &dirs, sites, &near);
        }
    });
    owners
}

/// The owners of one block (`dirs` row-major, `cols` wide) among the sites `near` (in
/// index order).
fn assign(out: &mut [u32], w: usize, x0: usize, cols: usize, dirs: &[Option<Vec3>], sites: &[Vec3], near: &[usize]) {
    for (j, d) in dirs.iter().enumerate() {
        let Some(d) = d else { continue };
        let owner = if let [only] = near {
            *only
        } else {
            let (mut best, mut best_dot) = (near[0], f64::NEG_INFINITY);
            for &i in near {
                let dot = d.dot(sites[i]);
                if dot > best_dot {
                    (best, best_dot) = (i, dot);
                }
            }
            best
        };
        out[(j / cols) * w + x0 + j % cols] = owner as u32;
    }
}


/// The `m` cells of `map` given each pixel's owner (`owners[y·W + x] < m` or [`NO_OWNER`]) as
/// emitters without direction and radius (see [`finish`]), with their first moments
/// `Σ ‖L‖ dω x`. Black pixels stay out of every cell: they light nothing (and a budget's
/// emitters own theirs).
pub(crate) fn cells_of(map: &EnvMap, owners: &[u32], m: usize, norm: Norm) -> (Vec<Emitter>, Vec<Vec3>) {
    let (w, h) = (map.width(), map.height());
    let geo = PixelGeometry::new(map);
    // Bands of rows in parallel, summed in band order: the sums do not depend on the threads.
    let bands: Vec<(Vec<Emitter>, Vec<Vec3>)> = (0..h.div_ceil(CELL_BAND_ROWS))
        .into_par_iter()
        .map(|band| {
            let mut cells: Vec<Emitter> = (0..m).map(|_| Emitter::default()).collect();
            let mut first = vec![Vec3::ZERO; m];
            for y in band * CELL_BAND_ROWS..((band + 1) * CELL_BAND_ROWS).min(h) {
                for x in 0..w {
                    let o = owners[y * w + x];
                    if o == NO_OWNER || map.image.data[y * w + x] == [0.0; 3] {
                        continue;
                    }
                    let Some(d) = geo.direction(x, y) else { continue };
                    let a = geo.solid_angle_sr(x, y);
                    let rgb = map.image.data[y * w + x];
                    let c = &mut cells[o as usize];
                    let mass = norm.of_pixel(rgb, a);
                    for k in 0..3 {
                        c.energy_rgb[k] += a * rgb[k] as f64;
                    }
                    c.mass += mass;
                    c.solid_angle_sr += a;
                    c.lit_pixels += (mass > 0.0) as u64;
                    first[o as usize] += d * mass;
                    let (yy, xx) = (y as u32, x as u32);
                    match c.runs.last_mut() {
                        Some(run) if run[0] == yy && run[2] == xx => run[2] = xx + 1,
                        _ => c.runs.push([yy, xx, xx + 1]),
                    }
                }
            }
            (cells, first)
        })
        .collect();
    let mut cells: Vec<Emitter> = (0..m).map(|_| Emitter::default()).collect();
    let mut first = vec![Vec3::ZERO; m];
    for (band_cells, band_first) in bands {
        for ((c, b), (f, bf)) in cells.iter_mut().zip(band_cells).zip(first.iter_mut().zip(band_first)) {
            for k in 0..3 {
                c.energy_rgb[k] += b.energy_rgb[k];
            }
            c.mass += b.mass;
            c.solid_angle_sr += b.solid_angle_sr;
            c.lit_pixels += b.lit_pixels;
            c.runs.extend(b.runs);
            *f += bf;
        }
    }
    (cells, first)
}

/// Rows per band of [`cells_of`].
const CELL_BAND_ROWS: usize = 16;

/// `c` as a light: its direction the normalized first moment `first`, its radius the largest
/// angle from it to one of its pixel centres.
pub(crate) fn finish(map: &EnvMap, mut c: Emitter, first: Vec3) -> Emitter {
    c.direction = first.normalized();
    let geo = PixelGeometry::new(map);
    c.radius_deg = largest_angle_rad(&geo, c.direction, &c.runs).to_degrees();
    c
}
