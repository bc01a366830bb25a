//! Budgeted rules (`construct::budget`): K lights plus the exact residual. Σ lights +
//! residual = ∫ L dω, the residual map plus the lights' pixels is the map, the SH projection
//! against analytic maps and a brute-force oracle, non-negative windowed irradiance, the
//! rule file's residual.

mod common;

use envquad::construct::budget::{build_budget, BudgetParams};
use envquad::envmap::{EnvMap, LoadOptions};
use envquad::rule::{rule_from_json, rule_to_json, ResidualKind};
use envquad::sphere::sh2::{basis, irradiance, COSINE_LOBE, IRRADIANCE_WINDOW, Y0};
use envquad::sphere::{spherical_fibonacci, Vec3};
use std::path::Path;

const SUN: [f32; 3] = [5000.0, 4500.0, 4000.0];

fn sky_and_sun(width: usize, sun: Vec3) -> EnvMap {
    let cos_r = 2.0f64.to_radians().cos();
    common::synthetic(width, |d| if d.dot(sun) >= cos_r { SUN } else { let s = (0.5 + 0.5 * d.y) as f32; [0.3 * s + 0.05, 0.4 * s + 0.05, 0.8 * s + 0.1] })
}

fn params(k: usize) -> BudgetParams {
    BudgetParams { k, ..Default::default() }
}

/// Σ lights + residual = ∫ L dω per channel (1e-9 relative), and the residual map plus the
/// lights' pixels gives back the map pixel for pixel.
fn check_partition(map: &EnvMap, k: usize) {
    let out = build_budget(map, &params(k)).unwrap();
    let set = &out.rules;
    let res = set.residual.as_ref().unwrap();
    let t = map.total_rgb();
    let l = set.rules[0].total_rgb();
    for c in 0..3 {
        assert!((l[c] + res.total_rgb[c] - t[c]).abs() <= 1e-9 * t[c], "K={k}: {l:?} + {:?} vs {t:?}", res.total_rgb);
        assert!((res.sh2_total_rgb()[c] - res.total_rgb[c]).abs() <= 1e-12 * t[c], "DC × √(4π) {:?} vs {:?}", res.sh2_total_rgb(), res.total_rgb);
    }
    assert!(set.rules[0].lights.len() <= k);
    let w = map.width();
    let mut back = out.residual_map.image.data.clone();
    let mut owned = vec![false; back.len()];
    for light in &set.rules[0].lights {
        let mut e = [0.0f64; 3];
        for &[y, x0, x1] in light.emitter_px.as_ref().unwrap() {
            for x in x0..x1 {
                let i = y as usize * w + x as usize;
                assert!(!owned[i], "pixel {i} owned twice");
                owned[i] = true;
                assert_eq!(back[i], [0.0; 3], "a light's pixel is left in the residual map");
                back[i] = map.image.data[i];
                let a = map.pixel_solid_angle_sr(x as usize, y as usize);
                for c in 0..3 {
                    e[c] += a * map.image.data[i][c] as f64;
                }
            }
        }
        for c in 0..3 {
            assert!((e[c] - light.weight_rgb[c]).abs() <= 1e-12 * t[c], "weight {:?} vs its pixels {e:?}", light.weight_rgb);
        }
    }
    assert!(back == map.image.data, "residual map + lights' pixels differs from the map");
}

#[test]
fn lights_and_residual_partition_the_map() {
    let map = sky_and_sun(128, Vec3::new(0.3, 0.6, -0.5).normalized());
    for k in [1, 2, 4, 8, 16] {
        check_partition(&map, k);
    }
    check_partition(&common::synthetic(64, |_| [1.0, 0.5, 0.25]), 3);
}

/// K = 1 on a sky with a disc sun: the light is the sun (its exact energy), the residual the sky.
#[test]
fn one_light_is_the_sun() {
    let sun = Vec3::new(0.3, 0.6, -0.5).normalized();
    let map = sky_and_sun(256, sun);
    let out = build_budget(&map, &params(1)).unwrap();
    let lights = &out.rules.rules[0].lights;
    assert_eq!(lights.len(), 1);
    assert!(lights[0].direction.dot(sun) > 0.9999, "{:?}", lights[0].direction);
    let cos_r = 2.0f64.to_radians().cos();
    let sky_max = out.residual_map.image.data.iter().map(|p| p[0]).fold(0.0f32, f32::max);
    assert!(sky_max < 1.0, "sun pixels left in the residual: max {sky_max}");
    let mut disc = [0.0f64; 3];
    for y in 0..map.height() {
        for x in 0..map.width() {
            if map.pixel_direction(x, y).unwrap().dot(sun) >= cos_r {
                for c in 0..3 {
                    disc[c] += map.pixel_solid_angle_sr(x, y) * SUN[c] as f64;
                }
            }
        }
    }
    for c in 0..3 {
        assert!((lights[0].weight_rgb[c] - disc[c]).abs() < 1e-9 * disc[c], "{:?} vs {disc:?}", lights[0].weight_rgb);
    }
}

/// SH of analytic maps: a constant L₀ has c₀ = √(4π) L₀ and nothing else; L = max(0, ω·a)
/// has c_lm = Â_l Y_lm(a) (Funk–Hecke); L = 1 + ω·a gives the irradiance π + (2π/3) w₁ n·a.
#[test]
fn sh_projection_of_analytic_maps() {
    // One lit pixel, taken by the light: the residual is black.
    let mut one = common::synthetic(64, |_| [0.0; 3]);
    one.image.data[100] = [1.0; 3];
    let cst = build_budget(&one, &params(1)).unwrap();
    assert_eq!(cst.rules.residual.as_ref().unwrap().total_rgb, [0.0; 3]);
    let map = common::synthetic(512, |_| [2.0; 3]);
    let (t, c) = envquad::construct::budget::residual::project_sh2(&map);
    assert!((t[0] - 8.0 * std::f64::consts::PI).abs() < 1e-9, "{t:?}");
    assert!((c[0][0] - 2.0 * (4.0 * std::f64::consts::PI).sqrt()).abs() < 1e-9);
    for (i, ci) in c.iter().enumerate().skip(1) {
        // The midpoint rule within each pixel: O(1/H²), at most 1.3e-5 of c₀ at H = 256.
        assert!(ci[0].abs() < 3e-5 * c[0][0], "constant map: c{i} = {}", ci[0]);
    }
    let a = Vec3::new(0.48, 0.6, -0.64).normalized();
    let lobe = common::synthetic(1024, |d| [d.dot(a).max(0.0) as f32; 3]);
    let (_, c) = envquad::construct::budget::residual::project_sh2(&lobe);
    let y = basis(a);
    for i in 0..9 {
        let band = if i == 0 { 0 } else if i < 4 { 1 } else { 2 };
        let want = COSINE_LOBE[band] * y[i];
        assert!((c[i][0] - want).abs() < 2e-4, "lobe: c{i} = {} vs {want}", c[i][0]);
    }
    let linear = common::synthetic(512, |d| [(1.0 + d.dot(a)) as f32; 3]);
    let (_, c) = envquad::construct::budget::residual::project_sh2(&linear);
    for n in spherical_fibonacci(200) {
        let e = irradiance(&c, IRRADIANCE_WINDOW, n)[0];
        let want = std::f64::consts::PI + 2.0 * std::f64::consts::PI / 3.0 * IRRADIANCE_WINDOW[1] * n.dot(a);
        assert!((e - want).abs() < 1e-4, "n {n:?}: {e} vs {want}");
    }
}

/// The projection equals a brute-force per-pixel sum of L Y dω.
#[test]
fn sh_projection_matches_brute_force() {
    let map = sky_and_sun(128, Vec3::new(-0.2, 0.3, 0.9).normalized());
    let (_, c) = envquad::construct::budget::residual::project_sh2(&map);
    let mut o = [[0.0f64; 3]; 9];
    for y in 0..map.height() {
        for x in 0..map.width() {
            let (d, a, p) = (map.pixel_direction(x, y).unwrap(), map.pixel_solid_angle_sr(x, y), map.image.get(x, y));
            for (i, yi) in basis(d).into_iter().enumerate() {
                for k in 0..3 {
                    o[i][k] += p[k] as f64 * yi * a;
                }
            }
        }
    }
    for i in 0..9 {
        for k in 0..3 {
            assert!((c[i][k] - o[i][k]).abs() <= 1e-9 * o[0][k], "c{i}[{k}] {} vs {}", c[i][k], o[i][k]);
        }
    }
    assert!((c[0][0] / Y0 - map.total_rgb()[0]).abs() < 1e-9 * map.total_rgb()[0]);
}

/// The windowed irradiance of every residual is ≥ 0 on 20 000 directions; unwindowed, the
/// sun map's own SH (K = 0 would be it) dips below 0 behind the sun.
#[test]
fn windowed_residual_irradiance_is_never_negative() {
    let map = sky_and_sun(256, Vec3::new(0.3, 0.6, -0.5).normalized());
    let (_, whole) = envquad::construct::budget::residual::project_sh2(&map);
    let dirs = spherical_fibonacci(20_000);
    let raw_min = dirs.iter().map(|&n| irradiance(&whole, [1.0; 3], n)[0]).fold(f64::INFINITY, f64::min);
    assert!(raw_min < 0.0, "the unwindowed SH of a sun map should ring below 0: {raw_min}");
    let win_min = dirs.iter().map(|&n| irradiance(&whole, IRRADIANCE_WINDOW, n)[0]).fold(f64::INFINITY, f64::min);
    assert!(win_min >= 0.0, "windowed: {win_min}");
    for k in [1, 4, 16] {
        let out = build_budget(&map, &params(k)).unwrap();
        let r = out.rules.residual.unwrap();
        let m = dirs.iter().flat_map(|&n| irradiance(&r.sh2_rgb, r.window, n)).fold(f64::INFINITY, f64::min);
        assert!(m >= 0.0, "K={k}: {m}");
    }
    let Some(p) = envquad_testdata::shared_path("hdri/rooitou_park_1k.hdr") else { return };
    let real = envquad::envmap::load(&p, &LoadOptions::default()).unwrap();
    let (_, c) = envquad::construct::budget::residual::project_sh2(&real);
    let m = dirs.iter().flat_map(|&n| irradiance(&c, IRRADIANCE_WINDOW, n)).fold(f64::INFINITY, f64::min);
    assert!(m >= 0.0, "rooitou_park windowed: {m}");
    for k in [1, 8] {
        check_partition(&real, k);
    }
}

/// The rule file keeps the residual (version 2); a version-1 file with one, a residual whose
/// SH do not carry its total, and a Σ that misses it are refused.
#[test]
fn rule_file_round_trips_the_residual() {
    let map = sky_and_sun(64, Vec3::new(0.3, 0.6, -0.5).normalized());
    let mut set = build_budget(&map, &params(3)).unwrap().rules;
    set.residual.as_mut().unwrap().kind = ResidualKind::Map;
    set.residual.as_mut().unwrap().map_file = Some("r.residual.exr".into());
    let text = rule_to_json(&set);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["version"], 2);
    let back = rule_from_json(&text, Path::new("r.json")).unwrap();
    assert_eq!(back, set);
    let spoil = |f: &dyn Fn(&mut serde_json::Value), want: &str| {
        let mut w = v.clone();
        f(&mut w);
        let e = rule_from_json(&w.to_string(), Path::new("r.json")).unwrap_err().to_string();
        assert!(e.contains(want), "expected '{want}' in '{e}'");
    };
    spoil(&|w| w["version"] = 1.into(), "'residual' needs version 2");
    spoil(&|w| w["residual"]["total"][0] = (w["residual"]["total"][0].as_f64().unwrap() * 1.01).into(), "differs from residual.total");
    spoil(&|w| w["residual"]["kind"] = "sh9".into(), "residual.kind: \"sh9\" is not one of sh2, map, none");
    spoil(&|w| { w["residual"].as_object_mut().unwrap().remove("map"); }, "kind 'map' needs 'map'");
    spoil(&|w| w["residual"]["sh2"]["window"] = serde_json::json!([0.9, 0.8, 0.7]), "w0 = 1");
    spoil(&|w| { w.as_object_mut().unwrap().remove("residual"); }, "differs from 'total'");
}

#[test]
fn bad_budgets_are_refused() {
    let map = sky_and_sun(32, Vec3::Y);
    let e = build_budget(&map, &params(0)).unwrap_err().to_string();
    assert!(e.contains("K must be at least 1"), "{e}");
    let e = build_budget(&map, &BudgetParams { cells_per_light: Some(0), ..params(2) }).unwrap_err().to_string();
    assert!(e.contains("cells per light"), "{e}");
    let e = build_budget(&common::synthetic(32, |_| [0.0; 3]), &params(2)).unwrap_err().to_string();
    assert!(e.contains("black"), "{e}");
}

/// An export's rotation turns the residual's SH with the lights: the rotated SH at the
/// rotated normal equal the rule's at the normal.
#[test]
fn export_rotation_turns_the_residual() {
    use envquad::export::{select_lights, RuleChoice};
    use envquad::sphere::{UpAxis, WorldFromEnv};
    let map = sky_and_sun(64, Vec3::new(0.3, 0.6, -0.5).normalized());
    let set = build_budget(&map, &params(2)).unwrap().rules;
    let r = set.residual.as_ref().unwrap();
    for w in [WorldFromEnv::new(UpAxis::Y, 90.0), WorldFromEnv::new(UpAxis::Z, 33.0)] {
        let sel = select_lights(&set, RuleChoice::Default, &w).unwrap();
        let rr = sel.residual.as_ref().unwrap();
        for n in spherical_fibonacci(64) {
            let (a, b) = (irradiance(&r.sh2_rgb, r.window, n), irradiance(&rr.sh2_rgb, rr.window, w.apply(n)));
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() < 1e-12 * r.total_rgb[c], "{a:?} vs {b:?}");
            }
        }
        assert!((sel.lights[0].direction - w.apply(set.rules[0].lights[0].direction)).length() < 1e-12);
    }
}

/// `eval` of a budgeted rule counts its kept residual: ΣB with the residual is the map's
/// total, and the irradiance of lights + windowed SH is far closer to the exact one than the
/// lights' alone; with the residual left out (`none`) the lights are measured alone.
#[test]
fn eval_counts_the_kept_residual() {
    let map = sky_and_sun(128, Vec3::new(0.3, 0.6, -0.5).normalized());
    let kept = build_budget(&map, &BudgetParams { residual: ResidualKind::Sh2, ..params(2) }).unwrap().rules;
    let dropped = build_budget(&map, &BudgetParams { residual: ResidualKind::None, ..params(2) }).unwrap().rules;
    let opts = envquad::eval::EvalOptions { normals: 512, ..Default::default() };
    let k = &envquad::eval::evaluate(&map, &kept, &opts).unwrap().rules[0];
    let d = &envquad::eval::evaluate(&map, &dropped, &opts).unwrap().rules[0];
    assert!(k.sum_rel_error < 1e-9, "with the residual: {k:?}");
    assert!(d.sum_rel_error > 0.05, "lights alone: {d:?}");
    assert!(k.irradiance_rms_rel_error < 0.5 * d.irradiance_rms_rel_error, "{} against {}", k.irradiance_rms_rel_error, d.irradiance_rms_rel_error);
}

/// Brute force: each pixel to the site of largest `x · s`, the lowest index on a tie.
fn nearest_site_oracle(map: &EnvMap, sites: &[Vec3]) -> Vec<u32> {
    let mut out = vec![envquad::construct::partition::NO_OWNER; map.width() * map.height()];
    for y in 0..map.height() {
        for x in 0..map.width() {
            let Some(d) = map.pixel_direction(x, y) else { continue };
            let (mut best, mut best_dot) = (0usize, f64::NEG_INFINITY);
            for (i, s) in sites.iter().enumerate() {
                if d.dot(*s) > best_dot {
                    (best, best_dot) = (i, d.dot(*s));
                }
            }
            out[y * map.width() + x] = best as u32;
        }
    }
    out
}

/// The budget's Voronoi cells (block-pruned nearest site) give every pixel the brute-force
/// owner: lat-long maps of odd and tiny sizes, a rotated map (Z up, turned 37°), a cube
/// strip, with 1 to 64 sites, among them two sites a pixel apart and an exact tie.
#[test]
fn voronoi_owners_match_brute_force() {
    use envquad::construct::budget::cells::voronoi_owners;
    use envquad::envmap::Projection;
    use envquad::sphere::{UpAxis, WorldFromEnv};
    use envquad::image::RgbImage;
    let mut maps: Vec<EnvMap> = [(3, 2), (17, 9), (64, 32), (250, 125), (512, 256)].iter().map(|&(w, h)| EnvMap::new(RgbImage::from_data(w, h, vec![[1.0; 3]; w * h]), Projection::LatLong)).collect();
    let mut turned = EnvMap::new(RgbImage::from_data(200, 100, vec![[1.0; 3]; 200 * 100]), Projection::LatLong);
    turned.world_from_env = WorldFromEnv::new(UpAxis::Z, 37.0);
    maps.push(turned);
    maps.push(EnvMap::new(RgbImage::from_data(40, 240, vec![[1.0; 3]; 40 * 240]), Projection::CubeStrip));
    for map in &maps {
        for n in [1usize, 2, 7, 16, 64] {
            let mut sites = spherical_fibonacci(n);
            if n >= 7 {
                // A near-duplicate (a third of a pixel apart on the 512-wide map) and an exact duplicate.
                let d = sites[3];
                sites[4] = (d + Vec3::new(0.0, 0.004, 0.0)).normalized();
                sites[5] = sites[2];
            }
            let got = voronoi_owners(map, &sites);
            let want = nearest_site_oracle(map, &sites);
            let differ = got.iter().zip(&want).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "{}x{} {:?}, {n} sites: {differ} pixels differ", map.width(), map.height(), map.projection);
        }
    }
}

/// The same budget whatever the threads (the parallel bands are summed in a fixed order).
#[test]
fn budget_does_not_depend_on_threads() {
    let map = sky_and_sun(256, Vec3::new(0.3, 0.6, -0.74).normalized());
    for k in [1, 4, 16] {
        let one = build_budget(&map, &BudgetParams { k, threads: Some(1), ..Default::default() }).unwrap();
        let two = build_budget(&map, &BudgetParams { k, threads: Some(2), ..Default::default() }).unwrap();
        let three = build_budget(&map, &BudgetParams { k, threads: Some(3), ..Default::default() }).unwrap();
        for other in [&two, &three] {
            assert_eq!(one.rules.rules, other.rules.rules, "K = {k}");
            assert_eq!(one.rules.residual, other.rules.residual, "K = {k}");
        }
    }
}
