//! The region-splitting peers (median cut, variance minimization): exact region integrals
//! against a brute-force sum, a partition of the image, equal-energy cuts, any N, the
//! poster's two-source example, determinism and clear errors.

mod common;

use envquad::construct::{build, BuildParams, Method};
use envquad::envmap::{EnvMap, Projection};
use envquad::image::RgbImage;
use envquad::rule::RuleSet;
use envquad::sphere::{angle_between, direction_from_uv, Vec3};

fn params(method: Method, n: usize) -> BuildParams {
    BuildParams { method, n, ..Default::default() }
}

/// The rectangles recorded in the rule, `(width, height, [x0, y0, x1, y1] per light)`.
fn rects(set: &RuleSet) -> (usize, usize, Vec<[usize; 4]>) {
    let r = &set.method["regions_px"];
    let w = r["width"].as_u64().unwrap() as usize;
    let h = r["height"].as_u64().unwrap() as usize;
    let rects = r["rects"].as_array().unwrap().iter().map(|a| {
        let v: Vec<usize> = a.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as usize).collect();
        [v[0], v[1], v[2], v[3]]
    });
    (w, h, rects.collect())
}

fn luminance(rgb: [f64; 3]) -> f64 {
    0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]
}

/// Brute force over a rectangle: `(Σ L dω, Σ ‖L‖ dω d)` with the canonical pixel geometry.
fn brute_force(map: &EnvMap, r: [usize; 4]) -> ([f64; 3], Vec3) {
    let (w, h) = (map.width(), map.height());
    let mut e = [0.0; 3];
    let mut c = Vec3::ZERO;
    for y in r[1]..r[3] {
        let sr = envquad::envmap::latlong_row_solid_angle(w, h, y);
        for x in r[0]..r[2] {
            let p = map.image.get(x, y);
            let pe = [sr * p[0] as f64, sr * p[1] as f64, sr * p[2] as f64];
            for k in 0..3 {
                e[k] += pe[k];
            }
            c += direction_from_uv((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64) * luminance(pe);
        }
    }
    (e, c)
}

/// Regions tile the image exactly once; each light holds its rectangle's brute-force
/// integral and sits at its energy centroid.
fn check_exact_partition(map: &EnvMap, set: &RuleSet) {
    let (w, h, rs) = rects(set);
    assert_eq!((w, h), (map.width(), map.height()));
    let lights = &set.rules[0].lights;
    assert_eq!(rs.len(), lights.len());
    let mut cover = vec![0u8; w * h];
    for r in &rs {
        assert!(r[0] < r[2] && r[1] < r[3] && r[2] <= w && r[3] <= h, "{r:?}");
        for y in r[1]..r[3] {
            for x in r[0]..r[2] {
                cover[y * w + x] += 1;
            }
        }
    }
    assert!(cover.iter().all(|&c| c == 1), "rectangles overlap or leave gaps");
    let total = envquad::envmap::stats(map).total_rgb;
    let sum = set.rules[0].total_rgb();
    for c in 0..3 {
        assert!((sum[c] - total[c]).abs() <= 1e-10 * total[c], "Σ B {sum:?} vs total {total:?}");
    }
    for (l, r) in lights.iter().zip(&rs) {
        let (e, c) = brute_force(map, *r);
        for k in 0..3 {
            assert!((l.weight_rgb[k] - e[k]).abs() <= 1e-9 * e[k].max(1e-300), "{r:?}: {:?} vs {e:?}", l.weight_rgb);
        }
        assert!(luminance(e) > 0.0, "empty light at {r:?}");
        let c = c.normalized();
        assert!(angle_between(l.direction, c) < 1e-9, "{r:?}: light not at the energy centroid");
    }
}

#[test]
fn regions_are_an_exact_partition_on_real_maps() {
    for name in ["rooitou_park_1k.hdr", "st_fagans_interior_1k.hdr"] {
        let Some(map) = common::load_hdri(name) else { return };
        for method in [Method::MedianCut, Method::VarianceMin] {
            for n in [1, 7, 64, 300] {
                let set = build(&map, &params(method, n), None).unwrap().rules;
                assert_eq!(set.rules[0].lights.len(), n, "{name} {method:?}");
                check_exact_partition(&map, &set);
            }
        }
    }
}

#[test]
fn median_cut_cuts_the_longer_side_into_equal_energies() {
    // Constant map 64×32: the whole image is 2π wide at the equator and π high, so the
    // first cut is vertical, through the middle.
    let map = common::synthetic(64, |_| [1.0, 1.0, 1.0]);
    let set = build(&map, &params(Method::MedianCut, 2), None).unwrap().rules;
    let (_, _, rs) = rects(&set);
    assert_eq!(rs, vec![[0, 0, 32, 32], [32, 0, 64, 32]]);
    // With four lights every light holds a quarter to within the energy of a pixel row.
    let set = build(&map, &params(Method::MedianCut, 4), None).unwrap().rules;
    let w: Vec<f64> = set.rules[0].lights.iter().map(|l| luminance(l.weight_rgb)).collect();
    let quarter = std::f64::consts::PI; // 4π / 4
    for x in &w {
        assert!((x - quarter).abs() < 0.05 * quarter, "{w:?}");
    }
    check_exact_partition(&map, &set);
}

#[test]
fn median_cut_accounts_for_solid_angle() {
    // Constant radiance: rows near the poles carry less energy per pixel. Equal-energy cuts
    // give 16 lights of equal energy to within the granularity of whole rows and columns
    // (< 5% here); cuts that ignored the solid angle would split a hemisphere at θ = 45°
    // into parts of 29% and 71% of its energy.
    let map = common::synthetic(256, |_| [1.0, 1.0, 1.0]);
    let set = build(&map, &params(Method::MedianCut, 16), None).unwrap().rules;
    let total: f64 = set.rules[0].lights.iter().map(|l| luminance(l.weight_rgb)).sum();
    for l in &set.rules[0].lights {
        let x = luminance(l.weight_rgb);
        assert!((x - total / 16.0).abs() < 0.05 * total / 16.0, "{x} vs {}", total / 16.0);
    }
}

/// Black except two 3×3 sources on the equator, `a` ten times brighter than `b`.
fn two_sources() -> (EnvMap, Vec3, Vec3) {
    let (w, h) = (128, 64);
    let mut img = RgbImage::new(w, h);
    let (ya, xa, xb) = (32, 40, 72);
    for dy in 0..3 {
        for dx in 0..3 {
            *img.get_mut(xa - 1 + dx, ya - 1 + dy) = [10.0, 10.0, 10.0];
            *img.get_mut(xb - 1 + dx, ya - 1 + dy) = [1.0, 1.0, 1.0];
        }
    }
    let c = |x: usize, y: usize| direction_from_uv((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
    (EnvMap::new(img, Projection::LatLong), c(xa, ya), c(xb, ya))
}

#[test]
fn variance_minimization_gives_each_source_its_own_light() {
    // Viriyothai & Debevec's Figure 2: median cut cuts through the brighter source, variance
    // minimization separates the two sources.
    let (map, a, b) = two_sources();
    let vm = build(&map, &params(Method::VarianceMin, 2), None).unwrap().rules;
    let d: Vec<Vec3> = vm.rules[0].lights.iter().map(|l| l.direction).collect();
    let near = |p: Vec3| d.iter().map(|&q| angle_between(p, q)).fold(f64::INFINITY, f64::min);
    let px = std::f64::consts::PI / 64.0;
    assert!(near(a) < 0.5 * px && near(b) < 0.5 * px, "VM lights {d:?} not on the sources");
    let mc = build(&map, &params(Method::MedianCut, 2), None).unwrap().rules;
    let d: Vec<Vec3> = mc.rules[0].lights.iter().map(|l| l.direction).collect();
    let near = |p: Vec3| d.iter().map(|&q| angle_between(p, q)).fold(f64::INFINITY, f64::min);
    assert!(near(b) > 5.0 * px, "median cut was expected to cut through the bright source");
    check_exact_partition(&map, &vm);
    check_exact_partition(&map, &mc);
}

#[test]
fn every_n_up_to_the_lit_pixels_and_a_clear_error_beyond() {
    let (map, _, _) = two_sources();
    for method in [Method::MedianCut, Method::VarianceMin] {
        let set = build(&map, &params(method, 18), None).unwrap().rules;
        assert_eq!(set.rules[0].lights.len(), 18);
        check_exact_partition(&map, &set);
        let e = build(&map, &params(method, 19), None).unwrap_err().to_string();
        assert!(e.contains("larger than the number of lit pixels (18)"), "{e}");
        let black = EnvMap::new(RgbImage::new(16, 8), Projection::LatLong);
        let e = build(&black, &params(method, 1), None).unwrap_err().to_string();
        assert!(e.contains("black"), "{e}");
    }
}

#[test]
fn one_pixel_map_puts_the_light_at_the_pixel_centre() {
    let Some(dir) = common::shared_data() else { return };
    let img = envquad::io::read_image(&dir.join("hdri/spot1Lux.hdr"), &Default::default()).unwrap().image;
    let map = EnvMap::new(img, Projection::LatLong);
    let s = envquad::envmap::stats(&map);
    for method in [Method::MedianCut, Method::VarianceMin] {
        let set = build(&map, &params(method, 1), None).unwrap().rules;
        let l = &set.rules[0].lights[0];
        assert!(angle_between(l.direction, s.brightest_direction) < 1e-9);
        for c in 0..3 {
            assert!((l.weight_rgb[c] - s.total_rgb[c]).abs() <= 1e-12 * s.total_rgb[c]);
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let Some(map) = common::load_hdri("kiara_1_dawn_1k.hdr") else { return };
    for method in [Method::MedianCut, Method::VarianceMin] {
        let one = build(&map, &BuildParams { threads: Some(1), ..params(method, 100) }, None).unwrap().rules;
        let two = build(&map, &BuildParams { threads: Some(2), ..params(method, 100) }, None).unwrap().rules;
        assert_eq!(one.rules, two.rules, "{method:?}");
    }
}

#[test]
fn other_projections_are_resampled_to_latlong() {
    let Some(map) = common::load_hdri("potsdamer_platz_1k.hdr") else { return };
    let cube = envquad::envmap::convert(&map, Projection::CubeStrip, 128).unwrap();
    let set = build(&cube, &params(Method::MedianCut, 32), None).unwrap().rules;
    assert_eq!(set.source.projection, Projection::CubeStrip.name());
    let [w, h] = [set.stats["resampled_to_latlong"][0].as_u64().unwrap(), set.stats["resampled_to_latlong"][1].as_u64().unwrap()];
    assert_eq!(w, 2 * h);
    assert!(((w * h) as f64 / (128.0 * 768.0) - 1.0).abs() < 0.05);
    let total = envquad::envmap::stats(&cube).total_rgb;
    let sum = set.rules[0].total_rgb();
    for c in 0..3 {
        assert!((sum[c] / total[c] - 1.0).abs() < 2e-3, "{sum:?} vs {total:?}");
    }
}

/// A peer's `method` carries only what applies to it (docs/FORMAT.md): no θ_T, seed,
/// iterations, steering or schedule (`"schedule": "fixed"` was written for every peer);
/// the incremental scheme keeps its steering and schedule, Lloyd has neither.
#[test]
fn method_records_only_the_parameters_that_apply() {
    let map = common::synthetic(64, |d| if d.y > 0.9 { [20.0, 18.0, 15.0] } else { [0.2, 0.3, 0.5] });
    for method in [Method::MedianCut, Method::VarianceMin] {
        let set = build(&map, &params(method, 8), None).unwrap().rules;
        let keys: Vec<&str> = set.method.keys().map(String::as_str).collect();
        for absent in ["threshold_deg", "seed", "max_iterations", "steering", "schedule"] {
            assert!(!keys.contains(&absent), "{method:?}: method has {absent}: {keys:?}");
        }
        assert_eq!(set.method["n"], 8);
        assert!(keys.contains(&"regions_px") && keys.contains(&"norm"), "{keys:?}");
    }
    let inc = build(&map, &params(Method::Incremental, 8), None).unwrap().rules;
    assert_eq!((inc.method["steering"].as_str(), inc.method["schedule"].as_str()), (Some("auto"), Some("fixed")));
    let lloyd = build(&map, &params(Method::Lloyd, 8), None).unwrap().rules;
    assert!(!lloyd.method.contains_key("steering") && !lloyd.method.contains_key("schedule"), "{:?}", lloyd.method);
}
