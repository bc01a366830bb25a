//! Exact integration of one spherical Voronoi cell over the moment pyramid.
//!
//! The cell of site `s` among candidate sites `T` is `{x : x·s > x·t ∀t ∈ T}` (ties go to
//! the lower index, as in the brute-force oracle). For each pyramid node the bounding cap
//! `(c, r)` is tested against every bisector half-space `{x : x·(s − t) > 0}`:
//! wholly on `t`'s side → skipped; wholly on `s`'s side for every `t` → its moments are added
//! in O(1); otherwise the node is opened, keeping only the candidates still undecided, and
//! a straddling leaf is resolved pixel by pixel with exactly the oracle's comparison.
//!
//! Completeness of `T`: the caller passes the sites within angle `ρ` of `s`. Any site
//! farther than `ρ` cannot claim a point within `ρ/2` of `s` (triangle inequality). The
//! cell's polygon among `T` is clipped first (`polygon.rs`); if it lies inside the cap
//! of radius `ρ/2`, the result is exact, otherwise `integrate_cell` returns `None` and the
//! caller retries with a larger `ρ`. The polygon also narrows the planes each node is tested
//! against to the cell's own edges (plus any bisector passing within 1e-9 of a vertex) and
//! prunes every node whose cap misses the polygon's bounding cap.

use crate::construct::voronoi::polygon::{clip_cell, reach_cos, Polygon};
use crate::construct::voronoi::pyramid::{Moments, Node, PixelField};
use crate::sphere::Vec3;

/// A cell's integrals.
#[derive(Clone, Debug, Default)]
pub struct Cell {
    /// Sums over the cell's pixels.
    pub m: Moments,
    /// Lower bound of `cos` of the largest angle between the site and a pixel of its cell.
    pub radius_cos: f64,
    /// The cell's neighbours for re-relaxation, from geometry alone: the sites whose bisectors
    /// bound its polygon (plus any passing within 1e-9 of a vertex), or every other site for
    /// a cell beyond a hemisphere. Not from the traversal, whose nodes a rotated map does not
    /// share, so that a rotated map relaxes the same cells.
    pub binding: Vec<u32>,
}

/// Scratch buffers reused across cells by one thread.
#[derive(Default)]
pub(crate) struct Scratch {
    stack: Vec<(u32, u32, u32)>,
    /// The bounding bisectors left by [`cell_shape`].
    pub planes: Vec<u32>,
    lists: Vec<u16>,
    normals: Vec<Vec3>,
    cand_dirs: Vec<Vec3>,
    poly: Polygon,
    poly_tmp: Polygon,
}

/// A convex polygon as its vertices, each with the site whose bisector is the edge from it to
/// the next vertex.
pub(crate) type PolygonEdges = Vec<(Vec3, u32)>;

impl Scratch {
    /// The polygon of the last [`cell_shape`], whose result was `shape`: empty unless that
    /// found one (`poly_radius_cos` set).
    pub fn polygon_edges(&self, shape: Option<&Shape>, out: &mut PolygonEdges) {
        out.clear();
        if shape.is_none_or(|s| s.poly_radius_cos.is_none() || s.twin_below) {
            return;
        }
        out.extend(self.poly.vertices.iter().zip(&self.poly.edge_of).filter_map(|(&v, e)| e.map(|t| (v, t))));
        if out.len() != self.poly.vertices.len() {
            out.clear();
        }
    }
}

const EPS: f64 = 1e-12;

/// A cap `(centre, cos r, sin r)` with `r < π/2`.
pub(crate) type Cap = (Vec3, f64, f64);

/// The geometry of a cell without its integrals: [`cell_shape`] leaves the bisectors that
/// bound it in [`Scratch::planes`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shape {
    /// A cap holding the cell (`None` when it would exceed a hemisphere: nothing is pruned).
    pub bound: Option<Cap>,
    /// cos of the largest angle between the site and its polygon's vertices (`None` without
    /// a polygon: a cell beyond the hemisphere's square).
    pub poly_radius_cos: Option<f64>,
    /// The site coincides with a site of lower index, which it binds to alone: every pixel
    /// ties between the two, ties go to the lower index (the oracle's rule), so the cell is
    /// empty. Its bisector with that twin has no normal and could not cut a polygon.
    pub twin_below: bool,
}

/// The cell of `sites[s]` among `all_candidates` (in any order; nearest first clips fastest)
/// as a polygon: its bounding bisectors go to `scratch.planes` — the polygon's edges plus any
/// bisector passing within 1e-9 of a vertex, or every candidate for a cell beyond the
/// hemisphere's square.
/// `None` when `half_rho` is given and the cell reaches beyond it (see [`integrate_cell`]).
pub(crate) fn cell_shape(sites: &[Vec3], s: u32, all_candidates: &[u32], half_rho: Option<f64>, scratch: &mut Scratch) -> Option<Shape> {
    let sd = sites[s as usize];
    let mut bound: Option<Cap> = None;
    let mut poly_radius_cos = None;
    scratch.planes.clear();
    // Without a search radius (all other sites are candidates) the polygon is still clipped,
    // from a square just inside the hemisphere around the site: a cell that fits gets the same
    // geometric planes, bound and radius as one found by a radius search, so the result does
    // not depend on how the candidates were found.
    let h = half_rho.unwrap_or(std::f64::consts::FRAC_PI_2 - 1e-3);
    scratch.cand_dirs.clear();
    scratch.cand_dirs.extend(all_candidates.iter().map(|&t| sites[t as usize]));
    let closed = {
        let Scratch { poly, poly_tmp, cand_dirs, .. } = scratch;
        clip_cell(sd, all_candidates, cand_dirs, h, poly, poly_tmp)
    };
    if closed {
        let Scratch { poly, cand_dirs, planes, .. } = scratch;
        // Candidates too far to reach the polygon cannot bound it (`polygon::reach_cos`).
        let skip_below = reach_cos(sd, poly);
        for (k, &t) in all_candidates.iter().enumerate() {
            if cand_dirs[k].dot(sd) < skip_below {
                continue;
            }
            if cand_dirs[k] == sd && t < s {
                return Some(twin_shape(sd, t, planes));
            }
            let edge = poly.edge_of.contains(&Some(t));
            let n = (sd - cand_dirs[k]).normalized();
            if edge || poly.vertices.iter().any(|v| v.dot(n) < 1e-9) {
                planes.push(t);
            }
        }
        let mut c = Vec3::ZERO;
        for &v in &poly.vertices {
            c += v;
        }
        let c = c.try_normalized().unwrap_or(sd);
        let min_cos = poly.vertices.iter().map(|v| v.dot(c)).fold(1.0f64, f64::min).min(c.dot(sd));
        let r = min_cos.clamp(-1.0, 1.0).acos() + 1e-7;
        // The node tests need a cap within a hemisphere; a larger one prunes nothing.
        if r < std::f64::consts::FRAC_PI_2 {
            bound = Some((c, r.cos(), r.sin()));
        }
        poly_radius_cos = Some(poly.vertices.iter().map(|v| v.dot(sd)).fold(1.0f64, f64::min));
    } else if half_rho.is_some() {
        return None;
    } else {
        if let Some((&t, _)) = all_candidates.iter().zip(&scratch.cand_dirs).find(|&(&t, &d)| t < s && d == sd) {
            return Some(twin_shape(sd, t, &mut scratch.planes));
        }
        // Larger than the hemisphere's square: every other site bounds it.
        scratch.planes.extend_from_slice(all_candidates);
    }
    Some(Shape { bound, poly_radius_cos, twin_below: false })
}

/// The shape of a site equal bit for bit to site `twin` of lower index (an interleaved
/// rule's composite holds one light of each of its M rules on the same sun pixel's centre,
/// each relaxed to that centroid): every pixel ties between the two and goes to the lower
/// index, so the cell is empty. The bisector of two equal directions has no normal and
/// cuts nothing, so the polygon clipped without it is the twin's; the twin, a candidate
/// within reach of every polygon around the site, is found among the bounding bisectors.
fn twin_shape(site: Vec3, twin: u32, planes: &mut Vec<u32>) -> Shape {
    planes.clear();
    planes.push(twin);
    Shape { bound: Some((site, 1.0, 0.0)), poly_radius_cos: Some(1.0), twin_below: true }
}

/// True unless the cap of `node` certainly misses `cap`: angle(c, bc) > r + R.
#[inline]
pub(crate) fn may_meet(node: &Node, cap: &Cap) -> bool {
    let (bc, cos_br, sin_br) = *cap;
    !(node.cos_r >= 0.0 && node.center.dot(bc) < node.cos_r * cos_br - node.sin_r * sin_br - EPS)
}

/// Integrates the cell of `sites[s]` against `candidates` (indices into `sites`, not
/// containing `s`; any order, nearest first is fastest). `half_rho` is `ρ/2` (< π/2) when the
/// candidates are the sites within `ρ`, or `None` when they are all other sites. Returns
/// `None` when the cell reaches beyond `ρ/2`.
///
/// With `coarse = (coarse_cos, coarse_mass)`, an undecided node whose cap radius is at most
/// `acos(coarse_cos)` and whose mass is at most `coarse_mass` is not opened: it goes wholly
/// to `s` or not by the comparison at its cap centre. The result is then an approximation
/// (used only to steer intermediate Lloyd steps); `coarse_cos > 1` makes it exact.
///
/// Without `FULL` the cell's moments are lean ([`Moments::add_pixel_part`]): `second`,
/// `bright_mass` and `bright_dir` stay zero — enough for a Lloyd step, the weights and the
/// choice of the cell to split, not for placing the split.
pub(crate) fn integrate_cell<const FULL: bool>(field: &PixelField, sites: &[Vec3], s: u32, all_candidates: &[u32], half_rho: Option<f64>, coarse: (f64, f64), scratch: &mut Scratch) -> Option<Cell> {
    let (coarse_cos, coarse_mass) = coarse;
    let sd = sites[s as usize];
    let nodes = &field.nodes;
    let Shape { bound, poly_radius_cos, twin_below } = cell_shape(sites, s, all_candidates, half_rho, scratch)?;
    if twin_below {
        return Some(Cell { m: Moments::default(), radius_cos: 1.0, binding: scratch.planes.clone() });
    }
    let candidates: &[u32] = &scratch.planes;
    assert!(candidates.len() < u16::MAX as usize, "too many candidate sites");
    scratch.normals.clear();
    scratch.normals.extend(candidates.iter().map(|&t| (sd - sites[t as usize]).normalized()));
    // The candidates' own directions, contiguous, for the per-pixel comparison.
    scratch.cand_dirs.clear();
    scratch.cand_dirs.extend(candidates.iter().map(|&t| sites[t as usize]));
    let tables = field.latlong_tables();
    scratch.stack.clear();
    scratch.lists.clear();
    scratch.lists.extend(0..candidates.len() as u16);
    scratch.stack.push((0, 0, candidates.len() as u32));

    let mut out = Moments::default();
    let mut radius_cos = 1.0f64;

    while let Some((ni, start, len)) = scratch.stack.pop() {
        let node: &Node = &nodes[ni as usize];
        if !node.valid {
            continue;
        }
        let (c, cos_r, sin_r) = (node.center, node.cos_r, node.sin_r);
        // Skip nodes whose cap misses the polygon's bounding cap.
        if let Some(b) = &bound {
            if !may_meet(node, b) {
                continue;
            }
        }
        // Undecided candidates for this node are appended to `lists`.
        let new_start = scratch.lists.len() as u32;
        let mut excluded = false;
        for k in start..start + len {
            let j = scratch.lists[k as usize];
            let v = scratch.normals[j as usize];
            let cos_a = c.dot(v);
            // With a = angle(c, v) and r ≤ π/2: the cap is wholly on t's side iff a − r > π/2,
            // i.e. cos a < −sin r; wholly on s's side iff a + r < π/2, i.e. cos a > sin r.
            // Caps with r > π/2 are always undecided (cos_r < 0).
            if cos_r >= 0.0 && cos_a < -sin_r - EPS {
                excluded = true;
                break;
            }
            let inside = cos_r >= 0.0 && cos_a > sin_r + EPS;
            if !inside {
                scratch.lists.push(j);
            }
        }
        if excluded {
            scratch.lists.truncate(new_start as usize);
            continue;
        }
        let new_len = scratch.lists.len() as u32 - new_start;
        if new_len == 0 {
            // Wholly inside the cell.
            out.add_part::<FULL>(&field.moments[ni as usize]);
            if poly_radius_cos.is_none() {
                // Without a polygon, bound the cell's radius by the node's far edge.
                let far = crate::sphere::angle_between(c, sd) + sin_r.atan2(cos_r);
                radius_cos = radius_cos.min(if far >= std::f64::consts::PI { -1.0 } else { far.cos() });
            }
            continue;
        }
        if node.cos_r >= coarse_cos && field.moments[ni as usize].mass <= coarse_mass {
            // Coarse mode: the node is not opened; the cell takes the share of its moments
            // that lies on s's side of every undecided bisector, estimated per bisector as
            // ½ + cos a / (2 sin r) (linear in the distance of the cap centre from the
            // plane). The share is continuous in the sites, so the relaxation's path is too:
            // a rounding-level change of the input moves the result by a rounding-level amount.
            let list = &scratch.lists[new_start as usize..];
            let mut share = 1.0f64;
            for &j in list {
                let cos_a = c.dot(scratch.normals[j as usize]);
                share *= (0.5 + 0.5 * cos_a / sin_r.max(1e-300)).clamp(0.0, 1.0);
            }
            if share > 0.0 {
                out.add_scaled::<FULL>(&field.moments[ni as usize], share);
                radius_cos = radius_cos.min(c.dot(sd) * cos_r - sin_r * (1.0 - c.dot(sd).powi(2)).max(0.0).sqrt());
            }
            continue;
        }
        if node.child_count == 0 {
            // Straddling leaf: exactly the oracle's per-pixel test.
            let list = &scratch.lists[new_start as usize..];
            let dirs = &scratch.cand_dirs;
            let norm = field.norm();
            let mine = |d: Vec3, ds: f64| {
                list.iter().all(|&j| {
                    let dt = d.dot(dirs[j as usize]);
                    !(dt > ds || (dt == ds && candidates[j as usize] < s))
                })
            };
            match tables {
                // Lat-long: the pyramid's own pixel directions, in a loop the compiler can
                // see through (bit-identical to `PixelField::for_each_pixel`).
                Some(t) => {
                    let map = field.map();
                    let (w, rot) = (map.width(), &map.world_from_env);
                    let identity = rot.is_identity();
                    for y in node.y0 as usize..node.y1 as usize {
                        let (st, ct, sr) = (t.sin_theta[y], t.cos_theta[y], t.row_sr[y]);
                        let row = &map.image.data[y * w..(y + 1) * w];
                        for x in node.x0 as usize..node.x1 as usize {
                            let d = t.direction_in_row(x, st, ct);
                            let d = if identity { d } else { rot.apply(d) };
                            let ds = d.dot(sd);
                            if mine(d, ds) {
                                radius_cos = radius_cos.min(ds);
                                out.add_pixel_part::<FULL>(d, sr, row[x], norm);
                            }
                        }
                    }
                }
                None => field.for_each_pixel(node, |d, w, rgb| {
                    let ds = d.dot(sd);
                    if mine(d, ds) {
                        radius_cos = radius_cos.min(ds);
                        out.add_pixel_part::<FULL>(d, w, rgb, norm);
                    }
                }),
            }
            continue;
        }
        for k in 0..node.child_count as u32 {
            scratch.stack.push((node.first_child + k, new_start, new_len));
        }
    }
    let binding = candidates.to_vec();
    // With a polygon, its vertices bound the cell's radius exactly.
    let radius_cos = poly_radius_cos.unwrap_or(radius_cos);
    Some(Cell { m: out, radius_cos, binding })
}

#[cfg(test)]
mod tests {
    use crate::sphere::uniform_sphere;
    use crate::construct::norm::Norm;
    use super::*;
    use crate::envmap::{EnvMap, Projection};
    use crate::image::RgbImage;
    use crate::random::Pcg32;
    use crate::sphere::{UpAxis, WorldFromEnv};

    /// A lean cell (`integrate_cell::<false>`) has the same bits as the full one in every sum
    /// it keeps, zeros in the radiance-weighted ones, and the same radius and bisectors — for
    /// exact and coarse cells, on lat-long maps with and without a rotation and on an angular
    /// map (pixels off the sphere), with a black region and a one-pixel sun.
    #[test]
    fn lean_cells_are_full_cells_less_the_split_moments() {
        let cases = [(Projection::LatLong, 96, 48, WorldFromEnv::default()), (Projection::LatLong, 64, 32, WorldFromEnv::new(UpAxis::Z, 37.0)), (Projection::Angular, 48, 48, WorldFromEnv::default())];
        for (projection, w, h, rot) in cases {
            let data = (0..w * h).map(|i| if i % 5 == 1 { [0.0; 3] } else if i == 700 { [900.0, 800.0, 700.0] } else { [((i * 7919) % 13) as f32, 0.25, ((i * 31) % 4) as f32] }).collect();
            let mut map = EnvMap::new(RgbImage::from_data(w, h, data), projection);
            map.world_from_env = rot;
            let field = PixelField::new(&map, Norm::Luminance);
            let mut rng = Pcg32::new(3, 9);
            let sites: Vec<Vec3> = (0..24).map(|_| uniform_sphere(&mut rng)).collect();
            let mut scratch = Scratch::default();
            let mut compared = 0;
            for coarse in [(2.0, 0.0), (0.9995, 0.05 * field.total.mass)] {
                for s in 0..sites.len() as u32 {
                    let others: Vec<u32> = (0..sites.len() as u32).filter(|&t| t != s).collect();
                    let full = integrate_cell::<true>(&field, &sites, s, &others, None, coarse, &mut scratch).expect("all sites are candidates");
                    let lean = integrate_cell::<false>(&field, &sites, s, &others, None, coarse, &mut scratch).expect("all sites are candidates");
                    let (f, l) = (full.m, lean.m);
                    assert_eq!((l.energy_rgb, l.mass, l.mass_dir, l.solid_angle_sr), (f.energy_rgb, f.mass, f.mass_dir, f.solid_angle_sr), "{projection:?} site {s}");
                    assert_eq!((l.max_pixel_mass, l.lit_pixels, lean.radius_cos, &lean.binding), (f.max_pixel_mass, f.lit_pixels, full.radius_cos, &full.binding));
                    assert_eq!((l.second, l.bright_mass, l.bright_dir), ([0.0; 6], 0.0, Vec3::ZERO));
                    if f.bright_mass > 0.0 {
                        compared += 1;
                    }
                }
            }
            assert!(compared >= 24, "{projection:?}: only {compared} lit cells");
        }
    }
}
