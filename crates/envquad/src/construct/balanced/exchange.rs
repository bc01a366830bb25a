//! Pixel-exact exchange of boundary pixels between power cells, after the Newton solve
//! stalls at pixel granularity (cells of a few heavy pixels near a sun's halo or a lamp).
//!
//! The masses are piecewise constant in the offsets ψ, so Newton's linear model cannot say
//! which single pixels to hand over. Here the model is exact instead: one traversal lists
//! every lit pixel near a boundary with the power values of every site within a band `H` of
//! its winner ([`band_pixels`]); while every offset moves by less than `H/2` a pixel not
//! listed keeps its cell and a listed one goes to the largest listed value plus its site's
//! offset change, so the cells' masses are exact functions of the changes `δ`.
//!
//! On that model, a Gauss–Seidel sweep over the cells furthest from the share `ν`: for cell
//! `i` the breakpoints of `δ_i` at which a listed pixel enters or leaves cell `i` (the other
//! offsets held) are sorted, and `δ_i` is set between the two breakpoints that minimize
//! `Σ_c (μ_c − ν)²` — a pixel-exact line search along `ψ_i`, each crossing one pixel moving
//! between cell `i` and its neighbour (the discrete exchange of Balzer, Schlömer & Deussen
//! 2009, "Capacity-constrained point distributions", done through the offsets so that the
//! cells stay a power diagram). Sweeps repeat until no move helps; then the diagram at
//! `ψ + δ` is computed on the map (the authority for the rule) and kept when its largest
//! error `max_c |μ_c − ν|` is no worse and `Σ (μ_c − ν)²` smaller; the model is re-centred
//! there, [`EXCHANGE_ROUNDS`] times at most.

use crate::construct::power::{band_pixels, power_cells, PowerCells, PowerSites};
use crate::construct::voronoi::pyramid::PixelField;
use crate::sphere::Vec3;

/// The model's band `H`, in units of the Jacobian's widest band `h` (see
/// `super::band`): offsets move by less than `H/2`.
pub const EXCHANGE_BAND_FACTOR: f64 = 1.0;

/// Model re-centrings (each one traversal for the band and one for the cells) at most.
pub const EXCHANGE_ROUNDS: usize = 4;

/// Gauss–Seidel sweeps over the unequal cells per model at most.
const SWEEPS: usize = 20;

/// Cells within this fraction of the share are left alone.
const EXCHANGE_TOLERANCE: f64 = super::BALANCE_TOLERANCE;

/// `(max_c |μ_c − ν|, Σ_c (μ_c − ν)²)`.
fn errors(masses: impl Iterator<Item = f64>, nu: f64) -> (f64, f64) {
    masses.fold((0.0, 0.0), |(mx, sq), m| (f64::max(mx, (m - nu).abs()), sq + (m - nu) * (m - nu)))
}

/// The exact local model: band pixels, their owners under `δ`, the cells' masses.
struct Model {
    mass: Vec<f64>,
    start: Vec<u32>,
    sites: Vec<(u32, f64)>,
    owner: Vec<u32>,
    /// Band pixels listing each site.
    by_site: Vec<Vec<u32>>,
    delta: Vec<f64>,
    cell_mass: Vec<f64>,
    radius: f64,
}

impl Model {
    fn owner_of(&self, p: usize) -> u32 {
        let (mut best, mut best_f) = (u32::MAX, f64::NEG_INFINITY);
        for &(j, v) in &self.sites[self.start[p] as usize..self.start[p + 1] as usize] {
            let g = v + self.delta[j as usize];
            if g > best_f {
                best_f = g;
                best = j;
            }
        }
        best
    }

    /// One pixel-exact line search along `δ_i`; true when it moved.
    fn line_search(&mut self, i: usize, nu: f64, cross: &mut Vec<(f64, u32, u32)>, touched: &mut Vec<(u32, f64)>) -> bool {
        cross.clear();
        for &p in &self.by_site[i] {
            let p = p as usize;
            let (mut gi, mut o, mut o_f) = (f64::NEG_INFINITY, u32::MAX, f64::NEG_INFINITY);
            for &(j, v) in &self.sites[self.start[p] as usize..self.start[p + 1] as usize] {
                let g = v + self.delta[j as usize];
                if j as usize == i {
                    gi = g;
                } else if g > o_f {
                    o_f = g;
                    o = j;
                }
            }
            if o != u32::MAX {
                cross.push((o_f - gi, p as u32, o));
            }
        }
        let d0 = self.delta[i];
        let mut best: Option<(f64, f64)> = None; // (objective change, t)
        // Upward: pixels not in cell i join it as t passes their breakpoint b > 0.
        // Downward: pixels of cell i leave to their runner-up as t passes b < 0.
        for up in [true, false] {
            let mut side: Vec<&(f64, u32, u32)> = cross.iter().filter(|c| if up { c.0 > 0.0 } else { c.0 < 0.0 }).collect();
            side.sort_by(|a, b| if up { a.0.total_cmp(&b.0) } else { b.0.total_cmp(&a.0) });
            touched.clear();
            let mut mi = self.cell_mass[i];
            let mut change = 0.0;
            for (n, &&(b, p, o)) in side.iter().enumerate() {
                if (d0 + b).abs() >= self.radius {
                    break;
                }
                let m = self.mass[p as usize];
                let s = if up { 1.0 } else { -1.0 };
                let slot = match touched.iter().position(|t| t.0 == o) {
                    Some(k) => k,
                    None => {
                        touched.push((o, self.cell_mass[o as usize]));
                        touched.len() - 1
                    }
                };
                let mo = touched[slot].1;
                let (mi2, mo2) = (mi + s * m, mo - s * m);
                change += (mi2 - nu).powi(2) - (mi - nu).powi(2) + (mo2 - nu).powi(2) - (mo - nu).powi(2);
                mi = mi2;
                touched[slot].1 = mo2;
                // Only between distinct breakpoints, and inside the trust region.
                let next = side.get(n + 1).map(|c| c.0);
                if next == Some(b) {
                    continue;
                }
                let t = match next {
                    Some(nb) if (d0 + nb).abs() < self.radius => 0.5 * (b + nb),
                    _ => {
                        let edge = if up { self.radius - d0 } else { -self.radius - d0 };
                        0.5 * (b + edge)
                    }
                };
                if best.is_none_or(|(c, _)| change < c) {
                    best = Some((change, t));
                }
            }
        }
        let Some((change, t)) = best else { return false };
        if change >= -1e-12 * nu * nu {
            return false;
        }
        self.delta[i] = d0 + t;
        for k in 0..self.by_site[i].len() {
            let p = self.by_site[i][k] as usize;
            let now = self.owner_of(p);
            let was = self.owner[p];
            if now != was {
                self.cell_mass[was as usize] -= self.mass[p];
                self.cell_mass[now as usize] += self.mass[p];
                self.owner[p] = now;
            }
        }
        true
    }
}

/// Exchanges boundary pixels between the cells `pc` of `dirs` at offsets `psi` (updated in
/// place) towards the share `nu`, with model band `EXCHANGE_BAND_FACTOR · h` (module doc).
/// Returns the cells kept and the power diagrams computed.
pub(crate) fn refine(field: &PixelField, dirs: &[Vec3], psi: &mut [f64], nu: f64, mut pc: PowerCells, h: f64) -> (PowerCells, usize) {
    let k = dirs.len();
    let mut evaluations = 0;
    if k < 2 || nu <= 0.0 || h <= 0.0 {
        return (pc, evaluations);
    }
    let band = EXCHANGE_BAND_FACTOR * h;
    let mut cross = Vec::new();
    let mut touched = Vec::new();
    for _ in 0..EXCHANGE_ROUNDS {
        let (mx, sq) = errors(pc.cells.iter().map(|c| c.mass), nu);
        if mx <= EXCHANGE_TOLERANCE * nu {
            break;
        }
        let bp = band_pixels(field, PowerSites { directions: dirs, offsets: psi }, band);
        evaluations += 1;
        let mut by_site = vec![Vec::new(); k];
        for p in 0..bp.mass.len() {
            for &(j, _) in &bp.sites[bp.start[p] as usize..bp.start[p + 1] as usize] {
                by_site[j as usize].push(p as u32);
            }
        }
        let mut model = Model { mass: bp.mass, start: bp.start, sites: bp.sites, owner: Vec::new(), by_site, delta: vec![0.0; k], cell_mass: pc.cells.iter().map(|c| c.mass).collect(), radius: 0.49 * band };
        model.owner = (0..model.mass.len()).map(|p| model.owner_of(p)).collect();
        let mut moved_any = false;
        for _ in 0..SWEEPS {
            let mut order: Vec<usize> = (0..k).filter(|&i| (model.cell_mass[i] - nu).abs() > EXCHANGE_TOLERANCE * nu).collect();
            order.sort_by(|&a, &b| (model.cell_mass[b] - nu).abs().total_cmp(&(model.cell_mass[a] - nu).abs()).then(a.cmp(&b)));
            let mut moved = false;
            for i in order {
                moved |= model.line_search(i, nu, &mut cross, &mut touched);
            }
            moved_any |= moved;
            if !moved {
                break;
            }
        }
        if !moved_any {
            break;
        }
        let trial: Vec<f64> = psi.iter().zip(&model.delta).map(|(p, d)| p + d).collect();
        let tc = power_cells(field, PowerSites { directions: dirs, offsets: &trial }, 0.0, 0.0);
        evaluations += 1;
        let (tmx, tsq) = errors(tc.cells.iter().map(|c| c.mass), nu);
        if tmx > mx || tsq >= sq {
            break;
        }
        psi.copy_from_slice(&trial);
        pc = tc;
    }
    (pc, evaluations)
}
