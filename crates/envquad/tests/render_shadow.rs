//! A delta light and a floating square: the shadow falls exactly where geometry puts it.
//!
//! The camera looks straight down at the plane y = 0; a square occluder floats at height h
//! (chosen per light so that the shadow lands beside the occluder's image). For a light
//! from unit direction d, the square's shadow is the square shifted by −h (d.x, d.z)/d.y. Each pixel's footprint is bounded by its four corner rays: pixels whose
//! whole footprint lies in the shadow must be exactly 0, pixels whose footprint is clear of
//! shadow and occluder must be exactly lit, boundary pixels are not judged.

mod common;
#[path = "render_helpers.rs"]
mod helpers;

use envquad::construct::{build, BuildParams};
use envquad::render::{Background, QuadratureLighting, RenderSettings, RqmcLighting, RqmcSampling};
use envquad::scene::Scene;
use envquad::sphere::Vec3;
use helpers::*;
use std::f64::consts::PI;

const RHO: f64 = 0.6;
const X0: f64 = -0.5;
const X1: f64 = 0.4;
const Z0: f64 = -0.3;
const Z1: f64 = 0.5;

#[derive(Debug, PartialEq)]
enum Class {
    Shadow,
    Lit,
    Occluder,
    Boundary,
}

/// Classifies every pixel for a light from `d`, with `margin` of slack around the shadow.
fn classify(scene: &Scene, d: Vec3, h: f64, margin: f64) -> Vec<Class> {
    let cam = scene.camera.rays(scene.width, scene.height).unwrap();
    let o = cam.origin();
    // Shadow rectangle of the square.
    let (sx, sz) = (-d.x / d.y * h, -d.z / d.y * h);
    let (a0, a1, b0, b1) = (X0 + sx, X1 + sx, Z0 + sz, Z1 + sz);
    let mut out = Vec::new();
    for y in 0..scene.height {
        for x in 0..scene.width {
            let corners: Vec<(f64, f64, bool)> = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .iter()
                .map(|&(cx, cy)| {
                    let r = cam.direction(x as f64 + cx, y as f64 + cy);
                    let at = |h: f64| o + r * ((h - o.y) / r.y);
                    let q = at(h);
                    let on_occluder = q.x >= X0 && q.x <= X1 && q.z >= Z0 && q.z <= Z1;
                    let p = at(0.0);
                    (p.x, p.z, on_occluder)
                })
                .collect();
            let occ = corners.iter().filter(|c| c.2).count();
            let class = if occ == 4 {
                Class::Occluder
            } else if occ > 0 {
                Class::Boundary
            } else if corners.iter().all(|&(px, pz, _)| px > a0 + margin && px < a1 - margin && pz > b0 + margin && pz < b1 - margin) {
                Class::Shadow
            } else if corners.iter().all(|c| c.0 < a0 - margin)
                || corners.iter().all(|c| c.0 > a1 + margin)
                || corners.iter().all(|c| c.1 < b0 - margin)
                || corners.iter().all(|c| c.1 > b1 + margin)
            {
                Class::Lit
            } else {
                Class::Boundary
            };
            out.push(class);
        }
    }
    out
}

/// The occluder height that shifts the shadow by about 1.1 for a light from `d`.
fn height_for(d: Vec3) -> f64 {
    (1.1 * d.y / (d.x * d.x + d.z * d.z).sqrt()).clamp(0.2, 2.0)
}

fn scene(h: f64) -> Scene {
    top_down_scene(vec![square(X0, X1, Z0, Z1, h)], RHO, 6.0, 40.0, 64, 64)
}

fn check(img: &envquad::image::RgbImage, classes: &[Class], lit: f64, tol: f64, what: &str) {
    let (mut n_shadow, mut n_lit, mut n_occ) = (0, 0, 0);
    for (i, (p, c)) in img.data.iter().zip(classes).enumerate() {
        let (x, y) = (i % img.width, i / img.width);
        match c {
            Class::Shadow => {
                n_shadow += 1;
                assert_eq!(p[0], 0.0, "{what}: pixel ({x}, {y}) should be in shadow, got {p:?}");
            }
            Class::Lit | Class::Occluder => {
                if *c == Class::Lit {
                    n_lit += 1;
                } else {
                    n_occ += 1;
                }
                assert!((p[0] as f64 - lit).abs() <= tol * lit, "{what}: pixel ({x}, {y}) {c:?} should be {lit}, got {p:?}");
            }
            Class::Boundary => {}
        }
    }
    eprintln!("{what}: {n_shadow} shadow, {n_lit} lit, {n_occ} occluder pixels judged");
    assert!(n_shadow > 40 && n_lit > 1500 && n_occ > 100, "{what}: too few pixels judged ({n_shadow}, {n_lit}, {n_occ})");
}

#[test]
fn hand_made_light_casts_the_analytic_shadow() {
    let d = Vec3::new(0.5, 1.0, 0.3).normalized();
    let b = 3.0;
    let set = rule_set(vec![light(d, b)]);
    let map = constant_map(8, 0.0);
    let q = QuadratureLighting::single(&set.rules[0]);
    let h = height_for(d);
    let s = scene(h);
    let out = render_with(&s, &q, &map, &RenderSettings { spp: 4, seed: 2, background: Background::None, ..Default::default() });
    check(&out.image, &classify(&s, d, h, 1e-9), RHO / PI * b * d.y, 1e-5, "hand-made light");
}

#[test]
fn delta_map_rule_and_env_sampling_cast_the_same_shadow() {
    // One lit pixel of a 512×256 map, 0.7° wide: about 47° above the horizon.
    let (w, px, py) = (512usize, 80usize, 60usize);
    let map = delta_map(w, px, py, [5000.0, 4000.0, 3000.0]);
    let centre = map.pixel_direction(px, py).unwrap();
    let sr = map.pixel_solid_angle_sr(px, py);
    // A rule of one light: its direction is the pixel's (within the pixel), its weight the
    // pixel's radiance × solid angle.
    let rules = build(&map, &BuildParams { n: 1, ..Default::default() }, None).unwrap().rules;
    let l = &rules.rules[0].lights[0];
    assert!(envquad::sphere::angle_between(l.direction, centre) < 0.7f64.to_radians(), "{:?} vs {centre:?}", l.direction);
    assert!((l.weight_rgb[0] - 5000.0 * sr).abs() < 1e-6 * 5000.0 * sr, "{:?}", l.weight_rgb);
    let h = height_for(centre);
    let s = scene(h);
    let settings = RenderSettings { spp: 4, seed: 5, background: Background::None, ..Default::default() };
    let q = QuadratureLighting::single(&rules.rules[0]);
    let out = render_with(&s, &q, &map, &settings);
    check(&out.image, &classify(&s, l.direction, h, 1e-9), RHO / PI * l.weight_rgb[0] * l.direction.y, 1e-5, "rule N = 1");
    // Env sampling draws every direction inside the pixel: the shadow may move by the
    // pixel's angular size (0.7° at height 1: about 0.03), the lit value by its cosine range.
    let env = RqmcLighting::new(&map, RqmcSampling::Env, 8, 1).unwrap();
    let out = render_with(&s, &env, &map, &settings);
    check(&out.image, &classify(&s, centre, h, 0.04), RHO / PI * 5000.0 * sr * centre.y, 0.01, "env sampling");
}

#[test]
fn shared_spot1lux_map_shadow() {
    let Some(data) = common::shared_data() else { return };
    let map = envquad::envmap::load(&data.join("hdri/spot1Lux.hdr"), &Default::default()).unwrap();
    let rules = build(&map, &BuildParams { n: 1, ..Default::default() }, None).unwrap().rules;
    let l = &rules.rules[0].lights[0];
    // The manifest: exactly one non-zero pixel, row 213, column 597.
    let centre = map.pixel_direction(597, 213).unwrap();
    assert!(envquad::sphere::angle_between(l.direction, centre) < 0.36f64.to_radians());
    assert!(l.direction.y > 0.1, "the spot1Lux light is {:.1}° above the horizon", l.direction.y.asin().to_degrees());
    let h = height_for(l.direction);
    let s = scene(h);
    let q = QuadratureLighting::single(&rules.rules[0]);
    let out = render_with(&s, &q, &map, &RenderSettings { spp: 2, seed: 1, background: Background::None, ..Default::default() });
    check(&out.image, &classify(&s, l.direction, h, 1e-9), RHO / PI * l.weight_rgb[0] * l.direction.y, 1e-5, "spot1Lux");
}

/// A UV sphere of `rings × segments` facets.
fn uv_sphere(centre: Vec3, r: f64, rings: usize, segments: usize) -> envquad::scene::TriangleMesh {
    let mut m = envquad::scene::TriangleMesh::default();
    for i in 0..=rings {
        let t = PI * i as f64 / rings as f64;
        for j in 0..segments {
            let p = 2.0 * PI * j as f64 / segments as f64;
            m.positions.push(centre + Vec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin()) * r);
        }
    }
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = ((i * segments + j) as u32, (i * segments + (j + 1) % segments) as u32);
            let (c, d) = (a + segments as u32, b + segments as u32);
            m.triangles.push([a, c, d]);
            m.triangles.push([a, d, b]);
        }
    }
    m
}

#[test]
fn smooth_shading_has_no_faceted_self_shadow_at_the_terminator() {
    // A coarse smooth sphere (6 × 10 facets) lit from the side: wherever the shading normal
    // faces the light, the point must be lit. Without the terminator fix (shadow rays from
    // the hit point itself) facets whose geometric normal faces away shadow themselves.
    let d = Vec3::new(1.0, 0.15, 0.2).normalized();
    let b = 2.0;
    let set = rule_set(vec![light(d, b)]);
    let map = constant_map(8, 0.0);
    let mut scene = top_down_scene(vec![], RHO, 6.0, 25.0, 64, 64);
    scene.ground = None;
    scene.meshes.push(envquad::scene::MeshInstance { name: "sphere".into(), mesh: uv_sphere(Vec3::new(0.0, 0.0, 0.0), 1.0, 6, 10), albedo: [RHO; 3], smooth_normals: true });
    let accel = envquad::render::SceneAccel::build(&scene).unwrap();
    let out = envquad::render::render(&scene, &accel, &QuadratureLighting::single(&set.rules[0]), &map, &RenderSettings { spp: 1, seed: 1, background: Background::None, ..Default::default() }, None).unwrap();
    let cam = scene.camera.rays(64, 64).unwrap();
    let mut judged = 0;
    for y in 0..64 {
        for x in 0..64 {
            // Judge pixels whose whole footprint faces the light clearly.
            let cos: Vec<f64> = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.5, 0.5)]
                .iter()
                .filter_map(|&(cx, cy)| accel.intersect(cam.origin(), cam.direction(x as f64 + cx, y as f64 + cy)).map(|h| h.shading_normal.dot(d)))
                .collect();
            if cos.len() == 5 && cos.iter().all(|&c| c > 0.02) {
                judged += 1;
                let v = out.image.get(x, y)[0] as f64;
                let lo = RHO / PI * b * cos.iter().cloned().fold(f64::INFINITY, f64::min);
                assert!(v >= 0.999 * lo, "pixel ({x}, {y}) faces the light (⟨n_s, ω⟩ ≥ {:.3}, so ≥ {lo}) but got {v}: self-shadowed", lo / (RHO / PI * b));
            }
        }
    }
    assert!(judged > 400, "{judged} pixels judged");
}
