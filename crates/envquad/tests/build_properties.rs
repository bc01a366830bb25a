//! Properties of built rules: convergence, delta and constant maps, rotation, determinism,
//! quality against plain Lloyd, and clear errors.

mod common;

use envquad::construct::{build, BuildParams, Method, PixelField};
use envquad::envmap::EnvMap;
use envquad::rule::Rule;
use envquad::sphere::{angle_between, UpAxis, Vec3, WorldFromEnv};
use envquad::Error;

/// Mass centroids of the oracle's Voronoi cells (independent of the builder's traversal).
fn oracle_centroids(field: &PixelField, dirs: &[Vec3]) -> Vec<Option<Vec3>> {
    let map = field.map();
    let mut acc = vec![Vec3::ZERO; dirs.len()];
    for y in 0..map.height() {
        for x in 0..map.width() {
            let Some(d) = field.direction(x, y) else { continue };
            let (mut best, mut best_dot) = (0, f64::NEG_INFINITY);
            for (i, s) in dirs.iter().enumerate() {
                if d.dot(*s) > best_dot {
                    best_dot = d.dot(*s);
                    best = i;
                }
            }
            let p = map.image.get(x, y);
            let m = field.solid_angle_sr(x, y) * field.norm().of_f32(p);
            acc[best] += d * m;
        }
    }
    acc.into_iter().map(|v| v.try_normalized()).collect()
}

fn dirs(rule: &Rule) -> Vec<Vec3> {
    rule.lights.iter().map(|l| l.direction).collect()
}

#[test]
fn final_decentrations_are_below_the_threshold() {
    let Some(map) = common::load_hdri("studio_small_03_1k.hdr") else { return };
    for (method, threshold) in [(Method::Incremental, None), (Method::Incremental, Some(0.3)), (Method::Lloyd, Some(1.0))] {
        let p = BuildParams { method, n: 48, threshold_deg: threshold, max_iterations: 500, ..Default::default() };
        let out = build(&map, &p, None).unwrap();
        assert_eq!(out.rules.stats["converged"], true, "{method:?} did not converge: {:?}", out.rules.stats);
        let field = PixelField::new(&map, p.norm);
        let d = dirs(&out.rules.rules[0]);
        let theta = p.threshold_rad();
        for (i, c) in oracle_centroids(&field, &d).into_iter().enumerate() {
            if let Some(c) = c {
                let dec = angle_between(d[i], c);
                assert!(dec <= theta * (1.0 + 1e-9), "{method:?}: light {i} decentred by {}° > θ_T {}°", dec.to_degrees(), theta.to_degrees());
            }
        }
        let reported = out.rules.stats["max_decentration_deg"].as_f64().unwrap();
        assert!(reported <= theta.to_degrees() * (1.0 + 1e-9));
    }
}

#[test]
fn iteration_cap_is_reported() {
    let Some(map) = common::load_hdri("forest_slope_1k.hdr") else { return };
    let p = BuildParams { method: Method::Lloyd, n: 64, max_iterations: 2, threshold_deg: Some(0.01), ..Default::default() };
    let out = build(&map, &p, None).unwrap();
    assert_eq!(out.rules.stats["converged"], false);
    assert_eq!(out.rules.stats["iterations"], 2);
    assert!(out.rules.stats["max_decentration_deg"].as_f64().unwrap() > 0.01);
}

#[test]
fn one_pixel_map_gives_one_light_at_the_pixel_centre() {
    let Some(map) = common::load_hdri("spot1Lux.hdr") else { return };
    let out = build(&map, &BuildParams { n: 1, ..Default::default() }, None).unwrap();
    let l = &out.rules.rules[0].lights[0];
    let centre = map.pixel_direction(597, 213).unwrap();
    assert!(angle_between(l.direction, centre) < 1e-12, "direction {:?} vs pixel centre {:?}", l.direction, centre);
    let total = map.total_rgb();
    for c in 0..3 {
        assert!((l.weight_rgb[c] - total[c]).abs() <= 1e-12 * total[c]);
    }
    // N = 2 needs two lit pixels.
    let err = build(&map, &BuildParams { n: 2, ..Default::default() }, None).unwrap_err();
    assert!(matches!(err, Error::InvalidInput { .. }) && err.to_string().contains("lit pixels (1)"), "{err}");
}

#[test]
fn constant_map_gives_near_equal_weights() {
    // Lloyd's fixed points on a uniform sphere have cells of nearly, not exactly, equal area;
    // at θ_T = 0.05° the ratio measured 1.19 (1.45 at the default θ_T of 1.4° for N = 64).
    // Which fixed point the relaxation ends in depends on its path and varies from N to N by
    // ±0.05: with the Gauss–Seidel steps between insertions (2026-12-15) it is 1.18 here and
    // 1.13–1.27 for N = 48…96 (mean 1.19; whole-cell Jacobi steps: 1.19 here, mean 1.20; see
    // `build::OWNED_OVER_RELAXATION`).
    let map = common::synthetic(512, |_| [1.0, 1.0, 1.0]);
    let out = build(&map, &BuildParams { n: 64, threshold_deg: Some(0.05), max_iterations: 1000, ..Default::default() }, None).unwrap();
    let w: Vec<f64> = out.rules.rules[0].lights.iter().map(|l| l.weight_rgb[1]).collect();
    let (min, max) = (w.iter().copied().fold(f64::MAX, f64::min), w.iter().copied().fold(0.0, f64::max));
    assert!(max / min <= 1.2, "max/min = {}", max / min);
    let sum: f64 = w.iter().sum();
    assert!((sum - 4.0 * std::f64::consts::PI).abs() < 1e-9, "sum {sum}");
}

#[test]
fn rotating_the_map_rotates_the_rule() {
    let Some(map) = common::load_hdri("venice_sunset_1k.hdr") else { return };
    for schedule in [envquad::construct::Schedule::Fixed, envquad::construct::Schedule::Scaled] {
        rotated_rule_is_the_rule_rotated(&map, &BuildParams { n: 24, schedule, ..Default::default() });
    }
}

fn rotated_rule_is_the_rule_rotated(map: &envquad::envmap::EnvMap, p: &BuildParams) {
    let a = build(map, p, None).unwrap();
    let mut rotated = map.clone();
    rotated.world_from_env = WorldFromEnv::new(UpAxis::Y, 90.0);
    let b = build(&rotated, p, None).unwrap();
    let rot = rotated.world_from_env;
    // The same directions, rotated, in the same order (a split's old direction keeps the
    // half nearer to it, so a rotation cannot swap the halves' indices).
    assert_eq!(a.rules.rules[0].lights.len(), b.rules.rules[0].lights.len());
    for (la, lb) in a.rules.rules[0].lights.iter().zip(&b.rules.rules[0].lights) {
        let expect = rot.apply(la.direction);
        assert!(angle_between(expect, lb.direction) < 1e-6, "{:?} rotated is {:?}, got {:?}", la.direction, expect, lb.direction);
        assert!((la.weight_rgb[0] - lb.weight_rgb[0]).abs() <= 1e-6 * la.weight_rgb[0]);
    }
}

#[test]
fn halvings_steer_the_first_half_from_n_128_and_the_rule_still_meets_theta_t() {
    use envquad::construct::kollig_keller::steering_levels::HALVINGS_MIN_N;
    let Some(map) = common::load_hdri("forest_slope_1k.hdr") else { return };
    let p = BuildParams { n: HALVINGS_MIN_N, ..Default::default() };
    let out = build(&map, &p, None).unwrap();
    let levels = out.rules.stats["steering_levels"].as_u64().unwrap();
    // 1024×512: n ≤ 2 on 32×16 (256 pixels a direction), … up to n = 64 on 256×128.
    assert_eq!(levels, 5, "halvings used");
    assert_eq!(out.rules.stats["converged"], true);
    assert!(out.rules.stats["max_decentration_deg"].as_f64().unwrap() <= p.threshold_rad().to_degrees() * (1.0 + 1e-9));
    // One history row per n; rows up to N/2 measured on halvings, the rest on the map itself.
    assert_eq!(out.history.len(), p.n);
    let theta_deg = p.threshold_rad().to_degrees();
    let mut above_theta = 0;
    for row in &out.history {
        assert_eq!(row.steering_level == 0, row.n > p.n / 2, "n = {} measured on level {}", row.n, row.steering_level);
        // A halving is relaxed to θ_T or one of its pixels (360°/width), whichever is larger.
        let pixel_deg = 360.0 / (1024 >> row.steering_level) as f64;
        let tolerance = if row.steering_level == 0 { theta_deg } else { theta_deg.max(pixel_deg) };
        assert!(row.max_decentration_deg <= tolerance * (1.0 + 1e-9), "n = {} on level {}: decentration {}° above {tolerance}°", row.n, row.steering_level, row.max_decentration_deg);
        above_theta += usize::from(row.max_decentration_deg > theta_deg);
    }
    // θ_T = 1.01° here: halvings of 256 pixels a row and coarser stop at their pixel size.
    assert!(above_theta > 0, "no halving stopped above θ_T");
    let exact = build(&map, &BuildParams { steering: envquad::construct::Steering::Exact, ..p.clone() }, None).unwrap();
    assert_eq!(exact.rules.stats["steering_levels"], 0);
    let (a, b) = (out.rules.stats["max_weight_ratio"].as_f64().unwrap(), exact.rules.stats["max_weight_ratio"].as_f64().unwrap());
    eprintln!("max-weight ratio with halvings {a}, without {b}");
    assert!(a < 1.15 * b, "halvings: ratio {a} against {b} without");
    let smaller = build(&map, &BuildParams { n: HALVINGS_MIN_N - 1, ..Default::default() }, None).unwrap();
    assert_eq!(smaller.rules.stats["steering_levels"], 0, "no halvings below HALVINGS_MIN_N");
}

#[test]
fn rotating_the_map_rotates_the_rule_steered_on_halvings() {
    let Some(map) = common::load_hdri("venice_sunset_1k.hdr") else { return };
    rotated_rule_is_the_rule_rotated(&map, &BuildParams { n: envquad::construct::kollig_keller::steering_levels::HALVINGS_MIN_N, ..Default::default() });
}

#[test]
fn coarse_steering_rotates_the_rule_to_well_within_the_tolerance() {
    // Coarse cells take continuous shares of the nodes they do not open, so the path of the
    // relaxation is continuous: the rule of a rotated map is the rotated rule up to where the
    // final exact iterations stop (measured 2e-4 rad at N = 24; θ_T is 4e-2 rad).
    let Some(map) = common::load_hdri("venice_sunset_1k.hdr") else { return };
    let p = BuildParams { n: 24, steering: envquad::construct::Steering::Coarse, ..Default::default() };
    let a = build(&map, &p, None).unwrap();
    let mut rotated = map.clone();
    rotated.world_from_env = WorldFromEnv::new(UpAxis::Y, 90.0);
    let b = build(&rotated, &p, None).unwrap();
    let rot = rotated.world_from_env;
    let (mut angle, mut weight) = (0.0f64, 0.0f64);
    for la in &a.rules.rules[0].lights {
        let expect = rot.apply(la.direction);
        let lb = b.rules.rules[0].lights.iter().min_by(|x, y| angle_between(expect, x.direction).total_cmp(&angle_between(expect, y.direction))).unwrap();
        angle = angle.max(angle_between(expect, lb.direction));
        weight = weight.max((la.weight_rgb[0] / lb.weight_rgb[0] - 1.0).abs());
    }
    eprintln!("coarse steering, rotated map: directions off by {angle:.2e} rad, weights by {weight:.2e}");
    assert!(angle < 2e-3 && weight < 2e-3, "{angle} rad, {weight}");
    for out in [&a, &b] {
        assert_eq!(out.rules.stats["converged"], true);
        assert!(out.rules.stats["max_decentration_deg"].as_f64().unwrap() <= p.threshold_rad().to_degrees() * (1.0 + 1e-9));
    }
}

#[test]
fn same_seed_same_rule_whatever_the_thread_count() {
    let Some(map) = common::load_hdri("kiara_1_dawn_1k.hdr") else { return };
    for method in [Method::Incremental, Method::Interleaved] {
        let p1 = BuildParams { method, n: 40, m: 4, threads: Some(1), seed: 7, ..Default::default() };
        let p2 = BuildParams { threads: Some(2), ..p1.clone() };
        let a = build(&map, &p1, None).unwrap();
        let b = build(&map, &p2, None).unwrap();
        assert_eq!(a.rules.rules, b.rules.rules, "{method:?}");
        assert_eq!(a.rules.composite, b.rules.composite);
        let c = build(&map, &BuildParams { seed: 8, ..p1.clone() }, None).unwrap();
        if method == Method::Interleaved {
            assert_ne!(a.rules.rules, c.rules.rules, "a different seed should perturb the copies differently");
        } else {
            // The first relaxation moves the single random direction onto the map's centroid,
            // so the incremental scheme does not depend on the seed at all.
            assert_eq!(a.rules.rules, c.rules.rules);
        }
    }
    // Steered on halvings (N ≥ 128), whose pyramids are built in parallel.
    let p1 = BuildParams { n: 128, threads: Some(1), ..Default::default() };
    let a = build(&map, &p1, None).unwrap();
    let b = build(&map, &BuildParams { threads: Some(2), ..p1.clone() }, None).unwrap();
    assert!(a.rules.stats["steering_levels"].as_u64().unwrap() > 0);
    assert_eq!(a.rules.rules, b.rules.rules, "halvings");
}

#[test]
fn incremental_weights_are_near_the_lower_bound_and_beat_lloyd() {
    for name in ["rooitou_park_1k.hdr", "st_fagans_interior_1k.hdr", "adams_place_bridge_1k.hdr"] {
        let Some(map) = common::load_hdri(name) else { return };
        let inc = build(&map, &BuildParams { n: 128, ..Default::default() }, None).unwrap();
        let ratio = inc.rules.stats["max_weight_ratio"].as_f64().unwrap();
        assert!(ratio < 3.0, "{name}: max weight is {ratio}× the lower bound");
        let lloyd = build(&map, &BuildParams { method: Method::Lloyd, n: 128, max_iterations: 100, ..Default::default() }, None).unwrap();
        let (wi, wl) = (inc.rules.stats["max_weight"].as_f64().unwrap(), lloyd.rules.stats["max_weight"].as_f64().unwrap());
        assert!(wi < wl, "{name}: incremental max weight {wi} not below Lloyd's {wl}");
    }
}

#[test]
fn interleaved_rules_have_consistent_weights() {
    let Some(map) = common::load_hdri("immenstadter_horn_1k.hdr") else { return };
    let out = build(&map, &BuildParams { method: Method::Interleaved, n: 16, m: 4, ..Default::default() }, None).unwrap();
    let set = &out.rules;
    assert_eq!(set.rules.len(), 4);
    let comp = set.composite.as_ref().expect("composite weights");
    assert_eq!(comp.lights.len(), 64);
    let total = map.total_rgb();
    for r in set.rules.iter().chain(std::iter::once(comp)) {
        let t = r.total_rgb();
        assert!((t[1] - total[1]).abs() <= 1e-9 * total[1]);
    }
    for (j, r) in set.rules.iter().enumerate() {
        for (i, l) in r.lights.iter().enumerate() {
            assert_eq!(l.direction, comp.lights[j * 16 + i].direction, "composite light order is rule-major");
        }
    }
    // Figure 5: k + 1 measurements, and the composite max weight well below the separate
    // rules'. Measured here (immenstadter_horn, M = 4, N = 16): separate 1.04 → 2.66 and
    // composite 1.22 → 1.41 over the k = 4 rounds — the separate rules lose as the paper says,
    // but the composite does not improve on this sun map (see the issue note).
    assert_eq!(out.history.len(), 5);
    let last = out.history.last().unwrap();
    assert!(last.composite_max_weight.unwrap() < 0.75 * last.max_weight, "{last:?}");
    assert!(out.history[0].composite_max_decentration_deg.unwrap() > 2.0 * last.composite_max_decentration_deg.unwrap(), "the composite steps should relax the composite rule: {:?}", out.history);
}

#[test]
fn bad_parameters_and_maps_give_clear_errors() {
    let map = common::synthetic(64, |d| [d.y.max(0.0) as f32; 3]);
    let e = build(&map, &BuildParams { n: 0, ..Default::default() }, None).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)) && e.to_string().contains("N must be at least 1"), "{e}");
    let e = build(&map, &BuildParams { n: 100_000, ..Default::default() }, None).unwrap_err();
    assert!(e.to_string().contains("larger than the number of lit pixels"), "{e}");
    let black: EnvMap = common::synthetic(64, |_| [0.0; 3]);
    let e = build(&black, &BuildParams::default(), None).unwrap_err();
    assert!(e.to_string().contains("the map is black"), "{e}");
    let e = build(&map, &BuildParams { threshold_deg: Some(-1.0), ..Default::default() }, None).unwrap_err();
    assert!(e.to_string().contains("threshold"), "{e}");
    let e = build(&map, &BuildParams { method: Method::Interleaved, m: 0, ..Default::default() }, None).unwrap_err();
    assert!(e.to_string().contains("M must be at least 1"), "{e}");
}

#[test]
fn scaled_schedule_meets_theta_t_with_less_work() {
    // The scaled schedule relaxes after the n-th insertion only to θ_T·√(N/n); the final
    // exact pass still brings every decentration to θ_T, with fewer Lloyd steps in all (moves
    // between insertions plus whole-cell evaluations; measured 6 200 vs 8 600 here).
    let Some(map) = common::load_hdri("rooitou_park_1k.hdr") else { return };
    let fixed = BuildParams { n: 128, schedule: envquad::construct::Schedule::Fixed, ..Default::default() };
    let scaled = BuildParams { schedule: envquad::construct::Schedule::Scaled, ..fixed.clone() };
    let (a, b) = (build(&map, &fixed, None).unwrap(), build(&map, &scaled, None).unwrap());
    let work = |o: &envquad::construct::BuildOutput| o.rules.stats["cell_evaluations"].as_u64().unwrap() + o.rules.stats["ownership_moves"].as_u64().unwrap();
    eprintln!("moves + cell evaluations: fixed {}, scaled {}", work(&a), work(&b));
    assert!(work(&b) < work(&a), "scaled {} vs fixed {}", work(&b), work(&a));
    assert_eq!(b.rules.stats["converged"], true);
    assert!(b.rules.stats["max_decentration_deg"].as_f64().unwrap() <= fixed.threshold_rad().to_degrees() * (1.0 + 1e-9));
    assert!(b.rules.stats["max_weight_ratio"].as_f64().unwrap() < 3.0);
    assert_eq!(b.rules.method["schedule"], "scaled");
    assert_eq!(a.rules.method["schedule"], "fixed");
    let sum: f64 = b.rules.rules[0].lights.iter().map(|l| l.weight_rgb[1]).sum();
    assert!((sum - map.total_rgb()[1]).abs() <= 1e-9 * sum);
}

#[test]
fn no_light_is_left_with_an_empty_cell_beside_a_sun() {
    // Splits beside a sun a few pixels wide can leave a direction in a gap between pixel
    // centres: an empty cell, weight 0, that Lloyd never moves. Before the final revival
    // these builds kept 1 (rooitou_park) and 2 (immenstadter_horn, rooitou_park exact) of them.
    use envquad::construct::Steering;
    for (name, steering) in [("rooitou_park_1k.hdr", Steering::Auto), ("rooitou_park_1k.hdr", Steering::Exact), ("immenstadter_horn_1k.hdr", Steering::Auto)] {
        let Some(map) = common::load_hdri(name) else { return };
        let p = BuildParams { n: 128, steering, ..Default::default() };
        let out = build(&map, &p, None).unwrap();
        let s = &out.rules.stats;
        assert!(s["revived_empty_cells"].as_u64().unwrap() >= 1, "{name} {steering:?}: the case this test is for did not arise");
        assert_eq!(s["empty_cells"], 0, "{name} {steering:?}");
        assert_eq!(s["converged"], true);
        let rule = &out.rules.rules[0];
        let field = PixelField::new(&map, p.norm);
        let (w, sa) = common::oracle_weights(&field, &dirs(rule));
        for (i, l) in rule.lights.iter().enumerate() {
            assert!(sa[i] > 0.0 && w[i][1] > 0.0, "{name} {steering:?}: light {i} has an empty cell");
            assert!((l.weight_rgb[1] - w[i][1]).abs() <= 1e-5 * w[i][1], "{name}: light {i}: {} against the oracle's {}", l.weight_rgb[1], w[i][1]);
        }
        // The revived directions are relaxed like any insertion: every one within θ_T of its
        // oracle centroid.
        for (i, c) in oracle_centroids(&field, &dirs(rule)).into_iter().enumerate() {
            let d = angle_between(rule.lights[i].direction, c.unwrap());
            assert!(d <= p.threshold_rad() * (1.0 + 1e-6), "{name}: light {i} decentred by {}°", d.to_degrees());
        }
    }
}
