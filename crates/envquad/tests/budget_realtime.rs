//! The real-time quality measure's parts: engine-style lighting (`render::EngineLighting`,
//! `--method engine`: K shadowed lights plus the unshadowed SH residual) on analytic scenes,
//! and the baselines (`construct::budget::baselines`: EEVEE's sun extraction, Filament's
//! dominant light, median cut plus SH) on synthetic maps with known answers; every light set
//! keeps Σ B + residual = ∫ L dω per channel.

mod common;

use envquad::construct::budget::baselines::eevee_sun::{eevee_sun, BLENDER_DEFAULT_THRESHOLD};
use envquad::construct::budget::baselines::filament::{direction_estimate, filament_sh};
use envquad::construct::budget::baselines::median_cut::median_cut_ambient;
use envquad::construct::budget::residual::project_sh2;
use envquad::construct::budget::{build_budget, BudgetParams};
use envquad::envmap::EnvMap;
use envquad::render::{make_lighting, render, Background, EngineLighting, LightSample, RenderMethod, RenderSettings, RqmcSampling, SceneAccel};
use envquad::rule::RuleSet;
use envquad::scene::{Camera, GroundPlane, MeshInstance, Scene, TriangleMesh};
use envquad::sphere::sh2::{irradiance, IRRADIANCE_WINDOW};
use envquad::sphere::{angle_between, Vec3};
use std::f64::consts::PI;

/// An open ground plane of albedo `rho` seen from above.
fn plane(rho: f64) -> Scene {
    Scene {
        meshes: vec![],
        ground: Some(GroundPlane { height: 0.0, albedo: [rho; 3], size: None }),
        camera: Camera { position: Vec3::new(0.0, 1.0, 0.0), look_at: Vec3::ZERO, up: Vec3::Z, fov_deg: 60.0 },
        width: 8,
        height: 8,
    }
}

fn draw(scene: &Scene, set: &RuleSet, map: &EnvMap) -> Vec<[f32; 3]> {
    let accel = SceneAccel::build(scene).unwrap();
    let l = make_lighting(RenderMethod::Engine, Some(set), map, RqmcSampling::Env, 1, 1).unwrap();
    render(scene, &accel, l.as_ref(), map, &RenderSettings { spp: 1, background: Background::None, ..Default::default() }, None).unwrap().image.data
}

/// A grey sky of radiance 0.2 plus a 3° disc of radiance `sun` around `dir`.
fn sun_map(width: usize, dir: Vec3, sun: f32) -> EnvMap {
    let cos_r = 3.0f64.to_radians().cos();
    common::synthetic(width, |d| if d.dot(dir) >= cos_r { [sun, 0.9 * sun, 0.8 * sun] } else { [0.2, 0.25, 0.3] })
}

fn assert_partition(map: &EnvMap, set: &RuleSet, what: &str) {
    let t = map.total_rgb();
    let l = set.rules[0].total_rgb();
    let r = set.residual.as_ref().unwrap();
    for c in 0..3 {
        assert!((l[c] + r.total_rgb[c] - t[c]).abs() <= 1e-6 * t[c], "{what}: lights {l:?} + residual {:?} vs ∫ L dω {t:?}", r.total_rgb);
        assert!((r.sh2_total_rgb()[c] - r.total_rgb[c]).abs() <= 1e-6 * t[c], "{what}: the residual's DC {:?} vs its total {:?}", r.sh2_total_rgb(), r.total_rgb);
    }
}

/// A constant map of radiance 1.5, all of it in the residual (no lights): the open plane's
/// radiance is ρ L exactly (the SH of a constant is exact, band 0 only).
#[test]
fn engine_constant_map_residual_is_exact() {
    let map = common::synthetic(64, |_| [1.5; 3]);
    let mut c = [[0.0; 3]; 9];
    c[0] = [1.5 * (4.0 * PI).sqrt(); 3];
    let lighting = EngineLighting::new(vec![], c, IRRADIANCE_WINDOW);
    let scene = plane(0.5);
    let accel = SceneAccel::build(&scene).unwrap();
    let out = render(&scene, &accel, &lighting, &map, &RenderSettings { spp: 1, background: Background::None, ..Default::default() }, None).unwrap();
    for p in &out.image.data {
        for &v in p {
            assert!((v as f64 - 0.75).abs() < 1e-4, "{p:?}");
        }
    }
}

/// On an open plane (nothing shadows) a budgeted rule renders as Σ B_i ⟨n, ω_i⟩⁺ + E_sh(n),
/// times ρ/π, computed here from the rule file's numbers; and `quad` renders a budgeted rule
/// the same way, the other quadrature methods refuse it.
#[test]
fn engine_open_plane_is_lights_plus_sh_irradiance() {
    let map = sun_map(128, Vec3::new(0.3, 0.8, 0.2).normalized(), 2000.0);
    let set = build_budget(&map, &BudgetParams { k: 4, ..Default::default() }).unwrap().rules;
    let n = Vec3::new(0.0, 1.0, 0.0);
    let res = set.residual.as_ref().unwrap();
    let e_sh = irradiance(&res.sh2_rgb, res.window, n);
    let mut want = [0.0f64; 3];
    for l in &set.rules[0].lights {
        for c in 0..3 {
            want[c] += l.weight_rgb[c] * n.dot(l.direction).max(0.0);
        }
    }
    for c in 0..3 {
        want[c] = 0.5 / PI * (want[c] + e_sh[c].max(0.0));
    }
    let got = draw(&plane(0.5), &set, &map);
    for p in &got {
        for c in 0..3 {
            assert!((p[c] as f64 - want[c]).abs() <= 1e-5 * want[c], "{p:?} vs {want:?}");
        }
    }
    let scene = plane(0.5);
    let accel = SceneAccel::build(&scene).unwrap();
    let quad = make_lighting(RenderMethod::Quad, Some(&set), &map, RqmcSampling::Env, 1, 1).unwrap();
    let q = render(&scene, &accel, quad.as_ref(), &map, &RenderSettings { spp: 1, background: Background::None, ..Default::default() }, None).unwrap();
    assert_eq!(q.image.data, got, "quad renders a budgeted rule as engine does");
    for m in [RenderMethod::QuadPerturbed, RenderMethod::QuadInterleaved, RenderMethod::QuadStratified] {
        let e = make_lighting(m, Some(&set), &map, RqmcSampling::Env, 1, 1).err().expect("refused");
        assert!(e.to_string().contains("residual"), "{m:?}: {e}");
    }
}

/// The lights are shadowed, the residual is not: under a rule whose only light is below an
/// opaque roof, the plane under the roof gets exactly the residual's irradiance.
#[test]
fn engine_shadows_the_lights_only() {
    let map = common::synthetic(64, |_| [1.0; 3]);
    let mut c = [[0.0; 3]; 9];
    c[0] = [(4.0 * PI).sqrt(); 3];
    let up = Vec3::new(0.0, 1.0, 0.0);
    let with_light = EngineLighting::new(vec![LightSample { direction: up, weight_rgb: [10.0; 3] }], c, IRRADIANCE_WINDOW);
    // A big roof (two triangles at height 2) over the whole view.
    let roof = TriangleMesh {
        positions: vec![Vec3::new(-50.0, 2.0, -50.0), Vec3::new(50.0, 2.0, -50.0), Vec3::new(50.0, 2.0, 50.0), Vec3::new(-50.0, 2.0, 50.0)],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    };
    let mut scene = plane(0.5);
    scene.meshes.push(MeshInstance { name: "roof".into(), mesh: roof, albedo: [0.5; 3], smooth_normals: false });
    scene.camera = Camera { position: Vec3::new(0.0, 1.0, 0.0), look_at: Vec3::new(0.0, 0.0, 0.0), up: Vec3::Z, fov_deg: 60.0 };
    let accel = SceneAccel::build(&scene).unwrap();
    let out = render(&scene, &accel, &with_light, &map, &RenderSettings { spp: 1, background: Background::None, ..Default::default() }, None).unwrap();
    for p in &out.image.data {
        assert!((p[0] as f64 - 0.5).abs() < 1e-4, "{p:?}: the residual's ρ L alone, the light shadowed");
    }
}

/// EEVEE's sun extraction on a sky below the threshold plus a disc above it: the sun is the
/// disc's excess over the threshold (hue kept: scaled by T / max channel), at the disc's
/// centre; the residual is the clamped map.
#[test]
fn eevee_sun_takes_the_excess_over_the_threshold() {
    let dir = Vec3::new(-0.4, 0.6, 0.5).normalized();
    let map = sun_map(256, dir, 500.0);
    let set = eevee_sun(&map, BLENDER_DEFAULT_THRESHOLD);
    assert_partition(&map, &set, "eevee-sun");
    assert_eq!(set.rules[0].lights.len(), 1);
    let sun = &set.rules[0].lights[0];
    assert!(angle_between(sun.direction, dir).to_degrees() < 1.0, "direction {:?} vs {dir:?}", sun.direction);
    let (w, h) = (map.width(), map.height());
    let mut want = [0.0f64; 3];
    let mut mean = Vec3::ZERO;
    for y in 0..h {
        for x in 0..w {
            let p = map.image.data[y * w + x];
            if p[0] > 10.0 {
                let a = map.pixel_solid_angle_sr(x, y);
                let excess = p.map(|v| v as f64 * (1.0 - 10.0 / p[0] as f64));
                for c in 0..3 {
                    want[c] += a * excess[c];
                }
                mean += map.pixel_direction(x, y).unwrap() * (a * (excess[0].powi(2) + excess[1].powi(2) + excess[2].powi(2)).sqrt());
            }
        }
    }
    for c in 0..3 {
        assert!((sun.weight_rgb[c] - want[c]).abs() <= 1e-9 * want[c], "{:?} vs {want:?}", sun.weight_rgb);
    }
    assert!(angle_between(sun.direction, mean.normalized()) < 1e-9, "the weighted mean direction");
    // No pixel above the threshold: no light, the whole map in the residual.
    let dim = common::synthetic(64, |_| [1.0, 2.0, 3.0]);
    let none = eevee_sun(&dim, BLENDER_DEFAULT_THRESHOLD);
    assert!(none.rules[0].lights.is_empty());
    assert_partition(&dim, &none, "eevee-sun, no sun");
}

/// Filament's estimate on a small bright disc: the direction is the disc's, the colour is the
/// SH irradiance at that normal — for a (nearly) delta lobe of energy S that is
/// S (¼ + w₁/2 + 5w₂/16) under the window — and the residual has the light's own projection
/// subtracted.
#[test]
fn filament_finds_a_single_lobe() {
    let dir = Vec3::new(0.5, 0.4, -0.6).normalized();
    let cos_r = 1.5f64.to_radians().cos();
    let map = common::synthetic(512, |d| if d.dot(dir) >= cos_r { [100.0, 80.0, 60.0] } else { [0.0; 3] });
    let (t, c) = project_sh2(&map);
    assert!(angle_between(direction_estimate(&c), dir).to_degrees() < 0.1, "{:?}", direction_estimate(&c));
    let set = filament_sh(&map);
    assert_partition(&map, &set, "filament-sh");
    let l = &set.rules[0].lights[0];
    let w = IRRADIANCE_WINDOW;
    let k1 = 0.25 + 0.5 * w[1] + 5.0 / 16.0 * w[2];
    for ch in 0..3 {
        assert!((l.weight_rgb[ch] - k1 * t[ch]).abs() <= 2e-3 * t[ch], "{:?} vs {k1} × {t:?}", l.weight_rgb);
    }
    // Without band 1 the light points up.
    assert_eq!(direction_estimate(&[[0.0; 3]; 9]), Vec3::new(0.0, 1.0, 0.0));
}

/// Median cut plus SH: at most K lights, each owning its pixels with their exact energy, the
/// heaviest of the F·K regions; the partition holds.
#[test]
fn median_cut_ambient_partition() {
    let map = sun_map(128, Vec3::new(0.2, 0.9, 0.1).normalized(), 3000.0);
    for (k, f) in [(1, 4), (4, 4), (8, 2)] {
        let set = median_cut_ambient(&map, k, f).unwrap();
        assert!(set.rules[0].lights.len() <= k && !set.rules[0].lights.is_empty());
        assert_partition(&map, &set, &format!("median-cut K={k} F={f}"));
        let weights: Vec<f64> = set.rules[0].lights.iter().map(|l| l.weight_rgb[1]).collect();
        assert!(weights.windows(2).all(|p| p[0] >= p[1] * 0.999), "heaviest first: {weights:?}");
    }
}

/// Every light set of the measure on shared maps keeps Σ B + residual = ∫ L dω to 1e-6.
#[test]
fn every_light_set_partitions_shared_maps() {
    for name in ["rooitou_park_1k.hdr", "st_fagans_interior_1k.hdr"] {
        let Some(map) = common::load_hdri(name) else { return };
        assert_partition(&map, &eevee_sun(&map, BLENDER_DEFAULT_THRESHOLD), &format!("{name} eevee-sun"));
        assert_partition(&map, &filament_sh(&map), &format!("{name} filament-sh"));
        assert_partition(&map, &median_cut_ambient(&map, 4, 4).unwrap(), &format!("{name} median-cut"));
        assert_partition(&map, &build_budget(&map, &BudgetParams { k: 4, ..Default::default() }).unwrap().rules, &format!("{name} budget"));
    }
}
