//! `envquad render`: outputs and sidecar, every method, overrides, comparisons, errors,
//! atomic outputs.

mod common;

use common::*;

const ASSET: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
const SMALL: [&str; 6] = ["--resolution", "40x30", "--spp", "2", "--shadow-rays", "8"];

#[test]
fn render_writes_exr_png_json_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_box(dir.path());
    let out = dir.path().join("img.exr");
    let mut args = vec!["render", "--mesh", s(&mesh), "--method", "quad", "-o", s(&out)];
    args.extend(SMALL);
    let o = envquad(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = stdout(&o);
    assert!(line.contains("eye rays") && line.contains("shadow rays traced") && line.contains("culled") && line.contains("Mrays/s"), "{line}");
    let img = envquad::io::read_image(&out, &Default::default()).unwrap().image;
    assert_eq!((img.width, img.height), (40, 30));
    assert!(img.data.iter().any(|p| p[0] > 0.0));
    assert!(dir.path().join("img.png").is_file());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("img.json")).unwrap()).unwrap();
    assert_eq!(v["method"], "quad");
    assert_eq!(v["resolution"], serde_json::json!([40, 30]));
    assert_eq!(v["spp"], 2);
    assert_eq!(v["shadow_rays_per_eye_ray"], 8, "a rule of N = --shadow-rays lights was built");
    assert_eq!(v["stats"]["eye_rays"], 40 * 30 * 2);
    let traced = v["stats"]["shadow_rays"].as_u64().unwrap();
    let culled = v["stats"]["shadow_rays_culled"].as_u64().unwrap();
    assert!(traced > 0 && culled > 0 && traced + culled <= 40 * 30 * 2 * 8, "{traced} {culled}");
    assert!(v["stats"]["mrays_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(v["triangles"]["triangles"], 12);
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(".tmp-")).collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// The summary names the thread count in the singular for one thread.
#[test]
fn render_summary_counts_threads_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_box(dir.path());
    let out = dir.path().join("img.exr");
    for (threads, want) in [("1", "Mrays/s (1 thread)"), ("2", "Mrays/s (2 threads)")] {
        let mut args = vec!["render", "--mesh", s(&mesh), "--method", "quad", "--threads", threads, "-o", s(&out)];
        args.extend(SMALL);
        let text = ok(&envquad(&args));
        assert!(text.lines().next().unwrap().ends_with(want), "{text}");
    }
}

#[test]
fn every_method_renders_and_compare_reports_errors() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_box(dir.path());
    let reference = dir.path().join("ref.exr");
    let mut args = vec!["render", "--mesh", s(&mesh), "--method", "reference", "--resolution", "40x30", "--spp", "2", "--shadow-rays", "64", "-o", s(&reference), "-q"];
    let o = envquad(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    for (method, extra) in [("quad", &[][..]), ("quad-perturbed", &[][..]), ("quad-interleaved", &["--rules", "4"][..]), ("rqmc", &["--sampling", "cosine"][..]), ("rqmc", &["--sampling", "env"][..])] {
        let out = dir.path().join(format!("{method}.exr"));
        args = vec!["render", "--mesh", s(&mesh), "--method", method, "-o", s(&out), "--compare", s(&reference)];
        args.extend(SMALL);
        args.extend(extra);
        let o = envquad(&args);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
        let text = stdout(&o);
        assert!(text.contains("RMSE") && text.contains("relative MSE"), "{text}");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap()).unwrap();
        let rmse = v["compare"]["rmse"].as_f64().unwrap();
        assert!(rmse > 0.0 && rmse.is_finite(), "{method}: {rmse}");
    }
    // Against itself the error is zero.
    let o = envquad(&["render", "--mesh", s(&mesh), "--method", "reference", "--resolution", "40x30", "--spp", "2", "--shadow-rays", "64", "-o", s(&dir.path().join("again.exr")), "--compare", s(&reference)]);
    assert!(stdout(&o).contains("RMSE 0.000000e0"), "{}", stdout(&o));
    // A size mismatch names the file, before the render (no output).
    let small = dir.path().join("small.exr");
    let args = vec!["render", "--mesh", s(&mesh), "--method", "quad", "--resolution", "20x10", "--spp", "1", "-o", s(&small), "--compare", s(&reference), "-q"];
    assert_one_line_error(&envquad(&args), 4, &["ref.exr", "is 40x30, the render 20x10"]);
    assert!(!small.exists());
    // A reference with a NaN pixel, or none at all, is refused before the render: no output.
    let nan = dir.path().join("nan.pfm");
    let mut px = vec![[0.5f32; 3]; 40 * 30];
    px[7] = [f32::NAN, 0.0, 0.0];
    envquad::io::write_pfm(&nan, &envquad::image::RgbImage::from_data(40, 30, px)).unwrap();
    let out = dir.path().join("never.exr");
    for (reference, what) in [(nan.clone(), "1 pixel of the image to compare with is NaN or infinite"), (dir.path().join("missing.exr"), "missing.exr")] {
        let args = vec!["render", "--mesh", s(&mesh), "--method", "quad", "--resolution", "40x30", "--spp", "1", "-o", s(&out), "--compare", s(&reference), "-q"];
        let o = envquad(&args);
        assert!(stderr(&o).contains(what), "{}", stderr(&o));
        assert_eq!(stderr(&o).trim_end().lines().count(), 1);
        assert!(!out.exists() && !out.with_extension("png").exists(), "an output was written");
    }
}

#[test]
fn a_scene_file_sets_defaults_and_flags_override_them() {
    let dir = tempfile::tempdir().unwrap();
    write_box(dir.path());
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        "resolution = [24, 16]\n[camera]\nposition = [2, 2, 3]\nlook_at = [0, 0.4, 0]\n[ground]\nheight = 0\nsize = 10\n[[mesh]]\npath = \"box.obj\"\nrotate_deg = [0, 30, 0]\n[render]\nmethod = \"rqmc\"\nspp = 3\nshadow_rays = 4\nbackground = \"none\"\n",
    )
    .unwrap();
    let out = dir.path().join("a.exr");
    let o = envquad(&["render", "--scene", s(&scene), "-o", s(&out), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["method"], "rqmc");
    assert_eq!(v["resolution"], serde_json::json!([24, 16]));
    assert_eq!(v["spp"], 3);
    assert_eq!(v["shadow_rays_per_eye_ray"], 4);
    assert_eq!(v["background"], "none");
    let o = envquad(&["render", "--scene", s(&scene), "-o", s(&out), "--json", "--method", "quad", "--spp", "1", "--resolution", "8x6"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((v["method"].as_str(), v["spp"].as_u64()), (Some("quad"), Some(1)));
    assert_eq!(v["resolution"], serde_json::json!([8, 6]));
    // A bad value in [render] names the scene file.
    std::fs::write(&scene, "[camera]\nposition = [2, 2, 3]\nlook_at = [0, 0, 0]\n[render]\nmethod = \"path-tracing\"\n").unwrap();
    assert_one_line_error(&envquad(&["render", "--scene", s(&scene), "-o", s(&out)]), 4, &["scene.toml", "path-tracing"]);
}

#[test]
fn the_same_seed_gives_the_same_file_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_box(dir.path());
    let mut files = Vec::new();
    for (t, seed) in [("1", "5"), ("2", "5"), ("2", "6")] {
        let out = dir.path().join(format!("t{t}s{seed}.exr"));
        let mut args = vec!["render", "--mesh", s(&mesh), "--method", "quad-perturbed", "--threads", t, "--seed", seed, "-o", s(&out), "-q"];
        args.extend(SMALL);
        let o = envquad(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        files.push(envquad::io::read_image(&out, &Default::default()).unwrap().image);
    }
    assert_eq!(files[0], files[1], "threads must not change the image");
    assert_ne!(files[1], files[2], "another seed, another image");
}

#[test]
fn bad_inputs_give_one_line_errors_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_box(dir.path());
    let out = dir.path().join("o.exr");
    let scene = dir.path().join("bad.toml");
    std::fs::write(&scene, "[camera]\nposition = [0, 1, 2]\nlook_at = [0, 0 0]\n").unwrap();
    assert_one_line_error(&envquad(&["render", "--scene", s(&scene), "-o", s(&out)]), 3, &["bad.toml", "line 3"]);
    std::fs::write(&scene, "[camera]\nposition = [0, 1, 2]\n").unwrap();
    assert_one_line_error(&envquad(&["render", "--scene", s(&scene), "-o", s(&out)]), 3, &["bad.toml", "look_at"]);
    std::fs::write(&scene, "[camera]\nposition = [0, 1, 2]\nlook_at = [0, 0, 0]\nfov_deg = -5\n").unwrap();
    assert_one_line_error(&envquad(&["render", "--scene", s(&scene), "-o", s(&out)]), 4, &["bad.toml", "fov_deg"]);
    std::fs::write(&scene, "[camera]\nposition = [0, 1, 2]\nlook_at = [0, 0, 0]\n[[mesh]]\npath = \"missing.ply\"\n").unwrap();
    assert_one_line_error(&envquad(&["render", "--scene", s(&scene), "-o", s(&out)]), 5, &["missing.ply", "bad.toml"]);
    assert_one_line_error(&envquad(&["render", "--mesh", s(&dir.path().join("nope.obj")), "-o", s(&out)]), 5, &["nope.obj"]);
    assert_one_line_error(&envquad(&["render", "--mesh", s(&mesh), "--env", s(&dir.path().join("nope.hdr")), "-o", s(&out)]), 5, &["nope.hdr"]);
    assert_one_line_error(&envquad(&["render", "--mesh", s(&mesh), "-o", s(&dir.path().join("img.png"))]), 2, &[".exr"]);
    assert_one_line_error(&envquad(&["render", "--mesh", s(&mesh), "-o", s(&dir.path().join("no/such/dir/o.exr"))]), 5, &["no/such/dir"]);
    assert_one_line_error(&envquad(&["render", "-o", s(&out)]), 2, &["--scene", "--mesh"]);
    assert_one_line_error(&envquad(&["render", "--mesh", s(&mesh), "--resolution", "big", "-o", s(&out)]), 2, &["WxH"]);
    // A single rule cannot drive quad-interleaved.
    let rule = dir.path().join("r.json");
    assert!(envquad(&["build", "-n", "8", "-o", s(&rule), "-q"]).status.success());
    assert_one_line_error(&envquad(&["render", "--mesh", s(&mesh), "--rule", s(&rule), "--method", "quad-interleaved", "-o", s(&out)]), 4, &["interleaved"]);
    // A rule built for another rotation of the map.
    assert_one_line_error(&envquad(&["render", "--mesh", s(&mesh), "--rule", s(&rule), "--rotate", "30", "--method", "quad", "-o", s(&out)]), 4, &["r.json", "rotated"]);
    assert!(!out.exists() && !out.with_extension("png").exists() && !out.with_extension("json").exists());
}

/// `--scene` or `--mesh` is required: the help says so (usage line and both options), and
/// a command line with neither (--env does not stand in for them) is refused before any
/// work with one line naming both; both together are refused too.
#[test]
fn render_help_and_error_say_that_scene_or_mesh_is_required() {
    let help = ok(&envquad(&["render", "--help"]));
    let usage = help.lines().find(|l| l.starts_with("Usage:")).unwrap_or_else(|| panic!("no usage line: {help}"));
    assert!(usage.contains("<--scene <FILE>|--mesh <FILE>>"), "{usage}");
    assert_eq!(help.matches("One of --scene and --mesh is required").count(), 2, "{help}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.exr");
    let o = envquad(&["render", "--env", ASSET, "--method", "quad", "--resolution", "16x12", "-o", s(&out)]);
    assert_one_line_error(&o, 2, &["required", "--scene <FILE>", "--mesh <FILE>", "(see 'envquad render --help')"]);
    let mesh = write_box(dir.path());
    let o = envquad(&["render", "--scene", s(&mesh), "--mesh", s(&mesh), "-o", s(&out)]);
    assert_one_line_error(&o, 2, &["'--scene <FILE>' cannot be used with '--mesh <FILE>'"]);
    assert!(!out.exists());
}

#[test]
fn a_failed_write_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_box(dir.path());
    let out = dir.path().join("o.exr");
    // The PNG's name is taken by a folder: the render is refused before any work, and
    // nothing is written (no EXR without its sidecars, no temporary files).
    std::fs::create_dir(dir.path().join("o.png")).unwrap();
    let mut args = vec!["render", "--mesh", s(&mesh), "--method", "quad", "-o", s(&out)];
    args.extend(SMALL);
    let o = envquad(&args);
    assert_one_line_error(&o, 5, &["o.png"]);
    let names: Vec<String> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.contains(".tmp-")), "{names:?}");
    assert!(!out.with_extension("json").exists(), "{names:?}");
    assert!(!out.exists(), "the EXR was written without its PNG: {names:?}");
    assert!(!stdout(&o).contains("eye rays"), "it rendered before refusing: {}", stdout(&o));
}

/// `--mesh-rotate DEG` turns the --mesh file about +Y before framing, and the sidecar records
/// it. The embedded Spot faces +Z, the camera's side: with the default (0) it is seen from the
/// front, and the distributed Spot (facing −Z, ../shared) turned by 180 gives the same image.
#[test]
fn mesh_rotate_turns_the_mesh_and_spot_faces_the_camera() {
    let dir = tempfile::tempdir().unwrap();
    let spot = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/spot.obj");
    let render = |mesh: &str, extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        let mut args = vec!["render", "--mesh", mesh, "--method", "quad", "-o", s(&out), "-q"];
        args.extend(SMALL);
        args.extend(extra);
        ok(&envquad(&args));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap()).unwrap();
        (envquad::io::read_image(&out, &Default::default()).unwrap().image, v)
    };
    let (front, v) = render(spot, &[], "front.exr");
    assert_eq!(v["mesh_rotate_deg"], 0.0);
    let (back, v) = render(spot, &["--mesh-rotate", "180"], "back.exr");
    assert_eq!(v["mesh_rotate_deg"], 180.0);
    let e = envquad::render::compare(&front, &back).unwrap();
    assert!(e.relative_mse > 1e-3, "turning Spot round changed nothing: {e:?}");
    // A negative angle is an angle, not a flag.
    let (_, v) = render(spot, &["--mesh-rotate", "-90"], "side.exr");
    assert_eq!(v["mesh_rotate_deg"], -90.0);
    if let Some(shared) = envquad_testdata::shared_path("meshes/spot.obj") {
        // The same cow up to rounding (cos 180° is exact, sin 180° is 1.2e-16).
        let (turned, _) = render(s(&shared), &["--mesh-rotate", "180"], "shared.exr");
        let e = envquad::render::compare(&turned, &front).unwrap();
        assert!(e.relative_mse < 1e-4, "{e:?}");
    }
    // Refused: a rotation that is not a number of degrees, and the mesh options with a scene file.
    let out = dir.path().join("x.exr");
    assert_one_line_error(&envquad(&["render", "--mesh", spot, "--mesh-rotate", "inf", "-o", s(&out)]), 2, &["--mesh-rotate must be a finite number"]);
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, format!("[[mesh]]\npath = \"{spot}\"\n")).unwrap();
    assert_one_line_error(&envquad(&["render", "--scene", s(&scene), "--mesh-rotate", "90", "-o", s(&out)]), 2, &["--mesh-rotate", "scene file"]);
    assert!(!out.exists());
}
