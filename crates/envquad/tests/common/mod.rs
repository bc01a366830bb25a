//! Helpers shared by the integration tests: locating ../shared, loading maps, and the
//! brute-force Voronoi oracle.
#![allow(dead_code)]

use envquad::construct::PixelField;
use envquad::envmap::{EnvMap, Projection};
use envquad::image::RgbImage;
use envquad::sphere::Vec3;
use std::path::PathBuf;

/// `../shared/data` next to the checkout, or `None` (the caller prints a skip message).
pub fn shared_data() -> Option<PathBuf> {
    envquad_testdata::shared_path("")
}

/// Loads a shared lat-long .hdr map by file name.
pub fn load_hdri(name: &str) -> Option<EnvMap> {
    let dir = shared_data()?.join("hdri");
    let path = dir.join(name);
    let img = envquad::io::read_image(&path, &Default::default()).expect("shared map loads");
    let mut map = EnvMap::new(img.image, Projection::LatLong);
    map.source.file = name.to_string();
    Some(map)
}

/// A synthetic lat-long map from a radiance function of the direction.
pub fn synthetic(width: usize, f: impl Fn(Vec3) -> [f32; 3]) -> EnvMap {
    let h = width / 2;
    let mut img = RgbImage::new(width, h);
    for y in 0..h {
        for x in 0..width {
            let d = envquad::sphere::direction_from_uv((x as f64 + 0.5) / width as f64, (y as f64 + 0.5) / h as f64);
            *img.get_mut(x, y) = f(d);
        }
    }
    EnvMap::new(img, Projection::LatLong)
}

/// Brute-force oracle: every pixel goes to the direction with the largest dot product
/// (ties to the lowest index); returns per-direction RGB weights and solid angles.
pub fn oracle_weights(field: &PixelField, dirs: &[Vec3]) -> (Vec<[f64; 3]>, Vec<f64>) {
    let map = field.map();
    let mut w = vec![[0.0f64; 3]; dirs.len()];
    let mut sa = vec![0.0f64; dirs.len()];
    for y in 0..map.height() {
        for x in 0..map.width() {
            let Some(d) = field.direction(x, y) else { continue };
            let a = field.solid_angle_sr(x, y);
            let mut best = 0;
            let mut best_dot = f64::NEG_INFINITY;
            for (i, s) in dirs.iter().enumerate() {
                let dd = d.dot(*s);
                if dd > best_dot {
                    best_dot = dd;
                    best = i;
                }
            }
            let p = map.image.get(x, y);
            for c in 0..3 {
                w[best][c] += a * p[c] as f64;
            }
            sa[best] += a;
        }
    }
    (w, sa)
}
