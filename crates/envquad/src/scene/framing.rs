//! Automatic framing: one mesh standing on a ground plane, seen from a 3/4 view.

use super::{Camera, GroundPlane, MeshInstance, Scene, TriangleMesh};
use crate::error::{Error, Result};
use crate::sphere::Vec3;

/// How [`Scene::framed`] places the camera and what the materials are.
#[derive(Clone, Debug, PartialEq)]
pub struct FramingOptions {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// The mesh's albedo.
    pub albedo: [f64; 3],
    /// The ground plane's albedo.
    pub ground_albedo: [f64; 3],
    /// Camera azimuth around the mesh in degrees, from +Z toward +X (0: looking at the
    /// mesh's +Z side).
    pub azimuth_deg: f64,
    /// Camera elevation above the horizontal through the mesh's centre, degrees.
    pub elevation_deg: f64,
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
    /// Interpolate vertex normals.
    pub smooth_normals: bool,
}

impl Default for FramingOptions {
    fn default() -> Self {
        FramingOptions {
            width: super::DEFAULT_RESOLUTION.0,
            height: super::DEFAULT_RESOLUTION.1,
            albedo: [0.8; 3],
            ground_albedo: [0.5; 3],
            azimuth_deg: 35.0,
            elevation_deg: 18.0,
            fov_deg: 35.0,
            smooth_normals: true,
        }
    }
}

impl Scene {
    /// A scene of `mesh` (in its own coordinates, +Y up) on an infinite ground plane
    /// touching the bottom of its bounding box, seen from a 3/4 view that fits the
    /// bounding sphere of the box into the image with a small margin.
    ///
    /// Errors: [`Error::InvalidInput`] for a mesh with a vertex index out of range, a vertex
    /// beyond [`super::MAX_COORDINATE`], without a finite vertex or of zero size.
    pub fn framed(mesh: TriangleMesh, name: &str, opts: &FramingOptions) -> Result<Scene> {
        mesh.check_indices(name)?;
        mesh.check_extent(name)?;
        let (lo, hi) = mesh.bounds().ok_or_else(|| Error::invalid_input(name, "the mesh has no finite vertex to frame"))?;
        let centre = (lo + hi) * 0.5;
        let radius = 0.5 * (hi - lo).length();
        if !(radius > 0.0) {
            return Err(Error::invalid_input(name, "the mesh has zero size"));
        }
        let vfov = opts.fov_deg.to_radians();
        let hfov = 2.0 * ((0.5 * vfov).tan() * opts.width as f64 / opts.height as f64).atan();
        let distance = 1.08 * radius / (0.5 * vfov.min(hfov)).sin();
        let (az, el) = (opts.azimuth_deg.to_radians(), opts.elevation_deg.to_radians());
        let dir = Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos());
        let camera = Camera { position: centre + dir * distance, look_at: centre, up: Vec3::Y, fov_deg: opts.fov_deg };
        Ok(Scene {
            meshes: vec![MeshInstance { name: name.to_string(), mesh, albedo: opts.albedo, smooth_normals: opts.smooth_normals }],
            ground: Some(GroundPlane { height: lo.y, albedo: opts.ground_albedo, size: None }),
            camera,
            width: opts.width,
            height: opts.height,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_under_the_mesh_camera_outside_it() {
        let mesh = TriangleMesh {
            positions: vec![Vec3::new(-1.0, 2.0, 0.0), Vec3::new(1.0, 2.0, 0.0), Vec3::new(0.0, 4.0, 1.0)],
            triangles: vec![[0, 1, 2]],
        };
        let s = Scene::framed(mesh, "t", &FramingOptions::default()).unwrap();
        assert_eq!(s.ground.unwrap().height, 2.0);
        let c = s.camera;
        assert!((c.look_at - Vec3::new(0.0, 3.0, 0.5)).length() < 1e-12);
        assert!((c.position - c.look_at).length() > 1.5 && c.position.y > c.look_at.y && c.position.x > 0.0 && c.position.z > 0.0);
        assert!(c.validate().is_ok());
    }
}
