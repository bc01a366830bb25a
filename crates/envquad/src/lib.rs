//! # envquad
//!
//! Quadrature rules for lighting with high-dynamic-range environment maps, after
//! T. Kollig and A. Keller, "Efficient Illumination by High Dynamic Range Images"
//! (Universität Kaiserslautern, Interner Bericht 323/02, 2002).
//!
//! A rule is a set of directions `ω_i` with RGB weights `B_i = ∫_{Ω_i} L dω` (Eq. 3), where
//! `Ω_i` is the spherical Voronoi cell of `ω_i`; each pair is a directional light and the
//! direct illumination of a diffuse point is `Σ B_i V(x, ω_i) f_r ⟨n, ω_i⟩` (Eq. 2).
//!
//! Layers, each depending only on those above it:
//! - [`sphere`]: vectors, angles, the canonical lat-long parametrisation, rotations.
//! - [`image`], [`io`]: plain RGB images and the file formats.
//! - [`envmap`]: [`envmap::EnvMap`], projections and their exact per-pixel solid angles.
//! - [`rule`]: [`rule::RuleSet`] and the versioned JSON rule file.
//! - [`construct`]: rule construction — the paper's methods, the exact Voronoi engine, the peers.
//! - [`viz`]: pictures of rules over their maps; [`plot`]: line plots (SVG and PNG) of measurements.
//! - [`export`]: rules as light sets for Mitsuba 3, pbrt-v4, Blender, USD, glTF, three.js, CSV; maps carrying their rule.
//! - [`scene`]: triangle meshes (OBJ, PLY), transforms, camera, the TOML scene file.
//! - [`eval`]: metrics of a rule against its map (weights, decentration, irradiance error).
//! - [`render`]: shadowed diffuse direct illumination by rules or Monte Carlo (§4, Fig. 6).
//!
//! Conventions (README "Conventions"): right-handed, +Y up, a rule's direction points from
//! the scene toward the light, weights are RGB in the map's units × sr.
//!
//! Errors: every fallible function returns [`Result`] with [`Error`], which names the file
//! or the data and the problem; bad input is an error, never a panic or NaN in an output.
//! Data made in memory goes through the checked constructors, which refuse what the file
//! readers refuse: [`image::RgbImage::try_from_data`], [`envmap::EnvMap::try_new`] (size,
//! NaN/Inf and negative pixels), [`sphere::WorldFromEnv::try_new`],
//! [`scene::TriangleMesh::check_indices`]. The unchecked forms (`from_data`, `EnvMap::new`,
//! `WorldFromEnv::new`, struct literals) are for data known to be good; the builder, the
//! evaluation, the renderer and the exporters still refuse what would make them panic or
//! write NaN (a size that does not fit the projection, a non-finite total, a zero
//! direction).
#![warn(missing_docs)]

pub mod cancel;
pub mod construct;
pub mod envmap;
pub mod error;
pub mod eval;
pub mod export;
pub mod image;
pub mod io;
pub mod plot;
pub mod random;
pub mod render;
pub mod rule;
pub mod scene;
pub mod sphere;
pub mod threads;
mod text;
mod xml;
pub mod viz;

pub use error::{Error, Result};
