//! The spherical Voronoi polygon of one site among candidate sites, by clipping.
//!
//! Starting from a spherical square inscribed in the cap of angular radius `ρ/2` around the
//! site `s`, the region is clipped by every bisector half-space `{x : x·(s − t) ≥ 0}`
//! (Sutherland–Hodgman on great circles). If no edge of the starting square survives, the
//! cell lies inside the square, hence inside the cap, and the surviving edges are exactly the
//! cell's bounding bisectors. The polygon decides which bisectors a pixel must be tested
//! against; the per-pixel test itself stays the oracle's comparison (see [`crate::construct::voronoi::cell`]).

use crate::sphere::{Frame, Vec3};

/// A convex spherical polygon: vertices counter-clockwise seen from outside, and for each
/// edge `k` (from vertex `k` to `k+1`) the candidate that produced it, or `None` for an edge
/// of the starting square.
#[derive(Clone, Debug, Default)]
pub(crate) struct Polygon {
    pub vertices: Vec<Vec3>,
    pub edge_of: Vec<Option<u32>>,
}

/// Clips the square of circumradius `half_rho` (< π/2) around `s` by the bisectors of `s`
/// and each `candidates[k]` (directions `cand_dirs[k]`). Returns `None` when the cell is not
/// inside the square (a starting edge survives) or is empty.
pub(crate) fn clip_cell(s: Vec3, candidates: &[u32], cand_dirs: &[Vec3], half_rho: f64, buf: &mut Polygon, tmp: &mut Polygon) -> bool {
    let f = Frame::from_normal(s);
    let (sin_h, cos_h) = half_rho.sin_cos();
    buf.vertices.clear();
    buf.edge_of.clear();
    for k in 0..4 {
        let a = std::f64::consts::FRAC_PI_2 * k as f64 + std::f64::consts::FRAC_PI_4;
        let (sa, ca) = a.sin_cos();
        buf.vertices.push(f.to_world(Vec3::new(ca * sin_h, sa * sin_h, cos_h)));
        buf.edge_of.push(None);
    }
    // Candidates whose direction is below this cosine cannot cut the polygon (see `reach_cos`).
    let mut skip_below = -1.0;
    for (k, &t) in candidates.iter().enumerate() {
        if cand_dirs[k].dot(s) < skip_below {
            continue;
        }
        let n = s - cand_dirs[k];
        if !clip(buf, tmp, n, t) {
            continue;
        }
        std::mem::swap(buf, tmp);
        if buf.vertices.len() < 3 {
            return false;
        }
        skip_below = reach_cos(s, buf);
    }
    buf.edge_of.iter().all(|e| e.is_some())
}

/// The cosine below which a candidate's direction `t` (its `t·s`) is too far from `s` for its
/// bisector to reach `poly`. With every vertex `v` within `R` of `s`, a `t` farther than
/// `R + acos(cos R − 1e-8)` has `v·s − v·t ≥ 1e-8` at every vertex: clipping by it changes nothing
/// (every vertex stays on the positive side, so `clip` would copy them bit for bit), and its unit
/// bisector normal has `v·n ≥ 5e-9` there, above the 1e-9 that [`crate::construct::voronoi::cell::cell_shape`]
/// counts as touching — for cells of any size.
pub(crate) fn reach_cos(s: Vec3, poly: &Polygon) -> f64 {
    let a = poly.vertices.iter().map(|v| v.dot(s)).fold(1.0f64, f64::min).clamp(-1.0, 1.0);
    let b = (a - 1e-8).max(-1.0);
    // cos(acos a + acos b) by the addition theorem, without trigonometry (it cost 3% of the
    // instructions at N = 3000); the sum reaches π exactly when b ≤ −a.
    if a + b <= 0.0 {
        -1.0
    } else {
        a * b - ((1.0 - a * a) * (1.0 - b * b)).sqrt()
    }
}

/// One Sutherland–Hodgman step: `out = poly ∩ {x : x·n ≥ 0}`; new edges are tagged `id`.
/// Returns false, leaving `out` untouched, when every vertex is on the positive side (the
/// polygon is unchanged). That test repeats the dot products of a cut, but most candidates
/// cut nothing, and skipping their copy is the cheaper side: computing each dot once and
/// always copying measured N = 3000 on studio_small_03 at 2.19 s against 2.03 s.
fn clip(poly: &Polygon, out: &mut Polygon, n: Vec3, id: u32) -> bool {
    if poly.vertices.iter().all(|v| v.dot(n) >= 0.0) {
        return false;
    }
    out.vertices.clear();
    out.edge_of.clear();
    let m = poly.vertices.len();
    for k in 0..m {
        let a = poly.vertices[k];
        let b = poly.vertices[(k + 1) % m];
        let (da, db) = (a.dot(n), b.dot(n));
        if da >= 0.0 {
            out.vertices.push(a);
            out.edge_of.push(poly.edge_of[k]);
            if db < 0.0 {
                // Leaving: the intersection starts an edge along the clipping circle.
                out.vertices.push((a * (-db) + b * da).normalized());
                out.edge_of.push(Some(id));
            }
        } else if db >= 0.0 {
            // Entering: the intersection continues the original edge.
            out.vertices.push((a * db + b * (-da)).normalized());
            out.edge_of.push(poly.edge_of[k]);
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Pcg32;

    /// Every candidate that `reach_cos` rules out leaves every vertex of the polygon strictly
    /// on the site's side of its bisector, by more than `cell_shape`'s 1e-9 — for cells from
    /// a hemisphere down to 1e-5 rad, and the skipping inside `clip_cell` gives the polygon of
    /// clipping by every candidate.
    #[test]
    fn candidates_out_of_reach_cannot_touch_the_polygon() {
        let mut rng = Pcg32::new(11, 3);
        let mut checked = 0;
        for scale in [1.0, 0.1, 1e-3, 1e-5] {
            for _ in 0..50 {
                let s = crate::sphere::uniform_sphere(&mut rng);
                let f = Frame::from_normal(s);
                let mut dirs: Vec<Vec3> = (0..24)
                    .map(|_| {
                        let (a, r) = (std::f64::consts::TAU * rng.next_f64(), scale * (0.05 + rng.next_f64()));
                        crate::sphere::exp_map(s, (f.s * a.cos() + f.t * a.sin()) * r)
                    })
                    .collect();
                dirs.sort_by(|a, b| b.dot(s).total_cmp(&a.dot(s)));
                let ids: Vec<u32> = (0..dirs.len() as u32).collect();
                let half = (4.0 * scale).min(1.5);
                let (mut p, mut tmp) = (Polygon::default(), Polygon::default());
                if !clip_cell(s, &ids, &dirs, half, &mut p, &mut tmp) {
                    continue;
                }
                // The same polygon, clipped by every candidate without skipping: the starting
                // square (no candidates), then each bisector in turn.
                let (mut full, mut b) = (Polygon::default(), Polygon::default());
                clip_cell(s, &[], &[], half, &mut full, &mut b);
                for (k, &t) in ids.iter().enumerate() {
                    if clip(&full, &mut b, s - dirs[k], t) {
                        std::mem::swap(&mut full, &mut b);
                    }
                }
                assert_eq!(p.vertices, full.vertices, "skipping changed the polygon");
                assert_eq!(p.edge_of, full.edge_of);
                let limit = reach_cos(s, &p);
                for d in &dirs {
                    if d.dot(s) < limit {
                        let n = (s - *d).normalized();
                        for v in &p.vertices {
                            assert!(v.dot(n) >= 5e-9, "scale {scale}: vertex at {} from a skipped bisector", v.dot(n));
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 100, "only {checked} skipped candidates checked");
    }

    /// `reach_cos` is `cos(R + acos(cos R − 1e-8))` for polygons from a hemisphere down to
    /// 1e-6 rad, and −1 (rule nothing out) once that sum reaches π.
    #[test]
    fn reach_cos_is_the_cosine_of_the_reach() {
        let s = Vec3::new(0.0, 0.0, 1.0);
        let quarter = std::f64::consts::FRAC_PI_2;
        for r in [1e-6, 1e-4, 0.01, 0.3, 1.0, 1.5, quarter - 1e-4, quarter + 1e-5, 2.0, 3.0] {
            let poly = Polygon { vertices: vec![Vec3::new(f64::sin(r), 0.0, f64::cos(r))], edge_of: vec![None] };
            let a = poly.vertices[0].dot(s);
            let reach = a.acos() + (a - 1e-8).max(-1.0).acos();
            let want = if reach >= std::f64::consts::PI { -1.0 } else { reach.cos() };
            let got = reach_cos(s, &poly);
            assert!((got - want).abs() < 1e-12, "R = {r}: {got} against {want}");
        }
    }
}
