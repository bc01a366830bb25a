//! Cube maps for real-time engines: the OpenGL face layout that glTF's
//! `EXT_lights_image_based` and Babylon.js read, texel directions and exact solid angles,
//! resampling an environment map onto a cube, and box downsampling.
//!
//! # Face layout (OpenGL; Babylon.js)
//!
//! Faces in the order +X, −X, +Y, −Y, +Z, −Z (KhronosGroup/glTF
//! extensions/2.0/Vendor/EXT_lights_image_based/README.md, "the standard orientations"), each
//! face an image whose row 0 is stored first. Texel `(x, y)` of an `n × n` face has face
//! coordinates `u = (x + ½)/n · 2 − 1` (to the right), `v = (y + ½)/n · 2 − 1` (down the rows)
//! and looks along `normal + u · right + v · down` in the tool's (glTF's) frame:
//!
//! | face | normal | right (`u`) | down (`v`) |
//! |------|--------|-------------|------------|
//! | +X   | +X     | −Z          | −Y         |
//! | −X   | −X     | +Z          | −Y         |
//! | +Y   | +Y     | +X          | +Z         |
//! | −Y   | −Y     | +X          | −Z         |
//! | +Z   | +Z     | +X          | −Y         |
//! | −Z   | −Z     | −X          | −Y         |
//!
//! This is the OpenGL cube map selection table (OpenGL 4.6 core profile, §8.13 "Cube Map
//! Texture Selection", Table 8.19: `s = ½(sc/|ma| + 1)`, `t = ½(tc/|ma| + 1)`, with `t = 0`
//! the first row uploaded) and Babylon.js's `CubeMapToSphericalPolynomialTools._FileFaces`
//! (@babylonjs/core Misc/HighDynamicRange/cubemapToSphericalPolynomial.ts, the
//! `worldAxisForNormal`, `worldAxisForFileX`, `worldAxisForFileY` of each face), which is how
//! the glTF loader's cube texture is read. It is the mirror image of OpenEXR's cube faces
//! (`crate::envmap::cube`: +X's right is +Z there).
//!
//! # Solid angle
//!
//! As in `crate::envmap::cube`: `A(u, v) = atan2(uv, √(u² + v² + 1))` summed over the texel's
//! corners (Rory Driscoll, "Cubemap Texel Solid Angle", 2012).

use crate::envmap::EnvMap;
use crate::sphere::Vec3;
use rayon::prelude::*;

/// `(normal, right, down)` of each face, in face order +X, −X, +Y, −Y, +Z, −Z (module doc).
pub const FACES: [[[f64; 3]; 3]; 6] = [
    [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]],
    [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
    [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
    [[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
];

/// The (unnormalised) direction of face point `(u, v) ∈ [−1, 1]²` of `face`.
pub fn face_point(face: usize, u: f64, v: f64) -> Vec3 {
    let [n, r, d] = FACES[face];
    Vec3::new(n[0] + u * r[0] + v * d[0], n[1] + u * r[1] + v * d[1], n[2] + u * r[2] + v * d[2])
}

/// The unit direction of texel `(x, y)`'s centre on `face` of an `n × n` cube.
pub fn texel_direction(face: usize, x: usize, y: usize, n: usize) -> Vec3 {
    let (u, v) = (texel_coord(x, n), texel_coord(y, n));
    face_point(face, u, v).normalized()
}

/// The face coordinate of texel index `i`'s centre, `(i + ½)/n · 2 − 1`.
pub fn texel_coord(i: usize, n: usize) -> f64 {
    (i as f64 + 0.5) / n as f64 * 2.0 - 1.0
}

/// `(face, x, y)` of the texel of an `n × n` cube that direction `d` falls in (the major axis
/// picks the face; OpenGL's table inverted).
pub fn texel_of_direction(d: Vec3, n: usize) -> (usize, usize, usize) {
    let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
    let face = if ax >= ay && ax >= az {
        if d.x >= 0.0 { 0 } else { 1 }
    } else if ay >= az {
        if d.y >= 0.0 { 2 } else { 3 }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    };
    let [nrm, r, dn] = FACES[face];
    let ma = d.x * nrm[0] + d.y * nrm[1] + d.z * nrm[2];
    let u = (d.x * r[0] + d.y * r[1] + d.z * r[2]) / ma;
    let v = (d.x * dn[0] + d.y * dn[1] + d.z * dn[2]) / ma;
    let idx = |c: f64| (((c + 1.0) / 2.0 * n as f64).floor().max(0.0) as usize).min(n - 1);
    (face, idx(u), idx(v))
}

fn area_element(u: f64, v: f64) -> f64 {
    (u * v).atan2((u * u + v * v + 1.0).sqrt())
}

/// The exact solid angle in sr of texel `(x, y)` of an `n × n` face (the same on every face).
pub fn texel_solid_angle(x: usize, y: usize, n: usize) -> f64 {
    let h = 1.0 / n as f64;
    let (u, v) = (texel_coord(x, n), texel_coord(y, n));
    area_element(u + h, v + h) - area_element(u - h, v + h) - area_element(u + h, v - h) + area_element(u - h, v - h)
}

/// A cube map of RGB values, `faces[f][y * size + x]`, in the layout of the module doc.
#[derive(Clone, Debug, PartialEq)]
pub struct Cube {
    /// Texels along a face's edge.
    pub size: usize,
    /// The six faces, +X, −X, +Y, −Y, +Z, −Z, row-major.
    pub faces: [Vec<[f64; 3]>; 6],
}

impl Cube {
    /// A cube whose texel value is `f` of the texel's centre direction.
    pub fn from_fn(size: usize, f: impl Fn(Vec3) -> [f64; 3] + Sync) -> Cube {
        Cube::from_texels(size, |face, x, y| f(texel_direction(face, x, y, size)))
    }

    /// A cube whose texel `(face, x, y)` is `f(face, x, y)`, texels in parallel.
    pub fn from_texels(size: usize, f: impl Fn(usize, usize, usize) -> [f64; 3] + Sync) -> Cube {
        let face = |fi: usize| (0..size * size).into_par_iter().map(|i| f(fi, i % size, i / size)).collect::<Vec<_>>();
        Cube { size, faces: [face(0), face(1), face(2), face(3), face(4), face(5)] }
    }

    /// The mean of `map`'s radiance over each texel, from `ss × ss` stratified points per
    /// texel (their solid angles as weights); `dir_to_map` takes a cube direction to the
    /// map's (canonical) frame.
    pub fn from_map(size: usize, ss: usize, map: &EnvMap, dir_to_map: impl Fn(Vec3) -> Vec3 + Sync) -> Cube {
        let h = 2.0 / size as f64;
        Cube::from_texels(size, |face, x, y| {
            let (u0, v0) = (x as f64 * h - 1.0, y as f64 * h - 1.0);
            let mut sum = [0.0; 3];
            let mut wsum = 0.0;
            for j in 0..ss {
                for i in 0..ss {
                    let u = u0 + (i as f64 + 0.5) / ss as f64 * h;
                    let v = v0 + (j as f64 + 0.5) / ss as f64 * h;
                    // dω ∝ (1 + u² + v²)^(−3/2) on the face plane.
                    let w = (1.0 + u * u + v * v).powf(-1.5);
                    let l = map.radiance(dir_to_map(face_point(face, u, v).normalized()));
                    for c in 0..3 {
                        sum[c] += w * l[c] as f64;
                    }
                    wsum += w;
                }
            }
            sum.map(|s| s / wsum)
        })
    }

    /// The cube at half the size, each texel the solid-angle-weighted mean of its 2 × 2
    /// children (so `∫ L dω` is kept exactly). `size` must be even.
    pub fn downsampled(&self) -> Cube {
        let n = self.size / 2;
        Cube::from_texels(n, |face, x, y| {
            let mut sum = [0.0; 3];
            let mut wsum = 0.0;
            for (cx, cy) in [(2 * x, 2 * y), (2 * x + 1, 2 * y), (2 * x, 2 * y + 1), (2 * x + 1, 2 * y + 1)] {
                let w = texel_solid_angle(cx, cy, self.size);
                let l = self.faces[face][cy * self.size + cx];
                for c in 0..3 {
                    sum[c] += w * l[c];
                }
                wsum += w;
            }
            sum.map(|s| s / wsum)
        })
    }

    /// `∫ L dω` over the cube (texel value × exact solid angle), RGB.
    pub fn integral_rgb(&self) -> [f64; 3] {
        let n = self.size;
        let mut t = [0.0; 3];
        for face in &self.faces {
            for (i, l) in face.iter().enumerate() {
                let w = texel_solid_angle(i % n, i / n, n);
                for c in 0..3 {
                    t[c] += w * l[c];
                }
            }
        }
        t
    }

    /// The largest channel value over every texel.
    pub fn max_value(&self) -> f64 {
        self.faces.iter().flatten().flat_map(|l| l.iter().copied()).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each texel's centre direction falls back in that texel; the faces' solid angles sum to 4π.
    #[test]
    fn texels_round_trip_and_tile_the_sphere() {
        let n = 8;
        let mut total = 0.0;
        for face in 0..6 {
            for y in 0..n {
                for x in 0..n {
                    let d = texel_direction(face, x, y, n);
                    assert_eq!(texel_of_direction(d, n), (face, x, y));
                    total += texel_solid_angle(x, y, n);
                }
            }
        }
        assert!((total - 4.0 * std::f64::consts::PI).abs() < 1e-12, "{total}");
    }

    /// The layout is OpenGL's: every face has right × down = −normal (the view from inside
    /// the cube mirrored, as OpenGL's table has it), +X's row 0 looks up (+Y) and its right
    /// edge along −Z.
    #[test]
    fn faces_follow_the_opengl_table() {
        for [n, r, d] in FACES {
            let rv = Vec3::new(r[0], r[1], r[2]);
            let dv = Vec3::new(d[0], d[1], d[2]);
            let c = rv.cross(dv);
            assert_eq!([c.x, c.y, c.z], [-n[0], -n[1], -n[2]]);
        }
        let top = texel_direction(0, 1, 0, 3);
        assert!(top.y > 0.5 && top.x > 0.0, "{top:?}");
        let right = texel_direction(0, 2, 1, 3);
        assert!(right.z < -0.5, "{right:?}");
    }

    /// Downsampling keeps ∫ L dω.
    #[test]
    fn downsampling_keeps_the_integral() {
        let c = Cube::from_fn(16, |d| [1.0 + d.x, 2.0 + d.y * d.z, (3.0 * d.z).exp()]);
        let a = c.integral_rgb();
        let b = c.downsampled().integral_rgb();
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-12 * a[k].abs(), "{a:?} {b:?}");
        }
    }
}
