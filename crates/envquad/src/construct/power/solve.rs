//! Offsets ψ that give every power cell a prescribed mass: semi-discrete optimal transport
//! from the map's `‖L‖ dω` to `N` sites.
//!
//! The cell masses `μ_i(ψ)` are the gradient of the convex Kantorovich dual
//! `Φ(ψ) = ∫ max_i (x·ω_i + ψ_i) dμ(x) − Σ ν_i ψ_i`, whose minimum has `μ_i = ν_i`.
//! Newton's method on it (Kitagawa, Mérigot & Thibert 2019, Algorithm 1; Lévy 2015, "A
//! numerical algorithm for L2 semi-discrete optimal transport in 3D", ESAIM M2AN): the
//! Jacobian `∂μ/∂ψ` is the graph Laplacian of the boundary weights `W_ij` (the mass per unit
//! of power gap along each i–j boundary). On pixels `μ` is piecewise constant, so `W` is
//! the finite difference over a band of a few pixels ([`super::diagram::PowerCells::boundary`]).
//! Each step solves `J δ = ν − μ` by conjugate gradients (J is symmetric positive
//! semi-definite, its null space the constants) and is damped as KMT's: the step is halved
//! until no cell falls below `ε = ½ min(min_i μ_i(ψ⁰), min_i ν_i)` (so every cell keeps
//! positive mass) and `‖μ − ν‖` drops by at least the factor `1 − τ/2`.
//!
//! **Targets that can always be met** ([`equal_share`], water-filling): a pixel heavier than
//! the equal share cannot be split, so the cell that holds it must get at least its mass.
//! Pixels heavier than the share are taken out one by one, heaviest first, and the share
//! recomputed over the other cells, `ν = (R − Σ_heavy m_p) / (K − #heavy)`. A cell whose heaviest pixel exceeds `ν`
//! then has target exactly that pixel's mass, every other cell `ν`; the targets sum to `R`
//! once each heavy pixel has a cell of its own.
//!
//! **Stopping rule at pixel granularity**: the masses are piecewise constant in ψ, jumping
//! by one pixel's mass when a boundary crosses a pixel centre, so a cell can only be matched
//! to within about half the mass of the heaviest pixel on its boundary. Cell `i` is matched
//! when `|μ_i − ν_i| ≤ max(tol_rel · ν_i, min(½ g_i, 5% ν_i))`, with `g_i` the heaviest pixel
//! (lighter than `ν`) within the band of its boundary ([`PowerCells::boundary_pixel_mass`]);
//! the line search measures only the error beyond that allowance.
//!
//! **Empty cells**: KMT's method needs every cell non-empty at the start. A site whose cell
//! is empty gets its offset raised just enough to win the pixel under it (its own centroid's
//! pixel after a Lloyd move), before the first step.

use crate::construct::power::diagram::{power_cells, PowerCells, PowerSites};
use crate::construct::voronoi::pyramid::{Moments, PixelField};
use crate::sphere::Vec3;

/// How a solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Newton steps taken.
    pub steps: usize,
    /// Power diagrams computed.
    pub evaluations: usize,
    /// `max_i |μ_i − ν_i| / ν_i` at the end.
    pub max_rel_error: f64,
    /// True when every cell is matched (see the module doc's stopping rule).
    pub converged: bool,
    /// Cells with no mass at the end.
    pub empty_cells: usize,
}

/// Halvings of the Newton step before the solve gives up (on pixels the masses are piecewise
/// constant: below about a pixel's worth of mass no step helps).
const MAX_HALVINGS: usize = 10;

/// The pixel-granularity allowance is at most this fraction of the target, so a matched
/// cell stays within 5% of its target however heavy its boundary pixels (the balanced
/// rules' bound is 10%).
pub const GRANULARITY_CAP: f64 = 0.05;

/// Attempts at giving every empty cell the pixel under its site.
const MAX_REPAIRS: usize = 4;

/// The water-filled equal share `ν` of `k` cells on `field` (module doc): pixels heavier than
/// the share are taken out heaviest first and the share recomputed over the other cells.
/// `k = 0` or no mass gives 0.
pub fn equal_share(field: &PixelField, k: usize) -> f64 {
    let map = field.map();
    let norm = field.norm();
    let (w, h) = (map.width(), map.height());
    let mut masses: Vec<f64> = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let m = norm.of_pixel(map.image.data[y * w + x], field.solid_angle_sr(x, y));
            if m > 0.0 {
                masses.push(m);
            }
        }
    }
    water_fill(&mut masses, field.total.mass, k)
}

/// [`equal_share`] on the pixel masses given (reordered), of total `total`.
pub fn water_fill(masses: &mut [f64], total: f64, k: usize) -> f64 {
    if k == 0 || total <= 0.0 {
        return 0.0;
    }
    let top = k.min(masses.len());
    if top < masses.len() {
        masses.select_nth_unstable_by(top, |a, b| b.total_cmp(a));
    }
    let heads = &mut masses[..top];
    heads.sort_unstable_by(|a, b| b.total_cmp(a));
    let mut rest = total;
    for (used, &m) in heads.iter().enumerate() {
        let share = rest / (k - used) as f64;
        if m <= share {
            return share;
        }
        rest -= m;
    }
    if top < k {
        rest.max(0.0) / (k - top) as f64
    } else {
        0.0
    }
}

/// Cell `c`'s target under share `nu`: the share. Pixels heavier than it are the caller's
/// to take out first (the balanced method makes them single-pixel cells), so every target
/// is reachable; a per-cell target that followed the heaviest pixel would jump as pixels
/// change cells and break the line search.
#[inline]
fn target_of(_c: &Moments, nu: f64) -> f64 {
    nu
}

/// `([‖(|μ − ν| − tol)₊‖₂, ‖μ − ν‖₂], max_i |μ_i − ν_i|/ν_i, min_i μ_i, all matched, empty cells)`.
fn errors(pc: &PowerCells, nu: f64, tol_rel: f64) -> ([f64; 2], f64, f64, bool, usize) {
    let (mut sq, mut full, mut rel, mut mn, mut ok, mut empty) = (0.0f64, 0.0f64, 0.0f64, f64::INFINITY, true, 0usize);
    for (i, c) in pc.cells.iter().enumerate() {
        let t = target_of(c, nu);
        let e = (c.mass - t).abs();
        let g = pc.boundary_pixel_mass.get(i).copied().unwrap_or(0.0);
        let g = if g > nu { 0.0 } else { g };
        let tol = (tol_rel * t).max((0.5 * g).min(GRANULARITY_CAP * t));
        // The line search's norm counts only what is reachable: the error beyond the cell's
        // tolerance (a dead zone), so steps are not spent on pixel granularity.
        let excess = (e - tol).max(0.0);
        sq += excess * excess;
        full += e * e;
        rel = rel.max(e / t);
        mn = mn.min(c.mass);
        empty += (c.mass <= 0.0) as usize;
        ok &= e <= tol;
    }
    ([sq.sqrt(), full.sqrt()], rel, mn, ok, empty)
}

/// The dual objective `Φ(ψ) = Σ_p m_p max_i (x_p·ω_i + ψ_i) − Σ_i ν ψ_i` at the cells `pc`
/// of `psi` (module doc): convex and piecewise linear in ψ, its gradient `μ − ν`. Over the
/// pixels it is `Σ_i (M_i·ω_i + ψ_i (μ_i − ν))`, with `M_i = Σ_{p∈Ω_i} m_p x_p` the cell's
/// `mass_dir`.
fn dual(pc: &PowerCells, directions: &[Vec3], psi: &[f64], nu: f64) -> f64 {
    pc.cells.iter().zip(directions).zip(psi).map(|((c, d), &o)| c.mass_dir.dot(*d) + o * (c.mass - nu)).sum()
}

/// Cells with fewer lit pixels than this are granular (see [`granular`]).
const GRANULAR_PIXELS: u64 = 16;

/// True when cell `i`'s mass moves in steps too coarse to match it to the pixel allowance's
/// cap: a pixel near its boundary heavier than [`GRANULARITY_CAP`] of the share, or fewer
/// than [`GRANULAR_PIXELS`] lit pixels.
fn granular(pc: &PowerCells, i: usize, share: f64) -> bool {
    pc.boundary_pixel_mass.get(i).is_some_and(|&g| g > GRANULARITY_CAP * share) || pc.cells[i].lit_pixels < GRANULAR_PIXELS
}

/// Raises the offset of every empty cell just enough that its site wins the pixel under it.
/// Returns whether anything changed.
fn repair_empty(field: &PixelField, directions: &[Vec3], offsets: &mut [f64], pc: &PowerCells) -> bool {
    let mut changed = false;
    for i in 0..directions.len() {
        if pc.cells[i].mass > 0.0 {
            continue;
        }
        let (x, y) = field.map().pixel_of_direction(directions[i]);
        let Some(d) = field.direction(x, y) else { continue };
        let best = (0..directions.len()).filter(|&j| j != i).map(|j| d.dot(directions[j]) + offsets[j]).fold(f64::NEG_INFINITY, f64::max);
        let need = best - d.dot(directions[i]);
        if need.is_finite() {
            offsets[i] = need + 1e-9 * (1.0 + need.abs());
            changed = true;
        }
    }
    changed
}

/// Finds offsets so that every cell's mass is its target under the equal share `share`
/// (normally [`equal_share`]; module doc) to `tol_rel` relative or pixel granularity, from
/// the given `offsets` (updated in place, so a caller can warm-start), in at most
/// `max_steps` Newton steps, with boundary band `band` (power-gap units). Returns the cells
/// at the final offsets.
#[allow(clippy::too_many_arguments)]
pub fn solve_offsets(field: &PixelField, directions: &[Vec3], offsets: &mut [f64], share: f64, tol_rel: f64, max_steps: usize, band: f64, band_rad: f64) -> (PowerCells, SolveReport) {
    solve_offsets_halving(field, directions, offsets, share, tol_rel, max_steps, band, band_rad, MAX_HALVINGS)
}

/// [`solve_offsets`] with at most `max_halvings` halvings of each step (a Lloyd round needs
/// only approximate offsets: its sites move next, and a line search that runs out at pixel
/// granularity costs a power diagram per halving).
#[allow(clippy::too_many_arguments)]
pub fn solve_offsets_halving(field: &PixelField, directions: &[Vec3], offsets: &mut [f64], share: f64, tol_rel: f64, max_steps: usize, band: f64, band_rad: f64, max_halvings: usize) -> (PowerCells, SolveReport) {
    let n = directions.len();
    let mut rep = SolveReport::default();
    let eval = |psi: &[f64], rep: &mut SolveReport| {
        rep.evaluations += 1;
        power_cells(field, PowerSites { directions, offsets: psi }, band, band_rad)
    };
    let mut pc = eval(offsets, &mut rep);
    for _ in 0..MAX_REPAIRS {
        if max_steps == 0 || !pc.cells.iter().any(|c| c.mass <= 0.0) || !repair_empty(field, directions, offsets, &pc) {
            break;
        }
        pc = eval(offsets, &mut rep);
    }
    let (mut norm, mut rel, mn0, mut ok, mut empty) = errors(&pc, share, tol_rel);
    // KMT's ε: cells that have mass keep at least half of the smallest (or of the share).
    let positive_min = pc.cells.iter().map(|c| c.mass).filter(|&m| m > 0.0).fold(f64::INFINITY, f64::min);
    let floor = 0.5 * (if mn0 > 0.0 { mn0 } else { positive_min }).min(share);
    let floor = if floor.is_finite() { floor } else { 0.0 };
    // Cells of a few heavy pixels (a sun's halo) can only be matched to a pixel: a step that
    // flips one of their pixels may empty them however small it is. The line search guards
    // the other cells; an emptied granular cell gets the pixel under its site back.
    let had_mass: Vec<bool> = pc.cells.iter().enumerate().map(|(i, c)| c.mass > 0.0 && !granular(&pc, i, share)).collect();
    let kept = |tc: &PowerCells| tc.cells.iter().zip(&had_mass).all(|(t, &h)| !h || t.mass >= floor);
    while !ok && rep.steps < max_steps && n > 1 {
        let rhs: Vec<f64> = pc.cells.iter().enumerate().map(|(i, c)| {
            let r = target_of(c, share) - c.mass;
            // A granular cell within a pixel of its target is left alone.
            if granular(&pc, i, share) && r.abs() <= pc.boundary_pixel_mass.get(i).copied().unwrap_or(0.0) { 0.0 } else { r }
        }).collect();
        let delta = solve_laplacian(n, &pc.boundary, &rhs);
        // Armijo on the dual Φ: the Newton direction is one of descent (J is positive
        // semi-definite, ∇Φ·δ = −(ν−μ)ᵀ J⁻¹ (ν−μ) < 0), and Φ, unlike the piecewise-constant
        // masses, decreases for every small enough step, so the line search always ends
        // with progress. The mass error need not fall at every step, only Φ.
        let phi = dual(&pc, directions, offsets, share);
        let slope: f64 = rhs.iter().zip(&delta).map(|(r, d)| -r * d).sum();
        let mut tau = 1.0;
        let mut accepted = None;
        let mut fallback = None;
        for _ in 0..=max_halvings {
            let trial: Vec<f64> = offsets.iter().zip(&delta).map(|(p, d)| p + tau * d).collect();
            let tc = eval(&trial, &mut rep);
            let (tn, trel, _, tok, tempty) = errors(&tc, share, tol_rel);
            // KMT's decrease, on either the error beyond the allowance or the whole error;
            // failing that at every step length, the longest step with Armijo's sufficient
            // decrease of Φ (no cell that had mass emptied).
            let decrease = tn[0] <= (1.0 - 0.5 * tau) * norm[0] || tn[1] <= (1.0 - 0.5 * tau) * norm[1];
            if kept(&tc) && decrease {
                accepted = Some((trial, tc, tn, trel, tok, tempty));
                break;
            }
            if fallback.is_none() && slope < 0.0 && dual(&tc, directions, &trial, share) <= phi + 1e-4 * tau * slope && tc.cells.iter().zip(&had_mass).all(|(t, &h)| !h || t.mass > 0.0) {
                fallback = Some((trial, tc, tn, trel, tok, tempty));
            }
            tau *= 0.5;
        }
        let Some((trial, mut tc, mut tn, mut trel, mut tok, mut tempty)) = accepted.or(fallback) else { break };
        offsets.copy_from_slice(&trial);
        if tempty > 0 && repair_empty(field, directions, offsets, &tc) {
            tc = eval(offsets, &mut rep);
            (tn, trel, _, tok, tempty) = errors(&tc, share, tol_rel);
        }
        pc = tc;
        (norm, rel, ok, empty) = (tn, trel, tok, tempty);
        rep.steps += 1;
    }
    rep.max_rel_error = rel;
    rep.converged = ok;
    rep.empty_cells = empty;
    (pc, rep)
}

/// Solves `L δ = rhs` for the graph Laplacian `L` of the weights `(i, j, W_ij)` by conjugate
/// gradients, with `δ` of mean 0 (the constants are L's null space). A cell with no boundary
/// weight (no pixel near its boundary, e.g. an empty cell) gets a diagonal floor of a
/// thousandth of the mean diagonal, so its step is large but finite (the damping tames it).
pub(crate) fn solve_laplacian(n: usize, w: &[(u32, u32, f64)], rhs: &[f64]) -> Vec<f64> {
    let mut diag = vec![0.0f64; n];
    for &(i, j, v) in w {
        diag[i as usize] += v;
        diag[j as usize] += v;
    }
    let mean_diag = diag.iter().sum::<f64>() / n as f64;
    let floor = if mean_diag > 0.0 { 1e3 * mean_diag } else { 1.0 };
    // Rows without weight: a floor; rows with weight: a tiny shift that makes L definite
    // without moving the solution by more than ~1e-9 relative.
    let shift: Vec<f64> = diag.iter().map(|&d| if d > 0.0 { 1e-9 * d } else { floor }).collect();
    let apply = |x: &[f64], y: &mut [f64]| {
        for i in 0..n {
            y[i] = (diag[i] + shift[i]) * x[i];
        }
        for &(i, j, v) in w {
            let (i, j) = (i as usize, j as usize);
            y[i] -= v * x[j];
            y[j] -= v * x[i];
        }
    };
    let mean = rhs.iter().sum::<f64>() / n as f64;
    let b: Vec<f64> = rhs.iter().map(|r| r - mean).collect();
    let precond: Vec<f64> = (0..n).map(|i| 1.0 / (diag[i] + shift[i])).collect();
    let mut x = vec![0.0; n];
    let mut r = b.clone();
    let mut z: Vec<f64> = r.iter().zip(&precond).map(|(r, p)| r * p).collect();
    let mut p = z.clone();
    let mut ap = vec![0.0; n];
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    for _ in 0..(4 * n).max(50) {
        if r.iter().map(|v| v * v).sum::<f64>().sqrt() <= 1e-8 * b_norm {
            break;
        }
        apply(&p, &mut ap);
        let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
        if pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
            z[i] = r[i] * precond[i];
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    x.iter().map(|v| v - mx).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a path graph 0–1–2 with unit weights, L δ = (1, 0, −1) has δ = (1, 0, −1).
    #[test]
    fn laplacian_solve_on_a_path() {
        let d = solve_laplacian(3, &[(0, 1, 1.0), (1, 2, 1.0)], &[1.0, 0.0, -1.0]);
        for (a, b) in d.iter().zip([1.0, 0.0, -1.0]) {
            assert!((a - b).abs() < 1e-6, "{d:?}");
        }
    }
}
