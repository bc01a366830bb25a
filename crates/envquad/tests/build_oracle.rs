//! The fast cell integrals equal the brute-force per-pixel oracle, and Σ B equals the total.

mod common;

use envquad::construct::{build, BuildParams, Method, PixelField};
use envquad::sphere::Vec3;

fn check_against_oracle(map: &envquad::envmap::EnvMap, params: &BuildParams) {
    let out = build(map, params, None).expect("build succeeds");
    let field = PixelField::new(map, params.norm);
    let total = map.total_rgb();
    let mut rules: Vec<&envquad::rule::Rule> = out.rules.rules.iter().collect();
    if let Some(c) = &out.rules.composite {
        rules.push(c);
    }
    for rule in rules {
        let dirs: Vec<Vec3> = rule.lights.iter().map(|l| l.direction).collect();
        let (w, sa) = common::oracle_weights(&field, &dirs);
        let max_w = w.iter().map(|x| x[1]).fold(0.0, f64::max);
        for (i, l) in rule.lights.iter().enumerate() {
            for c in 0..3 {
                let err = (l.weight_rgb[c] - w[i][c]).abs();
                assert!(err <= 1e-5 * w[i][c].abs().max(1e-3 * max_w), "{}: light {i} channel {c}: fast {} oracle {}", map.source.file, l.weight_rgb[c], w[i][c]);
            }
            assert!((l.solid_angle_sr - sa[i]).abs() <= 1e-9, "light {i}: solid angle {} vs {}", l.solid_angle_sr, sa[i]);
        }
        let sum = rule.total_rgb();
        for c in 0..3 {
            assert!((sum[c] - total[c]).abs() <= 1e-9 * total[c], "{}: sum {} total {}", map.source.file, sum[c], total[c]);
        }
    }
}

#[test]
fn incremental_matches_oracle_on_shared_maps() {
    for name in ["rooitou_park_1k.hdr", "st_fagans_interior_1k.hdr", "forest_slope_1k.hdr", "studio_small_03_1k.hdr"] {
        let Some(map) = common::load_hdri(name) else { return };
        // N = 160: the first 80 directions are steered on halvings of the map
        // (`build::steering_levels`); the final weights must not notice.
        check_against_oracle(&map, &BuildParams { n: 160, ..Default::default() });
    }
}

#[test]
fn lloyd_and_interleaved_match_oracle() {
    let Some(map) = common::load_hdri("venice_sunset_1k.hdr") else { return };
    check_against_oracle(&map, &BuildParams { method: Method::Lloyd, n: 40, max_iterations: 30, ..Default::default() });
    check_against_oracle(&map, &BuildParams { method: Method::Interleaved, n: 16, m: 4, ..Default::default() });
}

#[test]
fn synthetic_map_with_rotation_matches_oracle() {
    let mut map = common::synthetic(256, |d| {
        let s = (d.dot(Vec3::new(0.3, 0.8, 0.52).normalized()) * 40.0 - 38.0).exp() as f32;
        [0.2 + s, 0.3 + 0.5 * s, 0.4 + d.y.max(0.0) as f32]
    });
    map.world_from_env = envquad::sphere::WorldFromEnv::new(envquad::sphere::UpAxis::Z, 33.0);
    check_against_oracle(&map, &BuildParams { n: 50, ..Default::default() });
}

#[test]
fn coarse_steering_on_a_1k_map_gives_exact_weights_and_an_equal_rule() {
    let Some(map) = common::load_hdri("st_fagans_interior_1k.hdr") else { return };
    let coarse = BuildParams { n: 128, steering: envquad::construct::Steering::Coarse, ..Default::default() };
    check_against_oracle(&map, &coarse);
    let ratio = |p: &BuildParams| build(&map, p, None).unwrap().rules.stats["max_weight_ratio"].as_f64().unwrap();
    let (rc, re) = (ratio(&coarse), ratio(&BuildParams { steering: envquad::construct::Steering::Exact, ..coarse.clone() }));
    eprintln!("st_fagans N = 128: max weight ratio coarse {rc}, exact {re}");
    assert!(rc <= 1.15 * re, "coarse steering {rc} against exact {re}");
}

#[test]
fn coarse_steering_on_a_large_map_still_gives_exact_weights() {
    // Above 4 Mi pixels the insertions relax on coarse cells; the final weights must still be
    // exact, and the rule about as good as with exact relaxation throughout.
    let w = 2912;
    assert!(w * w / 2 > envquad::construct::kollig_keller::incremental::COARSE_STEERING_MIN_PIXELS);
    let sun = Vec3::new(-0.4, 0.5, 0.77).normalized();
    let mut map = common::synthetic(w, |d| {
        let sky = 0.3 + 0.7 * d.y.max(0.0) as f32;
        if d.dot(sun) > 0.5f64.to_radians().cos() {
            [2e3, 1.9e3, 1.8e3]
        } else {
            [sky * 0.6, sky * 0.8, sky]
        }
    });
    map.source.file = "synthetic 2912x1456 with a 1° sun".into();
    check_against_oracle(&map, &BuildParams { n: 24, ..Default::default() });
    let coarse = BuildParams { n: 96, ..Default::default() };
    let ratio = |p: &BuildParams| {
        let out = build(&map, p, None).unwrap();
        assert_eq!(out.rules.stats["converged"], true);
        out.rules.stats["max_weight_ratio"].as_f64().unwrap()
    };
    let (rc, re) = (ratio(&coarse), ratio(&BuildParams { steering: envquad::construct::Steering::Exact, ..coarse.clone() }));
    eprintln!("max weight ratio at N = 96: coarse steering {rc}, exact {re}");
    assert!(rc < 3.0 && rc <= 1.5 * re, "max weight ratio: coarse steering {rc}, exact {re}");
}

#[test]
fn interleaved_composite_with_coinciding_sun_lights_matches_oracle() {
    // Each of the 16 rules relaxes a light onto rooitou_park's sun pixel centre, bit for bit;
    // in the composite those directions coincide. Ties go to the lower index, as in the
    // oracle: one of them takes the pixels, the others are empty (they each took all of
    // them before, Σ B̃ 1.27 × the total).
    let Some(map) = common::load_hdri("rooitou_park_1k.hdr") else { return };
    let p = BuildParams { method: Method::Interleaved, n: 64, m: 16, ..Default::default() };
    let out = build(&map, &p, None).unwrap();
    let comp = out.rules.composite.as_ref().unwrap();
    let dirs: Vec<[u64; 3]> = comp.lights.iter().map(|l| l.direction.to_array().map(f64::to_bits)).collect();
    let distinct: std::collections::HashSet<_> = dirs.iter().collect();
    assert!(distinct.len() < dirs.len(), "no coinciding directions: the case this test is for did not arise");
    check_against_oracle(&map, &p);
}
