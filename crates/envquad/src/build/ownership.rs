//! Exact cell moments kept up to date under moves of one site at a time.
//!
//! Every pixel has an owner — the site nearest to it (largest dot product, ties to the lower
//! index: the oracle's rule) — and every site the sums of its pixels ([`Sums`]). The
//! owners live on the moment pyramid: a node whose pixels all belong to one site carries
//! that site (its descendants' labels are then stale), other nodes are *mixed*; the pixels
//! of a mixed leaf carry their own owners.
//!
//! When site `k` moves from `a` to `b` (all other sites fixed), a pixel owned by `o ≠ k`
//! passes to `k` exactly when `b` beats `ω_o` — nobody else got nearer — and a pixel owned
//! by `k` goes to the nearest of `b` and `k`'s old natural neighbours, the bisectors of its
//! old polygon (removing `k` splits its cell among exactly those). A node labelled `o` is
//! therefore decided by one cap-against-bisector test, a node labelled `k` by the bisectors
//! of `b` with those neighbours; only nodes straddling a changing boundary are opened, down
//! to pixels. Work per
//! move thus scales with the swept boundary, and the moments of *every* cell that gained or
//! lost pixels are exact afterwards — a Lloyd step of one site costs one traversal instead
//! of recomputing it and all its neighbours (Kollig & Keller §3, steps 2–4, done
//! Gauss–Seidel-wise; see `relax::Relaxer::relax_owned`).
//!
//! Only the [`Sums`] a Lloyd step and the choice of the cell to split need are kept (energy,
//! mass, first mass moment, solid angle, lit pixels); the cell to split is recomputed whole
//! for its heaviest pixel and second moments. Sums are updated by adding and subtracting, so
//! they agree with a fresh summation to rounding (the builder recomputes every cell from
//! scratch at the end). Pixel counts are integers and stay exact: a cell whose lit-pixel
//! count is zero has no mass, whatever rounding left in its float sums.

mod walk;

use super::cap_rows::{clip_run, enclosing_cap, for_each_run, wrapped_runs, Columns, PolarCap};
use super::polygon_rows::PolygonRows;
use super::cell::{may_meet, Cap};
use super::pyramid::{pixel_energy_mass, Moments, Node, PixelField};
use crate::sphere::Vec3;

/// Label of a node whose pixels belong to more than one site.
const MIXED: u32 = u32::MAX;
/// Label of a node without sphere pixels.
const NONE: u32 = u32::MAX - 1;

const EPS: f64 = 1e-12;

/// The label of a set of pixels, given the label `common` of some of them and `l` of the rest:
/// the common site, `MIXED` if they differ, `NONE` for no sphere pixels.
#[inline]
fn join(common: u32, l: u32) -> u32 {
    match (common, l) {
        (_, NONE) => common,
        (NONE, l) => l,
        (a, l) if a == l => a,
        _ => MIXED,
    }
}

/// Pixel owners and per-site moments.
pub(crate) struct Ownership {
    /// Node labels (empty once flat).
    node_owner: Vec<u32>,
    /// Owners of the pixels of mixed leaves; once flat, of every pixel.
    pixel_owner: Vec<u32>,
    /// Whether every pixel carries its owner (see [`Ownership::flatten`]).
    flat: bool,
    /// Sums over each site's pixels.
    pub moments: Vec<Sums>,
    /// The number of the last move that changed each site's pixels, so that callers can
    /// cache per-cell facts.
    pub version: Vec<u64>,
    moves: u64,
    /// The old and new polygon of a flat move's site (buffers of [`Traversal::scan_band`]).
    band: (PolygonRows, PolygonRows),
    /// [`BAND_MIN_ROWS`] (tests lower it to exercise both kinds of flat scan on small maps).
    band_min_rows: f64,
    /// Whether flat moves walk the ends of the mover's runs ([`Traversal::scan_walk`]; tests
    /// turn it off to exercise the full scans).
    walk: bool,
    /// The pixels a flat move hands over, collected before they are summed
    /// ([`Traversal::record_all`]); kept for its capacity.
    flat_changes: Vec<Change>,
    /// Moves walked, and how many of them ended with a full scan (for tests).
    walk_stats: (u64, u64),
}

/// The sums of a set of pixels that a Lloyd step (the mass centroid) and the choice of the
/// cell to split (the weight) need: a subset of [`Moments`], which can also be subtracted.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Sums {
    /// `Σ w L` (RGB).
    pub energy_rgb: [f64; 3],
    /// `Σ w ‖L‖`.
    pub mass: f64,
    /// `Σ w ‖L‖ d`.
    pub mass_dir: Vec3,
    /// `Σ w` in sr.
    pub solid_angle_sr: f64,
    /// Number of pixels with non-zero mass (exact under adding and subtracting).
    pub lit_pixels: u64,
}

impl Sums {
    /// The corresponding part of `m`.
    #[inline]
    pub fn of(m: &Moments) -> Sums {
        Sums { energy_rgb: m.energy_rgb, mass: m.mass, mass_dir: m.mass_dir, solid_angle_sr: m.solid_angle_sr, lit_pixels: m.lit_pixels }
    }

    #[inline]
    fn add(&mut self, o: &Sums) {
        for c in 0..3 {
            self.energy_rgb[c] += o.energy_rgb[c];
        }
        self.mass += o.mass;
        self.mass_dir += o.mass_dir;
        self.solid_angle_sr += o.solid_angle_sr;
        self.lit_pixels += o.lit_pixels;
    }

    /// Removes `o`, a subset of this set's pixels.
    #[inline]
    fn sub(&mut self, o: &Sums) {
        for c in 0..3 {
            self.energy_rgb[c] -= o.energy_rgb[c];
        }
        self.mass -= o.mass;
        self.mass_dir = self.mass_dir - o.mass_dir;
        self.solid_angle_sr -= o.solid_angle_sr;
        debug_assert!(self.lit_pixels >= o.lit_pixels, "removing pixels the set does not hold");
        self.lit_pixels = self.lit_pixels.saturating_sub(o.lit_pixels);
    }

    /// Adds one pixel, with [`Moments::add_pixel`]'s energy and mass ([`pixel_energy_mass`]).
    #[inline]
    fn add_pixel(&mut self, d: Vec3, w: f64, rgb: [f32; 3], norm: super::norm::Norm) {
        let (e, m) = pixel_energy_mass(w, rgb, norm);
        for c in 0..3 {
            self.energy_rgb[c] += e[c];
        }
        self.solid_angle_sr += w;
        if m > 0.0 {
            self.mass += m;
            self.mass_dir += d * m;
            self.lit_pixels += 1;
        }
    }

    /// The mass centroid (`None` without lit pixels, whatever rounding left in the float sums).
    pub fn centroid(&self) -> Option<Vec3> {
        if self.lit_pixels > 0 && self.mass > 0.0 {
            self.mass_dir.try_normalized()
        } else {
            None
        }
    }
}

/// One site's change, as [`Ownership::apply`] needs it (`sites[site]` must already hold the
/// site's new direction).
#[derive(Clone, Copy)]
pub(crate) enum Move<'a> {
    /// `site` moved from `from`. `old_planes` are the bisectors of its cell before the move (its
    /// natural neighbours), `old_bound` a cap holding that cell (`None`: do not prune). The new
    /// cell needs no polygon on the pyramid: it lies on the new direction's side of every
    /// other site's bisector, in particular of the old neighbours'. A flat ownership scans
    /// pixels instead and needs `new_bound`, a cap holding the new cell (`None`: scan all).
    ///
    /// `old_poly` and `new_poly` (a flat scan's, empty when unknown) are the old cell's polygon
    /// and a polygon holding the new cell, each vertex with the site whose bisector is the
    /// edge to the next vertex; with both, a flat scan takes only the rows' columns they may
    /// cover ([`Traversal::scan_band`]).
    Moved { site: u32, from: Vec3, old_planes: &'a [u32], old_bound: Option<Cap>, new_bound: Option<Cap>, old_poly: &'a [(Vec3, u32)], new_poly: &'a [(Vec3, u32)] },
    /// `site` was just inserted and owns nothing yet; `planes` bound its cell and `bound` holds it.
    Inserted { site: u32, planes: &'a [u32], bound: Option<Cap> },
}

impl Ownership {
    /// Everything owned by site 0.
    pub fn new(field: &PixelField) -> Self {
        let mut node_owner = vec![NONE; field.nodes.len()];
        node_owner[0] = if field.nodes[0].valid { 0 } else { NONE };
        let (w, h) = (field.map().width(), field.map().height());
        Ownership { node_owner, pixel_owner: vec![0; w * h], flat: false, moments: vec![Sums::of(&field.total)], version: vec![0], moves: 0, band: Default::default(), band_min_rows: BAND_MIN_ROWS, walk: true, flat_changes: Vec::new(), walk_stats: (0, 0) }
    }

    /// The exact ownership of `sites` (each pixel to the largest dot product, ties to the
    /// lower index), built top-down: a node keeps only the sites that can beat every other
    /// on some point of its cap, is labelled when one is left, and a leaf with several
    /// decides pixel by pixel.
    pub fn from_sites(field: &PixelField, sites: &[Vec3]) -> Self {
        let (w, h) = (field.map().width(), field.map().height());
        let n = sites.len();
        let mut own = Ownership { node_owner: vec![NONE; field.nodes.len()], pixel_owner: vec![0; w * h], flat: false, moments: vec![Sums::default(); n], version: vec![0; n], moves: 0, band: Default::default(), band_min_rows: BAND_MIN_ROWS, walk: true, flat_changes: Vec::new(), walk_stats: (0, 0) };
        let all: Vec<u32> = (0..n as u32).collect();
        own.label(field, sites, 0, &all);
        own
    }

    /// [`Ownership::from_sites`] below node `ni`, for the sites `cand` (ascending) that may own
    /// some of its pixels; returns the node's label.
    fn label(&mut self, field: &PixelField, sites: &[Vec3], ni: usize, cand: &[u32]) -> u32 {
        let node = field.nodes[ni];
        if !node.valid || cand.is_empty() {
            self.node_owner[ni] = NONE;
            return NONE;
        }
        // Bounds of d·ω_j over the node's cap (angle a to its centre, radius r): cos(a + r)
        // and cos(max(a − r, 0)). A site whose upper bound is below another's lower bound
        // (by far more than rounding) owns none of the node.
        let (cr, sr) = (node.cos_r, node.sin_r);
        let bounds = |j: u32| {
            let c = node.center.dot(sites[j as usize]);
            let s = (1.0 - c * c).max(0.0).sqrt();
            let lower = if c >= -cr { c * cr - s * sr } else { -1.0 };
            let upper = if c <= cr { c * cr + s * sr } else { 1.0 };
            (lower, upper)
        };
        let best_lower = cand.iter().map(|&j| bounds(j).0).fold(-1.0, f64::max);
        let kept: Vec<u32> = cand.iter().copied().filter(|&j| bounds(j).1 >= best_lower - EPS).collect();
        if kept.len() == 1 {
            let o = kept[0];
            self.moments[o as usize].add(&Sums::of(&field.moments[ni]));
            self.node_owner[ni] = o;
            return o;
        }
        let label = if node.child_count == 0 {
            let w = field.map().width();
            let norm = field.norm();
            let (pixel_owner, moments) = (&mut self.pixel_owner, &mut self.moments);
            let mut common = NONE;
            field.for_each_pixel_xy(&node, |x, y, d, sr, rgb| {
                let mut best = kept[0];
                let mut bv = d.dot(sites[best as usize]);
                for &j in &kept[1..] {
                    let dj = d.dot(sites[j as usize]);
                    if dj > bv {
                        best = j;
                        bv = dj;
                    }
                }
                pixel_owner[y * w + x] = best;
                moments[best as usize].add_pixel(d, sr, rgb, norm);
                common = join(common, best);
            });
            common
        } else {
            let mut common = NONE;
            for ch in node.first_child as usize..node.first_child as usize + node.child_count as usize {
                common = join(common, self.label(field, sites, ch, &kept));
            }
            common
        };
        self.node_owner[ni] = label;
        label
    }

    /// Registers a new site (owning nothing until it is applied as a move).
    pub fn push(&mut self) {
        self.moments.push(Sums::default());
        self.version.push(0);
    }

    /// Re-assigns the pixels `mv` changes; every site whose moments changed is appended to
    /// `changed` (each once per move).
    pub fn apply(&mut self, field: &PixelField, sites: &[Vec3], mv: &Move, changed: &mut Vec<u32>) {
        self.moves += 1;
        let stamp = self.moves;
        let (site, old_planes) = match *mv {
            Move::Moved { site, old_planes, .. } => (site, old_planes),
            Move::Inserted { site, .. } => (site, &[][..]),
        };
        let b = sites[site as usize];
        let old_dirs: Vec<Vec3> = old_planes.iter().map(|&j| sites[j as usize]).collect();
        // A pixel nearer to b than half the angle from b to its nearest old neighbour stays
        // k's: its angle to every neighbour exceeds that half (triangle inequality). The
        // margin keeps the two dot products apart by far more than their rounding.
        let nearest_cos = old_dirs.iter().map(|d| d.dot(b)).fold(-1.0, f64::max);
        let k_safe_cos = if old_dirs.is_empty() { f64::INFINITY } else { (0.5 * (1.0 + nearest_cos)).max(0.0).sqrt() + 1e-12 };
        let mut t = Traversal {
            field,
            sites,
            k: site,
            b,
            own: self,
            changed,
            stamp,
            new_cut: Vec::new(),
            new_bound: None,
            old: None,
            old_planes,
            old_dirs,
            k_safe_cos,
            last_bisector: (NONE, Vec3::ZERO),
        };
        if t.own.flat {
            let scan = match *mv {
                Move::Moved { old_bound: Some(a), new_bound: Some(n), .. } => enclosing_cap(a, n),
                Move::Moved { .. } => None,
                Move::Inserted { bound, .. } => bound,
            };
            // A move walks the ends of its runs where the region holding its new cell allows
            // (`walk`); else, for large cells, it scans the columns of its polygons; else the
            // whole cap. All three hand over the same pixels and sum them in the same order.
            let walk = match (*mv, scan) {
                (Move::Moved { from, new_poly, .. }, Some(_)) if t.own.walk && !new_poly.is_empty() && t.apart(from) && t.apart(b) => walk::NewRegionRows::of(b, new_poly, sites, &field.map().world_from_env),
                _ => None,
            };
            match (*mv, scan, walk) {
                (_, Some(cap), Some(rows)) => t.scan_walk(cap, &rows),
                (Move::Moved { from, old_poly, new_poly, .. }, Some(cap), None) if !old_poly.is_empty() && !new_poly.is_empty() && t.band_pays(cap, from) => t.scan_band(cap, from, old_poly, new_poly),
                _ => t.scan(scan),
            }
            return;
        }
        let unit = |from: Vec3, planes: &[u32]| planes.iter().map(|&j| (from - sites[j as usize]).normalized()).collect::<Vec<_>>();
        let new_planes = match *mv {
            Move::Moved { from, old_planes, old_bound, .. } => {
                t.old = Some((unit(from, old_planes), old_bound));
                old_planes
            }
            Move::Inserted { planes, bound, .. } => {
                t.new_bound = bound;
                planes
            }
        };
        t.new_cut = unit(b, new_planes);
        t.visit(0);
    }

    /// Whether [`Ownership::flatten`] pays for `field` with `sites` sites: on lat-long maps once
    /// a mean cell has at most [`FLAT_MAX_CELL_PIXELS`] pixels.
    pub fn flat_pays(field: &PixelField, sites: usize) -> bool {
        let pixels = field.map().width() * field.map().height();
        field.latlong_tables().is_some() && pixels <= FLAT_MAX_CELL_PIXELS * sites.max(1)
    }

    /// Whether every pixel carries its owner.
    pub fn is_flat(&self) -> bool {
        self.flat
    }

    /// Gives every pixel its owner and drops the node labels: from now on a move scans the
    /// pixels of a cap holding the old and the new cell, row by row ([`for_each_run`]), and
    /// decides each by the same exact test — or, for most moves, only the pixels at the ends
    /// of the mover's runs in those rows ([`Traversal::scan_walk`]). For small cells that is
    /// several times cheaper than descending the pyramid from its root, for large ones far
    /// dearer (it cannot hand over whole nodes), hence [`Ownership::flat_pays`]. Lat-long maps
    /// only.
    pub fn flatten(&mut self, field: &PixelField) {
        assert!(field.latlong_tables().is_some(), "a flat ownership scans lat-long rows");
        if self.flat {
            return;
        }
        let w = field.map().width();
        let mut stack = vec![0usize];
        while let Some(ni) = stack.pop() {
            let n = &field.nodes[ni];
            match self.node_owner[ni] {
                MIXED if n.child_count > 0 => stack.extend(n.first_child as usize..n.first_child as usize + n.child_count as usize),
                // A mixed leaf's pixels carry their owners already.
                MIXED => {}
                label => {
                    for y in n.y0 as usize..n.y1 as usize {
                        self.pixel_owner[y * w + n.x0 as usize..y * w + n.x1 as usize].fill(label);
                    }
                }
            }
        }
        self.node_owner = Vec::new();
        self.flat = true;
    }

    /// Number of changes applied so far.
    pub fn moves(&self) -> u64 {
        self.moves
    }

    /// Site owning pixel `(x, y)` (for tests).
    #[cfg(test)]
    pub fn owner_of(&self, field: &PixelField, x: u32, y: u32) -> Option<u32> {
        field.direction(x as usize, y as usize)?;
        if self.flat {
            return Some(self.pixel_owner[y as usize * field.map().width() + x as usize]);
        }
        let mut ni = 0usize;
        loop {
            let n = &field.nodes[ni];
            match self.node_owner[ni] {
                NONE => return None,
                MIXED if n.child_count == 0 => return Some(self.pixel_owner[y as usize * field.map().width() + x as usize]),
                MIXED => {
                    ni = (n.first_child as usize..n.first_child as usize + n.child_count as usize)
                        .find(|&c| {
                            let m = &field.nodes[c];
                            (m.x0..m.x1).contains(&x) && (m.y0..m.y1).contains(&y)
                        })
                        .expect("children tile their parent");
                }
                o => return Some(o),
            }
        }
    }
}

struct Traversal<'a, 'f, 'm> {
    field: &'a PixelField<'m>,
    sites: &'a [Vec3],
    /// The site that changes, and its new direction.
    k: u32,
    b: Vec3,
    own: &'f mut Ownership,
    changed: &'f mut Vec<u32>,
    stamp: u64,
    /// Unit normals `b − ω_j` of the bisectors bounding a region that holds k's new cell, and a
    /// cap holding it. For a move these are the old neighbours' bisectors with the new
    /// direction, so a node k owns and that lies inside all of them stays k's.
    new_cut: Vec<Vec3>,
    new_bound: Option<Cap>,
    /// For a move: unit normals `a − ω_j` of the old cell's bisectors (old direction `a`) and a
    /// cap holding the old cell.
    old: Option<(Vec<Vec3>, Option<Cap>)>,
    /// The old neighbours and their directions, contiguous (empty for an insertion).
    old_planes: &'a [u32],
    old_dirs: Vec<Vec3>,
    /// A pixel of k whose dot product with `b` exceeds this stays k's (see [`Ownership::apply`]).
    k_safe_cos: f64,
    /// The last site whose bisector with `b` a node was tested against, and its unit normal.
    last_bisector: (u32, Vec3),
}

/// Pixel transfers summed per (from, to) pair: a leaf or a scan rarely has more than a few
/// pairs, and each site's running sums are touched once per pair, not per pixel.
#[derive(Default)]
struct Transfers {
    pairs: [(u32, u32, Sums); 4],
    len: usize,
}

/// The number of pixels of a mean cell below which a flat ownership is used
/// ([`Ownership::flat_pays`]).
pub(crate) const FLAT_MAX_CELL_PIXELS: usize = 1024;

/// The radius, in rows, of the cap holding a flat move's cells from which the move scans only
/// the columns of the cells' polygons ([`Traversal::scan_band`]) instead of the cap's.
const BAND_MIN_ROWS: f64 = 16.0;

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
    fn visit(&mut self, ni: usize) -> u32 {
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
    fn judge(&self, d: Vec3, o: u32) -> u32 {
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
    fn scan(&mut self, cap: Option<Cap>) {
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
    fn band_pays(&self, cap: Cap, from: Vec3) -> bool {
        let rows = cap.2.atan2(cap.1) * self.field.map().height() as f64 / std::f64::consts::PI;
        rows >= self.own.band_min_rows && self.apart(from) && self.apart(self.b)
    }

    /// Whether `d` lies at least 1e-4 from every old neighbour, so that the unit normals of its
    /// bisectors with them are accurate far beyond the margins of the row computations.
    fn apart(&self, d: Vec3) -> bool {
        self.old_dirs.iter().all(|&o| (d - o).length_squared() >= 1e-8)
    }

    /// A flat ownership's move of k from `from` to `b`, as [`Traversal::scan`] but in each row
    /// of `cap` (holding the old and the new cell) only the columns that k's old cell or `b`'s
    /// side of the old neighbours' bisectors may cover ([`PolygonRows`]; that region holds k's
    /// new cell): a pixel outside both is not k's and cannot become k's — an old neighbour
    /// beats `b` there, and its owner is at least as near as that neighbour. Within the
    /// columns surely on `b`'s side of every old neighbour's bisector ([`PolygonRows::holds`])
    /// k's pixels stay k's and are not judged (see [`Traversal::judge`]).
    fn scan_band(&mut self, cap: Cap, from: Vec3, old_poly: &[(Vec3, u32)], new_poly: &[(Vec3, u32)]) {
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
    fn judge_run_into(&mut self, y: usize, x0: usize, x1: usize, changes: &mut Vec<Change>) {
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
    fn record_all(&mut self, changes: &[Change]) {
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
type Change = (u32, u32, u32, u32);

/// Orders one row's hand-overs by column, as a scan of the row from column 0 meets them.
#[inline]
fn sort_row(changes: &mut [Change]) {
    if !changes.is_sorted_by_key(|c| c.1) {
        changes.sort_unstable_by_key(|c| c.1);
    }
}

#[cfg(test)]
mod tests {
    use super::super::lloyd::uniform_sphere;
    use super::super::norm::Norm;
    use super::super::relax::Relaxer;
    use super::*;
    use crate::envmap::{EnvMap, Projection};
    use crate::image::RgbImage;
    use crate::random::Pcg32;
    use crate::sphere::{exp_map, Frame, UpAxis, WorldFromEnv};

    /// Brute force: every pixel to the site with the largest dot product (ties to the lower
    /// index), summed per site.
    fn oracle(field: &PixelField, sites: &[Vec3]) -> (Vec<Option<u32>>, Vec<Moments>) {
        let (w, h) = (field.map().width(), field.map().height());
        let mut owner = vec![None; w * h];
        let mut m = vec![Moments::default(); sites.len()];
        for y in 0..h {
            for x in 0..w {
                let Some(d) = field.direction(x, y) else { continue };
                let mut best = 0usize;
                for (j, s) in sites.iter().enumerate() {
                    if d.dot(*s) > d.dot(sites[best]) {
                        best = j;
                    }
                }
                owner[y * w + x] = Some(best as u32);
                m[best].add_pixel(d, field.solid_angle_sr(x, y), field.map().image.get(x, y), field.norm());
            }
        }
        (owner, m)
    }

    /// After every insertion and move (small steps, jumps across the sphere, a site moved
    /// onto another's bisector region), each pixel's owner and each site's sums equal the
    /// brute-force assignment — on lat-long maps with and without a rotation and on an
    /// angular map (pixels off the sphere), with black regions and a one-pixel sun; also
    /// after rebuilding the ownership from the sites and, on the lat-long maps, for the moves
    /// of a flat ownership.
    #[test]
    fn owners_and_moments_match_brute_force_after_every_move() {
        let cases = [
            (Projection::LatLong, 64, 32, WorldFromEnv::default()),
            (Projection::LatLong, 48, 24, WorldFromEnv::new(UpAxis::Z, 37.0)),
            (Projection::Angular, 32, 32, WorldFromEnv::default()),
        ];
        for (projection, w, h, rot) in cases {
            let data = (0..w * h)
                .map(|i| if i % 7 == 3 { [0.0; 3] } else if i == 300 { [500.0, 400.0, 300.0] } else { [((i * 7919) % 13) as f32, 0.5, ((i * 31) % 3) as f32] })
                .collect();
            let mut map = EnvMap::new(RgbImage::from_data(w, h, data), projection);
            map.world_from_env = rot;
            let field = PixelField::new(&map, Norm::Luminance);
            let mut rng = Pcg32::new(7, 1);
            let mut r = Relaxer::new(&field, vec![uniform_sphere(&mut rng)], 24);
            let mut own = Ownership::new(&field);
            let mut changed = Vec::new();
            let mut checked = 0;
            for step in 0..130 {
                changed.clear();
                if step == 40 {
                    // Rebuilt from scratch: the same owners and sums, and moves go on from there.
                    own = Ownership::from_sites(&field, &r.sites);
                } else if step == 60 && projection == Projection::LatLong {
                    // From here on the moves scan the pixels of a flat ownership: until step
                    // 75 only the columns of the cells' polygons (`Traversal::scan_band`, for
                    // any cell size), then those of the cap around them (on these small maps),
                    // from step 90 on they walk the ends of the mover's runs (`scan_walk`).
                    own.flatten(&field);
                    assert!(own.is_flat());
                    own.band_min_rows = 0.0;
                    own.walk = false;
                } else if step == 75 {
                    own.band_min_rows = BAND_MIN_ROWS;
                } else if step == 90 {
                    own.walk = true;
                } else if r.len() < 24 && step % 3 == 0 {
                    r.insert_owned(&mut own, uniform_sphere(&mut rng), 0, &mut changed);
                } else {
                    let i = (rng.next_u32() as usize) % r.len();
                    let to = match step % 4 {
                        // A jump anywhere.
                        0 => uniform_sphere(&mut rng),
                        // Halfway towards another site.
                        1 => (r.sites[i] + r.sites[(i + 1) % r.len()]).try_normalized().unwrap_or(r.sites[i]),
                        // A small step.
                        _ => {
                            let f = Frame::from_normal(r.sites[i]);
                            exp_map(r.sites[i], f.s * (0.05 * rng.next_f64()) + f.t * (0.05 * rng.next_f64() - 0.025))
                        }
                    };
                    r.move_owned(&mut own, i, to, &mut changed);
                }
                let (owner, m) = oracle(&field, &r.sites);
                for y in 0..h as u32 {
                    for x in 0..w as u32 {
                        assert_eq!(own.owner_of(&field, x, y), owner[y as usize * w + x as usize], "{projection:?} step {step}: owner of pixel ({x}, {y})");
                    }
                }
                let tol = 1e-12 * field.total.mass;
                for (j, (a, b)) in own.moments.iter().zip(&m).enumerate() {
                    assert_eq!(a.lit_pixels, b.lit_pixels, "{projection:?} step {step}: lit pixels of site {j}");
                    assert!((a.mass - b.mass).abs() <= tol && (a.mass_dir - b.mass_dir).length() <= tol, "{projection:?} step {step}: site {j} mass {} vs {}", a.mass, b.mass);
                    for c in 0..3 {
                        assert!((a.energy_rgb[c] - b.energy_rgb[c]).abs() <= 1e-12 * field.total.energy_rgb[c].max(1.0));
                    }
                    assert!((a.solid_angle_sr - b.solid_angle_sr).abs() <= 1e-12);
                }
                checked += 1;
            }
            assert_eq!(checked, 130);
            assert_eq!(r.len(), 24, "{projection:?}: all sites inserted");
            if projection == Projection::LatLong {
                assert!(own.walk_stats.0 >= 10, "{projection:?}: {} moves walked", own.walk_stats.0);
            }
        }
    }

    /// Every walked move of real builds — forest_slope N = 1000 (where a cell at the south pole
    /// once reached round the back of its rows past a walk) and rooitou_park N = 2000 with a
    /// rotation — is followed by a scan of its whole cap, which must hand over nothing more.
    /// Skipped without ../shared.
    #[test]
    fn walked_moves_of_real_builds_miss_nothing() {
        let dir = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/hdri"));
        if !dir.is_dir() {
            eprintln!("skipping: shared maps not found at {} (tests on real maps need ../shared)", dir.display());
            return;
        }
        walk::VERIFY_WALKS.store(true, std::sync::atomic::Ordering::Relaxed);
        for (name, n, rot) in [("forest_slope_1k.hdr", 1000, WorldFromEnv::default()), ("rooitou_park_1k.hdr", 2000, WorldFromEnv::new(UpAxis::Y, 33.0))] {
            let img = crate::io::read_image(&dir.join(name), &Default::default()).expect("shared map loads");
            let mut map = EnvMap::new(img.image, Projection::LatLong);
            map.world_from_env = rot;
            let params = crate::build::BuildParams { n, threads: Some(1), ..Default::default() };
            let out = crate::build::build(&map, &params, None).expect("the build succeeds");
            assert_eq!(out.rules.rules[0].lights.len(), n, "{name}");
        }
        walk::VERIFY_WALKS.store(false, std::sync::atomic::Ordering::Relaxed);
    }

    /// Lloyd steps of many small cells, the regime the walk is for (`Traversal::scan_walk`):
    /// after every move each pixel's owner equals the brute-force one — on a lat-long map with
    /// and without a rotation (cells across the seam and at the poles), with a black band and a
    /// few very bright pixels. Most moves are walked, and some end with the full scan a new
    /// neighbour calls for. The same moves scanned over the cells' polygons
    /// (`Traversal::scan_band`) or over the whole cap (`Traversal::scan`) give the same sums
    /// bit for bit: the hand-overs are summed in one order whatever the scan.
    #[test]
    fn walked_moves_match_brute_force() {
        for rot in [WorldFromEnv::default(), WorldFromEnv::new(UpAxis::Z, 23.0)] {
            let (w, h) = (160, 80);
            let data = (0..w * h)
                .map(|i| {
                    let (x, y) = (i % w, i / w);
                    if (30..34).contains(&y) {
                        [0.0; 3]
                    } else if i % 997 == 5 {
                        [300.0, 200.0, 100.0]
                    } else {
                        [1.0 + ((x * 7 + y * 13) % 11) as f32, 0.5 + (x % 5) as f32, 1.0]
                    }
                })
                .collect();
            let mut map = EnvMap::new(RgbImage::from_data(w, h, data), Projection::LatLong);
            map.world_from_env = rot;
            let field = PixelField::new(&map, Norm::Luminance);
            let mut rng = Pcg32::new(11, 3);
            let n = 120;
            let sites: Vec<Vec3> = (0..n).map(|_| uniform_sphere(&mut rng)).collect();
            // (walk, band_min_rows): walked, band scans for every cell, whole caps.
            let mut finals = Vec::new();
            for (walk, band_min_rows) in [(true, BAND_MIN_ROWS), (false, 0.0), (false, f64::INFINITY)] {
                let mut r = Relaxer::new(&field, sites.clone(), n);
                let mut own = Ownership::from_sites(&field, &sites);
                own.flatten(&field);
                (own.walk, own.band_min_rows) = (walk, band_min_rows);
                let mut changed = Vec::new();
                for step in 0..600 {
                    let i = step % n;
                    let Some(c) = own.moments[i].centroid() else { continue };
                    changed.clear();
                    r.move_owned(&mut own, i, c, &mut changed);
                    if walk && (step % 3 == 0 || step >= 480) {
                        let (owner, _) = oracle(&field, &r.sites);
                        for y in 0..h {
                            for x in 0..w {
                                assert_eq!(own.owner_of(&field, x as u32, y as u32), owner[y * w + x], "step {step}: owner of pixel ({x}, {y})");
                            }
                        }
                    }
                }
                if walk {
                    let (walked, rescanned) = own.walk_stats;
                    assert!(walked >= 400, "{walked} of 600 moves walked");
                    assert!(rescanned >= 1 && rescanned < walked / 5, "{rescanned} of {walked} walked moves rescanned");
                } else {
                    assert_eq!(own.walk_stats.0, 0);
                }
                finals.push((r.sites.clone(), own.moments.clone()));
            }
            assert!(finals[1] == finals[0], "band scans: other sums than walks");
            assert!(finals[2] == finals[0], "cap scans: other sums than walks");
        }
    }
}

