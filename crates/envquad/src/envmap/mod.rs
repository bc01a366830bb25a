//! Environment maps: an HDR image, the projection that lays it on the sphere, and the
//! rotation from the map's frame to the canonical frame.
//!
//! [`EnvMap`] is what the rule builder, the renderer and the evaluation read. It only holds
//! finite, non-negative radiance: negatives from lossy compression are clamped on load and
//! counted, NaN/Inf are refused or zeroed on request, and [`EnvMap::try_new`] refuses an
//! in-memory image with any of them ([`EnvMap::new`] trusts its caller).
//!
//! - [`Projection`] (`projection.rs`) dispatches to one file per layout: `cube.rs`
//!   (OpenEXR's cube strip and the face geometry), `cross.rs` (horizontal and vertical
//!   crosses), `angular.rs` (Debevec's light probe), `mirror_ball.rs`; `disc.rs` holds the
//!   exact disc-clipped pixel integrals the last two share.
//!
//! # Projections at a glance (map frame: right-handed, +Y up)
//!
//! | projection | size | layout | source of the convention |
//! |---|---|---|---|
//! | `latlong` | 2:1 | u = 0 looks along −Z, u = ¼ along +X, top row up | Mitsuba 3, OpenEXR `LatLongMap` |
//! | `cube` | 1:6 | faces +X, −X, +Y, −Y, +Z, −Z top to bottom | OpenEXR `ImfEnvmap.cpp` (`CubeMap::direction`, `pixelPosition`, `dataWindowForFace`) |
//! | `hcross` | 4:3 | `. +Y . .` / `−X −Z +X +Z` / `. −Y . .` | common "+Y / −X −Z +X +Z / −Y" cross |
//! | `vcross` | 3:4 | `. +Y .` / `−X −Z +X` / `. −Y .` / `. +Z .` (+Z upside down) | HDR Shop / Debevec light-probe crosses |
//! | `angular` | 1:1 | centre −Z, rim +Z, angle = π r | Debevec, Light Probe Image Gallery |
//! | `mirrorball` | 1:1 | centre +Z, rim −Z, angle = 2 asin r | OpenGL `GL_SPHERE_MAP`; Miller & Hoffman 1984 |
//!
//! Cube and cross faces are the undistorted views from the centre with the orientation of
//! [`CubeFace::direction`] (right/up: +X: +Z/+Y, −X: −Z/+Y, +Y: +X/+Z, −Y: +X/−Z, +Z: −X/+Y,
//! −Z: +X/+Y). Every pixel's solid angle is exact ([`Projection::pixel_solid_angle`]); the
//! sum over any map is 4π to ~1e-12.
//!
//! # Cost of exact solid angles
//!
//! [`EnvMap::pixel_solid_angle_sr`] computes on each call: ~30 ns a lat-long pixel, ~20 ns
//! mirror ball, 60–120 ns cube/cross (four `atan2`), ~220 ns angular (a Gauss–Legendre
//! boundary integral). Code that needs every pixel more than once should build a
//! [`SolidAngleTable`] (parallel) instead; `EnvMap` holds no cache, so it stays plain data
//! that can be built with a struct literal.
//! - [`SolidAngleTable`]: every pixel's exact solid angle, computed once in parallel.
//! - [`load`]: read a file, detect or check its projection, set `world_from_env`;
//!   [`write_map`]: write one, recording its projection in an OpenEXR header.
//! - [`convert`]: energy-preserving resampling to another projection or size.
//! - [`stats`]: luminance range, totals, brightest direction ([`MapStats`]).

mod angular;
mod convert;
mod cross;
mod cube;
pub(crate) mod disc;
mod geometry;
mod load;
mod mirror_ball;
mod projection;
mod stats;

pub use convert::{convert, convert_with, min_output_width, output_height, ConvertOptions, Filter};
pub use cube::CubeFace;
pub use geometry::PixelGeometry;
pub use load::{detect_by_aspect, load, load_bytes, write_map, LoadOptions};
pub use projection::{latlong_row_solid_angle, Projection};
pub use stats::{stats, MapStats};

use crate::error::{Error, Result};
use crate::image::RgbImage;
use crate::sphere::{Vec3, WorldFromEnv};
use rayon::prelude::*;

/// Where an environment map came from, recorded in rule files.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SourceInfo {
    /// The file it was read from (as given), or a description such as "embedded:...".
    pub file: String,
    /// File format: "exr", "hdr", "pfm", or "memory".
    pub format: String,
    /// For Radiance .hdr input: the RGBE decoding convention used (see README "Conventions").
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub rgbe_decoding: Option<String>,
    /// Pixels with a negative channel that were clamped to 0 on load.
    pub clamped_negative_pixels: u64,
    /// Pixels with NaN/Inf that were set to 0 on load (only when asked for).
    pub zeroed_nonfinite_pixels: u64,
    /// What the reader ignored or repaired in the file ([`crate::io::ImageMeta::warnings`]).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub notes: Vec<String>,
    /// What the file declared about its colours and how they were converted to the working
    /// space ([`crate::io::ImageMeta::color`]); `None` when nothing was declared and the
    /// working space is Rec. 709.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub color: Option<crate::io::ColorRecord>,
}

/// An HDR environment map in some [`Projection`].
#[derive(Clone, Debug)]
pub struct EnvMap {
    /// Linear radiance in the map's own units, finite and non-negative.
    pub image: RgbImage,
    /// How the image covers the sphere.
    pub projection: Projection,
    /// Map frame → canonical frame.
    pub world_from_env: WorldFromEnv,
    /// Provenance.
    pub source: SourceInfo,
}

impl EnvMap {
    /// A map from an image, **unchecked**: for data already known to be good (the file
    /// readers' output, a resampling or halving of a good map, a test's synthetic map). The
    /// image's size must fit the projection and every pixel must be finite and
    /// non-negative, but nothing here looks. [`crate::construct::build`] and
    /// [`crate::eval::evaluate`] refuse a map whose size does not fit or whose total is not
    /// finite; a negative pixel is summed in as it is, and [`EnvMap::radiance`] panics on a
    /// zero-sized map. Data from outside envquad (an array, a binding) belongs in
    /// [`EnvMap::try_new`].
    pub fn new(image: RgbImage, projection: Projection) -> Self {
        EnvMap { image, projection, world_from_env: WorldFromEnv::default(), source: SourceInfo { format: "memory".into(), ..Default::default() } }
    }
    /// A map from an image, checked: its size must fit the projection
    /// ([`Projection::check_size`]; a zero-sized image fits none), `image.data` must hold
    /// `width × height` pixels, and every pixel must be finite and non-negative. The file
    /// readers clamp negatives and refuse or zero NaN/Inf on load
    /// ([`crate::io::ReadOptions`]); an image from memory is not repaired but refused.
    ///
    /// Errors: [`Error::InvalidInput`] about `context` (the name of the map, e.g. "map"),
    /// saying what is wrong; for bad pixels, how many there are and the first in row-major
    /// order, with its position and value.
    pub fn try_new(image: RgbImage, projection: Projection, context: &str) -> Result<Self> {
        check_shape(&image, projection).map_err(|m| Error::invalid_input(context, m))?;
        let bad = |p: &[f32; 3]| p.iter().any(|&v| !v.is_finite() || v < 0.0);
        if let Some(i) = image.data.par_iter().position_first(bad) {
            let count = image.data[i..].par_iter().filter(|p| bad(p)).count();
            let (x, y, p) = (i % image.width, i / image.width, image.data[i]);
            return Err(Error::invalid_input(
                context,
                format!(
                    "{count} pixel{} NaN, infinite or negative (radiance must be finite and non-negative); the first is ({x}, {y}) = [{:?}, {:?}, {:?}]",
                    if count == 1 { " is" } else { "s are" },
                    p[0],
                    p[1],
                    p[2]
                ),
            ));
        }
        Ok(EnvMap::new(image, projection))
    }
    /// The O(1) part of [`EnvMap::try_new`]'s checks, for a map that may have been made with
    /// [`EnvMap::new`] or a struct literal: the size fits the projection and `image.data`
    /// holds every pixel. An [`Error::InvalidInput`] naming the map.
    pub(crate) fn check_shape(&self) -> Result<()> {
        check_shape(&self.image, self.projection).map_err(|m| Error::invalid_input(self.error_context(), m))
    }
    /// The map's name in errors: its file, or "map" for one built in memory.
    pub(crate) fn error_context(&self) -> String {
        if self.source.file.is_empty() { "map".to_string() } else { self.source.file.clone() }
    }
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.image.width
    }
    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.image.height
    }
    /// Canonical-frame direction through the centre of pixel `(x, y)`, `None` for pixels
    /// that carry no part of the sphere. `Some` exactly when [`EnvMap::pixel_solid_angle_sr`]
    /// is positive: a rim pixel of a disc map whose centre lies outside the disc gets the
    /// direction of the nearest point of the disc (see [`Projection::pixel_centre_direction`]).
    #[inline]
    pub fn pixel_direction(&self, x: usize, y: usize) -> Option<Vec3> {
        self.projection.pixel_centre_direction(self.image.width, self.image.height, x, y).map(|d| self.world_from_env.apply(d))
    }
    /// Exact solid angle of pixel `(x, y)` in sr (0 for pixels off the sphere).
    #[inline]
    pub fn pixel_solid_angle_sr(&self, x: usize, y: usize) -> f64 {
        self.projection.pixel_solid_angle(self.image.width, self.image.height, x, y)
    }
    /// The pixel containing canonical-frame direction `d`. Panics on a zero-sized map, which
    /// only [`EnvMap::new`] or a struct literal can make ([`EnvMap::try_new`] and the file
    /// readers refuse one); no check here, as renderers call this per ray.
    pub fn pixel_of_direction(&self, d: Vec3) -> (usize, usize) {
        let (px, py) = self.projection.direction_to_pixel(self.image.width, self.image.height, self.world_from_env.apply_inverse(d));
        let x = (px.floor().max(0.0) as usize).min(self.image.width - 1);
        let y = (py.floor().max(0.0) as usize).min(self.image.height - 1);
        (x, y)
    }
    /// Radiance seen in canonical direction `d` (nearest pixel). Panics on a zero-sized map,
    /// as [`EnvMap::pixel_of_direction`].
    pub fn radiance(&self, d: Vec3) -> [f32; 3] {
        let (x, y) = self.pixel_of_direction(d);
        self.image.get(x, y)
    }
    /// `∫ L dω` over the whole sphere, RGB, summed in `f64` over every pixel with its exact
    /// solid angle (rows in parallel, then summed in row order: deterministic).
    pub fn total_rgb(&self) -> [f64; 3] {
        let w = self.image.width;
        let rows: Vec<[f64; 3]> = (0..self.image.height)
            .into_par_iter()
            .map(|y| {
                let mut row = [0.0f64; 3];
                // A lat-long row has one solid angle (the same value per pixel).
                let row_sr = (self.projection == Projection::LatLong).then(|| latlong_row_solid_angle(w, self.image.height, y));
                for x in 0..w {
                    let sr = row_sr.unwrap_or_else(|| self.pixel_solid_angle_sr(x, y));
                    let p = self.image.get(x, y);
                    for c in 0..3 {
                        row[c] += sr * p[c] as f64;
                    }
                }
                row
            })
            .collect();
        let mut t = [0.0f64; 3];
        for row in rows {
            for c in 0..3 {
                t[c] += row[c];
            }
        }
        t
    }
    /// Every pixel's exact solid angle, computed once (in parallel). Worth it for the
    /// angular map, whose per-pixel integral costs a few dozen sines; lat-long and cube
    /// pixels are cheap enough to compute on the fly.
    pub fn solid_angle_table(&self) -> SolidAngleTable {
        SolidAngleTable::new(self.projection, self.image.width, self.image.height)
    }
}

/// Why `image` cannot carry `projection`: a size that does not fit it, or a pixel vector of
/// another length than `width × height`.
fn check_shape(image: &RgbImage, projection: Projection) -> std::result::Result<(), String> {
    if let Some(m) = projection.size_problem(image.width, image.height) {
        return Err(m);
    }
    if image.width.checked_mul(image.height) != Some(image.data.len()) {
        return Err(format!("the image is {}x{} but holds {} pixels", image.width, image.height, image.data.len()));
    }
    Ok(())
}

/// Every pixel's exact solid angle in sr for one projection and size, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidAngleTable {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `sr[y * width + x]` = [`Projection::pixel_solid_angle`] of pixel `(x, y)`.
    pub sr: Vec<f64>,
}

impl SolidAngleTable {
    /// Computes the table (rows in parallel).
    pub fn new(projection: Projection, width: usize, height: usize) -> Self {
        let mut sr = vec![0.0; width * height];
        if width > 0 {
            sr.par_chunks_mut(width).enumerate().for_each(|(y, row)| {
                for (x, v) in row.iter_mut().enumerate() {
                    *v = projection.pixel_solid_angle(width, height, x, y);
                }
            });
        }
        SolidAngleTable { width, height, sr }
    }
    /// Solid angle of pixel `(x, y)` in sr.
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> f64 {
        self.sr[y * self.width + x]
    }
    /// The sum over all pixels (4π up to rounding for every projection).
    pub fn total_sr(&self) -> f64 {
        self.sr.iter().sum()
    }
}
