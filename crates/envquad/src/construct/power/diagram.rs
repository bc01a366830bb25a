//! Per-pixel exact power cells over the moment pyramid.
//!
//! A pixel belongs to the site `i` maximizing the power value `f_i(x) = x·ω_i + ψ_i` at its
//! centre direction `x` (the first such `i` on a tie), exactly as the brute-force loop over
//! every pixel and every site would decide: the same `f64` expression, the same order.
//!
//! The traversal (Kanungo et al. 2002, "An efficient k-means clustering algorithm: analysis
//! and implementation", IEEE TPAMI 24(7) — its candidate filtering, for power functions):
//! over a node's bounding cap (centre `c`, radius `r`) a site at angle `α` from `c` has
//! `max f = cos(max(0, α − r)) + ψ` and `min f = cos(min(π, α + r)) + ψ`. A site whose
//! maximum lies below the best minimum wins nowhere in the cap and is dropped for the
//! subtree; a node left with one site adds its moment sums in O(1); leaves test each pixel
//! against the sites left. With a boundary band `h > 0` a site is kept while its maximum is
//! within `h` of the best minimum, so every pixel whose power gap to some other site is
//! below `h` is seen one by one: those pixels give the Jacobian estimate of [`super::solve`].

use crate::construct::voronoi::pyramid::{pixel_energy_mass, Moments, Node, PixelField};
use crate::sphere::Vec3;
use rayon::prelude::*;

/// Sites and offsets of a power diagram: cell `i` is where `x·directions[i] + offsets[i]`
/// is largest. Offsets are dimensionless (a dot product's units); all 0 is Voronoi.
#[derive(Clone, Copy, Debug)]
pub struct PowerSites<'a> {
    /// Unit site directions ω_i, canonical frame.
    pub directions: &'a [Vec3],
    /// Offsets ψ_i, one per site.
    pub offsets: &'a [f64],
}

/// The cells of a power diagram and, when asked for, its boundary weights.
#[derive(Clone, Debug, Default)]
pub struct PowerCells {
    /// Per cell: `Σ w L`, `Σ w ‖L‖`, `Σ w ‖L‖ x`, `Σ w`, heaviest pixel, lit pixels (the
    /// radiance-weighted second moments are left at 0).
    pub cells: Vec<Moments>,
    /// `(i, j, W_ij)` with `i < j`, sorted: `W_ij = (A_ij + A_ji)/2`, where `A_ij` is the
    /// mass of the pixels of cell `i` whose power gap to site `j` is below the band `h`,
    /// divided by `h` — the finite-difference estimate of `−∂μ_i/∂ψ_j`. Empty for `h = 0`.
    pub boundary: Vec<(u32, u32, f64)>,
    /// Per cell: the heaviest pixel mass within the band of a boundary of that cell, on
    /// either side of it — how finely the cell's mass can be matched by moving its boundary
    /// (the masses are piecewise constant in ψ, with jumps of one pixel's mass). All 0 for
    /// `h = 0`.
    pub boundary_pixel_mass: Vec<f64>,
}

/// Bounds `(min, max)` of `x·d + psi` over the node's cap.
#[inline(always)]
fn bounds(node: &Node, d: Vec3, psi: f64) -> (f64, f64) {
    let c = node.center.dot(d);
    let s = (1.0 - c * c).max(0.0).sqrt();
    let hi = if c >= node.cos_r { 1.0 } else { c * node.cos_r + s * node.sin_r };
    let lo = if c <= -node.cos_r { -1.0 } else { c * node.cos_r - s * node.sin_r };
    (lo + psi, hi + psi)
}

/// Rounding guard of the pruning test: far above the error of the bounds (a few ulps of 1),
/// far below any power gap that matters.
const PRUNE_GUARD: f64 = 1e-12;

/// What the traversal reports: whole nodes won by one cell, and single pixels.
trait Sink {
    fn node(&mut self, k: usize, cell: u32);
    /// Pixel `(x, y)` won by `cands[best]`; `f[t]` is the power value of `cands[t]`.
    #[allow(clippy::too_many_arguments)]
    fn pixel(&mut self, x: usize, y: usize, d: Vec3, sr: f64, rgb: [f32; 3], cands: &[u32], f: &[f64], best: usize);
}

struct Traversal<'f, 'a> {
    field: &'f PixelField<'a>,
    sites: PowerSites<'f>,
    band: f64,
}

/// Per-task scratch: the candidate stack, bounds and power values.
#[derive(Default)]
struct Scratch {
    cands: Vec<u32>,
    upper: Vec<f64>,
    f: Vec<f64>,
}

impl Traversal<'_, '_> {
    fn visit<S: Sink>(&self, k: usize, lo: usize, hi: usize, s: &mut Scratch, sink: &mut S) {
        let node = &self.field.nodes[k];
        if !node.valid {
            return;
        }
        let mut best_lo = f64::NEG_INFINITY;
        s.upper.clear();
        for t in lo..hi {
            let j = s.cands[t] as usize;
            let (l, u) = bounds(node, self.sites.directions[j], self.sites.offsets[j]);
            best_lo = best_lo.max(l);
            s.upper.push(u);
        }
        let keep_above = best_lo - self.band - PRUNE_GUARD;
        for t in lo..hi {
            if s.upper[t - lo] >= keep_above {
                let j = s.cands[t];
                s.cands.push(j);
            }
        }
        let (klo, khi) = (hi, s.cands.len());
        if khi - klo == 1 {
            sink.node(k, s.cands[klo]);
        } else if node.child_count == 0 {
            let Scratch { cands, f, .. } = s;
            let kept = &cands[klo..khi];
            let sites = self.sites;
            self.field.for_each_pixel_xy(node, |x, y, d, sr, rgb| {
                f.clear();
                let mut best = 0usize;
                let mut best_f = f64::NEG_INFINITY;
                for (t, &j) in kept.iter().enumerate() {
                    let v = d.dot(sites.directions[j as usize]) + sites.offsets[j as usize];
                    f.push(v);
                    if v > best_f {
                        best_f = v;
                        best = t;
                    }
                }
                sink.pixel(x, y, d, sr, rgb, kept, f, best);
            });
        } else {
            for c in node.first_child as usize..node.first_child as usize + node.child_count as usize {
                self.visit(c, klo, khi, s, sink);
            }
        }
        s.cands.truncate(hi);
    }

    /// Runs `make_sink`'s sinks over fixed subtrees in parallel; returns them in subtree order.
    fn run<S: Sink + Send>(&self, make_sink: impl Fn() -> S + Sync + Send) -> Vec<S> {
        let roots = subtree_roots(self.field);
        let n = self.sites.directions.len() as u32;
        roots
            .par_iter()
            .map_init(Scratch::default, |s, &k| {
                s.cands.clear();
                s.cands.extend(0..n);
                let mut sink = make_sink();
                self.visit(k, 0, n as usize, s, &mut sink);
                sink
            })
            .collect()
    }
}

/// Subtrees the traversal runs in parallel: the breadth-first frontier of at least
/// [`SUBTREES`] nodes (or all leaves), fixed by the map alone so that sums never depend on
/// the thread count.
const SUBTREES: usize = 256;

fn subtree_roots(field: &PixelField) -> Vec<usize> {
    let mut frontier = vec![0usize];
    loop {
        if frontier.len() >= SUBTREES || frontier.iter().all(|&k| field.nodes[k].child_count == 0) {
            return frontier;
        }
        let mut next = Vec::with_capacity(frontier.len() * 4);
        for &k in &frontier {
            let n = &field.nodes[k];
            if n.child_count == 0 {
                next.push(k);
            } else {
                next.extend(n.first_child as usize..n.first_child as usize + n.child_count as usize);
            }
        }
        frontier = next;
    }
}

struct CellSink<'f> {
    field_moments: &'f [Moments],
    norm: crate::construct::Norm,
    band: f64,
    /// Touched cells and their sums, in first-touch order.
    index: Vec<u32>,
    cells: Vec<(u32, Moments)>,
    pairs: Vec<(u64, f64)>,
    /// Heaviest band pixel per cell (see [`PowerCells::boundary_pixel_mass`]).
    edge_max: Vec<f64>,
    /// Mass per sr added to every band pixel's mass in the boundary weights.
    floor_density: f64,
    sites: PowerSites<'f>,
    band_rad: f64,
}

/// The boundary weights `W_ij` count, on top of each band pixel's mass, this fraction of the
/// map's mean mass per sr times its solid angle. Without it cells parted by black pixels (a
/// studio's dark walls) have no weight between them, the Laplacian splits into components,
/// and its solve returns an arbitrary constant offset per component, which moves whole
/// groups of cells at once; with it the graph is the diagram's adjacency, and across black
/// pixels the step is large but finite (the line search tames it).
pub const JACOBIAN_DENSITY_FLOOR: f64 = 1e-2;

impl CellSink<'_> {
    #[inline]
    fn cell(&mut self, c: u32) -> &mut Moments {
        let slot = self.index[c as usize];
        if slot == u32::MAX {
            self.index[c as usize] = self.cells.len() as u32;
            self.cells.push((c, Moments::default()));
            &mut self.cells.last_mut().expect("just pushed").1
        } else {
            &mut self.cells[slot as usize].1
        }
    }
}

impl Sink for CellSink<'_> {
    fn node(&mut self, k: usize, cell: u32) {
        let m = self.field_moments[k];
        self.cell(cell).add_part::<false>(&m);
    }
    fn pixel(&mut self, _x: usize, _y: usize, d: Vec3, sr: f64, rgb: [f32; 3], cands: &[u32], f: &[f64], best: usize) {
        let b = cands[best];
        let norm = self.norm;
        self.cell(b).add_pixel_part::<false>(d, sr, rgb, norm);
        if self.band > 0.0 {
            let (_, m) = pixel_energy_mass(sr, rgb, norm);
            // The Jacobian's mass counts a density floor on top of the pixel's own, so that
            // cells parted by black pixels stay coupled (see `JACOBIAN_DENSITY_FLOOR`).
            let mj = m + self.floor_density * sr;
            if mj > 0.0 {
                let sb = self.sites.directions[b as usize];
                for (t, &j) in cands.iter().enumerate() {
                    // Outside the widest band no pair's band can hold the pixel: skip the
                    // per-pair band (a square root) for most candidates.
                    let gap = f[best] - f[t];
                    if t == best || gap >= self.band {
                        continue;
                    }
                    // The pair's band: `band_rad` of angle across its boundary, where the
                    // gap x·(ω_b − ω_j) grows by |ω_b − ω_j| per radian; at most `band`.
                    let h = if self.band_rad > 0.0 { (self.band_rad * (sb - self.sites.directions[j as usize]).length()).min(self.band) } else { self.band };
                    if gap < h && h > 0.0 {
                        let (a, c) = if b < j { (b, j) } else { (j, b) };
                        self.pairs.push((((a as u64) << 32) | c as u64, mj / (2.0 * h)));
                        self.edge_max[b as usize] = self.edge_max[b as usize].max(m);
                        self.edge_max[j as usize] = self.edge_max[j as usize].max(m);
                    }
                }
            }
        }
    }
}

/// Sums `(key, value)` pairs over equal keys, in the order given (a stable sort keeps
/// equal keys in input order, so the sums do not depend on anything but the input).
fn reduce_pairs(mut pairs: Vec<(u64, f64)>) -> Vec<(u64, f64)> {
    pairs.sort_by_key(|p| p.0);
    let mut out: Vec<(u64, f64)> = Vec::new();
    for (k, v) in pairs {
        match out.last_mut() {
            Some(last) if last.0 == k => last.1 += v,
            _ => out.push((k, v)),
        }
    }
    out
}

/// The power cells of `sites` on `field`'s pixels, with boundary weights for band `h`
/// (`band = 0`: none; power-gap units). With `band_rad > 0` each pair `i, j` has its own
/// band `min(band, band_rad·|ω_i − ω_j|)`, the same angular width `band_rad` across every
/// boundary: a fixed gap band is a sliver of a pixel between far-apart sites and many
/// pixels between close ones. Per-pixel exact; parallel; the same bits for any thread count.
pub fn power_cells(field: &PixelField, sites: PowerSites, band: f64, band_rad: f64) -> PowerCells {
    let n = sites.directions.len();
    assert_eq!(n, sites.offsets.len(), "one offset per site");
    if n == 0 {
        return PowerCells::default();
    }
    let tr = Traversal { field, sites, band };
    let norm = field.norm();
    let floor_density = JACOBIAN_DENSITY_FLOOR * field.total.mass / (4.0 * std::f64::consts::PI);
    let parts = tr.run(|| CellSink { field_moments: &field.moments, norm, band, index: vec![u32::MAX; n], cells: Vec::new(), pairs: Vec::new(), edge_max: if band > 0.0 { vec![0.0; n] } else { Vec::new() }, floor_density, sites, band_rad });
    let mut cells = vec![Moments::default(); n];
    let mut pairs = Vec::new();
    let mut boundary_pixel_mass = vec![0.0f64; n];
    for p in parts {
        for (b, e) in boundary_pixel_mass.iter_mut().zip(&p.edge_max) {
            *b = b.max(*e);
        }
        for (c, m) in &p.cells {
            cells[*c as usize].add_part::<false>(m);
        }
        pairs.extend(reduce_pairs(p.pairs));
    }
    let boundary = reduce_pairs(pairs).into_iter().map(|(k, v)| ((k >> 32) as u32, k as u32, v)).collect();
    PowerCells { cells, boundary, boundary_pixel_mass }
}

/// The pixels near a boundary of a power diagram, for a pixel-exact local model of the
/// cells ([`band_pixels`]): every lit pixel at which some site other than the winner comes
/// within `band` of the winner's power value, with its mass and every such site's value.
#[derive(Clone, Debug, Default)]
pub struct BandPixels {
    /// Mass `w‖L‖` of each pixel.
    pub mass: Vec<f64>,
    /// Pixel `p`'s sites are `sites[start[p]..start[p + 1]]`, in increasing site index.
    pub start: Vec<u32>,
    /// `(site, x·ω_site + ψ_site)` at the pixel's centre.
    pub sites: Vec<(u32, f64)>,
}

struct BandSink {
    band: f64,
    norm: crate::construct::Norm,
    out: BandPixels,
}

impl Sink for BandSink {
    fn node(&mut self, _k: usize, _cell: u32) {}
    fn pixel(&mut self, _x: usize, _y: usize, _d: Vec3, sr: f64, rgb: [f32; 3], cands: &[u32], f: &[f64], best: usize) {
        let (_, m) = pixel_energy_mass(sr, rgb, self.norm);
        let floor = f[best] - self.band;
        if m <= 0.0 || cands.len() < 2 || !f.iter().enumerate().any(|(t, &v)| t != best && v >= floor) {
            return;
        }
        self.out.mass.push(m);
        self.out.sites.extend(cands.iter().zip(f).filter(|(_, &v)| v >= floor).map(|(&j, &v)| (j, v)));
        self.out.start.push(self.out.sites.len() as u32);
    }
}

/// The lit pixels of `field` whose power value under some site other than their winner is
/// within `band` of the winner's (see [`BandPixels`]), in a fixed order (the traversal's
/// subtrees in order). While every offset moves by less than `band / 2`, a pixel not listed
/// keeps its cell and a listed one goes to the site of the largest listed value plus its
/// offset's change: the cells' masses are exact functions of the offsets' changes there.
pub fn band_pixels(field: &PixelField, sites: PowerSites, band: f64) -> BandPixels {
    let mut out = BandPixels { start: vec![0], ..Default::default() };
    if sites.directions.is_empty() {
        return out;
    }
    let tr = Traversal { field, sites, band };
    let norm = field.norm();
    for part in tr.run(|| BandSink { band, norm, out: BandPixels::default() }) {
        let base = out.sites.len() as u32;
        out.mass.extend(part.out.mass);
        out.start.extend(part.out.start.iter().map(|s| s + base));
        out.sites.extend(part.out.sites);
    }
    out
}

struct OwnerSink<'f> {
    nodes: &'f [Node],
    /// `(x0, y0, x1, y1, cell)` rectangles won whole.
    rects: Vec<(u32, u32, u32, u32, u32)>,
}

impl Sink for OwnerSink<'_> {
    fn node(&mut self, k: usize, cell: u32) {
        let n = &self.nodes[k];
        self.rects.push((n.x0, n.y0, n.x1, n.y1, cell));
    }
    fn pixel(&mut self, x: usize, y: usize, _d: Vec3, _sr: f64, _rgb: [f32; 3], cands: &[u32], _f: &[f64], best: usize) {
        self.rects.push((x as u32, y as u32, x as u32 + 1, y as u32 + 1, cands[best]));
    }
}

/// The power cell of every pixel of `field`'s map, row-major, `u32::MAX` for pixels off the
/// sphere: the partition [`power_cells`] integrates (a pixel goes to the site with the
/// largest `x·ω_i + ψ_i` at its centre, the lower index on a tie).
pub fn pixel_owners(field: &PixelField, sites: PowerSites) -> Vec<u32> {
    let (w, h) = (field.map().width(), field.map().height());
    let mut owners = vec![u32::MAX; w * h];
    if sites.directions.is_empty() {
        return owners;
    }
    let tr = Traversal { field, sites, band: 0.0 };
    for part in tr.run(|| OwnerSink { nodes: &field.nodes, rects: Vec::new() }) {
        for (x0, y0, x1, y1, c) in part.rects {
            for y in y0 as usize..y1 as usize {
                owners[y * w + x0 as usize..y * w + x1 as usize].fill(c);
            }
        }
    }
    // A node won whole may cover pixels off the sphere (non-lat-long projections).
    for y in 0..h {
        for x in 0..w {
            if field.solid_angle_sr(x, y) <= 0.0 {
                owners[y * w + x] = u32::MAX;
            }
        }
    }
    owners
}
