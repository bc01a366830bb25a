//! Variance minimization (K. Viriyothai and P. Debevec, "Variance Minimization Light Probe
//! Sampling", SIGGRAPH 2009 poster): cut each rectangle where the larger of its two halves'
//! variances is smallest.
//!
//! The variance of a rectangle `r` is the poster's `Σ_{p∈r} L_p d_p²`, with `L_p = ‖L‖ dω`
//! (exact solid angle) and `d_p` the distance from pixel `p` to the centroid of `r` in the
//! sphere's local metric `dθ² + sin²θ dφ²`:
//!
//! `Var(r) = Σ w (θ − θ̄)² + Σ w s² (φ − φ̄)²`, `θ̄ = Σ wθ / Σ w`, `φ̄ = Σ w s² φ / Σ w s²`,
//! `s = sin θ` of the pixel's row — each term the minimum over its centre, so the variance
//! is a true weighted moment of inertia. Six `f64` summed-area tables (`w`, `wθ`, `wθ²`,
//! `ws²`, `ws²φ`, `ws²φ²`, coordinates centred on the image to limit cancellation) give it
//! in O(1); finding a cut scans every feasible boundary on both axes (O(width + height)).
//!
//! For any `N` (the poster splits every region once per level, `2^k` lights) the rectangle
//! of largest variance is cut next. Cuts leave a lit pixel on each side.

use crate::construct::peers::regions::{Axis, Grid, LitCounts, Rect, Splitter};
use crate::construct::peers::sat::SummedAreaTable;
use std::f64::consts::PI;

/// The variance-minimization [`Splitter`].
pub(crate) struct VarianceMin {
    /// `w, wθ, wθ², ws², ws²φ, ws²φ²` with `θ − π/2` and `φ − π`.
    t: [SummedAreaTable<f64>; 6],
    lit: LitCounts,
}

impl VarianceMin {
    pub fn new(g: &Grid, lit: LitCounts) -> Self {
        let theta = |y: usize| PI * (y as f64 + 0.5) / g.h as f64;
        let phi = |x: usize| 2.0 * PI * (x as f64 + 0.5) / g.w as f64 - PI;
        let s2 = |y: usize| g.tables.sin_theta[y] * g.tables.sin_theta[y];
        let t = [
            SummedAreaTable::new(g.w, g.h, |x, y| g.mass(x, y)),
            SummedAreaTable::new(g.w, g.h, |x, y| g.mass(x, y) * (theta(y) - 0.5 * PI)),
            SummedAreaTable::new(g.w, g.h, |x, y| g.mass(x, y) * (theta(y) - 0.5 * PI).powi(2)),
            SummedAreaTable::new(g.w, g.h, |x, y| g.mass(x, y) * s2(y)),
            SummedAreaTable::new(g.w, g.h, |x, y| g.mass(x, y) * s2(y) * phi(x)),
            SummedAreaTable::new(g.w, g.h, |x, y| g.mass(x, y) * s2(y) * phi(x) * phi(x)),
        ];
        VarianceMin { t, lit }
    }

    /// `Var(r)` (clamped at 0 against rounding).
    fn variance(&self, r: &Rect) -> f64 {
        let s = |k: usize| self.t[k].sum(r.x0, r.y0, r.x1, r.y1);
        let (w, wt, wtt, ws, wsp, wspp) = (s(0), s(1), s(2), s(3), s(4), s(5));
        let vt = if w > 0.0 { wtt - wt * wt / w } else { 0.0 };
        let vp = if ws > 0.0 { wspp - wsp * wsp / ws } else { 0.0 };
        vt.max(0.0) + vp.max(0.0)
    }
}

impl Splitter for VarianceMin {
    fn priority(&self, r: &Rect) -> f64 {
        self.variance(r)
    }

    fn split(&self, r: &Rect) -> Option<(Rect, Rect)> {
        if self.lit.count(r) < 2 {
            return None;
        }
        let mut best: Option<(f64, Axis, usize)> = None;
        for axis in [Axis::X, Axis::Y] {
            let Some((lo, hi)) = self.lit.feasible_cuts(r, axis) else { continue };
            for b in lo..=hi {
                let (a, c) = r.cut(axis, b);
                let cost = self.variance(&a).max(self.variance(&c));
                if best.is_none_or(|(bc, _, _)| cost < bc) {
                    best = Some((cost, axis, b));
                }
            }
        }
        best.map(|(_, axis, b)| r.cut(axis, b))
    }
}
