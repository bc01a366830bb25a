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

use super::cell::{may_meet, Cap};
use super::pyramid::{pixel_energy_mass, Moments, Node, PixelField};
use crate::sphere::Vec3;

/// Label of a node whose pixels belong to more than one site.
const MIXED: u32 = u32::MAX;
/// Label of a node without sphere pixels.
const NONE: u32 = u32::MAX - 1;

const EPS: f64 = 1e-12;

/// Pixel owners and per-site moments.
pub(crate) struct Ownership {
    node_owner: Vec<u32>,
    pixel_owner: Vec<u32>,
    /// Sums over each site's pixels.
    pub moments: Vec<Sums>,
    /// The number of the last move that changed each site's pixels, so that callers can
    /// cache per-cell facts.
    pub version: Vec<u64>,
    moves: u64,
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
pub(crate) enum Move<'a> {
    /// `site` moved from `from`. `old_planes` are the bisectors of its cell before the move (its
    /// natural neighbours), `old_bound` a cap holding that cell (`None`: do not prune). The new
    /// cell needs no polygon: it lies on the new direction's side of every other site's
    /// bisector, in particular of the old neighbours'.
    Moved { site: u32, from: Vec3, old_planes: &'a [u32], old_bound: Option<Cap> },
    /// `site` was just inserted and owns nothing yet; `planes` bound its cell and `bound` holds it.
    Inserted { site: u32, planes: &'a [u32], bound: Option<Cap> },
}

impl Ownership {
    /// Everything owned by site 0.
    pub fn new(field: &PixelField) -> Self {
        let mut node_owner = vec![NONE; field.nodes.len()];
        node_owner[0] = if field.nodes[0].valid { 0 } else { NONE };
        let (w, h) = (field.map().width(), field.map().height());
        Ownership { node_owner, pixel_owner: vec![0; w * h], moments: vec![Sums::of(&field.total)], version: vec![0], moves: 0 }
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
        let unit = |from: Vec3, planes: &[u32]| planes.iter().map(|&j| (from - sites[j as usize]).normalized()).collect::<Vec<_>>();
        let (site, old_planes, old, new_bound, new_planes) = match *mv {
            Move::Moved { site, from, old_planes, old_bound } => (site, old_planes, Some((unit(from, old_planes), old_bound)), None, old_planes),
            Move::Inserted { site, planes, bound } => (site, &[][..], None, bound, planes),
        };
        let b = sites[site as usize];
        let new_cut = unit(b, new_planes);
        let old_dirs = old_planes.iter().map(|&j| sites[j as usize]).collect();
        let mut t = Traversal { field, sites, k: site, b, own: self, changed, stamp, new_cut, new_bound, old, old_planes, old_dirs };
        t.visit(0);
    }

    /// Number of changes applied so far.
    pub fn moves(&self) -> u64 {
        self.moves
    }

    /// Site owning pixel `(x, y)` (for tests).
    #[cfg(test)]
    pub fn owner_of(&self, field: &PixelField, x: u32, y: u32) -> Option<u32> {
        field.direction(x as usize, y as usize)?;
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

    /// Updates node `ni`'s pixels; returns its new label.
    fn visit(&mut self, ni: usize) -> u32 {
        let node = &self.field.nodes[ni];
        if !node.valid {
            return NONE;
        }
        let k = self.k;
        let label = self.own.node_owner[ni];
        // Can the node hold a pixel of k's new cell, or of its old one?
        let in_new = self.new_bound.as_ref().is_none_or(|c| may_meet(node, c)) && !self.new_cut.iter().any(|&n| wholly_outside(node, n));
        let in_old = (label == k || label == MIXED)
            && self.old.as_ref().is_some_and(|(cut, bound)| bound.as_ref().is_none_or(|c| may_meet(node, c)) && !cut.iter().any(|&n| wholly_outside(node, n)));
        if !in_new && !in_old {
            return label;
        }
        if label != MIXED && label != k {
            // Only k can take pixels from their owner o.
            let v = (self.b - self.sites[label as usize]).normalized();
            if wholly_outside(node, v) {
                return label;
            }
            if wholly_inside(node, v) {
                self.transfer_node(ni, label, k);
                self.own.node_owner[ni] = k;
                return k;
            }
        } else if label == k && self.new_cut.iter().all(|&n| wholly_inside(node, n)) {
            // k keeps the node: it is on k's side of every old neighbour's bisector.
            return k;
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
            let l = self.visit(ch);
            common = match (common, l) {
                (_, NONE) => common,
                (NONE, l) => l,
                (a, l) if a == l => a,
                _ => MIXED,
            };
        }
        self.own.node_owner[ni] = common;
        common
    }

    /// Pixel by pixel, with exactly the oracle's comparison; returns the leaf's new label.
    fn leaf(&mut self, ni: usize, label: u32) -> u32 {
        let field = self.field;
        let node = field.nodes[ni];
        let norm = field.norm();
        let map = field.map();
        let w = map.width();
        let (rot, identity) = (&map.world_from_env, map.world_from_env.is_identity());
        let tables = field.latlong_tables();
        let k = self.k;
        let b = self.b;
        let mut common = NONE;
        // The pixels changing hands, summed per (from, to) pair: a leaf rarely has more than
        // two pairs, and each site's running sums are touched once per pair, not per pixel.
        let mut deltas: [(u32, u32, Sums); 4] = [(NONE, NONE, Sums::default()); 4];
        let mut pairs = 0usize;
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
                let dk = d.dot(b);
                let new = if o != k {
                    if self.k_beats(dk, d.dot(self.sites[o as usize]), o) {
                        k
                    } else {
                        o
                    }
                } else {
                    let (mut best, mut bv) = (k, dk);
                    for (&j, &dir) in self.old_planes.iter().zip(&self.old_dirs) {
                        let dj = d.dot(dir);
                        if dj > bv || (dj == bv && j < best) {
                            best = j;
                            bv = dj;
                        }
                    }
                    best
                };
                if new != o {
                    let slot = match deltas[..pairs].iter().position(|e| e.0 == o && e.1 == new) {
                        Some(p) => p,
                        None => {
                            if pairs == deltas.len() {
                                self.flush(&mut deltas[..pairs]);
                                pairs = 0;
                            }
                            deltas[pairs] = (o, new, Sums::default());
                            pairs += 1;
                            pairs - 1
                        }
                    };
                    deltas[slot].2.add_pixel(d, sr, row[x], norm);
                }
                self.own.pixel_owner[idx] = new;
                common = match common {
                    NONE => new,
                    a if a == new => a,
                    _ => MIXED,
                };
            }
        }
        self.flush(&mut deltas[..pairs]);
        common
    }

    /// Applies summed pixel transfers `(from, to, pixels)`.
    fn flush(&mut self, deltas: &mut [(u32, u32, Sums)]) {
        for (from, to, m) in deltas.iter() {
            self.own.moments[*from as usize].sub(m);
            self.own.moments[*to as usize].add(m);
            self.note(*from, *to);
        }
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
    /// angular map (pixels off the sphere), with black regions and a one-pixel sun.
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
            for step in 0..90 {
                changed.clear();
                if r.len() < 24 && step % 3 == 0 {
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
            assert_eq!(checked, 90);
            assert_eq!(r.len(), 24, "{projection:?}: all sites inserted");
        }
    }
}
