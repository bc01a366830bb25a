//! The columns of a lat-long row that an intersection of hemispheres — a convex spherical
//! polygon given by its bisector planes — may cover: an interval of longitudes holding every
//! pixel centre of the row that lies in it, or within a hair of it. The flat ownership's moves
//! (`crate::construct::voronoi::ownership`) scan only these columns of the old and the new polygon of the site
//! that moves, instead of every column of a cap around both.
//!
//! On the row of centres `p(φ) = (sin φ sin θ, cos θ, −cos φ sin θ)` a plane `n·p ≥ 0` reads
//! `R sin θ · sin(φ − β) + n_y cos θ ≥ 0` with `R = |(n_x, n_z)|`, `β = atan2(n_z, n_x)`: an arc of
//! the row centred at `β + π/2`, of half-width `acos(q)`, `q = −n_y cos θ / (R sin θ)`. The
//! polygon's part of the row lies in the intersection of these arcs. Within the window of
//! interest a plane's arc may fall in two pieces (where the row is nearly tangent to the
//! plane, close to a pole); their hull is taken, so the interval stays conservative — one
//! interval, whatever the polygon.

use crate::construct::voronoi::latlong_tables::LatLongTables;
use crate::sphere::Vec3;
use std::f64::consts::{PI, TAU};

/// Margin on `n·p` (unit normals, unit directions): a centre with `n·p ≥ −MARGIN` for every
/// plane is taken. Far above the rounding of the trigonometry here and of the owners' dot
/// products (~1e-15), far below the angle of a pixel of a 50-megapixel map (~3e-4 rad).
const MARGIN: f64 = 1e-10;

/// Angular slack (radians) on each end of an interval: above the error of [`acos_approx`]
/// (2.2e-8) and the rounding around it, far below a pixel of a 50-megapixel map.
const SLACK_RAD: f64 = 1e-7;

/// `acos(x)` for `x ∈ [−1, 1]` to within 2.2e-8 rad (Abramowitz & Stegun 4.4.46): a square
/// root and a polynomial of degree 7, several times cheaper than the library's correctly
/// rounded `acos` — the scans call it for every plane and row. The polynomial is evaluated in
/// Estrin's scheme (pairs of terms, then powers t², t⁴), whose products do not wait on each
/// other as Horner's do: the caps' per-row columns were 7% of a build at N = 3000.
#[inline]
pub(crate) fn acos_approx(x: f64) -> f64 {
    let t = x.abs().min(1.0);
    let (t2, c) = (t * t, [1.570_796_305_0, -0.214_598_801_6, 0.088_978_987_4, -0.050_174_304_6, 0.030_891_881_0, -0.017_088_125_6, 0.006_670_090_1, -0.001_262_491_1]);
    let t4 = t2 * t2;
    let p = (c[0] + c[1] * t) + t2 * (c[2] + c[3] * t) + t4 * ((c[4] + c[5] * t) + t2 * (c[6] + c[7] * t));
    let a = (1.0 - t).sqrt() * p;
    if x < 0.0 {
        PI - a
    } else {
        a
    }
}

/// One edge in the form the rows need.
#[derive(Clone, Copy, Debug)]
struct PlaneRow {
    /// `|(n_x, n_z)|` of the edge's plane.
    r: f64,
    /// Centre `β + π/2` of the plane's arc on every row.
    mu: f64,
    /// The plane's unit normal.
    n: Vec3,
    /// The range of `cos θ` of the edge's arc (widened by [`Y_SLACK`]): only rows within it
    /// meet the edge.
    y_lo: f64,
    y_hi: f64,
}

/// Widening of an edge's range of `cos θ`: far above the rounding of the vertices, far below
/// the spacing of the rows of any map (~3e-4 for 50 megapixels).
const Y_SLACK: f64 = 1e-9;

/// A convex spherical polygon, rasterised per row of a lat-long map.
#[derive(Clone, Debug, Default)]
pub(crate) struct PolygonRows {
    edges: Vec<PlaneRow>,
    /// The polygon's range of `cos θ`.
    y_lo: f64,
    y_hi: f64,
}

/// An interval of unwrapped longitudes `[lo, hi]` (radians).
pub(crate) type Span = (f64, f64);

impl PolygonRows {
    /// The polygon of `site` (world frame) whose vertex `k` starts the edge on the bisector of
    /// `site` and `sites[poly[k].1]`, in the frame of a map rotated by `rot`.
    pub fn set(&mut self, site: Vec3, poly: &[(Vec3, u32)], sites: &[Vec3], rot: &crate::sphere::WorldFromEnv) {
        self.set_edges(poly.iter().enumerate().map(|(k, &(v0, t))| {
            let v1 = poly[(k + 1) % poly.len()].0;
            (rot.apply_inverse((site - sites[t as usize]).normalized()), rot.apply_inverse(v0), rot.apply_inverse(v1))
        }));
    }

    /// The polygon of the edges `(n, v0, v1)`: the arc from `v0` to `v1` (shorter than π) on the
    /// plane of unit normal `n`, the polygon on its positive side; map frame.
    fn set_edges(&mut self, edges: impl Iterator<Item = (Vec3, Vec3, Vec3)>) {
        self.edges.clear();
        let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (n, v0, v1) in edges {
            let (mut lo, mut hi) = (v0.y.min(v1.y), v0.y.max(v1.y));
            // The arc's highest and lowest points may lie inside it: the plane's points
            // nearest to the poles, ±(ŷ − n_y n)/|…|.
            let top = Vec3::new(-n.y * n.x, 1.0 - n.y * n.y, -n.y * n.z);
            if let Some(top) = top.try_normalized() {
                let axis = v0.cross(v1);
                for (p, is_top) in [(top, true), (top * -1.0, false)] {
                    if v0.cross(p).dot(axis) >= -1e-12 && p.cross(v1).dot(axis) >= -1e-12 {
                        if is_top {
                            hi = hi.max(p.y);
                        } else {
                            lo = lo.min(p.y);
                        }
                    }
                }
            } else {
                // A plane through the poles' axis is horizontal: every row may meet it.
                (lo, hi) = (-1.0, 1.0);
            }
            let (lo, hi) = (lo - Y_SLACK, hi + Y_SLACK);
            y_lo = y_lo.min(lo);
            y_hi = y_hi.max(hi);
            self.edges.push(PlaneRow { r: (n.x * n.x + n.z * n.z).sqrt(), mu: n.z.atan2(n.x) + 0.5 * PI, n, y_lo: lo, y_hi: hi });
        }
        // A polygon around a pole reaches it, beyond every edge.
        if self.edges.iter().all(|e| e.n.y >= -MARGIN) {
            y_hi = 1.0;
        }
        if self.edges.iter().all(|e| e.n.y <= MARGIN) {
            y_lo = -1.0;
        }
        (self.y_lo, self.y_hi) = (y_lo, y_hi);
    }

    /// On the row of `(sin θ, cos θ) = (st, ct)`, within the window `[wl, wh]` of unwrapped
    /// longitudes (`wh − wl ≤ 2π`): an interval holding the longitude of every centre of the
    /// window that lies in the polygon or within `MARGIN` of it (`n·p ≥ −MARGIN` for every
    /// edge's plane); `None` when there is none. Only the edges whose range of `cos θ` holds
    /// the row are intersected: the polygon lies on the positive side of every edge's plane,
    /// so any subset of them bounds it, and the two edges the row crosses bound it tightly.
    pub fn row(&self, st: f64, ct: f64, wl: f64, wh: f64) -> Option<Span> {
        if ct < self.y_lo || ct > self.y_hi {
            return None;
        }
        let wc = 0.5 * (wl + wh);
        // A plane whose arc falls in two pieces of the span constrains nothing yet; it is
        // applied again once the others have narrowed the span, and if it still does, so is
        // every edge's plane.
        let (mut span, again) = self.clip_crossing(st, ct, wc, (wl, wh))?;
        if again {
            let still;
            (span, still) = self.clip_crossing(st, ct, wc, span)?;
            if still {
                for p in &self.edges {
                    if let Some(s) = p.clip(st, ct, wc, span)? {
                        span = s;
                    }
                }
            }
        }
        Some(span)
    }

    /// `span` clipped by the planes of the edges whose range of `cos θ` holds the row, and
    /// whether one of them fell in two pieces; `None` when nothing is left.
    fn clip_crossing(&self, st: f64, ct: f64, wc: f64, mut span: Span) -> Option<(Span, bool)> {
        let mut ambiguous = false;
        for p in self.edges.iter().filter(|p| (p.y_lo..=p.y_hi).contains(&ct)) {
            match p.clip(st, ct, wc, span)? {
                Some(s) => span = s,
                None => ambiguous = true,
            }
        }
        Some((span, ambiguous))
    }

    /// Whether the centres of the columns `x1..=x2` (unwrapped, fewer than a row) of the row
    /// `y` all lie inside the polygon by at least `MARGIN` on every edge's plane (the ends are
    /// held to twice that, for the rounding of their dot products). Exact for
    /// any polygon: on the row a plane's value is the sinusoid `R sin θ · sin(φ − β) + n_y cos θ`,
    /// whose minimum over an interval is at one of its ends unless the interval holds the
    /// sinusoid's trough (`φ = β − π/2`).
    pub fn holds(&self, tables: &LatLongTables, y: usize, x1: i64, x2: i64) -> bool {
        let w = tables.sin_phi.len() as i64;
        let (st, ct) = (tables.sin_theta[y], tables.cos_theta[y]);
        let (i1, i2) = (x1.rem_euclid(w) as usize, x2.rem_euclid(w) as usize);
        let (d1, d2) = (tables.direction_in_row(i1, st, ct), tables.direction_in_row(i2, st, ct));
        let rad_per_col = TAU / w as f64;
        let (phi1, len) = ((x1 as f64 + 0.5) * rad_per_col, (x2 - x1) as f64 * rad_per_col);
        self.edges.iter().all(|p| {
            if p.n.dot(d1) < 2.0 * MARGIN || p.n.dot(d2) < 2.0 * MARGIN {
                return false;
            }
            // The trough's offset from `phi1` in [0, 2π] (`floor`, not `rem_euclid`: its
            // fmod costs 2% of the instructions at N = 3000; the rounding is far below the slack).
            let x = p.mu - PI - phi1;
            let trough = x - TAU * (x / TAU).floor();
            // With the slack, a trough at either end counts as inside.
            trough > len + SLACK_RAD && trough < TAU - SLACK_RAD || p.n.y * ct - p.r * st >= 2.0 * MARGIN
        })
    }
}

impl PlaneRow {
    /// The part of `span` (unwrapped longitudes around `wc`) on the row `(st, ct)` where the
    /// plane's value is at least `−MARGIN`, widened by the slack: `None` when there is none,
    /// `Some(None)` when it falls in two pieces (or the plane constrains nothing there).
    #[inline]
    fn clip(&self, st: f64, ct: f64, wc: f64, span: Span) -> Option<Option<Span>> {
        let a = self.r * st;
        let c = self.n.y * ct;
        // The plane's value on the row lies in [c − a, c + a].
        if c - a >= -MARGIN || a < 1e-7 {
            // No constraint (or nearly constant on the row: none taken).
            return if c + a < -MARGIN { None } else { Some(Some(span)) };
        }
        let q = (-c - MARGIN) / a;
        if q > 1.0 {
            return None;
        }
        let h = acos_approx(q) + SLACK_RAD;
        if h >= PI {
            return Some(Some(span));
        }
        let mu = self.mu + TAU * ((wc - self.mu) / TAU).round();
        // The pieces of the arc and its copies 2π apart inside the span.
        let (mut first, mut count) = ((0.0, 0.0), 0);
        let mut hull = (f64::INFINITY, f64::NEG_INFINITY);
        for m in [-TAU, 0.0, TAU] {
            let (lo, hi) = ((mu + m - h).max(span.0), (mu + m + h).min(span.1));
            if lo <= hi {
                if count == 0 {
                    first = (lo, hi);
                }
                count += 1;
                hull = (hull.0.min(lo), hull.1.max(hi));
            }
        }
        match count {
            0 => None,
            1 => Some(Some(first)),
            _ if hull == span => Some(None),
            _ => Some(Some(hull)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::voronoi::cap_rows::{Columns, PolarCap};
    use crate::construct::voronoi::polygon::{clip_cell, Polygon};
    use crate::sphere::WorldFromEnv;
    use crate::random::Pcg32;

    /// Random polygons (bisectors of a site and its near neighbours, as the relaxation makes
    /// them; also at the poles and around the seam) on every row of a small map: each centre
    /// in the polygon (within the margin) has its longitude in the row's interval, the
    /// intervals take little more than the polygons' centres, and every column that
    /// [`PolygonRows::holds`] accepts lies inside by the margin.
    #[test]
    fn intervals_hold_the_polygon_and_little_else() {
        let mut rng = Pcg32::new(11, 5);
        let (w, h) = (120usize, 60usize);
        let t = LatLongTables::new(w, h);
        let (mut inside, mut taken, mut polygons) = (0usize, 0usize, 0usize);
        let (mut inside_held, mut rows_inner, mut rows_held) = (0usize, 0usize, 0usize);
        let mut rows = PolygonRows::default();
        for case in 0..400 {
            let s = match case {
                0 => Vec3::new(0.0, 1.0, 0.0),
                1 => Vec3::new(0.0, -1.0, 0.0),
                2 => Vec3::new(0.0, 0.0, -1.0),
                _ => crate::sphere::uniform_sphere(&mut rng),
            };
            let spread = [0.03, 0.1, 0.3, 0.8][case % 4];
            let f = crate::sphere::Frame::from_normal(s);
            let k = 3 + (rng.next_u32() % 6) as usize;
            let mut sites = vec![s];
            sites.extend((0..k).map(|j| {
                let a = TAU * (j as f64 + 0.4 * rng.next_f64()) / k as f64;
                let r = spread * (0.5 + rng.next_f64());
                crate::sphere::exp_map(s, (f.s * a.cos() + f.t * a.sin()) * r)
            }));
            // The site's Voronoi polygon among them, as the relaxation clips it.
            let cand: Vec<u32> = (1..=k as u32).collect();
            let (mut poly, mut tmp) = (Polygon::default(), Polygon::default());
            if !clip_cell(s, &cand, &sites[1..], 1.5, &mut poly, &mut tmp) {
                continue;
            }
            polygons += 1;
            let edges: Vec<(Vec3, u32)> = poly.vertices.iter().zip(&poly.edge_of).map(|(&v, e)| (v, e.unwrap())).collect();
            rows.set(s, &edges, &sites, &WorldFromEnv::default());
            let normals: Vec<Vec3> = cand.iter().map(|&t| (s - sites[t as usize]).normalized()).collect();
            // The window of each row: the columns of a cap around the polygon's part of
            // interest, as a move's scan takes them from the cap holding both cells.
            let cap = PolarCap::new(s, (3.0 * spread).min(1.4).cos());
            let s_phi = crate::sphere::theta_phi_from_direction(s).1;
            for y in cap.rows(&t) {
                let (st, ct) = (t.sin_theta[y], t.cos_theta[y]);
                let (first, last) = match cap.columns(&t, y, true) {
                    Columns::None => continue,
                    Columns::All => {
                        let f = (s_phi / TAU * w as f64).floor() as i64 - w as i64 / 2;
                        (f, f + w as i64 - 1)
                    }
                    Columns::Range(f, l) => (f, l),
                };
                let col = TAU / w as f64;
                let span = rows.row(st, ct, first as f64 * col, (last + 1) as f64 * col);
                // The columns a move would take as surely inside: the interval's, one in from
                // each end, when `holds` says so.
                let cols = |phi: f64| phi / col - 0.5;
                let inner = span.map(|(lo, hi)| (cols(lo).ceil() as i64 + 1, cols(hi).floor() as i64 - 1)).filter(|&(a, b)| a <= b);
                let held = inner.filter(|&(a, b)| rows.holds(&t, y, a, b));
                for xu in first..=last {
                    let d = t.direction(xu.rem_euclid(w as i64) as usize, y);
                    let phi = (xu as f64 + 0.5) * col;
                    let in_span = span.is_some_and(|(lo, hi)| (lo..=hi).contains(&phi));
                    let min = normals.iter().map(|n| n.dot(d)).fold(f64::INFINITY, f64::min);
                    if min >= -MARGIN {
                        assert!(in_span, "case {case} row {y} column {xu}: inside (min {min:e}) but outside the interval {span:?}");
                    }
                    if held.is_some_and(|(a, b)| (a..=b).contains(&xu)) {
                        assert!(min >= MARGIN, "case {case} row {y} column {xu}: held inside but min {min:e}");
                        inside_held += 1;
                    }
                    inside += (min > 0.0) as usize;
                    taken += in_span as usize;
                }
                rows_inner += inner.is_some() as usize;
                rows_held += held.is_some() as usize;
            }
        }
        assert!(polygons > 300 && inside > 10_000, "{polygons} polygons, {inside} centres inside");
        // Tight: the intervals take little more than the polygons' own centres (1.12× here;
        // the windows themselves hold 11.9×).
        assert!((taken as f64) < 1.2 * inside as f64, "the intervals take {taken} centres for {inside} inside");
        // `holds` accepts most rows' intervals, one column in from each end (91% of the rows,
        // 77% of the centres inside, here).
        assert!(rows_held as f64 > 0.85 * rows_inner as f64, "{rows_held} of {rows_inner} rows held");
        assert!(inside_held as f64 > 0.7 * inside as f64, "{inside_held} of {inside} centres held");
    }

    #[test]
    fn acos_approx_is_within_its_bound() {
        let mut worst = 0.0f64;
        for i in 0..=400_000 {
            let x = -1.0 + i as f64 / 200_000.0;
            worst = worst.max((acos_approx(x) - x.acos()).abs());
        }
        assert!(worst < 2.5e-8, "worst error {worst:e}");
        assert!(worst > 1e-9, "the bound is not vacuous: {worst:e}");
    }
}
