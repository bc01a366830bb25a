//! `quad-stratified` is unbiased: the mean of many seeds equals the exact value within its
//! confidence interval, for Voronoi rules (single and interleaved) and the peers' rectangles,
//! on a white furnace and on a point shadowed by a square of known form factor.

#[path = "render_helpers.rs"]
mod helpers;

use envquad::construct::{build, BuildParams, Method};
use envquad::render::{Background, RenderSettings, StratifiedLighting};
use envquad::rule::RuleSet;
use envquad::scene::{Camera, GroundPlane, MeshInstance, Scene};
use envquad::sphere::Vec3;
use helpers::*;
use std::f64::consts::PI;

const RHO: f64 = 0.5;
const L: f32 = 2.0;

fn rules_for(map: &envquad::envmap::EnvMap) -> Vec<(&'static str, RuleSet)> {
    [("incremental", Method::Incremental, 1), ("interleaved", Method::Interleaved, 4), ("median-cut", Method::MedianCut, 1)]
        .into_iter()
        .map(|(name, method, m)| (name, build(map, &BuildParams { method, n: 8, m, ..Default::default() }, None).unwrap().rules))
        .collect()
}

/// Mean and standard error of the per-seed means of the image's red channel.
fn mean_over_seeds(scene: &Scene, lighting: &StratifiedLighting, map: &envquad::envmap::EnvMap, seeds: u64, spp: usize) -> (f64, f64) {
    let v: Vec<f64> = (1..=seeds)
        .map(|seed| mean_red(&render_with(scene, lighting, map, &RenderSettings { spp, seed, background: Background::None, ..Default::default() }).image))
        .collect();
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[test]
fn white_furnace_mean_is_rho_l() {
    let map = constant_map(64, L);
    let scene = top_down_scene(vec![], RHO, 2.0, 60.0, 6, 6);
    let want = RHO * L as f64;
    for (name, rules) in rules_for(&map) {
        let st = StratifiedLighting::new(&map, &rules).unwrap();
        let (mean, se) = mean_over_seeds(&scene, &st, &map, 200, 16);
        eprintln!("{name}: furnace mean {mean:.6} ± {se:.2e} (want {want})");
        assert!(se > 0.0 && se < 0.003 * want, "{name}: standard error {se}");
        assert!((mean - want).abs() < 4.0 * se, "{name}: mean {mean} ± {se} vs {want}");
    }
}

/// Irradiance from a polygon of uniform radiance 1 at the origin with normal +Y (Lambert's
/// formula: E = ½ Σ_k γ_k n·(R_k × R_{k+1})/|R_k × R_{k+1}|, γ_k the angle between R_k and
/// R_{k+1}); the polygon is convex and above the point.
fn polygon_irradiance(v: &[Vec3]) -> f64 {
    let mut e = 0.0;
    for k in 0..v.len() {
        let (a, b) = (v[k].normalized(), v[(k + 1) % v.len()].normalized());
        let c = a.cross(b);
        e += a.dot(b).clamp(-1.0, 1.0).acos() * c.y / c.length();
    }
    0.5 * e.abs()
}

#[test]
fn a_point_under_a_square_gets_the_unblocked_part() {
    let map = constant_map(64, L);
    let (h, s) = (0.5, 0.35);
    let occluder = square(-s, s, -s, s, h);
    let blocked = polygon_irradiance(&occluder.positions);
    // Radiance of the ground under the square: ρ/π · L (π − E_blocked).
    let want = RHO / PI * L as f64 * (PI - blocked);
    assert!(blocked > 0.5 && blocked < 2.0, "form factor {blocked}");
    // A camera beside the square, under it, looking at the origin through a tiny field of
    // view: every eye ray hits the ground within 2e-4 of the origin.
    let scene = Scene {
        meshes: vec![MeshInstance { name: "square".into(), mesh: occluder, albedo: [RHO; 3], smooth_normals: false }],
        ground: Some(GroundPlane { height: 0.0, albedo: [RHO; 3], size: None }),
        camera: Camera { position: Vec3::new(2.0, 0.3, 0.0), look_at: Vec3::ZERO, up: Vec3::Y, fov_deg: 0.01 },
        width: 2,
        height: 2,
    };
    for (name, rules) in rules_for(&map) {
        let st = StratifiedLighting::new(&map, &rules).unwrap();
        let (mean, se) = mean_over_seeds(&scene, &st, &map, 200, 32);
        eprintln!("{name}: shadowed mean {mean:.6} ± {se:.2e} (want {want:.6})");
        assert!(se > 0.0 && se < 0.006 * want, "{name}: standard error {se}");
        assert!((mean - want).abs() < 4.0 * se + 1e-4 * want, "{name}: mean {mean} ± {se} vs {want}");
    }
}

#[test]
fn renders_depend_only_on_the_seed() {
    let map = synthetic_map(64, |d| [0.2 + d.y.max(0.0) as f32 * 3.0, 0.5, 0.3]);
    let scene = top_down_scene(vec![square(-0.3, 0.3, -0.3, 0.3, 0.4)], RHO, 2.0, 60.0, 8, 8);
    let rules = build(&map, &BuildParams { method: Method::Interleaved, n: 6, m: 3, ..Default::default() }, None).unwrap().rules;
    let st = StratifiedLighting::new(&map, &rules).unwrap();
    let settings = |seed, threads| RenderSettings { spp: 3, seed, threads: Some(threads), ..Default::default() };
    let a = render_with(&scene, &st, &map, &settings(7, 1)).image;
    assert_eq!(a.data, render_with(&scene, &st, &map, &settings(7, 2)).image.data, "same seed, other thread count");
    assert_ne!(a.data, render_with(&scene, &st, &map, &settings(8, 1)).image.data, "another seed draws other directions");
}
