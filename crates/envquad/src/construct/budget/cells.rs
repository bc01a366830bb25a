//! The compact regions of a budgeted rule: the heaviest-and-most-compact cells of the map
//! without its emitters.
//!
//! The rest is divided into `M = F·R` cells of nearly equal energy — by the incremental scheme
//! ([`crate::construct::build`], Kollig & Keller §3: centroidal Voronoi cells) or by median
//! cut (rectangles, [`CellMethod::MedianCut`]) — and each cell `C` is scored by `‖Σ_{p∈C} ‖L_p‖ dω_p x_p‖` — its energy times the
//! mean resultant length of its directions (1 for a point, 0 for a uniform sphere). With
//! equal energies the score ranks cells by compactness, that is by brightness: the lamps,
//! windows and bright sky patches whose shadows a viewer sees. The `R` best become lights at
//! their exact centroids with their exact energy; the others stay in the residual.
//! `F = 1` gives all the energy to lights (K Kollig–Keller lights, no residual); larger `F`
//! gives fewer, more compact lights and more residual (docs/RESULTS.md, "Budgeted rules").

use super::CellMethod;
use crate::construct::emitters::Emitter;
use crate::construct::partition::{pixel_owners, NO_OWNER};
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
    let lit = (0..w * h).filter(|&i| norm.of_pixel(rest.image.data[i], geo.solid_angle_sr(i % w, i / w)) > 0.0).count();
    let m = r.saturating_mul(f).min(lit);
    if m == 0 {
        return Ok((Vec::new(), 0));
    }
    let method = match cells {
        CellMethod::Incremental => Method::Incremental,
        CellMethod::MedianCut => Method::MedianCut,
    };
    let params = BuildParams { method, n: m, norm, threads: None, ..Default::default() };
    let built = build(rest, &params, None)?;
    let owners = pixel_owners(rest, &built.rules, 0)?;
    let (mut cells, first) = cells_of(rest, &owners, m, norm);
    let mut order: Vec<usize> = (0..m).filter(|&i| cells[i].mass > 0.0 && first[i].length() > 0.0).collect();
    order.sort_by(|&a, &b| first[b].length().total_cmp(&first[a].length()).then(a.cmp(&b)));
    order.truncate(r);
    Ok((order.into_iter().map(|i| finish(rest, std::mem::take(&mut cells[i]), first[i])).collect(), m))
}


/// The `m` cells of `map` given each pixel's owner (`owners[y·W + x] < m` or [`NO_OWNER`]) as
/// emitters without direction and radius (see [`finish`]), with their first moments
/// `Σ ‖L‖ dω x`. Black pixels stay out of every cell: they light nothing (and a budget's
/// emitters own theirs).
pub(crate) fn cells_of(map: &EnvMap, owners: &[u32], m: usize, norm: Norm) -> (Vec<Emitter>, Vec<Vec3>) {
    let (w, h) = (map.width(), map.height());
    let geo = PixelGeometry::new(map);
    let mut cells: Vec<Emitter> = (0..m).map(|_| Emitter::default()).collect();
    let mut first = vec![Vec3::ZERO; m];
    for y in 0..h {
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
}

/// `c` as a light: its direction the normalized first moment `first`, its radius the largest
/// angle from it to one of its pixel centres.
pub(crate) fn finish(map: &EnvMap, mut c: Emitter, first: Vec3) -> Emitter {
    c.direction = first.normalized();
    let geo = PixelGeometry::new(map);
    let mut radius = 0.0f64;
    for &[y, x0, x1] in &c.runs {
        for x in x0..x1 {
            if let Some(d) = geo.direction(x as usize, y as usize) {
                radius = radius.max(angle_between(c.direction, d));
            }
        }
    }
    c.radius_deg = radius.to_degrees();
    c
}
