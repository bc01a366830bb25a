//! Bad data handed to the library in memory, with no file reader in between (what a binding
//! passes from arrays): every case is a typed error naming the data and the problem, never a
//! panic and never NaN in the output.

use envquad::construct::{build, BuildParams, Method, Norm};
use envquad::envmap::{EnvMap, Projection};
use envquad::eval::{evaluate, EvalOptions};
use envquad::image::RgbImage;
use envquad::Error;

fn ones(w: usize, h: usize) -> RgbImage {
    RgbImage::from_data(w, h, vec![[1.0; 3]; w * h])
}

/// The context and message of an [`Error::InvalidInput`]; fails on any other outcome.
fn invalid_input<T>(r: envquad::Result<T>) -> (String, String) {
    match r {
        Err(Error::InvalidInput { context, message }) => (context, message),
        Err(e) => panic!("expected an InvalidInput error, got {e:?}"),
        Ok(_) => panic!("expected an InvalidInput error, got Ok"),
    }
}

#[test]
fn try_new_refuses_nan_infinite_and_negative_pixels_naming_the_first() {
    for (v, shown) in [(f32::NAN, "NaN"), (f32::INFINITY, "inf"), (f32::NEG_INFINITY, "-inf"), (-1.0, "-1.0")] {
        let mut img = ones(64, 32);
        img.data[100] = [1.0, v, 0.5];
        img.data[2000] = [v; 3];
        let (context, message) = invalid_input(EnvMap::try_new(img, Projection::LatLong, "map"));
        assert_eq!(context, "map");
        assert!(message.contains("2 pixels are NaN, infinite or negative"), "{message}");
        assert!(message.contains(&format!("the first is (36, 1) = [1.0, {shown}, 0.5]")), "{message}");
    }
    let mut img = ones(64, 32);
    img.data[64 * 31 + 63] = [0.0, 0.0, -1e-30];
    let (_, message) = invalid_input(EnvMap::try_new(img, Projection::LatLong, "sky"));
    assert!(message.contains("1 pixel is NaN, infinite or negative") && message.contains("(63, 31) = [0.0, 0.0, -1e-30]"), "{message}");
    // Zero and negative zero are radiance like any other.
    let mut img = ones(64, 32);
    img.data[5] = [0.0, -0.0, 0.0];
    let map = EnvMap::try_new(img, Projection::LatLong, "map").unwrap();
    assert_eq!(map.image.data[5], [0.0, -0.0, 0.0]);
}

#[test]
fn try_new_refuses_a_zero_sized_image_and_a_short_pixel_vector() {
    for p in Projection::ALL {
        let (context, message) = invalid_input(EnvMap::try_new(RgbImage::new(0, 0), p, "map"));
        assert_eq!(context, "map");
        assert!(message.contains("zero-sized image (0x0)"), "{p:?}: {message}");
    }
    let short = RgbImage { width: 64, height: 32, data: vec![[1.0; 3]; 100] };
    let (_, message) = invalid_input(EnvMap::try_new(short, Projection::LatLong, "map"));
    assert!(message.contains("64x32 but holds 100 pixels"), "{message}");
}

/// A 64×32 lat-long map of 1 with one pixel `[1, v, 1]`, made without checks.
fn unchecked_map_with(v: f32) -> EnvMap {
    let mut img = ones(64, 32);
    img.data[100] = [1.0, v, 1.0];
    EnvMap::new(img, Projection::LatLong)
}

#[test]
fn build_and_evaluate_refuse_a_map_whose_total_is_not_finite() {
    let good = build(&EnvMap::new(ones(64, 32), Projection::LatLong), &BuildParams { n: 8, ..Default::default() }, None).unwrap().rules;
    for v in [f32::NAN, f32::INFINITY] {
        let map = unchecked_map_with(v);
        // The max norm ignores a NaN channel (f64::max), so its mass stays finite: only the
        // RGB total shows it.
        for norm in [Norm::Luminance, Norm::Max] {
            for method in [Method::Incremental, Method::Lloyd, Method::Interleaved, Method::MedianCut, Method::VarianceMin] {
                let p = BuildParams { method, n: 8, m: 2, norm, ..Default::default() };
                let (context, message) = invalid_input(build(&map, &p, None));
                assert_eq!(context, "map", "{v} {norm:?} {method:?}");
                assert!(message.contains("not a finite number") || message.contains("is not finite"), "{v} {norm:?} {method:?}: {message}");
                assert!(message.contains("NaN or infinite"), "{message}");
            }
        }
        let (context, message) = invalid_input(evaluate(&map, &good, &EvalOptions { normals: 16, ..Default::default() }));
        assert_eq!(context, "map");
        assert!(message.contains("is not finite"), "{message}");
    }
    // A named map is named.
    let mut map = unchecked_map_with(f32::NAN);
    map.source.file = "sky.exr".into();
    let (context, _) = invalid_input(build(&map, &BuildParams { n: 8, ..Default::default() }, None));
    assert_eq!(context, "sky.exr");
}

#[test]
fn build_and_evaluate_refuse_a_map_whose_size_does_not_fit_its_projection() {
    let p4 = BuildParams { n: 4, ..Default::default() };
    let cases = [
        (EnvMap::new(RgbImage::new(0, 0), Projection::CubeStrip), "zero-sized image (0x0)"),
        (EnvMap::new(RgbImage::new(0, 0), Projection::LatLong), "zero-sized image (0x0)"),
        (EnvMap::new(ones(3, 5), Projection::LatLong), "must be 2:1"),
        (EnvMap::new(ones(8, 8), Projection::HorizontalCross), "must be 4:3"),
        (EnvMap::new(RgbImage { width: 64, height: 32, data: vec![[1.0; 3]; 10] }, Projection::LatLong), "holds 10 pixels"),
    ];
    for (map, expect) in &cases {
        for method in [Method::Incremental, Method::MedianCut] {
            let (context, message) = invalid_input(build(map, &BuildParams { method, ..p4.clone() }, None));
            assert_eq!(context, "map");
            assert!(message.contains(expect), "{method:?}: expected '{expect}' in '{message}'");
        }
        // evaluate refuses it before comparing it with the rule's map.
        let mut rule = build(&EnvMap::new(ones(64, 32), Projection::LatLong), &p4, None).unwrap().rules;
        (rule.source.width, rule.source.height, rule.source.projection) = (map.width(), map.height(), map.projection.name().into());
        let (_, message) = invalid_input(evaluate(map, &rule, &EvalOptions { normals: 4, ..Default::default() }));
        assert!(message.contains(expect), "evaluate: expected '{expect}' in '{message}'");
    }
}

#[test]
fn render_refuses_a_zero_sized_map() {
    use envquad::render::{render, RenderSettings, RqmcLighting, RqmcSampling, SceneAccel};
    use envquad::scene::{Camera, GroundPlane, Scene};
    use envquad::sphere::Vec3;
    let empty = EnvMap::new(RgbImage::new(0, 0), Projection::LatLong);
    let scene = Scene {
        meshes: vec![],
        ground: Some(GroundPlane { height: 0.0, albedo: [0.5; 3], size: None }),
        camera: Camera { position: Vec3::new(0.0, 1.0, 0.0), look_at: Vec3::ZERO, up: Vec3::Z, fov_deg: 60.0 },
        width: 4,
        height: 4,
    };
    let accel = SceneAccel::build(&scene).unwrap();
    let (_, message) = invalid_input(RqmcLighting::new(&empty, RqmcSampling::Env, 4, 1).map(|_| ()));
    assert!(message.contains("zero-sized image (0x0)"), "{message}");
    let cosine = RqmcLighting::new(&empty, RqmcSampling::Cosine, 4, 1).unwrap();
    let (context, message) = invalid_input(render(&scene, &accel, &cosine, &empty, &RenderSettings { spp: 1, ..Default::default() }, None));
    assert_eq!(context, "map");
    assert!(message.contains("zero-sized image (0x0)"), "{message}");
}

#[test]
fn try_from_data_refuses_a_pixel_vector_of_the_wrong_length() {
    let (context, message) = invalid_input(RgbImage::try_from_data(4, 2, vec![[0.0; 3]; 3]));
    assert_eq!(context, "image");
    assert!(message.contains("a 4x2 image needs 8 pixels, got 3"), "{message}");
    let (_, message) = invalid_input(RgbImage::try_from_data(usize::MAX, 2, vec![]));
    assert!(message.contains("overflow"), "{message}");
    let img = RgbImage::try_from_data(2, 1, vec![[1.0, 2.0, 3.0], [0.5; 3]]).unwrap();
    assert_eq!((img.width, img.height, img.get(1, 0)), (2, 1, [0.5; 3]));
}

#[test]
fn writers_refuse_an_image_whose_pixels_do_not_fill_it() {
    // The fields are public, so a struct literal can break the size invariant.
    let short = RgbImage { width: 4, height: 2, data: vec![[1.0; 3]; 3] };
    let dir = tempfile::tempdir().unwrap();
    for ext in ["exr", "hdr", "pfm", "png"] {
        let path = dir.path().join(format!("short.{ext}"));
        match envquad::io::write_image(&path, &short) {
            Err(Error::InvalidArgument(m)) => assert!(m.contains("4x2 image that holds 3 pixels") && m.contains(&format!("short.{ext}")), "{m}"),
            other => panic!("{ext}: expected InvalidArgument, got {other:?}"),
        }
        assert!(!path.exists(), "{ext}: nothing written");
    }
    let set = build(&EnvMap::new(ones(8, 4), Projection::LatLong), &BuildParams { n: 2, ..Default::default() }, None).unwrap().rules;
    match envquad::export::embedded_rule_exr_bytes(&RgbImage { width: 8, height: 4, data: vec![[1.0; 3]; 31] }, Projection::LatLong, &set, std::path::Path::new("e.exr")) {
        Err(Error::InvalidArgument(m)) => assert!(m.contains("8x4 image that holds 31 pixels for e.exr"), "{m}"),
        other => panic!("expected InvalidArgument, got {:?}", other.map(|b| b.len())),
    }
}

#[test]
fn a_triangle_index_out_of_range_is_an_error_naming_the_triangle() {
    use envquad::render::SceneAccel;
    use envquad::scene::{Camera, FramingOptions, MeshInstance, Scene, TriangleMesh};
    use envquad::sphere::Vec3;
    let mesh = TriangleMesh { positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z], triangles: vec![[0, 1, 2], [0, 3, 1], [0, 1, 7], [9, 1, 2]] };
    for smooth_normals in [false, true] {
        let scene = Scene {
            meshes: vec![MeshInstance { name: "m.obj".into(), mesh: mesh.clone(), albedo: [0.5; 3], smooth_normals }],
            ground: None,
            camera: Camera { position: Vec3::new(0.0, 0.0, 3.0), look_at: Vec3::ZERO, up: Vec3::Y, fov_deg: 40.0 },
            width: 4,
            height: 4,
        };
        let (context, message) = invalid_input(SceneAccel::build(&scene).map(|_| ()));
        assert_eq!(context, "m.obj");
        assert!(message.contains("triangle 2 [0, 1, 7] uses vertex 7, but the mesh has 4 vertices (2 triangles with an index out of range)"), "{message}");
    }
    let (context, message) = invalid_input(Scene::framed(mesh.clone(), "m.obj", &FramingOptions::default()));
    assert_eq!(context, "m.obj");
    assert!(message.contains("triangle 2"), "{message}");
    // The queries that cannot fail leave such triangles out.
    let n = mesh.vertex_normals();
    assert_eq!(n.len(), 4);
    assert!((n[2] - Vec3::Z).length() < 1e-12 && (n[3] - Vec3::Y).length() < 1e-12, "{n:?}");
    assert_eq!(mesh.bounds(), Some((Vec3::ZERO, Vec3::new(1.0, 1.0, 1.0))));
}

/// A rule of 4 lights on a constant map.
fn small_rule() -> envquad::rule::RuleSet {
    build(&EnvMap::new(ones(64, 32), Projection::LatLong), &BuildParams { n: 4, ..Default::default() }, None).unwrap().rules
}

#[test]
fn exports_refuse_a_nan_rotation_and_lights_no_file_could_hold() {
    use envquad::export::{export, select_lights, ExportOptions, RuleChoice, Target};
    use envquad::sphere::{UpAxis, Vec3, WorldFromEnv};
    let set = small_rule();
    for angle in [f64::NAN, f64::INFINITY] {
        match WorldFromEnv::try_new(UpAxis::Y, angle) {
            Err(Error::InvalidArgument(m)) => assert!(m.contains("finite number of degrees"), "{m}"),
            other => panic!("expected InvalidArgument, got {other:?}"),
        }
        match select_lights(&set, RuleChoice::Default, &WorldFromEnv::new(UpAxis::Y, angle)) {
            Err(Error::InvalidArgument(m)) => assert!(m.contains(&format!("finite number of degrees, got {angle}")), "{m}"),
            other => panic!("expected InvalidArgument, got {other:?}"),
        }
    }
    assert_eq!(WorldFromEnv::try_new(UpAxis::Z, 30.0).unwrap(), WorldFromEnv::new(UpAxis::Z, 30.0));
    // Lights a rule file could not hold, in a rule made in memory.
    type Spoil = fn(&mut envquad::rule::Light);
    let cases: [(Spoil, &str); 5] = [
        (|l| l.direction = Vec3::ZERO, "direction [0, 0, 0] is not a non-zero finite vector"),
        (|l| l.direction = Vec3::new(f64::NAN, 0.0, 1.0), "direction [NaN, 0, 1] is not a non-zero finite vector"),
        (|l| l.weight_rgb[1] = f64::INFINITY, "is not finite and non-negative"),
        (|l| l.weight_rgb[2] = -1.0, "is not finite and non-negative"),
        (|l| l.cone_angle_deg = f64::NAN, "cone angle NaN"),
    ];
    for (spoil, expect) in cases {
        let mut bad = set.clone();
        spoil(&mut bad.rules[0].lights[2]);
        let (context, message) = invalid_input(select_lights(&bad, RuleChoice::Default, &WorldFromEnv::default()));
        assert_eq!(context, "rule");
        assert!(message.starts_with("rules[0].lights[2]: ") && message.contains(expect), "expected '{expect}' in '{message}'");
    }
    let mut inter = build(&EnvMap::new(ones(64, 32), Projection::LatLong), &BuildParams { method: Method::Interleaved, n: 4, m: 2, ..Default::default() }, None).unwrap().rules;
    inter.composite.as_mut().unwrap().lights[5].direction = Vec3::ZERO;
    let (_, message) = invalid_input(select_lights(&inter, RuleChoice::Default, &WorldFromEnv::default()));
    assert!(message.starts_with("composite.lights[5]: direction [0, 0, 0]"), "{message}");
    assert!(select_lights(&inter, RuleChoice::Separate(1), &WorldFromEnv::default()).is_ok(), "the separate rules are untouched");
    // A selection made in memory: export refuses it for every target rather than writing NaN.
    let good = select_lights(&set, RuleChoice::Default, &WorldFromEnv::default()).unwrap();
    for t in Target::ALL {
        let text = export(&good, t, &ExportOptions::default()).unwrap();
        assert!(!text.contains("NaN") && !text.contains("null"), "{t}");
        let mut bad = good.clone();
        bad.lights[1].direction = Vec3::new(f64::NAN, f64::NAN, f64::NAN);
        let (context, message) = invalid_input(export(&bad, t, &ExportOptions::default()));
        assert_eq!(context, "selection");
        assert!(message.contains("light 1 (rule 0, light 1): direction [NaN, NaN, NaN]"), "{t}: {message}");
        let mut bad = good.clone();
        bad.total_rgb[0] = f64::NAN;
        let (_, message) = invalid_input(export(&bad, t, &ExportOptions::default()));
        assert!(message.contains("total [NaN,"), "{t}: {message}");
    }
}

#[test]
fn the_overlay_draws_voronoi_cells_for_rectangles_that_do_not_fit_their_grid() {
    use envquad::viz::{rule_overlay, OverlayOptions};
    // How many pixels of two overlays differ (a pixel dump would be unreadable).
    let differ = |a: &(usize, usize, Vec<[u8; 3]>), b: &(usize, usize, Vec<[u8; 3]>)| {
        assert_eq!((a.0, a.1, a.2.len()), (b.0, b.1, b.2.len()));
        a.2.iter().zip(&b.2).filter(|(p, q)| p != q).count()
    };
    let map = EnvMap::new(ones(64, 32), Projection::LatLong);
    let mut set = build(&map, &BuildParams { method: Method::MedianCut, n: 3, ..Default::default() }, None).unwrap().rules;
    let opts = OverlayOptions { width: 64, cells: true, ..Default::default() };
    let with_rects = rule_overlay(&map, &set, &opts);
    set.method.remove("regions_px");
    let voronoi = rule_overlay(&map, &set, &opts);
    assert!(differ(&with_rects, &voronoi) > 0, "the rectangles' borders are not the Voronoi cells'");
    // A rule made in memory (the reader refuses such files): x0 > x1, a rectangle past the
    // grid's edge. No panic; the Voronoi cells are drawn.
    for bad in [[40, 0, 10, 32], [0, 0, 65, 32], [0, 30, 64, 33]] {
        set.method.insert("regions_px".into(), serde_json::json!({"width": 64, "height": 32, "rects": [bad, [0, 0, 32, 32], [32, 0, 64, 32]]}));
        assert_eq!(differ(&rule_overlay(&map, &set, &opts), &voronoi), 0, "{bad:?}");
    }
}

#[test]
fn figure_helpers_refuse_pixels_that_do_not_fill_their_size() {
    use envquad::render::figure::{compose, resize, Panel};
    let argument = |r: envquad::Result<_>| match r {
        Err(Error::InvalidArgument(m)) => m,
        Err(e) => panic!("expected InvalidArgument, got {e:?}"),
        Ok(_) => panic!("expected InvalidArgument, got Ok"),
    };
    let m = argument(resize(&[], 0, 0, 1, 1).map(|_| ()));
    assert!(m.contains("cannot resize a 0x0 image to 1x1: it has no pixels"), "{m}");
    let m = argument(resize(&[[1, 2, 3]; 5], 2, 3, 1, 1).map(|_| ()));
    assert!(m.contains("2x3 image that holds 5 pixels"), "{m}");
    assert!(resize(&[], 0, 0, 0, 4).unwrap().is_empty());
    assert_eq!(resize(&[[0, 0, 0], [200, 100, 50]], 2, 1, 1, 1).unwrap(), vec![[100, 50, 25]]);
    let good = Panel { width: 4, height: 4, pixels: vec![[9; 3]; 16], label: "ok".into() };
    let short = Panel { width: 4, height: 4, pixels: vec![], label: "x".into() };
    let m = argument(compose(&[good.clone(), short], 2).map(|_| ()));
    assert!(m.contains("figure panel 1 (\"x\") is 4x4 but holds 0 pixels"), "{m}");
    let f = compose(&[good], 1).unwrap();
    assert_eq!(f.pixels.iter().filter(|p| **p == [9; 3]).count(), 16);
    // A preview of width 0 is one pixel, not a panic.
    let preview = envquad::viz::latlong_preview(&EnvMap::new(ones(8, 4), Projection::LatLong), 0);
    assert_eq!((preview.width, preview.height, preview.data), (1, 1, vec![[1.0; 3]]));
}
