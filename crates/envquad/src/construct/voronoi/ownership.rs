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


mod traversal;
mod walk;

use crate::construct::voronoi::cap_rows::enclosing_cap;
use crate::construct::voronoi::polygon_rows::PolygonRows;
use crate::construct::voronoi::cell::Cap;
use crate::construct::voronoi::pyramid::{pixel_energy_mass, Moments, PixelField};
use crate::sphere::Vec3;
use traversal::{Change, Traversal};
// Named only in a doc link.
#[cfg(doc)]
use crate::construct::voronoi::cap_rows::for_each_run;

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
    fn add_pixel(&mut self, d: Vec3, w: f64, rgb: [f32; 3], norm: crate::construct::norm::Norm) {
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

    /// The owner of every pixel, row-major (`y · W + x`), [`u32::MAX`] for pixels off the
    /// sphere: the partition a renderer samples cell by cell (`construct::partition`).
    pub fn pixel_owners(&self, field: &PixelField) -> Vec<u32> {
        let (w, h) = (field.map().width(), field.map().height());
        let mut out = vec![u32::MAX; w * h];
        if self.flat {
            out.copy_from_slice(&self.pixel_owner);
        } else {
            let mut stack = vec![0usize];
            while let Some(ni) = stack.pop() {
                let n = &field.nodes[ni];
                match self.node_owner[ni] {
                    NONE => {}
                    MIXED if n.child_count > 0 => stack.extend(n.first_child as usize..n.first_child as usize + n.child_count as usize),
                    MIXED => {
                        for y in n.y0 as usize..n.y1 as usize {
                            let r = y * w + n.x0 as usize..y * w + n.x1 as usize;
                            out[r.clone()].copy_from_slice(&self.pixel_owner[r]);
                        }
                    }
                    label => {
                        for y in n.y0 as usize..n.y1 as usize {
                            out[y * w + n.x0 as usize..y * w + n.x1 as usize].fill(label);
                        }
                    }
                }
            }
        }
        // Pixels off the sphere (rims of disc projections) belong to no cell.
        if field.latlong_tables().is_none() {
            for y in 0..h {
                for x in 0..w {
                    if field.direction(x, y).is_none() {
                        out[y * w + x] = u32::MAX;
                    }
                }
            }
        }
        out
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

/// The number of pixels of a mean cell below which a flat ownership is used
/// ([`Ownership::flat_pays`]).
pub(crate) const FLAT_MAX_CELL_PIXELS: usize = 1024;

/// The radius, in rows, of the cap holding a flat move's cells from which the move scans only
/// the columns of the cells' polygons ([`Traversal::scan_band`]) instead of the cap's.
const BAND_MIN_ROWS: f64 = 16.0;

#[cfg(test)]
mod tests;
