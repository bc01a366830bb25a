//! Rendering diffuse objects lit by an environment map, with shadows: the comparison of
//! Kollig & Keller's §4.3 and Figure 6.
//!
//! - [`SceneAccel`] (`accel.rs`): the scene's triangles in a BVH (built by `bvh_build.rs`, traversed by obvhs) and its ground
//!   plane; closest-hit eye rays, any-hit shadow rays.
//! - [`lighting`]: the [`DirectLighting`] interface and its estimators — quadrature rules
//!   (single, randomly perturbed §4.1, interleaved §4.2) and randomized quasi-Monte Carlo
//!   (cosine-weighted or map-proportional, [`EnvImportance`]), and sampling stratified by a
//!   rule's cells ([`StratifiedLighting`], unbiased), and a real-time engine's lighting of a
//!   budgeted rule ([`EngineLighting`]: its lights shadowed, its SH residual unshadowed).
//! - [`sampling`]: Owen-scrambled Sobol points, hemisphere warps, piecewise-constant
//!   distributions.
//! - [`render`] (`integrator.rs`): the image loop, parallel over rows, bitwise
//!   reproducible for a seed whatever the thread count.
//! - [`RenderMethod`] (`method.rs`): the methods of `envquad render` and their estimators.
//! - [`compare`](compare::compare): RMSE and relative MSE against a reference; [`figure`]:
//!   labelled side-by-side pictures.
//!
//! ```
//! use envquad::envmap::{EnvMap, Projection};
//! use envquad::image::RgbImage;
//! use envquad::render::{render, make_lighting, RenderMethod, RenderSettings, RqmcSampling, SceneAccel};
//! use envquad::scene::{Camera, GroundPlane, Scene};
//! use envquad::sphere::Vec3;
//!
//! // A white furnace: constant radiance 1 over an open plane of albedo 0.5.
//! let map = EnvMap::try_new(RgbImage::try_from_data(8, 4, vec![[1.0; 3]; 32])?, Projection::LatLong, "map")?;
//! let scene = Scene {
//!     meshes: vec![],
//!     ground: Some(GroundPlane { height: 0.0, albedo: [0.5; 3], size: None }),
//!     camera: Camera { position: Vec3::new(0.0, 1.0, 0.0), look_at: Vec3::ZERO, up: Vec3::Z, fov_deg: 60.0 },
//!     width: 8,
//!     height: 8,
//! };
//! let accel = SceneAccel::build(&scene)?;
//! let lighting = make_lighting(RenderMethod::Rqmc, None, &map, RqmcSampling::Cosine, 16, 1)?;
//! let out = render(&scene, &accel, lighting.as_ref(), &map, &RenderSettings { spp: 1, ..Default::default() }, None)?;
//! // Cosine sampling of a constant map is exact: ρ L = 0.5 in every pixel.
//! assert!(out.image.data.iter().all(|p| (p[0] - 0.5).abs() < 1e-5));
//! # Ok::<(), envquad::Error>(())
//! ```

mod accel;
pub mod bvh_build;
pub mod compare;
pub mod figure;
mod integrator;
pub mod lighting;
mod method;
pub mod sampling;

pub use accel::{AccelStats, SceneAccel, SurfaceHit};
pub use compare::{auto_exposure_stops, compare, ImageError};
pub use integrator::{render, Background, RenderOutput, RenderSettings, RenderStats};
pub use lighting::{DirectLighting, EngineLighting, EnvImportance, LightSample, QuadratureLighting, QuadratureMode, RqmcLighting, RqmcSampling, ShadingPoint, StratifiedLighting};
pub use method::{build_rule_for, make_lighting, RenderMethod, DEFAULT_INTERLEAVED_RULES, REFERENCE_SHADOW_RAYS};
