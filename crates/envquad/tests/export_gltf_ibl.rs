//! glTF `EXT_lights_image_based` (`export::gltf_ibl`, `export::cube`): the specular cube's
//! texels point where envquad's frame says (`export::frame::GLTF`), with and without the
//! export's rotation; the images decode to the residual's energy; the document is one valid
//! JSON file that names every image it uses.

use envquad::envmap::{EnvMap, Projection};
use envquad::export::cube::{texel_direction, texel_solid_angle, Cube};
use envquad::export::gltf_ibl::{base_cube, build, SPECULAR_MIPS, SPECULAR_SIZE};
use envquad::export::{export_gltf_ibl_to, frame, rgbd, select_lights, ExportOptions, RuleChoice};
use envquad::image::RgbImage;
use envquad::rule::{Light, Residual, ResidualKind, Rule, RuleSet};
use envquad::sphere::{sh2, UpAxis, Vec3, WorldFromEnv};

/// A 256 × 128 lat-long map, black but for one bright pixel at `(x, y)`.
fn one_pixel_map(x: usize, y: usize) -> EnvMap {
    let mut img = RgbImage::new(256, 128);
    img.data[y * 256 + x] = [100.0, 50.0, 25.0];
    EnvMap::new(img, Projection::LatLong)
}

fn brightest(c: &Cube) -> (usize, usize, usize) {
    let n = c.size;
    let mut best = (0, 0, 0, -1.0);
    for f in 0..6 {
        for (i, v) in c.faces[f].iter().enumerate() {
            if v[0] > best.3 {
                best = (f, i % n, i / n, v[0]);
            }
        }
    }
    (best.0, best.1, best.2)
}

fn residual(kind: ResidualKind, sh: sh2::Sh2Rgb) -> Residual {
    Residual::new(kind, [sh[0][0] / sh2::Y0, sh[0][1] / sh2::Y0, sh[0][2] / sh2::Y0], sh, Some("r.exr".into()))
}

/// The bright pixel lands in the cube texel whose glTF direction, taken back to envquad's
/// frame by `frame::GLTF`, is the pixel's direction (within a texel: 64² texels are up to
/// 1.8° wide), for pixels on several faces and under `--rotate 90` and `--up z`, where it
/// is the rotated pixel direction.
#[test]
fn cube_texels_point_where_the_frame_says() {
    let half_texel = (2.0f64 / SPECULAR_SIZE as f64).atan() * 1.01;
    for (x, y) in [(10, 64), (64, 20), (128, 64), (200, 100), (37, 12), (190, 110)] {
        let map = one_pixel_map(x, y);
        let pixel = map.pixel_direction(x, y).unwrap();
        for w in [WorldFromEnv::default(), WorldFromEnv::new(UpAxis::Y, 90.0), WorldFromEnv::new(UpAxis::Z, -30.0)] {
            let r = residual(ResidualKind::Map, [[0.0; 3]; 9]);
            let cube = base_cube(&r, Some(&map), &w).unwrap();
            let (f, tx, ty) = brightest(&cube);
            let got = frame::GLTF.to_canonical(texel_direction(f, tx, ty, SPECULAR_SIZE));
            let want = w.apply(pixel).normalized();
            let angle = got.dot(want).clamp(-1.0, 1.0).acos();
            assert!(angle <= half_texel, "pixel ({x}, {y}) under {w:?}: texel {f}/{tx},{ty} at {got:?}, pixel at {want:?}: {:.2}°", angle.to_degrees());
        }
    }
}

/// The cube of a residual map keeps its ∫ L dω to the stratified sampling's accuracy
/// (measured 0.1 % on a smooth map), and the sh2 cube holds E(n)/π of the windowed SH.
#[test]
fn cubes_keep_the_residuals_energy() {
    let mut img = RgbImage::new(256, 128);
    for y in 0..128 {
        for x in 0..256 {
            let v = 1.0 + (y as f32 / 40.0).sin() * 0.5 + (x as f32 / 30.0).cos() * 0.3;
            img.data[y * 256 + x] = [v, 2.0 * v, 0.5];
        }
    }
    let map = EnvMap::new(img, Projection::LatLong);
    let t = map.total_rgb();
    let cube = base_cube(&residual(ResidualKind::Map, [[0.0; 3]; 9]), Some(&map), &WorldFromEnv::default()).unwrap();
    let c = cube.integral_rgb();
    for k in 0..3 {
        assert!((c[k] - t[k]).abs() < 2e-3 * t[k], "channel {k}: cube {c:?} vs map {t:?}");
    }
    let mut sh = [[0.0; 3]; 9];
    sh[0] = [3.0, 2.0, 1.0];
    sh[3] = [1.0, 0.5, 0.2];
    sh[6] = [0.4, 0.1, 0.0];
    let r = residual(ResidualKind::Sh2, sh);
    let cube = base_cube(&r, None, &WorldFromEnv::default()).unwrap();
    for (f, x, y) in [(0, 3, 5), (2, 60, 1), (5, 31, 31)] {
        let d = texel_direction(f, x, y, SPECULAR_SIZE);
        let want = sh2::irradiance(&sh, r.window, frame::GLTF.to_canonical(d)).map(|e| e / std::f64::consts::PI);
        let got = cube.faces[f][y * SPECULAR_SIZE + x];
        for k in 0..3 {
            assert!((got[k] - want[k].max(0.0)).abs() < 1e-12, "{got:?} vs {want:?}");
        }
    }
}

/// The document: both extensions used, the scene uses light 0, 3 mips × 6 faces of PNG data
/// URIs of sizes 64, 32, 16 whose RGBD decodes (× intensity) to the residual map's mean.
#[test]
fn document_holds_the_image_based_light() {
    let mut img = RgbImage::new(256, 128);
    for (i, p) in img.data.iter_mut().enumerate() {
        let y = (i / 256) as f32;
        *p = [0.2 + y / 128.0, 0.3, 0.4 + 4.0 * (y < 10.0) as i32 as f32];
    }
    let map = EnvMap::new(img, Projection::LatLong);
    let total = map.total_rgb();
    let sun = Light { direction: Vec3::new(0.0, 1.0, 0.0), weight_rgb: [5.0, 5.0, 5.0], solid_angle_sr: 0.1, cone_angle_deg: 5.0, power_offset: 0.0, power_site: None, emitter_px: None };
    let (_, sh) = envquad::construct::budget::residual::project_sh2(&map);
    let res = Residual::new(ResidualKind::Map, total, sh, Some("r.exr".into()));
    let set = RuleSet { source: Default::default(), method: Default::default(), total_rgb: [total[0] + 5.0, total[1] + 5.0, total[2] + 5.0], rules: vec![Rule { lights: vec![sun] }], composite: None, residual: Some(res), stats: Default::default() };
    let sel = select_lights(&set, RuleChoice::Default, &WorldFromEnv::default()).unwrap();
    let opts = ExportOptions::default();
    let ibl = build(sel.residual.as_ref().unwrap(), Some(&map), &WorldFromEnv::default(), &opts).unwrap();
    let mut bytes = Vec::new();
    export_gltf_ibl_to(&sel, &opts, &ibl, &mut bytes).unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    assert_eq!(doc["extensionsUsed"], serde_json::json!(["KHR_lights_punctual", "EXT_lights_image_based"]));
    assert_eq!(doc["scenes"][0]["extensions"]["EXT_lights_image_based"]["light"], 0);
    let light = &doc["extensions"]["EXT_lights_image_based"]["lights"][0];
    assert_eq!(light["specularImageSize"], SPECULAR_SIZE);
    let intensity = light["intensity"].as_f64().unwrap();
    let mips = light["specularImages"].as_array().unwrap();
    assert_eq!(mips.len(), SPECULAR_MIPS);
    let images = doc["images"].as_array().unwrap();
    assert_eq!(images.len(), 6 * SPECULAR_MIPS);
    for (m, faces) in mips.iter().enumerate() {
        let mut sum = [0.0; 3];
        for (f, idx) in faces.as_array().unwrap().iter().enumerate() {
            let uri = images[idx.as_u64().unwrap() as usize]["uri"].as_str().unwrap();
            let b64 = uri.strip_prefix("data:image/png;base64,").unwrap();
            let png = base64::Engine::decode(&base64::engine::general_purpose::STANDARD, b64).unwrap();
            let (n, px) = rgbd::decode_png(&png).unwrap();
            assert_eq!(n, SPECULAR_SIZE >> m, "mip {m} face {f}");
            for (i, v) in px.iter().enumerate() {
                for k in 0..3 {
                    sum[k] += v[k] * intensity * texel_solid_angle(i % n, i / n, n);
                }
            }
        }
        for k in 0..3 {
            assert!((sum[k] - total[k]).abs() < 5e-3 * total[k], "mip {m} channel {k}: {sum:?} vs {total:?}");
        }
    }
    // Coefficients × intensity: l00 of the irradiance is Â₀ c₀ = π c₀.
    let e00 = light["irradianceCoefficients"][0][0].as_f64().unwrap() * intensity;
    assert!((e00 - std::f64::consts::PI * sh[0][0]).abs() < 1e-9 * e00, "{e00}");
}
