//! A flat ownership's move that judges only the pixels at the ends of the mover's runs.
//!
//! When site `k` moves from `a` to `b`, its pixels in a row of the lat-long map are read off the
//! owner array: one run `[x_a, x_b]` (checked). Its new pixels in that row are the row's part of
//! its new cell, which lies in the region `S` on `b`'s side of every old neighbour's bisector
//! (the polygon the move is given). Where `S` meets the row in one interval, the new pixels
//! are found by walking from each end of the old run — outwards while `k` gains the next
//! pixel, inwards while it loses it — with exactly the per-pixel test of a full scan
//! (`Traversal::judge`):
//!
//! * a pixel of `k` is lost only to an old neighbour, i.e. only outside `S`; so once a walk
//!   inwards reaches a pixel `k` keeps, every pixel of the old run between the two kept ends
//!   lies in `S` (an interval) and stays `k`'s, and no pixel beyond a lost end can be gained;
//! * a walk outwards stops at a pixel `k` does not gain. If its owner is an old neighbour, that
//!   neighbour beats `b` there, the pixel lies outside `S`, and so does everything beyond it.
//!   If its owner is another site, the pixel may lie in `S` with more of `k`'s new cell
//!   beyond (the new cell has a neighbour the old did not): the walk is then undone and the
//!   move scans its whole cap instead ([`Traversal::scan`]).
//!
//! "One interval" is meant within the row's window, the columns of a cap holding both cells.
//! `S` meets a row in one arc of the full circle unless an edge's great circle turns towards
//! the pole inside the edge with `S` on the pole's side ([`NewRegionRows`]); and one arc meets
//! the window in one interval unless together they span more than the whole row — excluded
//! when `S` lies within 90° of `b`'s longitude (checked on its vertices; a convex polygon in
//! that hemisphere spans less than π of longitude) and the window spans less than half the row.
//! Rows that fail either, rows without an old pixel that `S` reaches, rows whose old pixels are
//! not one run, rows where every old pixel is lost and rows around a pole are judged pixel by
//! pixel, as a full scan does. Per move this judges a few pixels per row instead of every
//! pixel of a cap around both cells (at N = 3000 on a 1k map, ≈ 980).
//!
//! The pixels that change hands are collected and summed in the order of a full scan (rows
//! ascending, columns ascending from 0), as the band scan's are: the sums, and so the rules,
//! do not depend on which scan a move took. The tests compare every walked move of two real
//! builds with a full scan (`VERIFY_WALKS`) and 600 walked Lloyd steps with brute force.

use super::traversal::{sort_row, Change, Traversal};
use crate::construct::voronoi::cap_rows::{wrapped_runs, Columns, PolarCap};
use crate::construct::voronoi::cell::Cap;
use crate::construct::voronoi::latlong_tables::LatLongTables;
use crate::sphere::{Vec3, WorldFromEnv};

/// Slack on `cos θ` of the latitude ranges below: far above the rounding of the vertices, far
/// below the spacing of the rows of any map (~3e-4 for 50 megapixels).
const Y_SLACK: f64 = 1e-9;

/// Slack on a plane's `n_y` when deciding on which side of it a pole lies.
const POLE_SLACK: f64 = 1e-10;

/// Slack on the horizontal projections of the region's vertices (see [`NewRegionRows::of`]).
const LONGITUDE_SLACK: f64 = 1e-9;

/// The most edges whose rows need a pixel-by-pixel test ([`NewRegionRows::of`]).
const MAX_SPLITS: usize = 16;

/// What the walk needs to know of the region `S` holding the new cell, in the map's frame:
/// the rows it may reach and the rows where its part may fall in two pieces.
pub(super) struct NewRegionRows {
    /// Range of `cos θ` of the region.
    y_lo: f64,
    y_hi: f64,
    /// Ranges of `cos θ` of the rows that meet an edge twice with the region between the two
    /// crossings' outer sides.
    splits: [(f64, f64); MAX_SPLITS],
    splits_len: usize,
}

impl NewRegionRows {
    /// The rows of the polygon `poly` of `b` (world frame; vertex `i` starts the edge on the
    /// bisector of `b` and `sites[poly[i].1]`), for a map rotated by `rot`; `None` when the
    /// walk should not be used (an edge's plane is horizontal, or too many edges split rows).
    ///
    /// Along an edge (an arc shorter than π) `cos θ` is monotonic unless the arc holds its
    /// great circle's point nearest to a pole. If it holds the northernmost point `t`, the rows
    /// with `cos θ` between the higher end's and `t`'s cross the edge twice; when the region
    /// lies on the pole's side of the plane (`n_y > 0`) its part of such a row is the row
    /// *outside* the two crossings — possibly two pieces. Likewise for the southernmost point.
    /// Every other row meets each edge at most once, and a row the boundary of a convex
    /// region crosses only twice meets it in one interval.
    pub fn of(b: Vec3, poly: &[(Vec3, u32)], sites: &[Vec3], rot: &WorldFromEnv) -> Option<Self> {
        let mut r = NewRegionRows { y_lo: f64::INFINITY, y_hi: f64::NEG_INFINITY, splits: [(0.0, 0.0); MAX_SPLITS], splits_len: 0 };
        let (mut north, mut south) = (true, true);
        // The region must lie within 90° of b's longitude (see `scan_walk`).
        let bm = rot.apply_inverse(b);
        let (ux, uz) = (bm.x, bm.z);
        let ul = (ux * ux + uz * uz).sqrt();
        for (i, &(v0, t)) in poly.iter().enumerate() {
            let n = rot.apply_inverse((b - sites[t as usize]).normalized());
            let (v0, v1) = (rot.apply_inverse(v0), rot.apply_inverse(poly[(i + 1) % poly.len()].0));
            if v0.x * ux + v0.z * uz <= LONGITUDE_SLACK * ul {
                return None;
            }
            north &= n.y >= -POLE_SLACK;
            south &= n.y <= POLE_SLACK;
            let (mut lo, mut hi) = (v0.y.min(v1.y), v0.y.max(v1.y));
            // The plane's points nearest to the poles, ±(ŷ − n_y n)/|…|; none for a
            // horizontal plane, whose every point is at one latitude.
            let top = Vec3::new(-n.y * n.x, 1.0 - n.y * n.y, -n.y * n.z).try_normalized()?;
            let axis = v0.cross(v1);
            let on_arc = |p: Vec3| v0.cross(p).dot(axis) >= -1e-12 && p.cross(v1).dot(axis) >= -1e-12;
            let mut split = None;
            if on_arc(top) {
                hi = hi.max(top.y);
                if n.y > -POLE_SLACK {
                    split = Some((v0.y.max(v1.y) - Y_SLACK, top.y + Y_SLACK));
                }
            } else if on_arc(top * -1.0) {
                lo = lo.min(-top.y);
                if n.y < POLE_SLACK {
                    split = Some((-top.y - Y_SLACK, v0.y.min(v1.y) + Y_SLACK));
                }
            }
            if let Some(s) = split {
                if r.splits_len == MAX_SPLITS {
                    return None;
                }
                r.splits[r.splits_len] = s;
                r.splits_len += 1;
            }
            r.y_lo = r.y_lo.min(lo - Y_SLACK);
            r.y_hi = r.y_hi.max(hi + Y_SLACK);
        }
        // A region on a pole's side of every edge holds the pole.
        if north {
            r.y_hi = 1.0;
        }
        if south {
            r.y_lo = -1.0;
        }
        Some(r)
    }

    /// Whether the region may reach the row of `cos θ = ct`.
    #[inline]
    fn reaches(&self, ct: f64) -> bool {
        (self.y_lo..=self.y_hi).contains(&ct)
    }

    /// Whether the region's part of the row of `cos θ = ct` may fall in two pieces.
    #[inline]
    fn may_split(&self, ct: f64) -> bool {
        self.splits[..self.splits_len].iter().any(|&(lo, hi)| (lo..=hi).contains(&ct))
    }
}

/// Tests set this to follow every walked move by a scan of its whole cap, which must change
/// nothing (a second scan of a move's pixels hands over none of them).
#[cfg(test)]
pub(crate) static VERIFY_WALKS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// One row of a walk: where its pixels are and how to find their directions.
struct Row<'r> {
    y: usize,
    /// Width of the map.
    w: usize,
    tables: &'r LatLongTables,
    st: f64,
    ct: f64,
    rot: Option<&'r WorldFromEnv>,
}

impl Row<'_> {
    /// The wrapped column of unwrapped column `x` (within a row of the window).
    #[inline]
    fn wrap(&self, x: i64) -> usize {
        let w = self.w as i64;
        (if x < 0 { x + w } else if x >= w { x - w } else { x }) as usize
    }

    /// World-frame direction of the centre of wrapped column `xw`.
    #[inline]
    fn direction(&self, xw: usize) -> Vec3 {
        let d = self.tables.direction_in_row(xw, self.st, self.ct);
        match self.rot {
            Some(r) => r.apply(d),
            None => d,
        }
    }
}

/// The run of `k` in the window `f..=l` (unwrapped) of a row whose owners are `owners`, as
/// unwrapped columns: `Ok(None)` without a pixel of `k`, `Err(())` when its pixels are not
/// one run.
#[inline]
fn run_of(owners: &[u32], k: u32, f: i64, l: i64) -> Result<Option<(i64, i64)>, ()> {
    let w = owners.len();
    // The window as one or two slices, in order.
    let start = f.rem_euclid(w as i64) as usize;
    let len = (l - f + 1) as usize;
    let (a, b) = if start + len <= w { (&owners[start..start + len], &owners[..0]) } else { (&owners[start..], &owners[..start + len - w]) };
    if len <= 64 {
        // Most windows (16–63 pixels at N = 3000 on a 1024×512 map): the whole window as one
        // bit mask, compared without a branch per pixel, then the run from its bits.
        let m = if b.is_empty() { eq_mask(a, k) } else { eq_mask(a, k) | eq_mask(b, k) << a.len() };
        if m == 0 {
            return Ok(None);
        }
        let first = m.trailing_zeros();
        let run_end = first + (!(m >> first)).trailing_zeros();
        return if run_end < 64 && m >> run_end != 0 { Err(()) } else { Ok(Some((f + first as i64, f + run_end as i64 - 1))) };
    }
    // k's first pixel, the end of the run it starts, and no pixel of k after that end.
    let end_in = |s: &[u32], p: usize| p + s[p..].iter().position(|&o| o != k).unwrap_or(s.len() - p);
    let (first, run_end) = if let Some(p) = a.iter().position(|&o| o == k) {
        let e = end_in(a, p);
        // A run reaching the end of `a` continues into `b`.
        (p, if e == a.len() { a.len() + end_in(b, 0) } else { e })
    } else if let Some(p) = b.iter().position(|&o| o == k) {
        (a.len() + p, a.len() + end_in(b, p))
    } else {
        return Ok(None);
    };
    let (rest_a, rest_b) = (&a[run_end.min(a.len())..], &b[run_end.saturating_sub(a.len())..]);
    if rest_a.contains(&k) || rest_b.contains(&k) {
        Err(())
    } else {
        Ok(Some((f + first as i64, f + run_end as i64 - 1)))
    }
}

/// Bit `i` set where `s[i] == k` (`s.len() ≤ 64`), eight owners at a time and without a
/// branch per pixel (the compiler turns part of each eight into vector compares; the gain is
/// the branches the early-exit scans mispredicted, not fewer instructions).
#[inline]
fn eq_mask(s: &[u32], k: u32) -> u64 {
    debug_assert!(s.len() <= 64);
    let mut m = 0u64;
    let mut chunks = s.chunks_exact(8);
    let mut base = 0;
    for c in &mut chunks {
        let mut bits = 0u64;
        for (i, &o) in c.iter().enumerate() {
            bits |= ((o == k) as u64) << i;
        }
        m |= bits << base;
        base += 8;
    }
    for (i, &o) in chunks.remainder().iter().enumerate() {
        m |= ((o == k) as u64) << (base + i);
    }
    m
}

impl Traversal<'_, '_, '_> {
    /// The flat move of k to `b` whose old and new cells lie in `cap` and whose new cell lies in
    /// the region `rows` describes (see the module documentation). The changes are collected
    /// first and summed in the order of a full scan of the cap (rows ascending, columns
    /// ascending), so that the sums — and the rules — are bit for bit those of that scan; a
    /// move that needs the full scan after all is undone and scanned.
    pub(super) fn scan_walk(&mut self, cap: Cap, rows: &NewRegionRows) {
        let field = self.field;
        let map = field.map();
        let w = map.width();
        let wi = w as i64;
        let tables = field.latlong_tables().expect("a flat ownership is lat-long");
        let rot = &map.world_from_env;
        let pc = PolarCap::new(rot.apply_inverse(cap.0), cap.1);
        let k = self.k;
        let mut changes = std::mem::take(&mut self.own.flat_changes);
        changes.clear();
        let mut rescan = false;
        for y in pc.rows(tables) {
            if rescan {
                break;
            }
            let (f, l) = match pc.columns(tables, y, true) {
                Columns::None => continue,
                Columns::All => {
                    self.judge_into(y, 0, wi - 1, &mut changes);
                    continue;
                }
                Columns::Range(f, l) => (f, l),
            };
            let ct = tables.cos_theta[y];
            // Rows where the region's part may fall in two pieces, or whose window spans more
            // than half the row (see the module documentation), are judged whole.
            if rows.may_split(ct) || 2 * (l - f + 2) > wi {
                self.judge_into(y, f, l, &mut changes);
                continue;
            }
            let (first, last) = match run_of(&self.own.pixel_owner[y * w..(y + 1) * w], k, f, l) {
                Ok(Some(run)) => run,
                Ok(None) => {
                    if rows.reaches(ct) {
                        self.judge_into(y, f, l, &mut changes);
                    }
                    continue;
                }
                Err(()) => {
                    self.judge_into(y, f, l, &mut changes);
                    continue;
                }
            };
            let row = Row { y, w, tables, st: tables.sin_theta[y], ct, rot: (!rot.is_identity()).then_some(rot) };
            let start = changes.len();
            // The left end: k keeps `first` and gains leftwards, or loses it and rightwards
            // until a pixel it keeps.
            let kept_left = if self.walk_keeps(&row, first, &mut changes) {
                rescan |= self.walk_gaining(&row, first - 1, f, -1, &mut changes);
                first
            } else {
                let mut x = first + 1;
                while x <= last && !self.walk_keeps(&row, x, &mut changes) {
                    x += 1;
                }
                x
            };
            if kept_left > last {
                // Every old pixel lost: the new ones, if any, lie elsewhere in the row.
                self.undo(&mut changes, start);
                self.judge_into(y, f, l, &mut changes);
                continue;
            }
            // The right end, down to the kept pixel found from the left.
            if last == kept_left || self.walk_keeps(&row, last, &mut changes) {
                rescan |= self.walk_gaining(&row, last + 1, l, 1, &mut changes);
            } else {
                let mut x = last - 1;
                while x > kept_left && !self.walk_keeps(&row, x, &mut changes) {
                    x -= 1;
                }
            }
            sort_row(&mut changes[start..]);
        }
        self.own.walk_stats.0 += 1;
        if rescan {
            self.own.walk_stats.1 += 1;
            self.undo(&mut changes, 0);
            self.own.flat_changes = changes;
            self.scan(Some(cap));
            return;
        }
        self.record_all(&changes);
        self.own.flat_changes = changes;
        #[cfg(test)]
        if VERIFY_WALKS.load(std::sync::atomic::Ordering::Relaxed) {
            let before = self.own.moments.clone();
            self.scan(Some(cap));
            assert!(before == self.own.moments, "a walked move of site {k} left pixels that a scan of its cap hands over");
        }
    }

    /// Gives the pixels of `changes[start..]` back to their old owners and drops them.
    fn undo(&mut self, changes: &mut Vec<Change>, start: usize) {
        let w = self.field.map().width();
        for &(y, xw, from, _) in changes[start..].iter().rev() {
            self.own.pixel_owner[y as usize * w + xw as usize] = from;
        }
        changes.truncate(start);
    }

    /// Judges k's pixel at unwrapped column `x` of `row`, handing it over (noted in `changes`)
    /// if lost; returns whether k keeps it.
    #[inline]
    fn walk_keeps(&mut self, row: &Row, x: i64, changes: &mut Vec<Change>) -> bool {
        let (k, xw) = (self.k, row.wrap(x));
        let new = self.judge(row.direction(xw), k);
        if new != k {
            self.own.pixel_owner[row.y * row.w + xw] = new;
            changes.push((row.y as u32, xw as u32, k, new));
        }
        new == k
    }

    /// Walks from unwrapped column `x` by `step` up to `end` (inclusive) while k gains the
    /// pixels (noted in `changes`); returns whether it stopped at a pixel of a site that is not
    /// an old neighbour (see the module documentation).
    #[inline]
    fn walk_gaining(&mut self, row: &Row, mut x: i64, end: i64, step: i64, changes: &mut Vec<Change>) -> bool {
        let k = self.k;
        while (x - end) * step <= 0 {
            let xw = row.wrap(x);
            let idx = row.y * row.w + xw;
            let o = self.own.pixel_owner[idx];
            if self.judge(row.direction(xw), o) != k {
                return !self.old_planes.contains(&o);
            }
            self.own.pixel_owner[idx] = k;
            changes.push((row.y as u32, xw as u32, o, k));
            x += step;
        }
        false
    }

    /// Judges every pixel of the unwrapped columns `f..=l` of row `y` as a full scan does,
    /// noting the changes in `changes` (columns ascending).
    fn judge_into(&mut self, y: usize, f: i64, l: i64, changes: &mut Vec<Change>) {
        for (x0, x1) in wrapped_runs(f, l, self.field.map().width()) {
            self.judge_run_into(y, x0, x1, changes);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::run_of;

    /// `run_of` by its definition: the unwrapped columns of `k` in the window, checked for
    /// being consecutive.
    fn brute(owners: &[u32], k: u32, f: i64, l: i64) -> Result<Option<(i64, i64)>, ()> {
        let w = owners.len() as i64;
        let hits: Vec<i64> = (f..=l).filter(|&x| owners[x.rem_euclid(w) as usize] == k).collect();
        match (hits.first(), hits.last()) {
            (None, _) | (_, None) => Ok(None),
            (Some(&a), Some(&b)) if b - a + 1 == hits.len() as i64 => Ok(Some((a, b))),
            _ => Err(()),
        }
    }

    #[test]
    fn finds_the_run_in_every_window_as_its_definition() {
        // Rows of 12 pixels, owners 0..3, so that runs, broken runs and runs across the seam
        // all occur; windows of every start (negative and past the row: unwrapped) and length.
        let mut state = 99u64;
        let mut checked = [0usize; 3];
        for _ in 0..300 {
            let row: Vec<u32> = (0..12)
                .map(|_| {
                    state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    ((state >> 33) % 3) as u32
                })
                .collect();
            for f in -12..24i64 {
                for len in 1..=12i64 {
                    let l = f + len - 1;
                    let want = brute(&row, 1, f, l);
                    assert_eq!(run_of(&row, 1, f, l), want, "row {row:?}, window {f}..={l}");
                    checked[match want {
                        Ok(None) => 0,
                        Ok(Some(_)) => 1,
                        Err(()) => 2,
                    }] += 1;
                }
            }
        }
        assert!(checked.iter().all(|&c| c > 1000), "every outcome exercised: {checked:?}");
    }

    /// The same on rows of 150 pixels made of runs 1–40 long, with windows up to the whole
    /// row: those of at most 64 pixels take the bit-mask path (runs across its 8-pixel chunks
    /// and across the seam), longer ones the scan.
    #[test]
    fn finds_long_runs_in_short_and_long_windows() {
        let mut state = 7u64;
        let mut next = |m: u64| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) % m
        };
        let mut checked = [[0usize; 3]; 2];
        for _ in 0..60 {
            let mut row = Vec::new();
            while row.len() < 150 {
                let (owner, len) = (next(3) as u32, 1 + next(40) as usize);
                row.extend(std::iter::repeat_n(owner, len.min(150 - row.len())));
            }
            for f in (-150..300i64).step_by(7) {
                for len in 1..=150i64 {
                    let l = f + len - 1;
                    let want = brute(&row, 1, f, l);
                    assert_eq!(run_of(&row, 1, f, l), want, "row {row:?}, window {f}..={l}");
                    checked[(len > 64) as usize][match want {
                        Ok(None) => 0,
                        Ok(Some(_)) => 1,
                        Err(()) => 2,
                    }] += 1;
                }
            }
        }
        assert!(checked.iter().flatten().all(|&c| c > 500), "every outcome on both paths: {checked:?}");
    }
}
