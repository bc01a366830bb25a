//! Scenes to render: triangle meshes placed in the world with a diffuse albedo, an optional
//! ground plane, and a pinhole camera.
//!
//! - [`TriangleMesh`] and [`load_mesh`] (`mesh.rs`, `obj.rs`, `ply.rs`): OBJ and PLY
//!   (ASCII, binary little- and big-endian) readers, polygons fan-triangulated.
//! - [`Transform`] (`transform.rs`): translate, rotate, uniform or per-axis scale.
//! - [`Camera`] (`camera.rs`): position, look-at, up, vertical field of view.
//! - [`SceneDescription`] (`file.rs`): the TOML scene file (`docs/RENDER.md`), with
//!   [`SceneDescription::build_scene`] to load its meshes.
//! - [`Scene::framed`] (`framing.rs`): a mesh on a plane under a 3/4 view, for
//!   `envquad render --mesh FILE` without a scene file.
//!
//! Nothing here knows about rays or light; [`crate::render`] builds its acceleration
//! structure from a [`Scene`].

mod camera;
mod file;
mod framing;
mod mesh;
mod obj;
mod ply;
mod transform;

pub use camera::{Camera, CameraRays};
pub use file::{EnvironmentDesc, MeshDesc, RenderDefaults, SceneDescription};
pub use framing::FramingOptions;
pub use mesh::{load_mesh, parse_mesh_bytes, TriangleMesh, MAX_COORDINATE};
pub use obj::parse_obj;
pub use ply::parse_ply;
pub use transform::Transform;

use crate::sphere::Vec3;

/// The image size used when neither a scene file nor the caller gives one.
pub const DEFAULT_RESOLUTION: (usize, usize) = (640, 480);

/// A mesh in world coordinates with its material.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshInstance {
    /// A name for messages (usually the file name).
    pub name: String,
    /// The triangles, already transformed to world coordinates.
    pub mesh: TriangleMesh,
    /// Lambertian albedo ρ per RGB channel, in `[0, 1]`: `f_r = ρ/π`.
    pub albedo: [f64; 3],
    /// Interpolate area-weighted vertex normals for shading (`true`) or shade flat with the
    /// geometric normal (`false`).
    pub smooth_normals: bool,
}

/// A horizontal ground plane `y = height` facing +Y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPlane {
    /// Its height (world y).
    pub height: f64,
    /// Lambertian albedo per RGB channel, in `[0, 1]`.
    pub albedo: [f64; 3],
    /// Side of a square centred below the world origin (`|x|, |z| ≤ size/2`); `None` for
    /// an infinite plane.
    pub size: Option<f64>,
}

impl GroundPlane {
    /// True when the point `(x, ·, z)` lies on the plane's extent.
    #[inline]
    pub fn contains_xz(&self, x: f64, z: f64) -> bool {
        match self.size {
            None => true,
            Some(s) => x.abs() <= 0.5 * s && z.abs() <= 0.5 * s,
        }
    }
}

/// Everything the renderer needs besides the lighting: geometry, materials, camera and
/// image size.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The meshes.
    pub meshes: Vec<MeshInstance>,
    /// The ground plane, if any.
    pub ground: Option<GroundPlane>,
    /// The camera.
    pub camera: Camera,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
}

impl Scene {
    /// Total number of triangles over all meshes (degenerate ones included).
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.mesh.triangle_count()).sum()
    }

    /// The bounding box of all meshes, `None` without any finite vertex.
    pub fn mesh_bounds(&self) -> Option<(Vec3, Vec3)> {
        self.meshes.iter().filter_map(|m| m.mesh.bounds()).reduce(|(a, b), (c, d)| {
            (Vec3::new(a.x.min(c.x), a.y.min(c.y), a.z.min(c.z)), Vec3::new(b.x.max(d.x), b.y.max(d.y), b.z.max(d.z)))
        })
    }
}
