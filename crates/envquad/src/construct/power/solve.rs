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
//! semi-definite, its null space the constants, the right side sums to 0) and is damped
//! as KMT's: the step is halved until no cell falls below half the smallest mass so far
//! and `‖μ − ν‖` drops by at least the factor `1 − τ/2`.

use crate::construct::power::diagram::{power_cells, PowerCells, PowerSites};
use crate::construct::voronoi::pyramid::PixelField;
use crate::sphere::Vec3;

/// How a solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Newton steps taken.
    pub steps: usize,
    /// Power diagrams computed.
    pub evaluations: usize,
    /// `max_i |μ_i − ν| / ν` at the end.
    pub max_rel_error: f64,
    /// True when `max_rel_error ≤ tolerance`.
    pub converged: bool,
}

/// Halvings of the Newton step before the solve gives up (on pixels the masses are piecewise
/// constant: below about a pixel's worth of mass no step helps).
const MAX_HALVINGS: usize = 8;

/// Finds offsets so that every cell's mass is `target` to `tol_rel` relative, from the
/// given `offsets` (updated in place), in at most `max_steps` Newton steps, with boundary
/// band `band` (power-gap units). Returns the cells at the final offsets.
pub fn solve_offsets(field: &PixelField, directions: &[Vec3], offsets: &mut [f64], target: f64, tol_rel: f64, max_steps: usize, band: f64) -> (PowerCells, SolveReport) {
    let n = directions.len();
    let mut rep = SolveReport::default();
    let eval = |psi: &[f64], rep: &mut SolveReport| {
        rep.evaluations += 1;
        power_cells(field, PowerSites { directions, offsets: psi }, band)
    };
    let mut pc = eval(offsets, &mut rep);
    let err_of = |pc: &PowerCells| -> (f64, f64, f64) {
        let (mut sq, mut mx, mut mn) = (0.0f64, 0.0f64, f64::INFINITY);
        for c in &pc.cells {
            let e = c.mass - target;
            sq += e * e;
            mx = mx.max(e.abs());
            mn = mn.min(c.mass);
        }
        (sq.sqrt(), mx, mn)
    };
    let (mut norm, mut mx, mn0) = err_of(&pc);
    let floor = 0.5 * mn0.min(target);
    while mx > tol_rel * target && rep.steps < max_steps && n > 1 {
        let rhs: Vec<f64> = pc.cells.iter().map(|c| target - c.mass).collect();
        let delta = solve_laplacian(n, &pc.boundary, &rhs);
        let mut tau = 1.0;
        let mut accepted = None;
        for _ in 0..=MAX_HALVINGS {
            let trial: Vec<f64> = offsets.iter().zip(&delta).map(|(p, d)| p + tau * d).collect();
            let tc = eval(&trial, &mut rep);
            let (tn, tmx, tmn) = err_of(&tc);
            if tmn >= floor && tn <= (1.0 - 0.5 * tau) * norm {
                accepted = Some((trial, tc, tn, tmx));
                break;
            }
            tau *= 0.5;
        }
        let Some((trial, tc, tn, tmx)) = accepted else { break };
        offsets.copy_from_slice(&trial);
        pc = tc;
        norm = tn;
        mx = tmx;
        rep.steps += 1;
    }
    rep.max_rel_error = mx / target;
    rep.converged = rep.max_rel_error <= tol_rel;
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
    let floor = if mean_diag > 0.0 { 1e-3 * mean_diag } else { 1.0 };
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
