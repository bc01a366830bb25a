//! Summed-area tables over a pixel grid (Crow 1984), for the region-splitting peers
//! ([`crate::construct::peers::median_cut`], [`crate::construct::peers::variance_min`]).
//!
//! Sums are accumulated in `f64` (`u32` for pixel counts), so a rectangle's sum is exact up
//! to the rounding of the four corner values — no integer truncation of radiance, the
//! defect of several public median-cut implementations. Rectangles are half-open,
//! `[x0, x1) × [y0, y1)`, which makes the two halves of a split disjoint and complete by
//! construction.

use rayon::prelude::*;

/// `S[y][x] = Σ_{y' < y, x' < x} f(x', y')` on a `(w + 1) × (h + 1)` grid.
pub(crate) struct SummedAreaTable<T> {
    w: usize,
    s: Vec<T>,
}

/// What a table can hold: `f64` sums or `u32` counts.
pub(crate) trait SatValue: Copy + Default + Send + Sync + std::ops::Add<Output = Self> + std::ops::Sub<Output = Self> {}
impl SatValue for f64 {}
impl SatValue for u32 {}

impl<T: SatValue> SummedAreaTable<T> {
    /// The table of `f(x, y)` over a `w × h` grid (rows in parallel).
    pub fn new(w: usize, h: usize, f: impl Fn(usize, usize) -> T + Sync) -> Self {
        let stride = w + 1;
        let mut s = vec![T::default(); stride * (h + 1)];
        s[stride..].par_chunks_mut(stride).enumerate().for_each(|(y, row)| {
            let mut acc = T::default();
            for x in 0..w {
                acc = acc + f(x, y);
                row[x + 1] = acc;
            }
        });
        for y in 1..=h {
            let (above, rest) = s.split_at_mut(y * stride);
            let prev = &above[(y - 1) * stride..];
            for (v, &p) in rest[..stride].iter_mut().zip(prev) {
                *v = *v + p;
            }
        }
        SummedAreaTable { w, s }
    }

    /// `Σ f` over `[x0, x1) × [y0, y1)`.
    #[inline]
    pub fn sum(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> T {
        let st = self.w + 1;
        // (a + d) − (b + c) in this order keeps u32 counts from wrapping.
        (self.s[y1 * st + x1] + self.s[y0 * st + x0]) - (self.s[y0 * st + x1] + self.s[y1 * st + x0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_sums_match_direct_sums() {
        let (w, h) = (13, 7);
        let f = |x: usize, y: usize| ((x * 31 + y * 17) % 11) as f64 * 0.25 + 0.125;
        let sat = SummedAreaTable::new(w, h, f);
        let cnt = SummedAreaTable::new(w, h, |x, y| ((x + y) % 3 == 0) as u32);
        for (x0, y0, x1, y1) in [(0, 0, w, h), (0, 0, 1, 1), (3, 2, 4, 7), (5, 0, 13, 3), (12, 6, 13, 7), (4, 4, 4, 6)] {
            let mut direct = 0.0;
            let mut n = 0;
            for y in y0..y1 {
                for x in x0..x1 {
                    direct += f(x, y);
                    n += ((x + y) % 3 == 0) as u32;
                }
            }
            assert!((sat.sum(x0, y0, x1, y1) - direct).abs() < 1e-12, "{x0} {y0} {x1} {y1}");
            assert_eq!(cnt.sum(x0, y0, x1, y1), n);
        }
    }
}
