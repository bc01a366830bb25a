//! `envquad::eval`: the exact irradiance against a brute-force per-pixel sum and an analytic
//! map, and the metrics of real rules.

mod common;

use envquad::construct::{build, BuildParams, Method, Norm, PixelField};
use envquad::eval::irradiance::exact_irradiance;
use envquad::eval::{evaluate, EvalOptions};
use envquad::sphere::{spherical_fibonacci, Vec3, WorldFromEnv};

/// Brute force: Σ over every pixel of ‖L‖ dω max(0, n·d).
fn brute_irradiance(field: &PixelField, n: Vec3) -> f64 {
    let map = field.map();
    let mut s = 0.0;
    for y in 0..map.height() {
        for x in 0..map.width() {
            let Some(d) = field.direction(x, y) else { continue };
            let p = map.image.get(x, y);
            let sr = field.solid_angle_sr(x, y);
            s += field.norm().of([sr * p[0] as f64, sr * p[1] as f64, sr * p[2] as f64]) * n.dot(d).max(0.0);
        }
    }
    s
}

#[test]
fn exact_irradiance_is_the_per_pixel_sum() {
    let Some(mut map) = common::load_hdri("rooitou_park_1k.hdr") else { return };
    for rotation in [0.0, 37.0] {
        map.world_from_env = WorldFromEnv::new(envquad::sphere::UpAxis::Y, rotation);
        let field = PixelField::new(&map, Norm::Luminance);
        for n in spherical_fibonacci(24) {
            let (fast, slow) = (exact_irradiance(&field, n), brute_irradiance(&field, n));
            assert!((fast - slow).abs() <= 1e-11 * slow.max(1e-300), "{n:?}: {fast} vs {slow}");
        }
    }
}

#[test]
fn exact_irradiance_on_a_cube_map_is_the_per_pixel_sum() {
    let Some(map) = common::load_hdri("potsdamer_platz_1k.hdr") else { return };
    let cube = envquad::envmap::convert(&map, envquad::envmap::Projection::CubeStrip, 48).unwrap();
    let field = PixelField::new(&cube, Norm::Luminance);
    for n in spherical_fibonacci(12) {
        let (fast, slow) = (exact_irradiance(&field, n), brute_irradiance(&field, n));
        assert!((fast - slow).abs() <= 1e-11 * slow, "{n:?}: {fast} vs {slow}");
    }
}

#[test]
fn constant_map_has_irradiance_pi_l() {
    let map = common::synthetic(512, |_| [2.0, 2.0, 2.0]);
    let field = PixelField::new(&map, Norm::Luminance);
    for n in spherical_fibonacci(16) {
        let e = exact_irradiance(&field, n);
        // Pixel-centre quadrature of the clamped cosine: error of order a pixel (π/256).
        assert!((e / (2.0 * std::f64::consts::PI) - 1.0).abs() < 2e-3, "{n:?}: {e}");
    }
}

#[test]
fn metrics_of_real_rules() {
    let Some(map) = common::load_hdri("st_fagans_interior_1k.hdr") else { return };
    let opts = EvalOptions { normals: 1024, ..Default::default() };
    let mut last_rms = f64::INFINITY;
    for n in [16, 64, 256] {
        let p = BuildParams { n, ..Default::default() };
        let set = build(&map, &p, None).unwrap().rules;
        let e = evaluate(&map, &set, &opts).unwrap();
        let r = &e.rules[0];
        assert_eq!(r.n, n);
        assert!(r.sum_rel_error < 1e-9, "{}", r.sum_rel_error);
        // The stored weights are the Voronoi integrals, and the relaxation converged.
        assert!(r.voronoi_weight_deviation.unwrap() < 1e-9, "{:?}", r.voronoi_weight_deviation);
        assert!(r.max_decentration_deg.unwrap() <= p.threshold_rad().to_degrees() * (1.0 + 1e-9));
        assert!((r.max_weight - set.stats["max_weight"].as_f64().unwrap()).abs() < 1e-12 * r.max_weight);
        assert!(r.irradiance_rms_rel_error < last_rms, "irradiance error must fall with N");
        assert!(r.irradiance_max_rel_error >= r.irradiance_rms_rel_error);
        last_rms = r.irradiance_rms_rel_error;
    }
    assert!(last_rms < 0.01, "N = 256: RMS irradiance error {last_rms}");
    // A median-cut rule: same sums, but its regions are not Voronoi cells.
    let set = build(&map, &BuildParams { method: Method::MedianCut, n: 64, ..Default::default() }, None).unwrap().rules;
    let r = &evaluate(&map, &set, &opts).unwrap().rules[0];
    assert!(r.sum_rel_error < 1e-9);
    assert!(r.voronoi_weight_deviation.unwrap() > 0.05, "{:?}", r.voronoi_weight_deviation);
}

#[test]
fn interleaved_rules_report_each_rule_and_the_composite() {
    let map = common::synthetic(128, |d| { let l = 1.0 + 4.0 * d.y.max(0.0) as f32; [l, l, l] });
    let p = BuildParams { method: Method::Interleaved, n: 8, m: 3, ..Default::default() };
    let set = build(&map, &p, None).unwrap().rules;
    let e = evaluate(&map, &set, &EvalOptions { normals: 256, ..Default::default() }).unwrap();
    let labels: Vec<&str> = e.rules.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(labels, ["rule 0", "rule 1", "rule 2", "composite"]);
    assert_eq!(e.rules[3].n, 24);
    for r in &e.rules {
        assert!(r.sum_rel_error < 1e-9);
    }
    // The composite's weights are its own Voronoi integrals.
    assert!(e.rules[3].voronoi_weight_deviation.unwrap() < 1e-9);
}

#[test]
fn a_different_map_is_refused() {
    let map = common::synthetic(64, |_| [1.0, 1.0, 1.0]);
    let set = build(&map, &BuildParams { n: 4, ..Default::default() }, None).unwrap().rules;
    let other = common::synthetic(128, |_| [1.0, 1.0, 1.0]);
    let e = evaluate(&other, &set, &EvalOptions::default()).unwrap_err().to_string();
    assert!(e.contains("built for a 64×32 latlong map"), "{e}");
    let mut rotated = map.clone();
    rotated.world_from_env = WorldFromEnv::new(envquad::sphere::UpAxis::Y, 90.0);
    let e = evaluate(&rotated, &set, &EvalOptions::default()).unwrap_err().to_string();
    assert!(e.contains("--rotate"), "{e}");
}
