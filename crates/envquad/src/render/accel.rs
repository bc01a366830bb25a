//! Ray queries against a [`Scene`]: its triangles in one compressed wide BVH (obvhs's
//! `CwBvh`, converted from the binned-SAH binary BVH of [`super::bvh_build`], which builds in
//! `O(n log n)` for meshes of any shape) and its ground plane intersected analytically.
//!
//! Closest-hit queries serve eye rays; shadow rays are any-hit queries that end at the
//! first hit (`CwBvh::ray_traverse_miss`). Triangles that are degenerate (zero area in
//! double or in single precision) or have a non-finite vertex are left out of the BVH and
//! counted in [`AccelStats`]; they are never an error.

use crate::error::{Error, Result};
use crate::scene::{GroundPlane, Scene};
use crate::sphere::Vec3;
use glam::Vec3A;
use obvhs::cwbvh::{bvh2_to_cwbvh::bvh2_to_cwbvh, CwBvh};
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;

/// What building the acceleration structure found.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct AccelStats {
    /// Triangles in the scene's meshes.
    pub triangles: usize,
    /// Triangles in the BVH.
    pub triangles_used: usize,
    /// Triangles skipped for zero area.
    pub skipped_degenerate: usize,
    /// Triangles skipped for a NaN or infinite vertex.
    pub skipped_nonfinite: usize,
    /// Seconds spent building the BVH.
    pub build_seconds: f64,
    /// The binary BVH build's work: Σ over its inner nodes of their triangle count
    /// ([`super::bvh_build::BuildWork`]), at most `n (48 + log2 n)` for `n` triangles.
    pub bvh_primitive_visits: u64,
}

/// A surface point found by [`SceneAccel::intersect`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    /// Distance along the (unit) ray.
    pub t: f64,
    /// The hit point.
    pub position: Vec3,
    /// Unit geometric normal, turned toward the ray's origin.
    pub geometric_normal: Vec3,
    /// Unit shading normal (interpolated vertex normal for smooth meshes, else the
    /// geometric normal), on the same side as `geometric_normal`.
    pub shading_normal: Vec3,
    /// Where shadow rays leave from, before the offset of [`SceneAccel::offset_origin`]: the
    /// hit point, or for smooth meshes the hit point lifted onto the vertices' tangent planes
    /// (J. Hanika, "Hacking the Shadow Terminator", Ray Tracing Gems II, 2021), which keeps
    /// the shading normal's terminator from breaking up into the triangles' staircase.
    pub shadow_point: Vec3,
    /// Lambertian albedo.
    pub albedo: [f64; 3],
}

#[derive(Clone, Copy, Debug)]
struct Face {
    vertices: [u32; 3],
    mesh: u32,
    /// Unit geometric normal `(b − a) × (c − a)`, normalised.
    normal: Vec3,
}

#[derive(Clone, Copy, Debug)]
struct Material {
    albedo: [f64; 3],
    smooth: bool,
}

/// The ray-tracing view of a [`Scene`].
pub struct SceneAccel {
    bvh: Option<CwBvh>,
    /// Triangles in BVH order (`bvh.primitive_indices` applied), for single-precision tests.
    tris: Vec<RtTriangle>,
    /// Faces in BVH order.
    faces: Vec<Face>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    materials: Vec<Material>,
    ground: Option<GroundPlane>,
    epsilon: f64,
    stats: AccelStats,
}

/// Why a triangle is left out of the BVH.
enum Skip {
    /// A vertex is NaN or infinite, or the triangle overflows: a vertex beyond single
    /// precision (the BVH's) or an edge cross product beyond `f64`.
    NonFinite,
    /// Zero area, in double or in single precision.
    Degenerate,
}

/// The unit geometric normal of a triangle the BVH can hold.
fn triangle_normal([a, b, c]: [Vec3; 3]) -> std::result::Result<Vec3, Skip> {
    let (a32, b32, c32) = (v3a(a), v3a(b), v3a(c));
    if !(a.is_finite() && b.is_finite() && c.is_finite() && a32.is_finite() && b32.is_finite() && c32.is_finite()) {
        return Err(Skip::NonFinite);
    }
    let n = (b - a).cross(c - a);
    let ng32 = (a32 - b32).cross(c32 - a32);
    if !(n.is_finite() && ng32.is_finite()) {
        return Err(Skip::NonFinite);
    }
    match n.try_normalized() {
        Some(normal) if ng32.length_squared() > 0.0 => Ok(normal),
        _ => Err(Skip::Degenerate),
    }
}

#[inline]
fn v3a(v: Vec3) -> Vec3A {
    Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}

impl SceneAccel {
    /// Builds the BVH over all meshes of `scene`.
    ///
    /// Errors: [`Error::InvalidInput`] naming the mesh when a triangle has a vertex index
    /// out of range ([`crate::scene::TriangleMesh::check_indices`]), a vertex beyond
    /// [`crate::scene::MAX_COORDINATE`] ([`crate::scene::TriangleMesh::check_extent`]) or when none of a mesh's
    /// triangles can be rendered.
    pub fn build(scene: &Scene) -> Result<SceneAccel> {
        for inst in &scene.meshes {
            inst.mesh.check_indices(&inst.name)?;
            inst.mesh.check_extent(&inst.name)?;
        }
        let t0 = std::time::Instant::now();
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut materials = Vec::new();
        let mut faces = Vec::new();
        let mut stats = AccelStats::default();
        for (mi, inst) in scene.meshes.iter().enumerate() {
            let base = positions.len() as u32;
            positions.extend_from_slice(&inst.mesh.positions);
            if inst.smooth_normals {
                normals.extend(inst.mesh.vertex_normals());
            } else {
                normals.extend(std::iter::repeat_n(Vec3::ZERO, inst.mesh.positions.len()));
            }
            materials.push(Material { albedo: inst.albedo, smooth: inst.smooth_normals });
            let (used_before, nonfinite_before) = (faces.len(), stats.skipped_nonfinite);
            for t in &inst.mesh.triangles {
                stats.triangles += 1;
                match triangle_normal(t.map(|i| inst.mesh.positions[i as usize])) {
                    Ok(normal) => faces.push(Face { vertices: t.map(|i| i + base), mesh: mi as u32, normal }),
                    Err(Skip::NonFinite) => stats.skipped_nonfinite += 1,
                    Err(Skip::Degenerate) => stats.skipped_degenerate += 1,
                }
            }
            let (count, nonfinite) = (inst.mesh.triangles.len(), stats.skipped_nonfinite - nonfinite_before);
            if count > 0 && faces.len() == used_before {
                let why = if nonfinite == count {
                    "non-finite or overflowing vertices (NaN, Inf, or beyond single precision after the scene's transform)".to_string()
                } else {
                    format!("{nonfinite} with non-finite or overflowing vertices, {} degenerate (zero area)", count - nonfinite)
                };
                return Err(Error::invalid_input(&inst.name, format!("none of its {count} triangle(s) can be rendered: {why}")));
            }
        }
        stats.triangles_used = faces.len();
        let (bvh, tris, faces) = if faces.is_empty() {
            (None, Vec::new(), faces)
        } else {
            let input: Vec<Triangle> = faces
                .iter()
                .map(|f| {
                    let [a, b, c] = f.vertices.map(|i| v3a(positions[i as usize]));
                    Triangle { v0: a, v1: b, v2: c }
                })
                .collect();
            let boxes: Vec<_> = input.iter().map(Triangle::aabb).collect();
            let (bvh2, work) = super::bvh_build::build_bvh2(&boxes);
            stats.bvh_primitive_visits = work.primitive_visits;
            // Up to 3 triangles per wide leaf, children ordered for traversal (obvhs's defaults).
            let bvh = bvh2_to_cwbvh(&bvh2, 3, true, false);
            let tris = bvh.primitive_indices.iter().map(|&i| RtTriangle::from(&input[i as usize])).collect();
            let ordered = bvh.primitive_indices.iter().map(|&i| faces[i as usize]).collect();
            (Some(bvh), tris, ordered)
        };
        // Ray offsets: a small fraction of the scene's size (1e-4 of the meshes' bounding
        // box diagonal), far above the single-precision error of hit points.
        let scale = scene.mesh_bounds().map_or(1.0, |(lo, hi)| (hi - lo).length()).max(1e-6);
        stats.build_seconds = t0.elapsed().as_secs_f64();
        Ok(SceneAccel { bvh, tris, faces, positions, normals, materials, ground: scene.ground, epsilon: 1e-4 * scale, stats })
    }

    /// What the build found.
    pub fn stats(&self) -> AccelStats {
        self.stats
    }

    /// The distance by which shadow-ray origins are moved off surfaces along the geometric
    /// normal (scaled up for points far from the origin).
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The origin for rays leaving `hit` on its visible side.
    #[inline]
    pub fn offset_origin(&self, hit: &SurfaceHit) -> Vec3 {
        let p = hit.shadow_point;
        let m = p.x.abs().max(p.y.abs()).max(p.z.abs());
        p + hit.geometric_normal * (self.epsilon + 1e-6 * m)
    }

    /// Distance to the ground plane along the ray, if it is hit at `t > 0`.
    #[inline]
    fn ground_t(&self, o: Vec3, d: Vec3) -> Option<f64> {
        let g = self.ground.as_ref()?;
        if d.y == 0.0 {
            return None;
        }
        let t = (g.height - o.y) / d.y;
        if !(t > 0.0 && t.is_finite()) {
            return None;
        }
        let p = o + d * t;
        g.contains_xz(p.x, p.z).then_some(t)
    }

    /// The closest surface along the ray from `origin` in unit direction `dir`.
    pub fn intersect(&self, origin: Vec3, dir: Vec3) -> Option<SurfaceHit> {
        let tg = self.ground_t(origin, dir);
        let mut best: Option<(f64, usize)> = None;
        if let Some(bvh) = &self.bvh {
            let tmax = tg.map_or(f32::INFINITY, |t| t as f32 * (1.0 + 1e-6));
            let ray = Ray::new(v3a(origin), v3a(dir), 0.0, tmax);
            let mut hit = RayHit::none();
            if bvh.ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r)) {
                let f = &self.faces[hit.primitive_id as usize];
                // The distance again in double precision, on the triangle's plane.
                let a = self.positions[f.vertices[0] as usize];
                let denom = dir.dot(f.normal);
                let t = if denom != 0.0 { (a - origin).dot(f.normal) / denom } else { hit.t as f64 };
                let t = if t.is_finite() && t > 0.0 { t } else { hit.t as f64 };
                best = Some((t, hit.primitive_id as usize));
            }
        }
        match (best, tg) {
            (Some((t, id)), tg) if tg.is_none_or(|g| t < g) => Some(self.triangle_hit(origin, dir, t, id)),
            (_, Some(t)) => {
                let g = self.ground.expect("ground hit implies a ground");
                let n = if dir.y < 0.0 { Vec3::Y } else { -Vec3::Y };
                let mut p = origin + dir * t;
                p.y = g.height;
                Some(SurfaceHit { t, position: p, geometric_normal: n, shading_normal: n, shadow_point: p, albedo: g.albedo })
            }
            _ => None,
        }
    }

    fn triangle_hit(&self, origin: Vec3, dir: Vec3, t: f64, id: usize) -> SurfaceHit {
        let f = &self.faces[id];
        let p = origin + dir * t;
        let ng = if f.normal.dot(dir) > 0.0 { -f.normal } else { f.normal };
        let mat = self.materials[f.mesh as usize];
        let mut ns = ng;
        let mut shadow_point = p;
        if mat.smooth {
            let [a, b, c] = f.vertices.map(|i| self.positions[i as usize]);
            let (v0, v1, v2) = (b - a, c - a, p - a);
            let (d00, d01, d11, d20, d21) = (v0.dot(v0), v0.dot(v1), v1.dot(v1), v2.dot(v0), v2.dot(v1));
            let den = d00 * d11 - d01 * d01;
            if den > 0.0 {
                let v = ((d11 * d20 - d01 * d21) / den).clamp(0.0, 1.0);
                let w = ((d00 * d21 - d01 * d20) / den).clamp(0.0, 1.0);
                let u = (1.0 - v - w).max(0.0);
                // Vertex normals on the eye's side of the face.
                let side = if f.normal.dot(dir) > 0.0 { -1.0 } else { 1.0 };
                let [na, nb, nc] = f.vertices.map(|i| self.normals[i as usize] * side);
                if let Some(n) = (na * u + nb * v + nc * w).try_normalized() {
                    // Keep the shading normal facing the eye; fall back to the geometric one.
                    if n.dot(ng) > 0.0 && n.dot(dir) < 0.0 {
                        ns = n;
                        // Hanika 2021: P' = Σ_k b_k (P − min(0, ⟨P − V_k, n_k⟩) n_k).
                        let lift = |vk: Vec3, nk: Vec3| nk * (p - vk).dot(nk).min(0.0);
                        let q = p - (lift(a, na) * u + lift(b, nb) * v + lift(c, nc) * w);
                        if q.is_finite() {
                            shadow_point = q;
                        }
                    }
                }
            }
        }
        SurfaceHit { t, position: p, geometric_normal: ng, shading_normal: ns, shadow_point, albedo: mat.albedo }
    }

    /// True when the ray from `origin` in unit direction `dir` hits anything at `t > 0`
    /// (the ground plane first, then any triangle; traversal stops at the first hit).
    #[inline]
    pub fn occluded(&self, origin: Vec3, dir: Vec3) -> bool {
        if self.ground_t(origin, dir).is_some() {
            return true;
        }
        match &self.bvh {
            Some(bvh) => {
                let ray = Ray::new_inf(v3a(origin), v3a(dir));
                // Most shadow rays from the ground miss the meshes' box: one slab test.
                if bvh.total_aabb.intersect_ray(&ray) == f32::INFINITY {
                    return false;
                }
                !bvh.ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
            }
            None => false,
        }
    }
}
