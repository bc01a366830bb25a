//! Median cut (P. Debevec, "A Median Cut Algorithm for Light Probe Sampling", SIGGRAPH
//! 2005 poster), for any `N`: the most energetic rectangle is cut next, across its longer
//! side, into two halves of (as nearly as whole pixels allow) equal energy.
//!
//! - Energy is `Σ ‖L‖ dω` with each pixel's exact solid angle (the paper's cos-latitude
//!   weighting, exactly).
//! - "Longer side": the width is measured as the arc at the rectangle's central latitude,
//!   `Δx · 2π/W · sin θ_c`, against the height `Δy · π/H` (the paper: "the width scaled by
//!   the cosine of the latitude").
//! - The cut is the pixel boundary `b` that minimizes `|E[a₀, b) − E/2|` (the smaller `b`
//!   on a tie), restricted to positions leaving a lit pixel on each side; if every lit pixel
//!   lies in one column (row), the other side is cut instead.
//! - Debevec's algorithm splits every region once per level, giving `2^k` lights; splitting
//!   the most energetic region first gives any `N` and, at `N = 2^k`, puts the extra cuts
//!   where they lower the largest light most.

use crate::construct::peers::regions::{first_true, Axis, Grid, LitCounts, Rect, Splitter};
use crate::construct::peers::sat::SummedAreaTable;

/// The median-cut [`Splitter`].
pub(crate) struct MedianCut {
    energy: SummedAreaTable<f64>,
    lit: LitCounts,
    /// Arc length of one pixel along a row at the equator, and along a column (radians).
    dx: f64,
    dy: f64,
    h: usize,
}

impl MedianCut {
    pub fn new(g: &Grid, lit: LitCounts) -> Self {
        let energy = SummedAreaTable::new(g.w, g.h, |x, y| g.mass(x, y));
        MedianCut { energy, lit, dx: 2.0 * std::f64::consts::PI / g.w as f64, dy: std::f64::consts::PI / g.h as f64, h: g.h }
    }

    fn energy(&self, r: &Rect) -> f64 {
        self.energy.sum(r.x0, r.y0, r.x1, r.y1)
    }

    /// The equal-energy cut of `r` along `axis` within the feasible `[lo, hi]`.
    fn median(&self, r: &Rect, axis: Axis, lo: usize, hi: usize) -> usize {
        let (a0, _) = r.extent(axis);
        let half = 0.5 * self.energy(r);
        let left = |b: usize| self.energy(&r.slab(axis, a0, b));
        // The first b whose left part holds at least half, then the better of it and b − 1.
        let b = first_true(lo, hi + 1, |b| left(b) >= half).unwrap_or(hi);
        if b > lo && (half - left(b - 1)) <= (left(b) - half) {
            b - 1
        } else {
            b
        }
    }
}

impl Splitter for MedianCut {
    fn priority(&self, r: &Rect) -> f64 {
        self.energy(r)
    }

    fn split(&self, r: &Rect) -> Option<(Rect, Rect)> {
        if self.lit.count(r) < 2 {
            return None;
        }
        let theta_c = 0.5 * (r.y0 + r.y1) as f64 * std::f64::consts::PI / self.h as f64;
        let width = (r.x1 - r.x0) as f64 * self.dx * theta_c.sin();
        let height = (r.y1 - r.y0) as f64 * self.dy;
        let order = if width >= height { [Axis::X, Axis::Y] } else { [Axis::Y, Axis::X] };
        order.into_iter().find_map(|axis| {
            let (lo, hi) = self.lit.feasible_cuts(r, axis)?;
            Some(r.cut(axis, self.median(r, axis, lo, hi)))
        })
    }
}
