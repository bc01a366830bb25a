//! The residual's spherical harmonics: `c_i = Σ_p L_p Y_i(x_p) dω_p` over every pixel, `dω_p`
//! the pixel's exact solid angle ([`EnvMap::pixel_solid_angle_sr`]), `x_p` its centre
//! direction; band 0 is then exact (`√(4π) c₀ = Σ_p L_p dω_p`, the residual's total), bands 1–2
//! are the midpoint rule within each pixel. Rows are summed in parallel and added in row
//! order (deterministic).

use crate::envmap::{EnvMap, PixelGeometry};
use crate::sphere::sh2::{basis, Sh2Rgb, Y0};
use rayon::prelude::*;

/// `(∫ L dω, the SH coefficients)` of `map`, RGB, canonical frame.
pub fn project_sh2(map: &EnvMap) -> ([f64; 3], Sh2Rgb) {
    let w = map.width();
    let geo = PixelGeometry::new(map);
    let rows: Vec<([f64; 3], Sh2Rgb)> = (0..map.height())
        .into_par_iter()
        .map(|y| {
            let (mut t, mut c) = ([0.0f64; 3], [[0.0f64; 3]; 9]);
            for x in 0..w {
                let p = map.image.data[y * w + x];
                if p == [0.0; 3] {
                    continue;
                }
                let Some(d) = geo.direction(x, y) else { continue };
                let a = geo.solid_angle_sr(x, y);
                let yb = basis(d);
                for k in 0..3 {
                    let la = p[k] as f64 * a;
                    t[k] += la;
                    for i in 1..9 {
                        c[i][k] += la * yb[i];
                    }
                }
            }
            (t, c)
        })
        .collect();
    let (mut t, mut c) = ([0.0f64; 3], [[0.0f64; 3]; 9]);
    for (rt, rc) in rows {
        for k in 0..3 {
            t[k] += rt[k];
            for i in 1..9 {
                c[i][k] += rc[i][k];
            }
        }
    }
    // Band 0 from the total itself, so that √(4π) c₀ = total holds to one rounding.
    for k in 0..3 {
        c[0][k] = t[k] * Y0;
    }
    (t, c)
}
