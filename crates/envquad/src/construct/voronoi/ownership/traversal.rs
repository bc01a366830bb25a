//! The traversal of one move: the pixels whose owner a move of one site changes, found on the
//! pyramid or, once the ownership is flat, by scanning rows, and handed over in the sites' sums.

use super::{join, Ownership, Sums, EPS, MIXED, NONE};
use crate::construct::voronoi::cap_rows::{clip_run, for_each_run, wrapped_runs, Columns, PolarCap};
use crate::construct::voronoi::cell::{may_meet, Cap};
use crate::construct::voronoi::pyramid::{Node, PixelField};
use crate::sphere::Vec3;
// Named only in doc links.
#[cfg(doc)]
use {super::BAND_MIN_ROWS, crate::construct::voronoi::polygon_rows::PolygonRows};

pub(super) struct Traversal<'a, 'f, 'm> {
    pub(super) field: &'a PixelField<'m>,
    pub(super) sites: &'a [Vec3],
    /// The site that changes, and its new direction.
    pub(super) k: u32,
    pub(super) b: Vec3,
    pub(super) own: &'f mut Ownership,
    pub(super) changed: &'f mut Vec<u32>,
    pub(super) stamp: u64,
    /// Unit normals `b − ω_j` of the bisectors bounding a region that holds k's new cell, and a
    /// cap holding it. For a move these are the old neighbours' bisectors with the new
    /// direction, so a node k owns and that lies inside all of them stays k's.
    pub(super) new_cut: Vec<Vec3>,
    pub(super) new_bound: Option<Cap>,
    /// For a move: unit normals `a − ω_j` of the old cell's bisectors (old direction `a`) and a
    /// cap holding the old cell.
    pub(super) old: Option<(Vec<Vec3>, Option<Cap>)>,
    /// The old neighbours and their directions, contiguous (empty for an insertion).
    pub(super) old_planes: &'a [u32],
    pub(super) old_dirs: Vec<Vec3>,
    /// A pixel of k whose dot product with `b` exceeds this stays k's (see [`Ownership::apply`]).
    pub(super) k_safe_cos: f64,
    /// The last site whose bisector with `b` a node was tested against, and its unit normal.
    pub(super) last_bisector: (u32, Vec3),
}

/// Pixel transfers summed per (from, to) pair: a leaf or a scan rarely has more than a few
/// pairs, and each site's running sums are touched once per pair, not per pixel.
#[derive(Default)]
struct Transfers {
    pairs: [(u32, u32, Sums); 4],
    len: usize,
}

/// True when `node`'s cap lies wholly on the positive side of plane `n`.
#[inline]
fn wholly_inside(node: &Node, n: Vec3) -> bool {
    node.cos_r >= 0.0 && node.center.dot(n) > node.sin_r + EPS
}

/// True when `node`'s cap lies wholly on the negative side of plane `n`.
#[inline]
fn wholly_outside(node: &Node, n: Vec3) -> bool {
    node.cos_r >= 0.0 && node.center.dot(n) < -node.sin_r - EPS
}

impl Traversal<'_, '_, '_> {
    /// Wins `k` (at `b`) a point whose dot products with `b` and `ω_o` are `dk`, `do_`?
    #[inline]
    fn k_beats(&self, dk: f64, do_: f64, o: u32) -> bool {
        dk > do_ || (dk == do_ && self.k < o)
    }

    fn transfer_node(&mut self, ni: usize, from: u32, to: u32) {
        let m = Sums::of(&self.field.moments[ni]);
        self.own.moments[from as usize].sub(&m);
        self.own.moments[to as usize].add(&m);
        self.note(from, to);
    }

    fn note(&mut self, from: u32, to: u32) {
        for s in [from, to] {
            let v = &mut self.own.version[s as usize];
            if *v != self.stamp {
                *v = self.stamp;
                self.changed.push(s);
            }
        }
    }

    /// The unit normal `b − ω_o` of the bisector of `b` and site `o`, cached for the last `o`:
    /// neighbouring nodes mostly carry the same label.
    #[inline]
    fn bisector_with(&mut self, o: u32) -> Vec3 {
        if self.last_bisector.0 != o {
            self.last_bisector = (o, (self.b - self.sites[o as usize]).normalized());
        }
        self.last_bisector.1
    }

    /// Can `node` hold a pixel of k's new cell?
    #[inline]
    fn may_hold_new(&self, node: &Node) -> bool {
        self.new_bound.as_ref().is_none_or(|c| may_meet(node, c)) && !self.new_cut.iter().any(|&n| wholly_outside(node, n))
    }

    /// Can `node` hold a pixel of k's old cell?
    #[inline]
    fn may_hold_old(&self, node: &Node) -> bool {
        self.old.as_ref().is_some_and(|(cut, bound)| bound.as_ref().is_none_or(|c| may_meet(node, c)) && !cut.iter().any(|&n| wholly_outside(node, n)))
    }

    /// Updates node `ni`'s pixels; returns its new label.
    pub(super) fn visit(&mut self, ni: usize) -> u32 {
        let node = &self.field.nodes[ni];
        if !node.valid {
            return NONE;
        }
        let k = self.k;
        let label = self.own.node_owner[ni];
        // The cheapest test that settles the node first: one plane for another site's node,
        // k's new region for k's own, both cells' regions only for a mixed node.
        if label != MIXED && label != k {
            // Only k can take pixels from their owner o: those on b's side of their bisector.
            let v = self.bisector_with(label);
            if wholly_outside(node, v) {
                return label;
            }
            if wholly_inside(node, v) {
                self.transfer_node(ni, label, k);
                self.own.node_owner[ni] = k;
                return k;
            }
            if !self.may_hold_new(node) {
                return label;
            }
        } else if label == k {
            // k keeps the node if it is on k's side of every old neighbour's bisector.
            if self.new_cut.iter().all(|&n| wholly_inside(node, n)) {
                return k;
            }
        } else if !self.may_hold_new(node) && !self.may_hold_old(node) {
            return label;
        }
        if node.child_count == 0 {
            let l = self.leaf(ni, label);
            self.own.node_owner[ni] = l;
            return l;
        }
        let kids = node.first_child as usize..node.first_child as usize + node.child_count as usize;
        if label != MIXED {
            // The children's labels are stale under a uniform node.
            for ch in kids.clone() {
                self.own.node_owner[ch] = if self.field.nodes[ch].valid { label } else { NONE };
            }
        }
        let mut common = NONE;
        for ch in kids {
            common = join(common, self.visit(ch));
        }
        self.own.node_owner[ni] = common;
        common
    }

    /// The new owner of a pixel at `d` owned by `o`: exactly the oracle's comparison (largest
    /// dot product, ties to the lower index) among the sites that can take it.
    #[inline]
    pub(super) fn judge(&self, d: Vec3, o: u32) -> u32 {
        self.judge_among(d, o, self.old_planes.iter().copied().zip(self.old_dirs.iter().copied()))
    }

    /// [`Traversal::judge`] with k's old neighbours narrowed to `near`: those that could beat
    /// `b` somewhere in the pixels judged (a neighbour whose bisector has them all on b's
    /// side never can, so leaving it out changes no decision).
    #[inline]
    fn judge_among(&self, d: Vec3, o: u32, near: impl Iterator<Item = (u32, Vec3)>) -> u32 {
        let (k, dk) = (self.k, d.dot(self.b));
        if o != k {
            // Only k can take a pixel from its owner o.
            return if self.k_beats(dk, d.dot(self.sites[o as usize]), o) { k } else { o };
        }
        if dk > self.k_safe_cos {
            return k;
        }
        // k's pixel goes to the nearest of b and k's old neighbours.
        let (mut best, mut bv) = (k, dk);
        for (j, dir) in near {
            let dj = d.dot(dir);
            if dj > bv || (dj == bv && j < best) {
                best = j;
                bv = dj;
            }
        }
        best
    }

    /// Notes that the pixel at `d` (solid angle `sr`, radiance `rgb`) passes from `from` to `to`.
    #[inline]
    fn record(&mut self, tr: &mut Transfers, from: u32, to: u32, d: Vec3, sr: f64, rgb: [f32; 3]) {
        let slot = match tr.pairs[..tr.len].iter().position(|e| e.0 == from && e.1 == to) {
            Some(p) => p,
            None => {
                if tr.len == tr.pairs.len() {
                    self.flush(tr);
                }
                tr.pairs[tr.len] = (from, to, Sums::default());
                tr.len += 1;
                tr.len - 1
            }
        };
        tr.pairs[slot].2.add_pixel(d, sr, rgb, self.field.norm());
    }

    /// Applies the summed transfers and empties `tr`.
    fn flush(&mut self, tr: &mut Transfers) {
        for (from, to, m) in &tr.pairs[..tr.len] {
            self.own.moments[*from as usize].sub(m);
            self.own.moments[*to as usize].add(m);
            self.note(*from, *to);
        }
        tr.len = 0;
    }

    /// Pixel by pixel ([`Traversal::judge`]); returns the leaf's new label.
    fn leaf(&mut self, ni: usize, label: u32) -> u32 {
        let field = self.field;
        let node = field.nodes[ni];
        let map = field.map();
        let w = map.width();
        let (rot, identity) = (&map.world_from_env, map.world_from_env.is_identity());
        let tables = field.latlong_tables();
        let mut common = NONE;
        let mut tr = Transfers::default();
        // The old neighbours that can take one of k's pixels here: not those whose bisector
        // with b has the whole leaf on b's side (`new_cut` holds their unit normals, in the
        // order of `old_planes`).
        let mut near = [(0u32, Vec3::ZERO); 16];
        let mut near_len = 0;
        let mut narrowed = (label == MIXED || label == self.k) && self.new_cut.len() == self.old_planes.len();
        if narrowed {
            for ((&j, &dir), &n) in self.old_planes.iter().zip(&self.old_dirs).zip(&self.new_cut) {
                if !wholly_inside(&node, n) {
                    if near_len == near.len() {
                        narrowed = false;
                        break;
                    }
                    near[near_len] = (j, dir);
                    near_len += 1;
                }
            }
        }
        for y in node.y0 as usize..node.y1 as usize {
            let row = &map.image.data[y * w..(y + 1) * w];
            let (st, ct, row_sr) = match tables {
                Some(t) => (t.sin_theta[y], t.cos_theta[y], t.row_sr[y]),
                None => (0.0, 0.0, 0.0),
            };
            for x in node.x0 as usize..node.x1 as usize {
                let idx = y * w + x;
                let (d, sr) = match tables {
                    Some(t) => {
                        let d = t.direction_in_row(x, st, ct);
                        (if identity { d } else { rot.apply(d) }, row_sr)
                    }
                    None => match field.direction(x, y) {
                        Some(d) => (d, field.solid_angle_sr(x, y)),
                        None => continue,
                    },
                };
                let o = if label == MIXED { self.own.pixel_owner[idx] } else { label };
                let new = if narrowed { self.judge_among(d, o, near[..near_len].iter().copied()) } else { self.judge(d, o) };
                if new != o {
                    self.record(&mut tr, o, new, d, sr, row[x]);
                }
                self.own.pixel_owner[idx] = new;
                common = join(common, new);
            }
        }
        self.flush(&mut tr);
        common
    }

    /// A flat ownership's move: every pixel whose centre may lie in `cap` (`None`: every
    /// pixel), row by row, by [`Traversal::judge`] — except k's pixels well inside the cap
    /// of cosine [`Traversal::k_safe_cos`] around `b`, which stay k's and are only counted.
    pub(super) fn scan(&mut self, cap: Option<Cap>) {
        let field = self.field;
        let map = field.map();
        let (w, h) = (map.width(), map.height());
        let tables = field.latlong_tables().expect("a flat ownership is lat-long");
        let rot = map.world_from_env;
        let safe = (self.k_safe_cos < 1.0).then(|| PolarCap::new(rot.apply_inverse(self.b), self.k_safe_cos));
        let mut changes = std::mem::take(&mut self.own.flat_changes);
        changes.clear();
        let mut run = |t: &mut Self, y: usize, x0: usize, x1: usize| {
            let (a, b) = match &safe {
                Some(c) => clip_run(x0, x1, w, c.columns(tables, y, false)),
                None => (x0, x0),
            };
            t.judge_run_into(y, x0, a, &mut changes);
            t.judge_others_into(y, a, b, &mut changes);
            t.judge_run_into(y, b, x1, &mut changes);
        };
        match cap {
            Some((c, cos_r, _)) => for_each_run(tables, rot.apply_inverse(c), cos_r, |y, x0, x1| run(self, y, x0, x1)),
            None => (0..h).for_each(|y| run(self, y, 0, w)),
        }
        self.record_all(&changes);
        self.own.flat_changes = changes;
    }

    /// Whether [`Traversal::scan_band`] should take a flat move from `from` whose cells lie in
    /// `cap`: when the cap's radius spans at least [`BAND_MIN_ROWS`] rows, and k's old and new
    /// directions are not within 1e-4 of an old neighbour — there the margins of
    /// [`PolygonRows`] on the unit bisector normals would no longer dominate the rounding of the
    /// owners' dot products, scaled by the sites' distance.
    pub(super) fn band_pays(&self, cap: Cap, from: Vec3) -> bool {
        let rows = cap.2.atan2(cap.1) * self.field.map().height() as f64 / std::f64::consts::PI;
        rows >= self.own.band_min_rows && self.apart(from) && self.apart(self.b)
    }

    /// Whether `d` lies at least 1e-4 from every old neighbour, so that the unit normals of its
    /// bisectors with them are accurate far beyond the margins of the row computations.
    pub(super) fn apart(&self, d: Vec3) -> bool {
        self.old_dirs.iter().all(|&o| (d - o).length_squared() >= 1e-8)
    }

    /// A flat ownership's move of k from `from` to `b`, as [`Traversal::scan`] but in each row
    /// of `cap` (holding the old and the new cell) only the columns that k's old cell or `b`'s
    /// side of the old neighbours' bisectors may cover ([`PolygonRows`]; that region holds k's
    /// new cell): a pixel outside both is not k's and cannot become k's — an old neighbour
    /// beats `b` there, and its owner is at least as near as that neighbour. Within the
    /// columns surely on `b`'s side of every old neighbour's bisector ([`PolygonRows::holds`])
    /// k's pixels stay k's and are not judged (see [`Traversal::judge`]).
    pub(super) fn scan_band(&mut self, cap: Cap, from: Vec3, old_poly: &[(Vec3, u32)], new_poly: &[(Vec3, u32)]) {
        let field = self.field;
        let map = field.map();
        let w = map.width();
        let tables = field.latlong_tables().expect("a flat ownership is lat-long");
        let rot = map.world_from_env;
        // Taken for the scan (leaving empty Vecs, no allocation) and put back with its capacity.
        let mut band = std::mem::take(&mut self.own.band);
        let (old, new) = &mut band;
        old.set(from, old_poly, self.sites, &rot);
        new.set(self.b, new_poly, self.sites, &rot);
        let c = rot.apply_inverse(cap.0);
        let pc = PolarCap::new(c, cap.1);
        let phi_c = pc.phi_c();
        let rad_per_col = std::f64::consts::TAU / w as f64;
        let col_of = |phi: f64| phi / rad_per_col - 0.5;
        let wi = w as i64;
        // The pixels handed over, summed at the end in the order of a scan of the whole cap
        // (columns ascending in each row, also across the seam), so that the sums do not
        // depend on the kind of scan.
        let mut changes = std::mem::take(&mut self.own.flat_changes);
        changes.clear();
        // Unwrapped columns [a, b] (fewer than a row) of row y, judged or (`own`) only k's
        // pixels skipped.
        let run = |t: &mut Self, changes: &mut Vec<Change>, y: usize, a: i64, b: i64, own: bool| {
            for (x0, x1) in wrapped_runs(a, b, w) {
                if own {
                    t.judge_others_into(y, x0, x1, changes);
                } else {
                    t.judge_run_into(y, x0, x1, changes);
                }
            }
        };
        for y in pc.rows(tables) {
            let (f, l) = match pc.columns(tables, y, true) {
                Columns::None => continue,
                Columns::All => {
                    let f = col_of(phi_c).floor() as i64 - wi / 2;
                    (f, f + wi - 1)
                }
                Columns::Range(f, l) => (f, l),
            };
            let (wl, wh) = (f as f64 * rad_per_col, (l + 1) as f64 * rad_per_col);
            let (st, ct) = (tables.sin_theta[y], tables.cos_theta[y]);
            let new_span = new.row(st, ct, wl, wh);
            let span = match (old.row(st, ct, wl, wh), new_span) {
                (Some(a), Some(b)) => (a.0.min(b.0), a.1.max(b.1)),
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => continue,
            };
            let first = (col_of(span.0).ceil() as i64).max(f);
            let last = (col_of(span.1).floor() as i64).min(l);
            if first > last {
                continue;
            }
            // The columns surely inside b's side of every old neighbour's bisector: a pixel of
            // k there stays k's; one of another site is judged.
            let inner = new_span
                .map(|(lo, hi)| ((col_of(lo).ceil() as i64 + 1).max(first), (col_of(hi).floor() as i64 - 1).min(last)))
                .filter(|&(x1, x2)| x1 <= x2 && new.holds(tables, y, x1, x2));
            let start = changes.len();
            match inner {
                Some((x1, x2)) => {
                    run(self, &mut changes, y, first, x1 - 1, false);
                    run(self, &mut changes, y, x1, x2, true);
                    run(self, &mut changes, y, x2 + 1, last, false);
                }
                None => run(self, &mut changes, y, first, last, false),
            }
            sort_row(&mut changes[start..]);
        }
        self.record_all(&changes);
        self.own.flat_changes = changes;
        self.own.band = band;
    }

    /// The pixels `[x0, x1)` of row `y` judged as [`Traversal::scan`] judges them, the ones
    /// that change hands handed over and noted in `changes` (columns ascending).
    #[inline]
    pub(super) fn judge_run_into(&mut self, y: usize, x0: usize, x1: usize, changes: &mut Vec<Change>) {
        let field = self.field;
        let map = field.map();
        let w = map.width();
        let t = field.latlong_tables().expect("a flat ownership is lat-long");
        let (rot, identity) = (&map.world_from_env, map.world_from_env.is_identity());
        let (st, ct) = (t.sin_theta[y], t.cos_theta[y]);
        for x in x0..x1 {
            let idx = y * w + x;
            let o = self.own.pixel_owner[idx];
            let d = t.direction_in_row(x, st, ct);
            let new = self.judge(if identity { d } else { rot.apply(d) }, o);
            if new != o {
                self.own.pixel_owner[idx] = new;
                changes.push((y as u32, x as u32, o, new));
            }
        }
    }

    /// [`Traversal::judge_run_into`] for the pixels `[x0, x1)` of row `y` that k does not
    /// own: the columns lie well inside k's new cell, where k's pixels stay k's.
    #[inline]
    fn judge_others_into(&mut self, y: usize, x0: usize, x1: usize, changes: &mut Vec<Change>) {
        let w = self.field.map().width();
        for x in x0..x1 {
            if self.own.pixel_owner[y * w + x] != self.k {
                self.judge_run_into(y, x, x + 1, changes);
            }
        }
    }

    /// Sums the hand-overs `changes` into the sites' moments, in their order.
    pub(super) fn record_all(&mut self, changes: &[Change]) {
        let field = self.field;
        let map = field.map();
        let (w, rot) = (map.width(), &map.world_from_env);
        let tables = field.latlong_tables().expect("a flat ownership is lat-long");
        let identity = rot.is_identity();
        let mut tr = Transfers::default();
        for &(y, xw, from, to) in changes {
            let (y, xw) = (y as usize, xw as usize);
            let d = tables.direction(xw, y);
            self.record(&mut tr, from, to, if identity { d } else { rot.apply(d) }, tables.row_sr[y], map.image.data[y * w + xw]);
        }
        self.flush(&mut tr);
    }
}

/// A pixel a flat move hands over: row, wrapped column, old and new owner. The three flat
/// scans collect these and sum them in one order — rows ascending, columns ascending from 0 —
/// so that the sites' sums do not depend on which scan a move took.
pub(super) type Change = (u32, u32, u32, u32);

/// Orders one row's hand-overs by column, as a scan of the row from column 0 meets them.
#[inline]
pub(super) fn sort_row(changes: &mut [Change]) {
    if !changes.is_sorted_by_key(|c| c.1) {
        changes.sort_unstable_by_key(|c| c.1);
    }
}
