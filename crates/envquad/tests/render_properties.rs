//! Properties of the integrator: linearity in the lights, horizon culling, seeds and
//! threads, degenerate triangles.

#[path = "render_helpers.rs"]
mod helpers;

use envquad::construct::{build, BuildParams, Method};
use envquad::render::{
    make_lighting, render, Background, DirectLighting, QuadratureLighting, RenderMethod, RenderSettings, RqmcLighting, RqmcSampling, SceneAccel,
};
use envquad::scene::{Camera, GroundPlane, MeshInstance, Scene, TriangleMesh};
use envquad::sphere::Vec3;
use helpers::*;

/// A lumpy map: a sun, a bright patch and a blue sky gradient.
fn lumpy_map() -> envquad::envmap::EnvMap {
    let sun = Vec3::new(0.6, 0.7, 0.3).normalized();
    let patch = Vec3::new(-0.7, 0.3, -0.6).normalized();
    synthetic_map(128, move |d| {
        let s = if d.dot(sun) > 0.995 { 400.0 } else { 0.0 };
        let p = if d.dot(patch) > 0.9 { 8.0 } else { 0.0 };
        let sky = 0.2 + 0.8 * d.y.max(0.0) as f32;
        [s + p + 0.3 * sky, s + 0.8 * p + 0.5 * sky, s + 0.5 * p + sky]
    })
}

/// A box standing on the ground, a floating square and a tilted triangle, seen at 3/4.
fn occluder_scene(w: usize, h: usize) -> Scene {
    let cube = {
        let mut m = TriangleMesh::default();
        for i in 0..8 {
            m.positions.push(Vec3::new((i & 1) as f64 * 0.6 - 0.3, ((i >> 1) & 1) as f64 * 0.6, ((i >> 2) & 1) as f64 * 0.6 - 0.3));
        }
        for q in [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]] {
            m.triangles.push([q[0], q[1], q[2]]);
            m.triangles.push([q[0], q[2], q[3]]);
        }
        m
    };
    let tri = TriangleMesh {
        positions: vec![Vec3::new(0.5, 0.1, 0.4), Vec3::new(1.1, 0.9, 0.2), Vec3::new(0.7, 0.2, -0.5)],
        triangles: vec![[0, 1, 2]],
    };
    Scene {
        meshes: vec![
            MeshInstance { name: "cube".into(), mesh: cube, albedo: [0.7, 0.6, 0.5], smooth_normals: false },
            MeshInstance { name: "square".into(), mesh: square(-0.9, -0.4, 0.2, 0.7, 0.8), albedo: [0.5; 3], smooth_normals: false },
            MeshInstance { name: "tri".into(), mesh: tri, albedo: [0.9; 3], smooth_normals: true },
        ],
        ground: Some(GroundPlane { height: 0.0, albedo: [0.5; 3], size: Some(6.0) }),
        camera: Camera { position: Vec3::new(1.8, 1.6, 2.4), look_at: Vec3::new(0.0, 0.3, 0.0), up: Vec3::Y, fov_deg: 50.0 },
        width: w,
        height: h,
    }
}

fn settings(spp: usize, seed: u64) -> RenderSettings {
    RenderSettings { spp, seed, background: Background::None, ..Default::default() }
}

#[test]
fn a_rule_renders_as_the_sum_of_its_lights() {
    let map = lumpy_map();
    let rules = build(&map, &BuildParams { n: 12, ..Default::default() }, None).unwrap().rules;
    let scene = occluder_scene(48, 36);
    let accel = SceneAccel::build(&scene).unwrap();
    let s = settings(2, 4);
    let full = render(&scene, &accel, &QuadratureLighting::single(&rules.rules[0]), &map, &s, None).unwrap().image;
    let mut sum = vec![[0.0f64; 3]; full.data.len()];
    for l in &rules.rules[0].lights {
        let one = rule_set(vec![l.clone()]);
        let img = render(&scene, &accel, &QuadratureLighting::single(&one.rules[0]), &map, &s, None).unwrap().image;
        for (a, p) in sum.iter_mut().zip(&img.data) {
            for c in 0..3 {
                a[c] += p[c] as f64;
            }
        }
    }
    let max = full.data.iter().flat_map(|p| p.iter()).fold(0.0f32, |m, &v| m.max(v)) as f64;
    assert!(max > 0.0);
    for (i, (a, p)) in sum.iter().zip(&full.data).enumerate() {
        for c in 0..3 {
            assert!((a[c] - p[c] as f64).abs() <= 1e-5 * max, "pixel {i} channel {c}: rule {} vs sum of lights {}", p[c], a[c]);
        }
    }
}

#[test]
fn horizon_culling_changes_no_pixel() {
    let map = lumpy_map();
    let single = build(&map, &BuildParams { n: 16, ..Default::default() }, None).unwrap().rules;
    let inter = build(&map, &BuildParams { method: Method::Interleaved, n: 8, m: 3, ..Default::default() }, None).unwrap().rules;
    let scene = occluder_scene(40, 30);
    let accel = SceneAccel::build(&scene).unwrap();
    let lightings: Vec<(&str, Box<dyn DirectLighting + '_>)> = vec![
        ("quad", make_lighting(RenderMethod::Quad, Some(&single), &map, RqmcSampling::Env, 0, 1).unwrap()),
        ("quad-perturbed", make_lighting(RenderMethod::QuadPerturbed, Some(&single), &map, RqmcSampling::Env, 0, 1).unwrap()),
        ("quad-interleaved", make_lighting(RenderMethod::QuadInterleaved, Some(&inter), &map, RqmcSampling::Env, 0, 1).unwrap()),
        ("rqmc env", Box::new(RqmcLighting::new(&map, RqmcSampling::Env, 16, 1).unwrap())),
    ];
    for (name, l) in &lightings {
        let mut s = settings(3, 9);
        let culled = render(&scene, &accel, l.as_ref(), &map, &s, None).unwrap();
        s.cull_below_horizon = false;
        let all = render(&scene, &accel, l.as_ref(), &map, &s, None).unwrap();
        assert!(culled.stats.shadow_rays_culled > 0, "{name}: nothing was culled");
        assert_eq!(all.stats.shadow_rays_culled, 0);
        assert_eq!(all.stats.shadow_rays, culled.stats.shadow_rays + culled.stats.shadow_rays_culled, "{name}");
        for (i, (a, b)) in culled.image.data.iter().zip(&all.image.data).enumerate() {
            assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits), "{name}: pixel {i} differs: {a:?} culled vs {b:?} traced");
        }
    }
}

#[test]
fn a_seed_reproduces_the_image_bit_for_bit_on_any_thread_count() {
    let map = lumpy_map();
    let single = build(&map, &BuildParams { n: 8, ..Default::default() }, None).unwrap().rules;
    let scene = occluder_scene(37, 23);
    let accel = SceneAccel::build(&scene).unwrap();
    let perturbed = make_lighting(RenderMethod::QuadPerturbed, Some(&single), &map, RqmcSampling::Env, 0, 1).unwrap();
    let rqmc = RqmcLighting::new(&map, RqmcSampling::Cosine, 8, 1).unwrap();
    for (name, l) in [("perturbed", perturbed.as_ref()), ("rqmc", &rqmc as &dyn DirectLighting)] {
        let mut images = Vec::new();
        for threads in [1, 2, 3] {
            let s = RenderSettings { threads: Some(threads), ..settings(4, 77) };
            images.push(render(&scene, &accel, l, &map, &s, None).unwrap().image);
        }
        let bits = |img: &envquad::image::RgbImage| img.data.iter().flat_map(|p| p.map(f32::to_bits)).collect::<Vec<u32>>();
        assert_eq!(bits(&images[0]), bits(&images[1]), "{name}: 1 vs 2 threads");
        assert_eq!(bits(&images[0]), bits(&images[2]), "{name}: 1 vs 3 threads");
        let other = render(&scene, &accel, l, &map, &RenderSettings { threads: Some(2), ..settings(4, 78) }, None).unwrap().image;
        assert_ne!(bits(&images[0]), bits(&other), "{name}: another seed should give another image");
    }
}

#[test]
fn methods_agree_on_average_with_the_reference() {
    // On a smooth map without occluders in view of most pixels, every method estimates the
    // same integral: their image means agree with the reference to a few percent.
    let map = synthetic_map(64, |d| {
        let v = 0.5 + 0.5 * d.y.max(0.0) as f32 + 0.3 * (d.x as f32).max(0.0);
        [v, 0.8 * v, 0.6 * v]
    });
    let scene = occluder_scene(32, 24);
    let accel = SceneAccel::build(&scene).unwrap();
    let single = build(&map, &BuildParams { n: 64, ..Default::default() }, None).unwrap().rules;
    let inter = build(&map, &BuildParams { method: Method::Interleaved, n: 64, m: 4, ..Default::default() }, None).unwrap().rules;
    let s = settings(4, 3);
    let reference = render(&scene, &accel, make_lighting(RenderMethod::Reference, None, &map, RqmcSampling::Env, 256, 3).unwrap().as_ref(), &map, &s, None).unwrap();
    let m_ref = mean_red(&reference.image);
    for (method, rules, s_rays) in [
        (RenderMethod::Rqmc, None, 32),
        (RenderMethod::Quad, Some(&single), 0),
        (RenderMethod::QuadPerturbed, Some(&single), 0),
        (RenderMethod::QuadInterleaved, Some(&inter), 0),
    ] {
        for sampling in [RqmcSampling::Env, RqmcSampling::Cosine] {
            let l = make_lighting(method, rules, &map, sampling, s_rays, 3).unwrap();
            let out = render(&scene, &accel, l.as_ref(), &map, &s, None).unwrap();
            let m = mean_red(&out.image);
            assert!((m - m_ref).abs() < 0.03 * m_ref, "{} ({sampling:?}): mean {m} vs reference {m_ref}", method.name());
            let e = envquad::render::compare(&out.image, &reference.image).unwrap();
            assert!(e.rmse < 0.2 * m_ref, "{}: RMSE {} vs mean {m_ref}", method.name(), e.rmse);
        }
    }
}

#[test]
fn degenerate_and_nan_triangles_are_skipped_and_counted() {
    let mesh = TriangleMesh {
        positions: vec![
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(0.0, 0.5, 0.5),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(f64::NAN, 0.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 1, 1], [0, 3, 3], [0, 1, 4], [1, 1, 1]],
    };
    let mut scene = occluder_scene(16, 12);
    scene.meshes.push(MeshInstance { name: "bad".into(), mesh, albedo: [0.5; 3], smooth_normals: true });
    let accel = SceneAccel::build(&scene).unwrap();
    let st = accel.stats();
    assert_eq!(st.skipped_degenerate, 3, "{st:?}");
    assert_eq!(st.skipped_nonfinite, 1, "{st:?}");
    assert_eq!(st.triangles_used, st.triangles - 4);
    let map = lumpy_map();
    let rqmc = RqmcLighting::new(&map, RqmcSampling::Env, 8, 1).unwrap();
    let out = render(&scene, &accel, &rqmc, &map, &settings(2, 1), None).unwrap();
    assert!(out.image.data.iter().all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)));
}

#[test]
fn a_mesh_of_only_non_finite_triangles_is_refused() {
    let tri = |p: [Vec3; 3]| TriangleMesh { positions: p.to_vec(), triangles: vec![[0, 1, 2]] };
    let nan = tri([Vec3::new(f64::NAN, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]);
    let inf = tri([Vec3::new(0.0, 0.0, 0.0), Vec3::new(f64::INFINITY, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]);
    for (name, mesh) in [("nan.obj", nan), ("inf.obj", inf)] {
        let mut scene = occluder_scene(4, 3);
        scene.meshes.push(MeshInstance { name: name.into(), mesh, albedo: [0.5; 3], smooth_normals: true });
        let e = SceneAccel::build(&scene).err().expect("refused").to_string();
        assert!(e.starts_with(&format!("{name}: none of its 1 triangle(s) can be rendered: non-finite or overflowing")), "{e}");
    }
}

#[test]
fn a_vertex_beyond_the_coordinate_bound_is_refused_by_name() {
    // Finite, but too large for the BVH's single precision (2e38: obvhs's wide-BVH conversion
    // indexed out of bounds) or for the camera's arithmetic (1e300): refused, naming the
    // mesh, the vertex and the value, whether or not a usable triangle is beside it.
    for (value, axis) in [(2e38, 2), (1e300, 0), (-1.5e12, 1)] {
        let mut far = [0.0; 3];
        far[axis] = value;
        let mesh = TriangleMesh {
            positions: vec![Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.5, 0.5, 0.0), Vec3::new(0.0, 0.5, 0.5), Vec3::from_array(far)],
            triangles: vec![[0, 1, 2], [0, 1, 3]],
        };
        let mut scene = occluder_scene(4, 3);
        scene.meshes.push(MeshInstance { name: "far.obj".into(), mesh: mesh.clone(), albedo: [0.5; 3], smooth_normals: true });
        let e = SceneAccel::build(&scene).err().expect("refused").to_string();
        let want = format!("far.obj: vertex 3 (0-based) at ({:?}, {:?}, {:?}) has {} = {value:e}, beyond the 1e12 in magnitude", far[0], far[1], far[2], ["x", "y", "z"][axis]);
        assert!(e.starts_with(&want), "{e}");
        let e = envquad::scene::Scene::framed(mesh, "far.obj", &Default::default()).expect_err("refused").to_string();
        assert!(e.starts_with(&want), "{e}");
    }
    // At the bound itself the mesh renders, and an unused far vertex does not matter.
    let mesh = TriangleMesh {
        positions: vec![Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.5, 0.5, 0.0), Vec3::new(0.0, 0.5, envquad::scene::MAX_COORDINATE), Vec3::new(1e300, 0.0, 0.0)],
        triangles: vec![[0, 1, 2]],
    };
    let mut scene = occluder_scene(4, 3);
    scene.meshes.push(MeshInstance { name: "edge.obj".into(), mesh, albedo: [0.5; 3], smooth_normals: true });
    let st = SceneAccel::build(&scene).unwrap().stats();
    assert_eq!(st.skipped_nonfinite, 0, "{st:?}");
}

#[test]
fn meshes_of_any_shape_build_their_bvh_in_n_log_n() {
    // PLOC (obvhs's builder) took O(n²) where merge costs tie: 30 000 copies of one triangle
    // took 27 s, 100 000 triangles in a row along x and a 6-million-vertex fan over a minute.
    // The work of the binned-SAH build is counted, not timed.
    let n = 30_000usize;
    let copies = TriangleMesh { positions: vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)], triangles: vec![[0, 1, 2]; n] };
    let row = TriangleMesh {
        positions: (0..n).flat_map(|i| [Vec3::new(i as f64, 0.0, 0.0), Vec3::new(i as f64 + 0.5, 0.0, 0.0), Vec3::new(i as f64, 0.5, 0.0)]).collect(),
        triangles: (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect(),
    };
    let fan_positions: Vec<Vec3> = (0..n + 2).map(|i| { let a = std::f64::consts::TAU * i as f64 / (n + 2) as f64; Vec3::new(a.cos(), a.sin(), 0.0) }).collect();
    let mut fan_triangles = Vec::new();
    for k in 1..n as u32 + 1 {
        fan_triangles.push([0, k, k + 1]);
    }
    let fan = TriangleMesh { positions: fan_positions, triangles: fan_triangles };
    for (name, mesh) in [("copies", copies), ("row", row), ("fan", fan)] {
        let mut scene = occluder_scene(4, 3);
        scene.meshes = vec![MeshInstance { name: name.into(), mesh, albedo: [0.5; 3], smooth_normals: false }];
        let st = SceneAccel::build(&scene).unwrap().stats();
        assert_eq!(st.triangles_used, n, "{name}: {st:?}");
        let bound = n as f64 * ((n as f64).log2() + 4.0);
        assert!((st.bvh_primitive_visits as f64) <= bound, "{name}: {} visits > n (log2 n + 4) = {bound}", st.bvh_primitive_visits);
    }
}
