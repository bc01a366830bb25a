//! `envmap::convert`: energy preservation on the shared HDRIs and synthetic maps, locality,
//! frames, timings (printed, never asserted).
//!
//! Data: `/work/shared/data/hdri` (MANIFEST.md there); tests using it skip with a message
//! when it is missing.

use envquad::envmap::{convert, convert_with, load, stats, ConvertOptions, EnvMap, Filter, LoadOptions, Projection};
use envquad::image::RgbImage;
use envquad::sphere::{angle_between, UpAxis, Vec3, WorldFromEnv};
use std::path::PathBuf;
use std::time::Instant;

fn hdri_dir() -> Option<PathBuf> {
    envquad_testdata::shared_path("hdri")
}

fn hdris() -> Vec<PathBuf> {
    let Some(dir) = hdri_dir() else { return Vec::new() };
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "hdr")).collect();
    v.sort();
    v
}

/// Largest relative change of a channel total.
fn rel_change(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|c| if a[c] == 0.0 { (b[c] - a[c]).abs() } else { (b[c] / a[c] - 1.0).abs() }).fold(0.0, f64::max)
}

/// Requirement: ∫ L dω of every shared map changes by < 0.5% under lat-long → cube(256) →
/// lat-long(1024) and a lat-long 1024 → 256 down-sample.
///
/// Measured (largest channel change, → cube / → back to lat-long / → lat-long 256):
/// adams_place_bridge, the worst, 4.0e-4 / 4.3e-4 / 4.4e-4; the hard sun of rooitou_park
/// 2.4e-4 / 4.9e-5 / 4.6e-6; the single-pixel light spot1Lux.hdr 1.5e-5 / 3.3e-5 / 5.1e-6;
/// every other map ≤ 4e-5. (An earlier bilinear version lost 1.2% of spot1Lux in the
/// down-sample: see `bspline3` in `envmap/convert.rs`.)
#[test]
fn energy_of_shared_maps_is_preserved() {
    let files = hdris();
    for f in &files {
        let map = load(f, &LoadOptions::default()).unwrap();
        let t0 = map.total_rgb();
        let cube = convert(&map, Projection::CubeStrip, 256).unwrap();
        let back = convert(&cube, Projection::LatLong, 1024).unwrap();
        let down = convert(&map, Projection::LatLong, 256).unwrap();
        let (c, b, d) = (rel_change(t0, cube.total_rgb()), rel_change(t0, back.total_rgb()), rel_change(t0, down.total_rgb()));
        eprintln!("{:28} → cube256 {c:.2e}  → lat-long1024 {b:.2e}  → lat-long256 {d:.2e}", f.file_name().unwrap().to_string_lossy());
        for (what, r) in [("cube 256", c), ("cube 256 → lat-long 1024", b), ("lat-long 256", d)] {
            assert!(r < 5e-3, "{}: total changed by {r:.3e} under {what}", f.display());
            // Measured ≤ 4.4e-4: keep a regression bound close to it.
            assert!(r < 1e-3, "{}: total changed by {r:.3e} under {what} (was ≤ 4.4e-4)", f.display());
        }
    }
}

/// The other projections on two maps (a soft sky and a hard sun).
/// Measured: ≤ 2.4e-4 into crosses, angular, mirror ball and a 2048 lat-long, ≤ 8.3e-5
/// back to lat-long 1024.
#[test]
fn energy_into_every_projection() {
    let files = hdris();
    for name in ["forest_slope_1k.hdr", "rooitou_park_1k.hdr"] {
        let Some(f) = files.iter().find(|f| f.ends_with(name)) else { continue };
        let map = load(f, &LoadOptions::default()).unwrap();
        let t0 = map.total_rgb();
        for (p, width) in [(Projection::HorizontalCross, 1024), (Projection::VerticalCross, 768), (Projection::Angular, 1024), (Projection::MirrorBall, 1024), (Projection::LatLong, 2048)] {
            let out = convert(&map, p, width).unwrap();
            let r = rel_change(t0, out.total_rgb());
            let back = convert(&out, Projection::LatLong, 1024).unwrap();
            let rb = rel_change(t0, back.total_rgb());
            eprintln!("{name} → {} {width}: {r:.2e}, and back to lat-long 1024: {rb:.2e}", p.name());
            assert!(r < 5e-3 && rb < 5e-3, "{name} → {}: {r:.3e} / back {rb:.3e}", p.name());
        }
    }
}

/// The bilinear filter is sharper but keeps a hard sun's energy less well (see
/// `Filter`): measured rooitou_park → cube 256: 3.9e-3 bilinear, 2.4e-4 B-spline.
#[test]
fn bilinear_filter_trades_energy_for_sharpness() {
    let Some(f) = hdris().into_iter().find(|f| f.ends_with("rooitou_park_1k.hdr")) else { return };
    let map = load(&f, &LoadOptions::default()).unwrap();
    let t0 = map.total_rgb();
    let bl = convert_with(&map, Projection::CubeStrip, 256, &ConvertOptions { filter: Filter::Bilinear, ..Default::default() }).unwrap();
    let bs = convert(&map, Projection::CubeStrip, 256).unwrap();
    let (rl, rs) = (rel_change(t0, bl.total_rgb()), rel_change(t0, bs.total_rgb()));
    eprintln!("rooitou_park → cube 256: energy change bilinear {rl:.2e}, cubic B-spline {rs:.2e}");
    assert!(rl < 5e-3 && rs < 5e-4 && rs < rl, "bilinear {rl:.3e}, B-spline {rs:.3e}");
}

/// A one-pixel light keeps its energy and stays where it was, through every projection.
#[test]
fn delta_light_keeps_energy_and_direction() {
    let (w, h) = (256, 128);
    for &(x, y) in &[(37usize, 50usize), (200, 64), (128, 3), (10, 120)] {
        let mut img = RgbImage::new(w, h);
        *img.get_mut(x, y) = [1000.0, 500.0, 250.0];
        let map = EnvMap::new(img, Projection::LatLong);
        let dir = map.pixel_direction(x, y).unwrap();
        let t0 = map.total_rgb();
        for (p, width) in [(Projection::CubeStrip, 64), (Projection::HorizontalCross, 256), (Projection::VerticalCross, 192), (Projection::Angular, 256), (Projection::MirrorBall, 256), (Projection::LatLong, 128), (Projection::LatLong, 512)] {
            let out = convert(&map, p, width).unwrap();
            let r = rel_change(t0, out.total_rgb());
            // Energy-weighted mean direction of the output.
            let mut m = Vec3::ZERO;
            for yy in 0..out.height() {
                for xx in 0..out.width() {
                    let e = out.image.get(xx, yy)[0] as f64 * out.pixel_solid_angle_sr(xx, yy);
                    if e > 0.0 {
                        m += out.pixel_direction(xx, yy).unwrap() * e;
                    }
                }
            }
            let err = angle_between(m.normalized(), dir).to_degrees();
            eprintln!("delta at ({x},{y}) → {} {width}: energy {r:.2e}, centroid off by {err:.3}°", p.name());
            // Measured: energy ≤ 3.8e-3 (disc maps, where a pixel spans many input pixels
            // near the rim: the angular map for (10, 120), the mirror ball for (200, 64));
            // ≤ 5.3e-4 for cubes and crosses, ≤ 8.2e-5 lat-long → lat-long. Centroid ≤ 0.55°
            // (the pole pixel (128, 3) into a 64-pixel cube); a 256×128 pixel is 1.4°.
            assert!(r < 5e-3, "delta at ({x},{y}) → {}: energy changed by {r:.3e}", p.name());
            assert!(err < 1.0, "delta at ({x},{y}) → {}: moved by {err:.3}°", p.name());
        }
    }
}

#[test]
fn output_keeps_frame_and_source() {
    let mut map = EnvMap::new(RgbImage::from_data(8, 4, vec![[1.0; 3]; 32]), Projection::LatLong);
    map.world_from_env = WorldFromEnv::new(UpAxis::Z, 30.0);
    map.source.file = "x.hdr".into();
    let out = convert(&map, Projection::CubeStrip, 4).unwrap();
    assert_eq!(out.world_from_env, map.world_from_env);
    assert_eq!(out.source, map.source);
    assert_eq!((out.width(), out.height(), out.projection), (4, 24, Projection::CubeStrip));
    // A rotated map's brightest direction survives conversion in the canonical frame.
    let mut img = RgbImage::new(64, 32);
    *img.get_mut(20, 10) = [50.0; 3];
    let mut m = EnvMap::new(img, Projection::LatLong);
    m.world_from_env = WorldFromEnv::new(UpAxis::Z, 60.0);
    let s0 = stats(&m);
    let s1 = stats(&convert(&m, Projection::CubeStrip, 32).unwrap());
    assert!(angle_between(s0.brightest_direction, s1.brightest_direction).to_degrees() < 5.0, "{:?} vs {:?}", s0.brightest_direction, s1.brightest_direction);
}

/// Timings (printed only; see the report in the envmap module docs for numbers).
#[test]
fn print_timings() {
    let Some(f) = hdris().into_iter().find(|f| f.ends_with("forest_slope_1k.hdr")) else { return };
    let map = load(&f, &LoadOptions::default()).unwrap();
    let t = Instant::now();
    let cube = convert(&map, Projection::CubeStrip, 256).unwrap();
    let t_cube = t.elapsed();
    let t = Instant::now();
    let _ = convert(&cube, Projection::LatLong, 1024).unwrap();
    let t_back = t.elapsed();
    let t = Instant::now();
    let _ = convert(&map, Projection::LatLong, 256).unwrap();
    let t_down = t.elapsed();
    let t = Instant::now();
    let _ = convert(&map, Projection::Angular, 512).unwrap();
    let t_ang = t.elapsed();
    eprintln!(
        "convert timings ({} threads): lat-long 1024x512 → cube 256: {t_cube:?}; cube 256 → lat-long 1024: {t_back:?}; → lat-long 256: {t_down:?}; → angular 512: {t_ang:?}",
        rayon::current_num_threads()
    );
}

/// Same projection, same size, no change of frame: the pixels are copied bit for bit (the
/// B-spline resampling changed rooitou_park's ∫ L dω by −0.12%); a frame change still
/// resamples.
#[test]
fn same_projection_and_size_is_the_identity() {
    let mut maps = vec![("gradient".to_string(), EnvMap::new(RgbImage::from_data(64, 32, (0..64 * 32).map(|i| [(i % 7) as f32, (i % 13) as f32 * 0.5, 100.0 * (i % 64 == 5) as u8 as f32]).collect()), Projection::LatLong))];
    if let Some(f) = hdris().into_iter().find(|f| f.ends_with("rooitou_park_1k.hdr")) {
        maps.push(("rooitou_park".into(), load(&f, &LoadOptions::default()).unwrap()));
    }
    let disc = EnvMap::new(RgbImage::from_data(40, 40, (0..1600).map(|i| [(i % 11) as f32; 3]).collect()), Projection::Angular);
    maps.push(("angular".into(), disc));
    for (name, map) in &maps {
        for to_world in [false, true] {
            let out = convert_with(map, map.projection, map.width(), &ConvertOptions { to_world, ..Default::default() }).unwrap();
            assert!(out.image == map.image, "{name} (to_world {to_world}): pixels changed");
            assert_eq!(out.total_rgb(), map.total_rgb(), "{name}");
            assert_eq!((out.projection, out.world_from_env), (map.projection, map.world_from_env));
        }
        // Rotated and asked for the canonical frame: resampled, not copied.
        let mut rot = map.clone();
        rot.world_from_env = WorldFromEnv::new(UpAxis::Y, 90.0);
        let out = convert_with(&rot, map.projection, map.width(), &ConvertOptions { to_world: true, ..Default::default() }).unwrap();
        assert!(out.image != map.image, "{name}: a rotation must resample");
        assert!(out.world_from_env.is_identity());
        // Without to_world the frame is kept and the pixels copied.
        assert!(convert(&rot, map.projection, map.width()).unwrap().image == map.image);
    }
}
