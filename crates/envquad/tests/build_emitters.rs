//! Emitter separation and the balanced method: exact emitter lights, Σ B = ∫ L dω, the
//! single-pixel map, rotation, thread counts, equal energies on the shared maps.

mod common;

use envquad::construct::balanced::rule_pixel_owners;
use envquad::construct::emitters::{find_emitters, Separation};
use envquad::construct::{build, BuildParams, Method, Norm, PixelField};
use envquad::envmap::{EnvMap, Projection};
use envquad::image::RgbImage;
use envquad::rule::RuleSet;
use envquad::sphere::{angle_between, Vec3, WorldFromEnv, UpAxis};

const SUN: [f32; 3] = [5000.0, 4500.0, 4000.0];

/// A sky (smooth gradient) and a disc sun of radius 2° around `sun`.
fn sky_and_sun(width: usize, sun: Vec3) -> EnvMap {
    let cos_r = 2.0f64.to_radians().cos();
    common::synthetic(width, |d| if d.dot(sun) >= cos_r { SUN } else { let s = (0.5 + 0.5 * d.y) as f32; [0.3 * s + 0.05, 0.4 * s + 0.05, 0.8 * s + 0.1] })
}

fn balanced(n: usize) -> BuildParams {
    BuildParams { method: Method::Balanced, n, ..Default::default() }
}

fn check_sum(set: &RuleSet, map: &EnvMap) {
    let t = map.total_rgb();
    for r in set.rules.iter().chain(set.composite.iter()) {
        let s = r.total_rgb();
        for c in 0..3 {
            assert!((s[c] - t[c]).abs() <= 1e-10 * t[c], "Σ B {s:?} vs ∫ L dω {t:?}");
        }
    }
}

/// The disc sun is one emitter: its light sits at the disc's exact ‖L‖-weighted centroid
/// (brute force over the disc's pixels) and weighs exactly the disc's ∫ L dω.
#[test]
fn a_disc_sun_is_separated_exactly() {
    let sun = Vec3::new(0.3, 0.6, -0.5).normalized();
    let map = sky_and_sun(512, sun);
    let cos_r = 2.0f64.to_radians().cos();
    let (mut e, mut dir) = ([0.0f64; 3], Vec3::ZERO);
    for y in 0..map.height() {
        for x in 0..map.width() {
            let d = map.pixel_direction(x, y).unwrap();
            if d.dot(sun) >= cos_r {
                let a = map.pixel_solid_angle_sr(x, y);
                let pe = SUN.map(|c| a * c as f64);
                for c in 0..3 {
                    e[c] += pe[c];
                }
                dir += d * Norm::Luminance.of(pe);
            }
        }
    }
    let dir = dir.normalized();
    // At N = 64 the disc holds so many shares that an equal-energy rule spreads lights over
    // it (its radius times √shares is above half a cell's radius); a budget still takes it.
    let at_64 = |s| find_emitters(&map, 64, Norm::Luminance, s).len();
    assert_eq!((at_64(Separation::EqualEnergy), at_64(Separation::Budget)), (0, 1));
    for n in [8, 32] {
        let ems = find_emitters(&map, n, Norm::Luminance, Separation::EqualEnergy);
        assert_eq!(ems.len(), 1, "N = {n}: {} emitters", ems.len());
        let out = build(&map, &balanced(n), None).unwrap();
        let l = &out.rules.rules[0].lights[0];
        assert!(l.emitter_px.is_some());
        assert!(angle_between(l.direction, dir) < 1e-12, "N = {n}: centroid off by {} rad", angle_between(l.direction, dir));
        for c in 0..3 {
            assert!((l.weight_rgb[c] - e[c]).abs() <= 1e-12 * e[c], "N = {n}: weight {:?} vs {e:?}", l.weight_rgb);
        }
        check_sum(&out.rules, &map);
        // The remaining cells have equal energies.
        let rest: Vec<f64> = out.rules.rules[0].lights[1..].iter().map(|l| Norm::Luminance.of(l.weight_rgb)).collect();
        let mean = rest.iter().sum::<f64>() / rest.len() as f64;
        for w in &rest {
            assert!((w - mean).abs() <= 0.006 * mean, "N = {n}: {w} vs mean {mean}");
        }
        // The recorded partition (emitter runs + power offsets) reproduces every weight.
        let owners = rule_pixel_owners(&PixelField::new(&map, Norm::Luminance), &out.rules.rules[0]);
        let mut w = vec![[0.0f64; 3]; n];
        for y in 0..map.height() {
            for x in 0..map.width() {
                let a = map.pixel_solid_angle_sr(x, y);
                let p = map.image.get(x, y);
                let o = owners[y * map.width() + x] as usize;
                for c in 0..3 {
                    w[o][c] += a * p[c] as f64;
                }
            }
        }
        for (i, l) in out.rules.rules[0].lights.iter().enumerate() {
            for c in 0..3 {
                assert!((l.weight_rgb[c] - w[i][c]).abs() <= 1e-9 * w[i][c].max(1e-9), "N = {n}: light {i}: {:?} vs recomputed {:?}", l.weight_rgb, w[i]);
            }
        }
    }
}

/// spot1Lux.hdr, one non-zero pixel: one light, on that pixel, with all the energy.
#[test]
fn a_single_pixel_gives_one_light_on_it() {
    let Some(dir) = common::shared_data() else { return };
    let img = envquad::io::read_image(&dir.join("hdri/spot1Lux.hdr"), &Default::default()).unwrap();
    let map = EnvMap::new(img.image, Projection::LatLong);
    let (x, y) = (0..map.width() * map.height()).map(|i| (i % map.width(), i / map.width())).find(|&(x, y)| map.image.get(x, y) != [0.0; 3]).unwrap();
    let out = build(&map, &balanced(1), None).unwrap();
    let l = &out.rules.rules[0].lights[0];
    assert_eq!(out.rules.rules[0].lights.len(), 1);
    assert!(angle_between(l.direction, map.pixel_direction(x, y).unwrap()) < 1e-12);
    assert_eq!(l.emitter_px.as_deref(), Some(&[[y as u32, x as u32, x as u32 + 1]][..]));
    check_sum(&out.rules, &map);
}

/// Rotating the map (its world_from_env) rotates the rule: the sites and offsets solve the
/// same problem on rotated pixel directions, so they agree to the solver's rounding — 1e-6 rad
/// and 1e-6 relative weight — unless a pixel centre sits on a boundary, which a
/// non-symmetric map and a generic rotation make unlikely.
#[test]
fn rotating_the_map_rotates_the_rule() {
    let sun = Vec3::new(0.3, 0.6, -0.5).normalized();
    let map = sky_and_sun(256, sun);
    let mut rotated = map.clone();
    rotated.world_from_env = WorldFromEnv::new(UpAxis::Y, 73.0);
    let a = build(&map, &balanced(24), None).unwrap().rules;
    let b = build(&rotated, &balanced(24), None).unwrap().rules;
    for (la, lb) in a.rules[0].lights.iter().zip(&b.rules[0].lights) {
        let want = rotated.world_from_env.apply(la.direction);
        assert!(angle_between(want, lb.direction) < 1e-6, "direction off by {}", angle_between(want, lb.direction));
        for c in 0..3 {
            assert!((la.weight_rgb[c] - lb.weight_rgb[c]).abs() <= 1e-6 * la.weight_rgb[c], "{:?} vs {:?}", la.weight_rgb, lb.weight_rgb);
        }
    }
}

/// 1 and 2 threads give the same bits.
#[test]
fn balanced_rules_do_not_depend_on_the_thread_count() {
    let map = sky_and_sun(256, Vec3::new(-0.2, 0.3, 0.9).normalized());
    for method in [Method::Balanced, Method::BalancedInterleaved] {
        let p = |t| BuildParams { method, n: 20, m: 3, threads: Some(t), ..Default::default() };
        let (a, b) = (build(&map, &p(1), None).unwrap().rules, build(&map, &p(2), None).unwrap().rules);
        assert_eq!(a.rules, b.rules);
        assert_eq!(a.composite, b.composite);
        check_sum(&a, &map);
    }
}

/// On the shared maps: Σ B = ∫ L dω, and max ‖B‖ of the power cells / max(their share,
/// heaviest remaining pixel) ≤ 1.1.
#[test]
fn shared_maps_have_equal_power_cells() {
    for name in ["rooitou_park_1k.hdr", "st_fagans_interior_1k.hdr", "venice_sunset_1k.hdr"] {
        let Some(map) = common::load_hdri(name) else { return };
        for n in [16, 64] {
            let out = build(&map, &balanced(n), None).unwrap();
            check_sum(&out.rules, &map);
            let r = out.rules.stats["power_max_weight_ratio"].as_f64().unwrap();
            assert!(r <= 1.1, "{name} N = {n}: power cells' max weight ratio {r}");
        }
    }
}

/// A map with emitters reads back from its rule file with its emitter runs and offsets.
#[test]
fn balanced_rules_round_trip_through_the_file() {
    let map = sky_and_sun(128, Vec3::Y);
    let out = build(&map, &balanced(8), None).unwrap();
    let text = envquad::rule::rule_to_json(&out.rules);
    let back = envquad::rule::rule_from_json(&text, std::path::Path::new("r.json")).unwrap();
    assert_eq!(back.rules, out.rules.rules);
    assert_eq!(back.method_name(), "balanced");
}

#[allow(dead_code)]
fn unused(_: RgbImage) {}

/// Every light of a balanced rule sits at the exact centroid of its own cell (power cell or
/// emitter runs) and weighs exactly that cell's integral, converged or not: `eval` measures
/// the rule on those cells. Brute force here: the owners of every pixel from the rule file's
/// sites and offsets, summed per light.
#[test]
fn balanced_lights_sit_at_their_cells_centroids() {
    let map = sky_and_sun(256, Vec3::new(0.3, 0.5, -0.81).normalized());
    for (n, iterations) in [(16, 200), (64, 1)] {
        let p = BuildParams { max_iterations: iterations, ..balanced(n) };
        let out = build(&map, &p, None).unwrap();
        let rule = &out.rules.rules[0];
        let owners = rule_pixel_owners(&PixelField::new(&map, Norm::Luminance), rule);
        let (w, h) = (map.width(), map.height());
        let mut sums = vec![([0.0f64; 3], Vec3::ZERO); rule.lights.len()];
        for y in 0..h {
            for x in 0..w {
                let o = owners[y * w + x] as usize;
                let sr = map.pixel_solid_angle_sr(x, y);
                let px = map.image.data[y * w + x];
                let d = map.pixel_direction(x, y).unwrap();
                let m = Norm::Luminance.of([px[0] as f64, px[1] as f64, px[2] as f64]) * sr;
                for c in 0..3 {
                    sums[o].0[c] += px[c] as f64 * sr;
                }
                sums[o].1 += d * m;
            }
        }
        let mean = rule.lights.iter().map(|l| Norm::Luminance.of(l.weight_rgb)).sum::<f64>() / n as f64;
        for (i, (l, (e, md))) in rule.lights.iter().zip(&sums).enumerate() {
            for c in 0..3 {
                assert!((l.weight_rgb[c] - e[c]).abs() <= 1e-9 * mean, "N = {n}, light {i}: weight {:?} against its cell's {e:?}", l.weight_rgb);
            }
            if l.emitter_px.is_none() && md.length() > 0.0 {
                let a = angle_between(l.direction, md.normalized());
                assert!(a < 1e-9, "N = {n}, light {i}: {a} rad from its cell's centroid");
            }
        }
        let ev = envquad::eval::evaluate(&map, &out.rules, &Default::default()).unwrap();
        let m = &ev.rules[0];
        assert!(m.max_decentration_deg.unwrap() < 1e-6 && m.voronoi_weight_deviation.unwrap() < 1e-9, "N = {n}: eval on the rule's own cells: {m:?}");
    }
}
