//! The moment pyramid: a quadtree over the map's pixel grid whose nodes carry the sums a
//! Lloyd step needs (energy `Σ L dω`, mass `Σ ‖L‖ dω`, first and second mass moments of the
//! pixel directions, solid angle) and a bounding cap of their pixel-centre directions.
//!
//! A node whose cap lies wholly inside one Voronoi cell contributes its sums in O(1); only
//! nodes straddling a cell boundary are opened, down to single pixels
//! (see [`crate::construct::voronoi::cell`]). Every sum is over whole pixels with their exact solid angle, so
//! cell integrals equal the per-pixel answer.

use crate::construct::norm::Norm;
use crate::construct::voronoi::latlong_tables::LatLongTables;
use crate::envmap::{EnvMap, Projection};
use crate::sphere::Vec3;
use rayon::prelude::*;

/// Sums over a set of pixels. Mass is `w‖L‖` with `w` the pixel's solid angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    /// `Σ w L` (RGB): the quadrature weight of Eq. (3) when the set is a cell.
    pub energy_rgb: [f64; 3],
    /// `Σ w ‖L‖`.
    pub mass: f64,
    /// `Σ w ‖L‖ d`: its normalisation is the mass centroid (the paper's "average of the closest points").
    pub mass_dir: Vec3,
    /// `Σ w ‖L‖² d dᵀ` as (xx, xy, xz, yy, yz, zz): the second moment weighted by mass × radiance,
    /// which follows the brightest part of a cell, for splitting it along its principal axis.
    pub second: [f64; 6],
    /// `Σ w ‖L‖²`.
    pub bright_mass: f64,
    /// `Σ w ‖L‖² d`.
    pub bright_dir: Vec3,
    /// `Σ w` in sr.
    pub solid_angle_sr: f64,
    /// Largest single-pixel mass in the set.
    pub max_pixel_mass: f64,
    /// Number of pixels with non-zero mass.
    pub lit_pixels: u64,
}

impl Moments {
    #[inline]
    pub(crate) fn add(&mut self, o: &Moments) {
        self.add_part::<true>(o)
    }

    /// [`Moments::add`] of every sum (`FULL`) or of a lean set's ([`Moments::add_pixel_part`]).
    #[inline(always)]
    pub(crate) fn add_part<const FULL: bool>(&mut self, o: &Moments) {
        for c in 0..3 {
            self.energy_rgb[c] += o.energy_rgb[c];
        }
        self.mass += o.mass;
        self.mass_dir += o.mass_dir;
        if FULL {
            for k in 0..6 {
                self.second[k] += o.second[k];
            }
            self.bright_mass += o.bright_mass;
            self.bright_dir += o.bright_dir;
        }
        self.solid_angle_sr += o.solid_angle_sr;
        self.max_pixel_mass = self.max_pixel_mass.max(o.max_pixel_mass);
        self.lit_pixels += o.lit_pixels;
    }

    /// Adds `f` times `o` (0 < f ≤ 1): a fractional share of a node, for coarse cells.
    /// Pixel counts round to the nearest whole pixel; the heaviest pixel counts when more
    /// than half of the node is added.
    #[inline]
    pub(crate) fn add_scaled<const FULL: bool>(&mut self, o: &Moments, f: f64) {
        for c in 0..3 {
            self.energy_rgb[c] += f * o.energy_rgb[c];
        }
        self.mass += f * o.mass;
        self.mass_dir += o.mass_dir * f;
        if FULL {
            for k in 0..6 {
                self.second[k] += f * o.second[k];
            }
            self.bright_mass += f * o.bright_mass;
            self.bright_dir += o.bright_dir * f;
        }
        self.solid_angle_sr += f * o.solid_angle_sr;
        if f > 0.5 {
            self.max_pixel_mass = self.max_pixel_mass.max(o.max_pixel_mass);
        }
        self.lit_pixels += (f * o.lit_pixels as f64).round() as u64;
    }

    #[inline]
    pub(crate) fn add_pixel(&mut self, d: Vec3, w: f64, rgb: [f32; 3], norm: Norm) {
        self.add_pixel_part::<true>(d, w, rgb, norm)
    }

    /// Adds one pixel to every sum (`FULL`), or *leanly*: to all but the radiance-weighted
    /// ones (`second`, `bright_mass`, `bright_dir`, which stay as they are) — the sums a Lloyd
    /// step and the choice of the cell to split read; only the split itself needs the others.
    /// The sums it does add are the same bits either way.
    #[inline(always)]
    pub(crate) fn add_pixel_part<const FULL: bool>(&mut self, d: Vec3, w: f64, rgb: [f32; 3], norm: Norm) {
        let (e, m) = pixel_energy_mass(w, rgb, norm);
        for c in 0..3 {
            self.energy_rgb[c] += e[c];
        }
        self.solid_angle_sr += w;
        if m > 0.0 {
            self.mass += m;
            self.mass_dir += d * m;
            if FULL {
                let l = norm.of_f32(rgb);
                let b = m * l;
                self.bright_mass += b;
                self.bright_dir += d * b;
                let (mx, my, mz) = (b * d.x, b * d.y, b * d.z);
                self.second[0] += mx * d.x;
                self.second[1] += mx * d.y;
                self.second[2] += mx * d.z;
                self.second[3] += my * d.y;
                self.second[4] += my * d.z;
                self.second[5] += mz * d.z;
            }
            self.max_pixel_mass = self.max_pixel_mass.max(m);
            self.lit_pixels += 1;
        }
    }
}

/// A pixel's energy `w L` (RGB) and mass `‖w L‖`, for solid angle `w` and radiance `rgb`: the
/// one formula every sum over pixels uses.
#[inline]
pub(crate) fn pixel_energy_mass(w: f64, rgb: [f32; 3], norm: Norm) -> ([f64; 3], f64) {
    let e = [w * rgb[0] as f64, w * rgb[1] as f64, w * rgb[2] as f64];
    (e, norm.of(e))
}

/// What the traversal reads of a node: its cap, rectangle and children — one cache line.
/// The moments live in a parallel array and are touched only for nodes wholly inside a cell.
#[derive(Clone, Copy, Debug)]
#[repr(align(64))]
pub(crate) struct Node {
    /// Centre of the bounding cap of the node's pixel-centre directions.
    pub center: Vec3,
    /// cos and sin of the cap's angular radius (inflated by a small safety margin).
    pub cos_r: f64,
    pub sin_r: f64,
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
    /// Index of the first child; children are contiguous. `child_count == 0` for a leaf.
    pub first_child: u32,
    pub child_count: u8,
    /// False when the node holds no pixel of the sphere.
    pub valid: bool,
}

/// Safety margin added to every cap radius (radians), far above the rounding error of the
/// dot products it guards and far below a pixel of a 50-megapixel map (~2e-4 rad).
const CAP_MARGIN_RAD: f64 = 1e-7;

enum Geometry {
    /// Lat-long fast path: per-row and per-column trigonometry, per-row solid angle.
    LatLong(LatLongTables),
    /// Any projection: per-pixel direction and solid angle.
    General { dirs: Vec<Vec3>, sr: Vec<f64> },
}

/// A map prepared for exact Voronoi integration: pixel geometry plus the moment pyramid.
pub struct PixelField<'a> {
    map: &'a EnvMap,
    norm: Norm,
    geometry: Geometry,
    pub(crate) nodes: Vec<Node>,
    /// Moments of each node, parallel to `nodes`.
    pub(crate) moments: Vec<Moments>,
    /// Sums over the whole map.
    pub total: Moments,
}

impl<'a> PixelField<'a> {
    /// Prepares `map` with `norm` (parallel over leaves).
    pub fn new(map: &'a EnvMap, norm: Norm) -> Self {
        let (w, h) = (map.width(), map.height());
        let geometry = if map.projection == Projection::LatLong {
            Geometry::LatLong(LatLongTables::new(w, h))
        } else {
            let mut dirs = vec![Vec3::ZERO; w * h];
            let mut sr = vec![0.0; w * h];
            dirs.par_chunks_mut(w).zip(sr.par_chunks_mut(w)).enumerate().for_each(|(y, (drow, srow))| {
                for x in 0..w {
                    let a = map.pixel_solid_angle_sr(x, y);
                    match map.pixel_direction(x, y) {
                        Some(d) if a > 0.0 => {
                            drow[x] = d;
                            srow[x] = a;
                        }
                        _ => {}
                    }
                }
            });
            Geometry::General { dirs, sr }
        };
        let mut field = PixelField { map, norm, geometry, nodes: Vec::new(), moments: Vec::new(), total: Moments::default() };
        field.build_tree();
        field.total = field.moments[0];
        field
    }

    /// The map.
    pub fn map(&self) -> &EnvMap {
        self.map
    }
    /// The norm.
    pub fn norm(&self) -> Norm {
        self.norm
    }

    /// The per-row and per-column trigonometry of a lat-long map (`None` for other projections).
    pub(crate) fn latlong_tables(&self) -> Option<&LatLongTables> {
        match &self.geometry {
            Geometry::LatLong(t) => Some(t),
            Geometry::General { .. } => None,
        }
    }

    /// Canonical direction of pixel `(x, y)`'s centre as the builder uses it (bit-identical
    /// to [`EnvMap::pixel_direction`] for lat-long maps), or `None` off the sphere.
    #[inline]
    pub fn direction(&self, x: usize, y: usize) -> Option<Vec3> {
        match &self.geometry {
            Geometry::LatLong(t) => Some(self.map.world_from_env.apply(t.direction(x, y))),
            Geometry::General { dirs, sr } => {
                let i = y * self.map.width() + x;
                (sr[i] > 0.0).then(|| dirs[i])
            }
        }
    }

    /// Exact solid angle of pixel `(x, y)` in sr (0 off the sphere).
    #[inline]
    pub fn solid_angle_sr(&self, x: usize, y: usize) -> f64 {
        match &self.geometry {
            Geometry::LatLong(t) => t.row_sr[y],
            Geometry::General { sr, .. } => sr[y * self.map.width() + x],
        }
    }

    /// Calls `f(direction, solid_angle, rgb)` for every sphere pixel of rectangle `node`.
    #[inline]
    pub(crate) fn for_each_pixel(&self, node: &Node, f: impl FnMut(Vec3, f64, [f32; 3])) {
        self.for_each_pixel_in(node.x0, node.y0, node.x1, node.y1, f)
    }

    /// Calls `f(direction, solid_angle, rgb)` for every sphere pixel of `[x0, x1) × [y0, y1)`.
    #[inline]
    pub(crate) fn for_each_pixel_in(&self, x0: u32, y0: u32, x1: u32, y1: u32, mut f: impl FnMut(Vec3, f64, [f32; 3])) {
        self.for_each_pixel_xy_in(x0, y0, x1, y1, |_, _, d, sr, rgb| f(d, sr, rgb))
    }

    /// Calls `f(x, y, direction, solid_angle, rgb)` for every sphere pixel of `node`.
    #[inline]
    pub(crate) fn for_each_pixel_xy(&self, node: &Node, f: impl FnMut(usize, usize, Vec3, f64, [f32; 3])) {
        self.for_each_pixel_xy_in(node.x0, node.y0, node.x1, node.y1, f)
    }

    /// Calls `f(x, y, direction, solid_angle, rgb)` for every sphere pixel of `[x0, x1) × [y0, y1)`.
    #[inline]
    fn for_each_pixel_xy_in(&self, x0: u32, y0: u32, x1: u32, y1: u32, mut f: impl FnMut(usize, usize, Vec3, f64, [f32; 3])) {
        let w = self.map.width();
        let data = &self.map.image.data;
        match &self.geometry {
            Geometry::LatLong(t) => {
                let rot = &self.map.world_from_env;
                let identity = rot.is_identity();
                for y in y0 as usize..y1 as usize {
                    let (st, ct, sr) = (t.sin_theta[y], t.cos_theta[y], t.row_sr[y]);
                    let row = &data[y * w..(y + 1) * w];
                    for x in x0 as usize..x1 as usize {
                        let d = t.direction_in_row(x, st, ct);
                        let d = if identity { d } else { rot.apply(d) };
                        f(x, y, d, sr, row[x]);
                    }
                }
            }
            Geometry::General { dirs, sr } => {
                for y in y0 as usize..y1 as usize {
                    for x in x0 as usize..x1 as usize {
                        let i = y * w + x;
                        if sr[i] > 0.0 {
                            f(x, y, dirs[i], sr[i], data[i]);
                        }
                    }
                }
            }
        }
    }

    /// The leaf side: 4 pixels, 8 above 4 Mi pixels.
    fn leaf_size(&self) -> u32 {
        if self.map.width() * self.map.height() > (1 << 22) {
            8
        } else {
            4
        }
    }

    /// A side longer than this is halved: the leaf side, and 1.5× the leaf side (12) for the
    /// 8-pixel leaves of maps above 4 Mi pixels. Halving while longer than 8 made 4–5-pixel
    /// leaves (4× the nodes) on every such map whose sides are not near 8·2^k — all 50 MP
    /// lat-long sizes (10000 / 2^11 ≈ 4.9) — and the nodes cost more memory than the
    /// image; with 12 the leaves are 6–12 pixels, exactly 8 at 8·2^k (8192×4096), so the
    /// tree there and on all smaller maps is unchanged.
    fn split_above(&self) -> u32 {
        let leaf = self.leaf_size();
        if leaf == 8 {
            12
        } else {
            leaf
        }
    }

    fn build_tree(&mut self) {
        let split = self.split_above();
        let (w, h) = (self.map.width() as u32, self.map.height() as u32);
        let blank = |x0, y0, x1, y1| Node { center: Vec3::ZERO, cos_r: -1.0, sin_r: 0.0, x0, y0, x1, y1, first_child: 0, child_count: 0, valid: false };
        // Breadth-first layout: children always follow their parent, so a reverse sweep is bottom-up.
        let mut nodes = Vec::with_capacity(tree_node_count(w, h, split));
        nodes.push(blank(0, 0, w, h));
        let mut i = 0;
        // A side of `len` pixels from `a`: halved while longer than `split`.
        let halves = |a: u32, len: u32| if len > split { ([(a, a + len / 2), (a + len / 2, a + len)], 2) } else { ([(a, a + len), (0, 0)], 1) };
        while i < nodes.len() {
            let n = nodes[i];
            let (nw, nh) = (n.x1 - n.x0, n.y1 - n.y0);
            if nw > split || nh > split {
                let ((xs, nx), (ys, ny)) = (halves(n.x0, nw), halves(n.y0, nh));
                nodes[i].first_child = nodes.len() as u32;
                nodes[i].child_count = (nx * ny) as u8;
                for &(y0, y1) in &ys[..ny] {
                    for &(x0, x1) in &xs[..nx] {
                        nodes.push(blank(x0, y0, x1, y1));
                    }
                }
            }
            i += 1;
        }
        // Leaves in parallel and in place: moments and a cap around the mean pixel direction.
        let norm = self.norm;
        let mut moments = vec![Moments::default(); nodes.len()];
        nodes.par_iter_mut().zip(moments.par_iter_mut()).filter(|(n, _)| n.child_count == 0).for_each(|(n, m)| {
            let mut sum = Vec3::ZERO;
            let mut count = 0usize;
            let mut add = |d: Vec3, sr: f64, rgb: [f32; 3]| {
                m.add_pixel(d, sr, rgb, norm);
                sum += d;
                count += 1;
            };
            match &self.geometry {
                // Lat-long: the same directions as `for_each_pixel_in`, in a plain loop.
                Geometry::LatLong(t) => {
                    let rot = &self.map.world_from_env;
                    let identity = rot.is_identity();
                    let data = &self.map.image.data;
                    for y in n.y0 as usize..n.y1 as usize {
                        let (st, ct, sr) = (t.sin_theta[y], t.cos_theta[y], t.row_sr[y]);
                        let row = &data[y * w as usize..(y + 1) * w as usize];
                        for x in n.x0 as usize..n.x1 as usize {
                            let d = t.direction_in_row(x, st, ct);
                            add(if identity { d } else { rot.apply(d) }, sr, row[x]);
                        }
                    }
                }
                Geometry::General { .. } => self.for_each_pixel_in(n.x0, n.y0, n.x1, n.y1, add),
            }
            if count > 0 {
                let c = sum.try_normalized().unwrap_or(Vec3::Y);
                let mut min_dot = 1.0f64;
                let small = 8 * (n.x1 - n.x0) <= w && 8 * (n.y1 - n.y0) <= h;
                if let (Geometry::LatLong(_), true) = (&self.geometry, small) {
                    // The pixel centres of a lat-long rectangle lie between two meridians and
                    // two parallels. From a point inside, the angle along a parallel grows with
                    // |φ − φc| and along a meridian is unimodal, so over the rectangle (spanning
                    // less than an eighth of the map each way) it is largest at a corner.
                    for (x, y) in [(n.x0, n.y0), (n.x1 - 1, n.y0), (n.x0, n.y1 - 1), (n.x1 - 1, n.y1 - 1)] {
                        let d = self.direction(x as usize, y as usize).expect("lat-long pixels are on the sphere");
                        min_dot = min_dot.min(d.dot(c));
                    }
                } else {
                    self.for_each_pixel_in(n.x0, n.y0, n.x1, n.y1, |d, _, _| min_dot = min_dot.min(d.dot(c)));
                }
                set_cap(n, c, min_dot.clamp(-1.0, 1.0).acos());
                n.valid = true;
            }
        });
        for k in (0..nodes.len()).rev() {
            let n = nodes[k];
            if n.child_count == 0 {
                continue;
            }
            let kids = n.first_child as usize..n.first_child as usize + n.child_count as usize;
            let mut m = Moments::default();
            let mut sum = Vec3::ZERO;
            let mut any = false;
            for c in kids.clone() {
                if nodes[c].valid {
                    m.add(&moments[c]);
                    let px = ((nodes[c].x1 - nodes[c].x0) * (nodes[c].y1 - nodes[c].y0)) as f64;
                    sum += nodes[c].center * px;
                    any = true;
                }
            }
            moments[k] = m;
            if any {
                let center = sum.try_normalized().unwrap_or(Vec3::Y);
                let mut r = 0.0f64;
                for c in kids {
                    if nodes[c].valid {
                        let rc = nodes[c].sin_r.atan2(nodes[c].cos_r);
                        r = r.max(crate::sphere::angle_between(center, nodes[c].center) + rc);
                    }
                }
                set_cap(&mut nodes[k], center, r);
                nodes[k].valid = true;
            }
        }
        self.nodes = nodes;
        self.moments = moments;
    }
}

fn set_cap(n: &mut Node, center: Vec3, r: f64) {
    let r = r + CAP_MARGIN_RAD;
    n.center = center;
    if r >= std::f64::consts::PI {
        n.cos_r = -1.0;
        n.sin_r = 0.0;
    } else {
        let (s, c) = r.sin_cos();
        n.cos_r = c;
        n.sin_r = s;
    }
}

/// The number of nodes [`PixelField`]'s tree has for a `w`×`h` map whose sides are halved
/// while longer than `split` (so that the node vector is allocated once, at its size).
fn tree_node_count(w: u32, h: u32, split: u32) -> usize {
    fn count(w: u32, h: u32, split: u32, memo: &mut std::collections::HashMap<(u32, u32), usize>) -> usize {
        if w <= split && h <= split {
            return 1;
        }
        if let Some(&n) = memo.get(&(w, h)) {
            return n;
        }
        let sides = |len: u32| if len > split { vec![len / 2, len - len / 2] } else { vec![len] };
        let mut n = 1;
        for &ch in &sides(h) {
            for &cw in &sides(w) {
                n += count(cw, ch, split, memo);
            }
        }
        memo.insert((w, h), n);
        n
    }
    count(w, h, split, &mut std::collections::HashMap::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::RgbImage;
    use crate::sphere::{UpAxis, WorldFromEnv};

    /// Every node's cap holds every pixel centre of its rectangle, and its moments are the
    /// sums of its pixels — on lat-long maps (whose leaf caps come from the rectangle's
    /// corners) with and without a rotation, at sizes where leaves are small and large
    /// against the map, and on a non-lat-long projection.
    #[test]
    fn caps_contain_their_pixels_and_moments_sum_them() {
        let cases = [
            (Projection::LatLong, 64, 32, WorldFromEnv::default()),
            (Projection::LatLong, 96, 48, WorldFromEnv::new(UpAxis::Z, 37.0)),
            (Projection::LatLong, 16, 8, WorldFromEnv::default()),
            (Projection::LatLong, 8, 4, WorldFromEnv::new(UpAxis::Y, 200.0)),
            (Projection::Angular, 32, 32, WorldFromEnv::default()),
        ];
        for (projection, w, h, rot) in cases {
            let data = (0..w * h).map(|i| [((i * 7919) % 13) as f32, ((i * 104_729) % 5) as f32 * 0.5, 1.0]).collect();
            let mut map = EnvMap::new(RgbImage::from_data(w, h, data), projection);
            map.world_from_env = rot;
            let field = PixelField::new(&map, Norm::Luminance);
            let mut checked = 0;
            for (node, m) in field.nodes.iter().zip(&field.moments) {
                let mut mass = 0.0;
                let mut pixels = 0;
                field.for_each_pixel(node, |d, sr, rgb| {
                    assert!(node.valid);
                    assert!(d.dot(node.center) >= node.cos_r - 1e-15, "{projection:?} {w}x{h}: pixel outside its node's cap");
                    mass += sr * Norm::Luminance.of_f32(rgb);
                    pixels += 1;
                });
                if pixels > 0 {
                    assert!((m.mass - mass).abs() <= 1e-12 * mass.max(1e-300), "{} vs {}", m.mass, mass);
                    checked += 1;
                }
            }
            assert!(checked >= 3, "{checked} nodes");
        }
    }

    /// The node vector is allocated at the tree's size ([`tree_node_count`]), on maps whose
    /// sides are and are not 4·2^k.
    #[test]
    fn node_count_is_exact() {
        for (w, h) in [(64, 32), (100, 50), (37, 23), (1000, 500)] {
            let map = EnvMap::new(RgbImage::from_data(w, h, vec![[1.0; 3]; w * h]), Projection::LatLong);
            let field = PixelField::new(&map, Norm::Luminance);
            assert_eq!(field.nodes.len(), tree_node_count(w as u32, h as u32, 4), "{w}x{h}");
            assert_eq!(field.nodes.capacity(), field.nodes.len(), "{w}x{h}");
        }
    }

    /// Above 4 Mi pixels the node count follows the pixel count instead of jumping 4× at
    /// sizes away from 8·2^k: leaves are 6–12 pixels wide, the tree at 8192×4096 is the one
    /// that halving to 8-pixel leaves made, and every 50 MP size has fewer nodes than
    /// 8192×4096 has per pixel. (Halving while longer than 8 gave 3.50 M nodes at 9216×4608
    /// and 10240×5120 against 0.87 M at 8192×4096.)
    #[test]
    fn large_map_node_counts_do_not_jump() {
        let base = tree_node_count(8192, 4096, 12);
        assert_eq!(base, tree_node_count(8192, 4096, 8));
        assert_eq!(tree_node_count(9216, 4608, 8), 3_495_253, "the old rule");
        let per_pixel = base as f64 / (8192.0 * 4096.0);
        for (w, h) in [(8000u32, 4000u32), (8400, 4200), (8704, 4352), (9216, 4608), (9728, 4864), (10000, 5000), (10240, 5120), (16384, 8192)] {
            let n = tree_node_count(w, h, 12) as f64 / (w as f64 * h as f64);
            assert!(n <= per_pixel * 1.05, "{w}x{h}: {n} nodes a pixel against {per_pixel} at 8192x4096");
        }
    }
}
