//! Importance sampling of an environment map: directions drawn with density proportional
//! to the map's luminance, for any projection (as pbrt-v4's image infinite light and
//! Mitsuba 3's `envmap` emitter do for lat-long maps).
//!
//! Pixel `(x, y)` is chosen with probability `P_xy ∝ Y(L_xy) · Ω_xy`, where `Ω_xy` is its
//! exact solid angle ([`EnvMap::pixel_solid_angle_sr`]), so the probability of a pixel is
//! its share of `∫ Y(L) dω`. Inside the pixel:
//! - lat-long maps: uniformly in solid angle (`φ` uniform, `cos θ` uniform over the pixel's
//!   band), so the density is `P_xy / Ω_xy` exactly;
//! - other projections: uniformly in the pixel square, mapped through the projection, with
//!   density `P_xy / J(p)` where `J` is the projection's solid-angle density at the point
//!   ([`crate::envmap::Projection::solid_angle_density`]).
//!
//! The estimator `L(ω) / p(ω)` is then unbiased for `∫ L dω` (pixels are constant
//! radiance, as everywhere in envquad).

use crate::envmap::{EnvMap, Projection};
use crate::error::{Error, Result};
use crate::image::luminance;
use crate::render::sampling::{GridSample, PiecewiseConstant2D};
use crate::sphere::Vec3;
use std::f64::consts::PI;

/// A direction drawn by [`EnvImportance::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvSample {
    /// Unit direction toward the map, canonical (world) frame.
    pub direction: Vec3,
    /// The radiance of the pixel the direction lies in.
    pub radiance_rgb: [f32; 3],
    /// Density of the direction in solid angle, sr⁻¹.
    pub pdf_sr: f64,
}

/// The luminance-proportional sampling distribution of one map.
#[derive(Clone, Debug)]
pub struct EnvImportance<'a> {
    map: &'a EnvMap,
    dist: PiecewiseConstant2D,
    /// Lat-long only: per row `(cos θ₀, cos θ₁, Ω)` of its top and bottom edges and the
    /// solid angle of one of its pixels.
    rows: Vec<(f64, f64, f64)>,
    /// Lat-long only: per column `(sin φ₀, cos φ₀)` of its left edge.
    columns: Vec<(f64, f64)>,
}

impl<'a> EnvImportance<'a> {
    /// Builds the distribution over `map`'s pixels. [`Error::InvalidInput`] for a map with no
    /// light (all pixels black) or one whose size does not fit its projection.
    pub fn new(map: &'a EnvMap) -> Result<Self> {
        map.check_shape()?;
        let (w, h) = (map.width(), map.height());
        let mut weights = vec![0.0f64; w * h];
        for y in 0..h {
            for x in 0..w {
                weights[y * w + x] = luminance(map.image.get(x, y)) * map.pixel_solid_angle_sr(x, y);
            }
        }
        let dist = PiecewiseConstant2D::new(&weights, w)
            .ok_or_else(|| Error::invalid_input(map.source.file.clone(), "the map is black: nothing to importance-sample"))?;
        let (rows, columns) = if map.projection == Projection::LatLong {
            (
                (0..h).map(|y| ((PI * y as f64 / h as f64).cos(), (PI * (y + 1) as f64 / h as f64).cos(), map.pixel_solid_angle_sr(0, y))).collect(),
                (0..w).map(|x| (2.0 * PI * x as f64 / w as f64).sin_cos()).collect(),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        Ok(EnvImportance { map, dist, rows, columns })
    }

    /// The map sampled.
    pub fn map(&self) -> &EnvMap {
        self.map
    }

    /// A direction for `u ∈ [0, 1)²`; `None` when the point falls off the sphere (only
    /// possible in the rim pixels of disc-shaped projections: such a sample contributes 0).
    #[inline]
    pub fn sample(&self, u: [f64; 2]) -> Option<EnvSample> {
        self.direction_in(self.dist.sample(u))
    }

    /// [`EnvImportance::sample`] for many points, calling `emit` for each sample on the
    /// sphere in order; `scratch` is working memory. Faster than one at a time: the table
    /// look-ups of different points overlap.
    pub fn sample_many(&self, u: &[[f64; 2]], scratch: &mut Vec<GridSample>, mut emit: impl FnMut(EnvSample)) {
        self.dist.sample_many(u, scratch);
        for g in scratch.iter() {
            if let Some(e) = self.direction_in(*g) {
                emit(e);
            }
        }
    }

    /// The direction at the drawn position inside the drawn pixel, and its density.
    #[inline]
    fn direction_in(&self, g: GridSample) -> Option<EnvSample> {
        let GridSample { x, y, offset: (dx, dy), probability: p } = g;
        let (w, h) = (self.map.width(), self.map.height());
        let radiance_rgb = self.map.image.data[y * w + x];
        let (dir_env, pdf_sr) = if let (Some(&(c0, c1, sr)), Some(&(s0, k0))) = (self.rows.get(y), self.columns.get(x)) {
            // Uniform in solid angle over the pixel: φ uniform, cos θ uniform in the band;
            // the direction in the canonical parametrisation (`sphere::direction_from_uv`),
            // (sin φ sin θ, cos θ, −cos φ sin θ). sin φ and cos φ come from the column's left
            // edge φ₀ and the small step δ = 2π dx / W < 2π/W by the angle-addition formulas,
            // with sin δ and cos δ by Taylor series (error below δ⁷/5040, under 1e-16 for
            // W ≥ 256; narrower maps take the library sine).
            let cos_t = (c0 + dy * (c1 - c0)).clamp(-1.0, 1.0);
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let d = 2.0 * PI * dx / w as f64;
            let (sd, cd) = if w >= 256 {
                let d2 = d * d;
                (d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0))), 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0))))
            } else {
                d.sin_cos()
            };
            let (sin_p, cos_p) = (s0 * cd + k0 * sd, k0 * cd - s0 * sd);
            (Vec3::new(sin_p * sin_t, cos_t, -cos_p * sin_t), p / sr)
        } else {
            let (px, py) = (x as f64 + dx, y as f64 + dy);
            let d = self.map.projection.pixel_direction(w, h, px, py)?;
            let j = self.map.projection.solid_angle_density(w, h, px, py);
            if !(j > 0.0) {
                return None;
            }
            (d, p / j)
        };
        Some(EnvSample { direction: self.map.world_from_env.apply(dir_env), radiance_rgb, pdf_sr })
    }

    /// The density in solid angle of drawing canonical direction `d`.
    pub fn pdf(&self, d: Vec3) -> f64 {
        let (x, y) = self.map.pixel_of_direction(d);
        let p = self.dist.probability(x, y);
        if p == 0.0 {
            return 0.0;
        }
        if self.map.projection == Projection::LatLong {
            p / self.map.pixel_solid_angle_sr(x, y)
        } else {
            let (w, h) = (self.map.width(), self.map.height());
            let (px, py) = self.map.projection.direction_to_pixel(w, h, self.map.world_from_env.apply_inverse(d));
            let j = self.map.projection.solid_angle_density(w, h, px, py);
            if j > 0.0 {
                p / j
            } else {
                0.0
            }
        }
    }
}
