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
    /// The pixel centre direction of the run `x0..x1` of row `y` farthest from the unit
    /// direction `c` (the smallest `c · x`; `None` when the run is empty or no pixel of it has
    /// a direction).
    ///
    /// On a lat-long map a row's centres lie on a circle of latitude, where
    /// `c · x = c'_y cos θ + sin θ ρ cos(φ − β)` (`c'` = `c` in the map's frame, `β` the
    /// longitude of `c'`): a cosine of φ, smallest at `φ = β + π` and growing away from it
    /// on either side. The farthest centre of an arc is an end of the run or one of the
    /// centres next to `β + π`, so those few are compared, not the whole run (a cell of a
    /// budget covers a quarter of the map). The comparison is of the same dot products a
    /// pixel-by-pixel search makes. Other projections search pixel by pixel.
    pub fn farthest_on_run(&self, c: Vec3, y: usize, x0: usize, x1: usize) -> Option<Vec3> {
        let w = self.map.width();
        if x1 <= x0 {
            return None;
        }
        let mut best: Option<(f64, Vec3)> = None;
        let mut consider = |x: usize| {
            if let Some(d) = self.direction(x, y) {
                let dot = c.dot(d);
                if best.is_none_or(|(b, _)| dot < b) {
                    best = Some((dot, d));
                }
            }
        };
        if self.latlong.is_none() || x1 - x0 <= 8 {
            (x0..x1).for_each(consider);
            return best.map(|(_, d)| d);
        }
        let ce = self.map.world_from_env.apply_inverse(c);
        // x = (sin φ sin θ, cos θ, −cos φ sin θ): c' · x = c'_y cos θ + sin θ (c'_x sin φ − c'_z cos φ).
        let beta = ce.x.atan2(-ce.z);
        // Pixel x's centre is at φ = 2π (x + ½) / W.
        let at = ((beta + PI) / (2.0 * PI) * w as f64 - 0.5).floor() as i64;
        consider(x0);
        consider(x1 - 1);
        for dx in -1..=2 {
            let x = (at + dx).rem_euclid(w as i64) as usize;
            if (x0..x1).contains(&x) {
                consider(x);
            }
        }
        best.map(|(_, d)| d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::RgbImage;
    use crate::sphere::{UpAxis, WorldFromEnv};

    /// The few centres [`PixelGeometry::farthest_on_run`] compares give the smallest `c · x`
    /// of the whole run: lat-long maps of even and odd widths, turned and not, directions
    /// at the poles, on the equator and at random, runs short and long, whole rows; and the
    /// pixel-by-pixel search of a cube strip.
    #[test]
    fn farthest_on_run_equals_the_pixel_by_pixel_search() {
        let mut rng = crate::random::Pcg32::new(0x2545_f491, 1);
        let mut unit = || rng.next_f64();
        let mut checked = 0;
        for (w, h, projection) in [(16, 8, Projection::LatLong), (33, 17, Projection::LatLong), (1024, 512, Projection::LatLong), (8, 48, Projection::CubeStrip)] {
            for turn in [None, Some(WorldFromEnv::new(UpAxis::Z, 37.0)), Some(WorldFromEnv::new(UpAxis::Y, 90.0))] {
                let mut map = EnvMap::new(RgbImage::from_data(w, h, vec![[1.0; 3]; w * h]), projection);
                if let Some(t) = turn {
                    map.world_from_env = t;
                }
                let geo = PixelGeometry::new(&map);
                let mut dirs = vec![Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, -1.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.3, 0.0, -0.9).normalized()];
                for _ in 0..20 {
                    let z = 2.0 * unit() - 1.0;
                    let phi = 2.0 * PI * unit();
                    let s = (1.0 - z * z).sqrt();
                    dirs.push(Vec3::new(s * phi.cos(), z, s * phi.sin()));
                }
                for c in dirs {
                    for _ in 0..10 {
                        let y = (unit() * h as f64) as usize;
                        let (a, b) = ((unit() * w as f64) as usize, (unit() * w as f64) as usize);
                        for (x0, x1) in [(a.min(b), a.max(b) + 1), (0, w)] {
                            let brute = (x0..x1).filter_map(|x| geo.direction(x, y)).map(|d| c.dot(d)).fold(f64::INFINITY, f64::min);
                            let found = geo.farthest_on_run(c, y, x0, x1).map(|d| c.dot(d));
                            assert_eq!(found, Some(brute), "{w}×{h} {projection:?} c {c:?} row {y} run {x0}..{x1}");
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 4 * 3 * 24 * 10 * 2);
    }
}
