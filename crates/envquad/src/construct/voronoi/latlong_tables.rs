//! Per-row and per-column trigonometry of a lat-long pixel grid, shared by the moment
//! pyramid and the region-splitting peers, so every builder sees bit-identical pixel
//! directions and solid angles.

use crate::envmap::latlong_row_solid_angle;
use crate::sphere::Vec3;

/// `sin θ`, `cos θ` and the exact solid angle of each row's pixels; `sin φ`, `cos φ` of
/// each column — all at pixel centres (README "Conventions").
pub(crate) struct LatLongTables {
    pub sin_theta: Vec<f64>,
    pub cos_theta: Vec<f64>,
    pub sin_phi: Vec<f64>,
    pub cos_phi: Vec<f64>,
    /// Solid angle of one pixel of each row, sr.
    pub row_sr: Vec<f64>,
}

impl LatLongTables {
    pub fn new(w: usize, h: usize) -> Self {
        let mut t = LatLongTables { sin_theta: Vec::with_capacity(h), cos_theta: Vec::with_capacity(h), sin_phi: Vec::with_capacity(w), cos_phi: Vec::with_capacity(w), row_sr: Vec::with_capacity(h) };
        for y in 0..h {
            // Same expression as `direction_from_uv`, so directions agree to the bit.
            let theta = std::f64::consts::PI * ((y as f64 + 0.5) / h as f64);
            let (s, c) = theta.sin_cos();
            t.sin_theta.push(s);
            t.cos_theta.push(c);
            t.row_sr.push(latlong_row_solid_angle(w, h, y));
        }
        for x in 0..w {
            let phi = 2.0 * std::f64::consts::PI * ((x as f64 + 0.5) / w as f64);
            let (s, c) = phi.sin_cos();
            t.sin_phi.push(s);
            t.cos_phi.push(c);
        }
        t
    }

    /// Map-frame direction of pixel `(x, y)`'s centre.
    #[inline]
    pub fn direction(&self, x: usize, y: usize) -> Vec3 {
        self.direction_in_row(x, self.sin_theta[y], self.cos_theta[y])
    }

    /// Map-frame direction of the centre of pixel `x` of the row whose `(sin θ, cos θ)` is
    /// `(st, ct)`: the one formula every pixel loop uses (README "Conventions").
    #[inline]
    pub fn direction_in_row(&self, x: usize, st: f64, ct: f64) -> Vec3 {
        Vec3::new(self.sin_phi[x] * st, ct, -self.cos_phi[x] * st)
    }
}
