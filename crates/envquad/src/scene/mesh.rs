//! Indexed triangle meshes and [`load_mesh`], which reads OBJ and PLY files.

use super::{obj, ply, Transform};
use crate::error::{Error, Result};
use crate::sphere::Vec3;
use std::path::Path;

/// The largest coordinate magnitude (world units, after any transform) of a vertex that
/// envquad renders: [`TriangleMesh::check_extent`] refuses larger finite ones. The BVH works in
/// single precision (`f32`, largest 3.4e38) and sums surface areas (squares of extents) over
/// millions of nodes; the camera squares distances in `f64`. At 1e12 a box's surface area is
/// at most ~2.4e25 and a sum of 1e8 of them ~2.4e33, far inside `f32`: a unit triangle beside
/// a vertex at 2e38 made obvhs's wide-BVH conversion index out of bounds, one at 1e300
/// overflowed the framing camera.
pub const MAX_COORDINATE: f64 = 1e12;

/// An indexed triangle mesh: vertex positions and triangles of vertex indices.
///
/// Polygons of the source file are already fan-triangulated. Triangles may be degenerate
/// (zero area, repeated vertices) or have non-finite vertices: such triangles are kept here
/// and skipped, and counted, when the ray-tracing structure is built
/// ([`crate::render::SceneAccel`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Triangles as indices into `positions`, every index in range (the file readers check
    /// it, [`TriangleMesh::check_indices`] checks a mesh made in memory).
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Refuses a triangle with a vertex index beyond `positions`: an
    /// [`Error::InvalidInput`] about `name` naming the first such triangle and index.
    /// [`crate::render::SceneAccel::build`] and [`crate::scene::Scene::framed`] call it.
    pub fn check_indices(&self, name: &str) -> Result<()> {
        let n = self.positions.len();
        let out_of_range = |t: &[u32; 3]| t.iter().any(|&i| i as usize >= n);
        let Some((k, t)) = self.triangles.iter().enumerate().find(|(_, t)| out_of_range(t)) else {
            return Ok(());
        };
        let bad = self.triangles.iter().filter(|t| out_of_range(t)).count();
        // The triangle's largest index is one out of range.
        let i = t.iter().max().copied().unwrap_or_default();
        Err(Error::invalid_input(
            name,
            format!("triangle {k} {t:?} uses vertex {i}, but the mesh has {n} vertices ({bad} triangle{} with an index out of range)", if bad == 1 { "" } else { "s" }),
        ))
    }

    /// Refuses a vertex that some triangle uses whose coordinate is finite but larger in
    /// magnitude than [`MAX_COORDINATE`]: an [`Error::InvalidInput`] about `name` naming the
    /// first such vertex (its 0-based index in the file's vertex list), its position and the
    /// coordinate. NaN and infinite vertices pass: their triangles are skipped and counted.
    /// [`crate::render::SceneAccel::build`] and [`crate::scene::Scene::framed`] call it.
    pub fn check_extent(&self, name: &str) -> Result<()> {
        let mut used = vec![false; self.positions.len()];
        for t in self.valid_triangles() {
            for &i in t {
                used[i as usize] = true;
            }
        }
        let too_big = |v: f64| v.is_finite() && v.abs() > MAX_COORDINATE;
        let found = self.positions.iter().enumerate().find(|&(i, p)| used[i] && p.to_array().into_iter().any(too_big));
        let Some((i, p)) = found else { return Ok(()) };
        let (axis, value) = ["x", "y", "z"].into_iter().zip(p.to_array()).find(|&(_, v)| too_big(v)).expect("a coordinate is too big");
        Err(Error::invalid_input(
            name,
            format!(
                "vertex {i} (0-based) at ({:?}, {:?}, {:?}) has {axis} = {value:e}, beyond the {MAX_COORDINATE:e} in magnitude that envquad can render (its BVH is single precision and squares extents; scale the mesh down)",
                p.x, p.y, p.z
            ),
        ))
    }

    /// The triangles whose indices are all in range (all of them in a checked mesh).
    fn valid_triangles(&self) -> impl Iterator<Item = &[u32; 3]> {
        let n = self.positions.len();
        self.triangles.iter().filter(move |t| t.iter().all(|&i| (i as usize) < n))
    }

    /// The axis-aligned bounding box `(min, max)` of the finite vertices that some
    /// triangle uses, or `None` when there is none. A triangle with an index out of range
    /// ([`TriangleMesh::check_indices`]) is left out.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut used = vec![false; self.positions.len()];
        for t in self.valid_triangles() {
            for &i in t {
                used[i as usize] = true;
            }
        }
        let mut lo = Vec3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        let mut any = false;
        for (p, _) in self.positions.iter().zip(&used).filter(|(p, u)| **u && p.is_finite()) {
            any = true;
            lo = Vec3::new(lo.x.min(p.x), lo.y.min(p.y), lo.z.min(p.z));
            hi = Vec3::new(hi.x.max(p.x), hi.y.max(p.y), hi.z.max(p.z));
        }
        any.then_some((lo, hi))
    }

    /// The mesh with `transform` applied to every vertex.
    pub fn transformed(&self, transform: &Transform) -> TriangleMesh {
        TriangleMesh { positions: self.positions.iter().map(|&p| transform.apply_point(p)).collect(), triangles: self.triangles.clone() }
    }

    /// Area-weighted vertex normals (each triangle adds its unnormalised geometric normal
    /// `(b − a) × (c − a)` to its three vertices). Vertices that no usable triangle touches
    /// get the zero vector; a triangle with an index out of range
    /// ([`TriangleMesh::check_indices`]) is left out. Meaningful for consistently wound
    /// meshes only; the renderer falls back to the geometric normal where they disagree.
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut n = vec![Vec3::ZERO; self.positions.len()];
        for t in self.valid_triangles() {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let g = (b - a).cross(c - a);
            if g.is_finite() {
                for &i in t {
                    n[i as usize] += g;
                }
            }
        }
        n.into_iter().map(|v| v.try_normalized().unwrap_or(Vec3::ZERO)).collect()
    }
}

/// Reads a triangle mesh from an OBJ (`.obj`) or PLY (`.ply`: ASCII, binary little- or
/// big-endian) file. The format is chosen by the file's first bytes (`ply` magic) and
/// otherwise by its extension; polygons are fan-triangulated.
///
/// Errors: [`Error::Io`] when the file cannot be read; [`Error::Format`] naming the file
/// (and line or element) when it is malformed — an unparsable number, a face index out of
/// range, a truncated binary body; [`Error::Unsupported`] for other extensions.
pub fn load_mesh(path: &Path) -> Result<TriangleMesh> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_mesh_bytes(&bytes, path)
}

/// [`load_mesh`] on a file's contents already in memory; `name` is used for the format
/// choice (its extension) and in error messages.
pub fn parse_mesh_bytes(bytes: &[u8], name: &Path) -> Result<TriangleMesh> {
    if bytes.starts_with(b"ply") {
        return ply::parse_ply(bytes, name);
    }
    let ext = name.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("obj") => {
            let text = std::str::from_utf8(bytes).map_err(|e| Error::format(name, format!("not UTF-8 text (byte {}): an OBJ file is text", e.valid_up_to())))?;
            obj::parse_obj(text, name)
        }
        Some("ply") => Err(Error::format(name, "a PLY file must start with \"ply\"")),
        _ => Err(Error::unsupported(
            name,
            format!(
                "cannot choose a mesh format from the extension {}: envquad reads .obj and .ply",
                ext.map_or_else(|| "(none)".to_string(), |e| format!(".{e}"))
            ),
        )),
    }
}

/// Appends the fan triangulation `(v0, v_k, v_{k+1})` of a polygon to `out`; polygons of
/// fewer than three vertices add nothing.
pub(crate) fn fan_triangulate(poly: &[u32], out: &mut Vec<[u32; 3]>) {
    for k in 1..poly.len().saturating_sub(1) {
        out.push([poly[0], poly[k], poly[k + 1]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fan_and_bounds_and_normals() {
        let mut tris = Vec::new();
        fan_triangulate(&[0, 1, 2, 3], &mut tris);
        assert_eq!(tris, vec![[0, 1, 2], [0, 2, 3]]);
        fan_triangulate(&[4, 5], &mut tris);
        assert_eq!(tris.len(), 2);
        let m = TriangleMesh {
            positions: vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, -1.0), Vec3::new(0.0, 0.0, -1.0), Vec3::new(9.0, 9.0, 9.0)],
            triangles: tris,
        };
        let (lo, hi) = m.bounds().unwrap();
        assert_eq!((lo, hi), (Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 0.0)), "unused vertex 4 ignored");
        let n = m.vertex_normals();
        assert!((n[0] - Vec3::Y).length() < 1e-12, "{:?}", n[0]);
        assert_eq!(n[4], Vec3::ZERO);
    }

    #[test]
    fn unknown_extension_is_unsupported() {
        let e = parse_mesh_bytes(b"solid x", Path::new("a.stl")).unwrap_err();
        assert!(matches!(e, Error::Unsupported { .. }) && e.to_string().contains("a.stl"), "{e}");
    }
}
