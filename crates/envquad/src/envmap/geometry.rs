//! Pixel directions and solid angles for loops over every pixel: [`PixelGeometry`].
//!
//! [`EnvMap::pixel_direction`] and [`EnvMap::pixel_solid_angle_sr`] cost a few sines per
//! pixel. A lat-long map is separable — `x = (sin φ sin θ, cos θ, −cos φ sin θ)` with `θ`
//! from the row and `φ` from the column, the solid angle from the row alone — so the tables
//! hold one `sin θ, cos θ` and solid angle per row and one `sin φ, cos φ` per column (W + H
//! entries, not W·H), computed by the same expressions as the projection
//! ([`crate::sphere::direction_from_uv`], [`super::projection::latlong_row_solid_angle`]):
//! the results are bit-identical. Other projections fall back to the per-pixel calls.

use super::{EnvMap, Projection};
use crate::sphere::Vec3;
use std::f64::consts::PI;

/// Row and column tables of a lat-long map.
struct LatLongTables {
    sin_theta: Vec<f64>,
    cos_theta: Vec<f64>,
    sr: Vec<f64>,
    sin_phi: Vec<f64>,
    cos_phi: Vec<f64>,
}

/// Fast per-pixel geometry of one map (module doc).
pub struct PixelGeometry<'a> {
    map: &'a EnvMap,
    latlong: Option<LatLongTables>,
}

impl<'a> PixelGeometry<'a> {
    /// The tables of `map` (none for a projection that is not lat-long).
    pub fn new(map: &'a EnvMap) -> Self {
        let (w, h) = (map.width(), map.height());
        let latlong = (map.projection == Projection::LatLong).then(|| {
            let (mut sin_theta, mut cos_theta, mut sr) = (Vec::with_capacity(h), Vec::with_capacity(h), Vec::with_capacity(h));
            for y in 0..h {
                let (s, c) = (PI * ((y as f64 + 0.5) / h as f64)).sin_cos();
                sin_theta.push(s);
                cos_theta.push(c);
                sr.push(super::projection::latlong_row_solid_angle(w, h, y));
            }
            let (mut sin_phi, mut cos_phi) = (Vec::with_capacity(w), Vec::with_capacity(w));
            for x in 0..w {
                let (s, c) = (2.0 * PI * ((x as f64 + 0.5) / w as f64)).sin_cos();
                sin_phi.push(s);
                cos_phi.push(c);
            }
            LatLongTables { sin_theta, cos_theta, sr, sin_phi, cos_phi }
        });
        PixelGeometry { map, latlong }
    }
    /// [`EnvMap::pixel_direction`] of pixel `(x, y)`.
    #[inline]
    pub fn direction(&self, x: usize, y: usize) -> Option<Vec3> {
        match &self.latlong {
            Some(t) => {
                let st = t.sin_theta[y];
                Some(self.map.world_from_env.apply(Vec3::new(t.sin_phi[x] * st, t.cos_theta[y], -t.cos_phi[x] * st)))
            }
            None => self.map.pixel_direction(x, y),
        }
    }
    /// [`EnvMap::pixel_solid_angle_sr`] of pixel `(x, y)`.
    #[inline]
    pub fn solid_angle_sr(&self, x: usize, y: usize) -> f64 {
        match &self.latlong {
            Some(t) => t.sr[y],
            None => self.map.pixel_solid_angle_sr(x, y),
        }
    }
}
