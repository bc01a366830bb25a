//! The pixels of a lat-long map whose centres may lie in a spherical cap, as runs of columns
//! per row — a conservative rasterisation: every pixel whose centre is in the cap is in a run,
//! and a run holds only pixels within about a pixel of the cap. The flat ownership scan
//! (`crate::construct::voronoi::ownership`) visits these pixels and decides each by the exact per-pixel test.

use crate::construct::voronoi::latlong_tables::LatLongTables;
use crate::construct::voronoi::polygon_rows::acos_approx;
use crate::sphere::{theta_phi_from_direction, Vec3};
use std::f64::consts::PI;

/// Angular slack (radians) added to the cap in θ and φ: far above the rounding of the
/// trigonometry below and the 2.2e-8 of [`acos_approx`] (every row's half width), far below
/// a pixel of a 50-megapixel map (~3e-4 rad).
const SLACK_RAD: f64 = 1e-6;

/// A cap in the polar coordinates of a lat-long map's frame.
pub(crate) struct PolarCap {
    cos_r: f64,
    /// Radius (radians), and whether it reaches a whole sphere.
    r: f64,
    theta_c: f64,
    phi_c: f64,
    sin_c: f64,
    cos_c: f64,
}

/// The columns of one row whose centres a rasterisation takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Columns {
    None,
    All,
    /// Columns `first..=last`, unwrapped (`first` may be negative, `last` ≥ the width; fewer than a row).
    Range(i64, i64),
}

impl PolarCap {
    /// The cap of map-frame centre `c` and angular radius `acos(cos_r)`.
    pub fn new(c: Vec3, cos_r: f64) -> Self {
        let (theta_c, phi_c) = theta_phi_from_direction(c);
        PolarCap { cos_r, r: cos_r.clamp(-1.0, 1.0).acos(), theta_c, phi_c, sin_c: (c.x * c.x + c.z * c.z).sqrt(), cos_c: c.y }
    }

    /// The longitude of the cap's centre (radians, in [0, 2π)).
    pub fn phi_c(&self) -> f64 {
        self.phi_c
    }

    /// The rows that may hold a pixel centre inside the cap.
    pub fn rows(&self, tables: &LatLongTables) -> std::ops::Range<usize> {
        let h = tables.sin_theta.len();
        if self.r + SLACK_RAD >= PI {
            return 0..h;
        }
        // Rows whose centre θ_y = π (y + ½) / h lies within r of θ_c.
        let row_of = |theta: f64| theta * h as f64 / PI - 0.5;
        let y0 = row_of(self.theta_c - self.r - SLACK_RAD).ceil().max(0.0) as usize;
        let y1 = (row_of(self.theta_c + self.r + SLACK_RAD).floor() + 1.0).clamp(0.0, h as f64) as usize;
        y0.min(y1)..y1
    }

    /// The columns of row `y` whose centres may lie inside the cap (`outer`) or surely lie
    /// inside it, by a margin far above the rounding of any dot product (`!outer`).
    pub fn columns(&self, tables: &LatLongTables, y: usize, outer: bool) -> Columns {
        if self.r + SLACK_RAD >= PI {
            return if outer { Columns::All } else { Columns::None };
        }
        let (st, ct) = (tables.sin_theta[y], tables.cos_theta[y]);
        // A centre (θ_y, φ) is in the cap iff cos(φ − φ_c) ≥ q (spherical law of cosines).
        let denom = st * self.sin_c;
        if denom < 1e-6 {
            // The row or the cap's centre is within 1e-6 rad of a pole.
            return if outer { Columns::All } else { Columns::None };
        }
        let q = (self.cos_r - ct * self.cos_c) / denom;
        let half_width = if outer {
            if q > 1.0 + 1e-9 {
                return Columns::None;
            }
            acos_approx((q - 1e-9).clamp(-1.0, 1.0)) + SLACK_RAD
        } else {
            if q + 1e-9 > 1.0 {
                return Columns::None;
            }
            acos_approx((q + 1e-9).max(-1.0)) - SLACK_RAD
        };
        let w = tables.sin_phi.len();
        if half_width >= PI {
            return if outer { Columns::All } else { Columns::None };
        }
        if half_width <= 0.0 {
            return Columns::None;
        }
        // Columns whose centre φ_x = 2π (x + ½) / w lies within the half width of φ_c.
        let col_per_rad = w as f64 / (2.0 * PI);
        let first = ((self.phi_c - half_width) * col_per_rad - 0.5).ceil() as i64;
        let last = ((self.phi_c + half_width) * col_per_rad - 0.5).floor() as i64;
        if last < first {
            Columns::None
        } else if last - first + 1 >= w as i64 {
            if outer {
                Columns::All
            } else {
                Columns::None
            }
        } else {
            Columns::Range(first, last)
        }
    }
}

/// Calls `f(y, x0, x1)` for runs `[x0, x1)` of row `y` (rows ascending, at most two runs per row,
/// disjoint, ascending) covering every pixel of the lat-long map whose centre lies in the
/// cap of map-frame centre `c` and angular radius `acos(cos_r)`.
pub(crate) fn for_each_run(tables: &LatLongTables, c: Vec3, cos_r: f64, mut f: impl FnMut(usize, usize, usize)) {
    let w = tables.sin_phi.len();
    let cap = PolarCap::new(c, cos_r);
    for y in cap.rows(tables) {
        match cap.columns(tables, y, true) {
            Columns::None => {}
            Columns::All => f(y, 0, w),
            Columns::Range(first, last) => {
                for (x0, x1) in wrapped_runs(first, last, w) {
                    if x0 < x1 {
                        f(y, x0, x1);
                    }
                }
            }
        }
    }
}

/// The unwrapped columns `first..=last` (at most a row) of a row `w` wide as at most two runs
/// `[x0, x1)`, ascending; an unused run is empty.
pub(crate) fn wrapped_runs(first: i64, last: i64, w: usize) -> [(usize, usize); 2] {
    let len = (last - first + 1).max(0) as usize;
    let start = first.rem_euclid(w as i64) as usize;
    if start + len <= w {
        [(start, start + len), (0, 0)]
    } else {
        [(0, start + len - w), (start, w)]
    }
}

/// The part of the run `[x0, x1)` (of a row `w` wide) inside the unwrapped columns `cols`, as
/// `(start, end)`; empty when `start == end`. `cols` spans less than a row, so it meets the
/// run in at most one piece unless the run is the whole row — then the longer piece.
pub(crate) fn clip_run(x0: usize, x1: usize, w: usize, cols: Columns) -> (usize, usize) {
    match cols {
        Columns::None => (x0, x0),
        Columns::All => (x0, x1),
        Columns::Range(first, last) => {
            let mut best = (x0, x0);
            for shift in [-(w as i64), 0, w as i64] {
                let a = (first + shift).max(x0 as i64);
                let b = (last + 1 + shift).min(x1 as i64);
                if b - a > best.1 as i64 - best.0 as i64 {
                    best = (a as usize, b as usize);
                }
            }
            best
        }
    }
}

/// A cap (centre, cos and sin of the radius) holding the caps `a` and `b`; `None` (the whole
/// sphere) when that would reach beyond a hemisphere.
pub(crate) fn enclosing_cap(a: (Vec3, f64, f64), b: (Vec3, f64, f64)) -> Option<(Vec3, f64, f64)> {
    let ra = a.2.atan2(a.1);
    let rb = b.2.atan2(b.1);
    let d = crate::sphere::angle_between(a.0, b.0);
    if d + rb <= ra {
        return Some(a);
    }
    if d + ra <= rb {
        return Some(b);
    }
    let r = 0.5 * (d + ra + rb) + 1e-9;
    if r >= 0.5 * PI {
        return None;
    }
    // The centre lies on the arc from a's centre to b's, r − ra from a's.
    let t = crate::sphere::log_map(a.0, b.0);
    let len = t.length();
    let c = if len > 0.0 { crate::sphere::exp_map(a.0, t * ((r - ra).max(0.0) / len)) } else { a.0 };
    let (s, co) = r.sin_cos();
    Some((c, co, s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Pcg32;
    use crate::sphere::angle_between;

    fn random_dir(rng: &mut Pcg32) -> Vec3 {
        crate::sphere::uniform_sphere(rng)
    }

    /// Every pixel centre inside the cap is covered exactly once, runs are disjoint and
    /// ascending, and nothing farther than two pixels from the cap is visited — for caps of
    /// all sizes, near the poles, across the seam and containing a pole.
    #[test]
    fn runs_cover_the_cap_and_little_else() {
        let mut rng = Pcg32::new(3, 9);
        for (w, h) in [(64usize, 32usize), (100, 50), (37, 19)] {
            let t = LatLongTables::new(w, h);
            let mut centres = vec![Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 0.0, -1.0)];
            centres.extend((0..60).map(|_| random_dir(&mut rng)));
            for (ci, &c) in centres.iter().enumerate() {
                for r in [0.01, 0.05, 0.2, 0.7, 1.5, 2.5, 3.2] {
                    let cos_r = f64::cos(r);
                    let mut hits = vec![0u32; w * h];
                    let mut last = (0usize, 0usize);
                    for_each_run_checked(&t, c, cos_r, &mut hits, &mut last);
                    for y in 0..h {
                        for x in 0..w {
                            let d = t.direction(x, y);
                            let a = angle_between(d, c);
                            let n = hits[y * w + x];
                            assert!(n <= 1, "pixel ({x}, {y}) visited {n} times");
                            if d.dot(c) >= cos_r {
                                assert_eq!(n, 1, "{w}×{h} cap {ci} r {r}: pixel ({x}, {y}) inside but not visited");
                            }
                            if n == 1 {
                                // Only the slack of the rasterisation (≈ 5e-5 rad), not whole pixels.
                                assert!(a <= r + 1e-4, "{w}×{h} cap {ci} r {r}: pixel ({x}, {y}) at {a} visited");
                            }
                        }
                    }
                }
            }
        }
    }

    /// Columns taken as surely inside hold only centres inside the cap (by more than the
    /// margin), and most of them.
    #[test]
    fn inner_columns_lie_inside() {
        let mut rng = Pcg32::new(4, 4);
        let (w, h) = (90usize, 45usize);
        let t = LatLongTables::new(w, h);
        let (mut inside, mut taken) = (0usize, 0usize);
        for _ in 0..200 {
            let c = random_dir(&mut rng);
            let r = 0.02 + 1.2 * rng.next_f64();
            let cap = PolarCap::new(c, r.cos());
            for y in 0..h {
                let cols = cap.columns(&t, y, false);
                let (a, b) = clip_run(0, w, w, cols);
                for x in 0..w {
                    let d = t.direction(x, y);
                    let is_in = d.dot(c) >= r.cos();
                    inside += is_in as usize;
                    if (a..b).contains(&x) || matches!(cols, Columns::Range(f, l) if (f..=l).contains(&(x as i64 + w as i64)) || (f..=l).contains(&(x as i64 - w as i64)) || (f..=l).contains(&(x as i64))) {
                        taken += 1;
                        assert!(d.dot(c) > r.cos() + 1e-10, "pixel ({x}, {y}) taken as inside at cos {} vs {}", d.dot(c), r.cos());
                    }
                }
            }
        }
        assert!(taken as f64 > 0.8 * inside as f64, "inner columns take {taken} of {inside} inside pixels");
    }

    #[test]
    fn clip_run_wraps() {
        assert_eq!(clip_run(0, 10, 10, Columns::Range(-2, 1)), (0, 2));
        assert_eq!(clip_run(5, 10, 10, Columns::Range(-2, 1)), (8, 10));
        assert_eq!(clip_run(2, 6, 10, Columns::Range(8, 12)), (2, 3));
        assert_eq!(clip_run(3, 6, 10, Columns::Range(7, 8)), (3, 3));
        assert_eq!(clip_run(0, 4, 10, Columns::All), (0, 4));
        assert_eq!(clip_run(0, 4, 10, Columns::None), (0, 0));
    }

    fn for_each_run_checked(t: &LatLongTables, c: Vec3, cos_r: f64, hits: &mut [u32], last: &mut (usize, usize)) {
        let w = t.sin_phi.len();
        *last = (0, 0);
        for_each_run(t, c, cos_r, |y, x0, x1| {
            assert!(x0 < x1 && x1 <= w, "run [{x0}, {x1}) of row {y}");
            assert!((y, x0) >= *last, "runs ascending");
            *last = (y, x1);
            for x in x0..x1 {
                hits[y * w + x] += 1;
            }
        });
    }

    #[test]
    fn enclosing_cap_holds_both() {
        let mut rng = Pcg32::new(5, 2);
        for _ in 0..500 {
            let (a, b) = (random_dir(&mut rng), random_dir(&mut rng));
            let (ra, rb) = (0.4 * rng.next_f64(), 0.4 * rng.next_f64());
            let cap = |c: Vec3, r: f64| (c, r.cos(), r.sin());
            let Some((c, co, _)) = enclosing_cap(cap(a, ra), cap(b, rb)) else {
                assert!(angle_between(a, b) + ra + rb >= PI - 1e-9, "None only beyond a hemisphere");
                continue;
            };
            let r = co.acos();
            assert!(angle_between(c, a) + ra <= r + 1e-9 && angle_between(c, b) + rb <= r + 1e-9);
            assert!(r <= 0.5 * (angle_between(a, b) + ra + rb).max(2.0 * ra.max(rb)) + 1e-6, "not larger than needed");
        }
    }
}
