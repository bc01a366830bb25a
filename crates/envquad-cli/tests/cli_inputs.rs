//! Bad or mismatched inputs across subcommands: render's map options, the reference's shadow
//! rays, rules checked against their maps (size, projection, orientation, total ∫ L dω),
//! rule files that are not rule files, `--threads 0`, meshes with no usable triangle,
//! `convert --rotate/--up`.

mod common;

use common::*;

use envquad::image::RgbImage;
use std::path::{Path, PathBuf};

const ASSET: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
const TINY: [&str; 6] = ["--resolution", "8x6", "--spp", "1", "--shadow-rays", "4"];

/// A W×H lat-long map: dim grey with one bright pixel at (bx, by), written as PFM.
fn write_map(dir: &Path, name: &str, w: usize, h: usize, bright: (usize, usize), nan: bool) -> PathBuf {
    let mut data = vec![[0.1f32, 0.2, 0.3]; w * h];
    data[bright.1 * w + bright.0] = [50.0, 40.0, 30.0];
    if nan {
        data[0] = [f32::NAN, 0.0, 0.0];
    }
    let p = dir.join(name);
    envquad::io::write_image(&p, &RgbImage::from_data(w, h, data)).unwrap();
    p
}

/// A triangle above the ground, as OBJ.
fn write_tri(dir: &Path) -> PathBuf {
    let p = dir.join("tri.obj");
    std::fs::write(&p, "v -0.5 0 -0.5\nv 0.5 0 -0.5\nv 0 1 0\nf 1 2 3\n").unwrap();
    p
}

fn build(dir: &Path, map: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec!["build", s(map), "-q", "-o", s(&out)];
    args.extend(extra);
    ok(&envquad(&args));
    out
}

fn sidecar(exr: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(exr.with_extension("json")).unwrap()).unwrap()
}

#[test]
fn render_takes_the_map_options_of_build() {
    let dir = tempfile::tempdir().unwrap();
    let nan = write_map(dir.path(), "nan.pfm", 32, 16, (8, 8), true);
    let tri = write_tri(dir.path());
    let out = dir.path().join("o.exr");
    let base = ["render", "--mesh", s(&tri), "--env", s(&nan), "--method", "rqmc", "-q", "-o", s(&out)];
    let o = envquad(&[&base[..], &TINY[..]].concat());
    assert_one_line_error(&o, 4, &["nan.pfm", "--zero-nonfinite"]);
    ok(&envquad(&[&base[..], &TINY[..], &["--zero-nonfinite"]].concat()));
    assert!(sidecar(&out)["stats"]["eye_rays"].as_u64() == Some(48));
    // --rgbe changes what the embedded (Radiance) map decodes to, so the images differ.
    let render_rgbe = |rgbe: &str, name: &str| {
        let out = dir.path().join(name);
        ok(&envquad(&[&["render", "--mesh", s(&tri), "--method", "rqmc", "-q", "--rgbe", rgbe, "-o", s(&out)][..], &TINY[..]].concat()));
        envquad::io::read_image(&out, &Default::default()).unwrap().image
    };
    let (r, t) = (render_rgbe("radiance", "r.exr"), render_rgbe("truncate", "t.exr"));
    let sum = |i: &RgbImage| i.data.iter().map(|p| p[1] as f64).sum::<f64>();
    assert!(sum(&t) < sum(&r) * 0.999 && sum(&t) > sum(&r) * 0.98, "{} {}", sum(&t), sum(&r));
}

#[test]
fn reference_uses_256_shadow_rays_unless_the_flag_says_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let tri = write_tri(dir.path());
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        format!("resolution = [4, 3]\n[camera]\nposition = [0, 0.5, 3]\nlook_at = [0, 0.5, 0]\n[[mesh]]\npath = \"{}\"\n[render]\nshadow_rays = 4\nspp = 1\n", s(&tri)),
    )
    .unwrap();
    let rays = |extra: &[&str]| {
        let out = dir.path().join("o.exr");
        ok(&envquad(&[&["render", "--scene", s(&scene), "-q", "-o", s(&out)][..], extra].concat()));
        sidecar(&out)["shadow_rays_per_eye_ray"].as_u64().unwrap()
    };
    assert_eq!(rays(&["--method", "reference"]), 256, "the scene's shadow_rays does not weaken the reference");
    assert_eq!(rays(&["--method", "reference", "--shadow-rays", "8"]), 8);
    assert_eq!(rays(&["--method", "rqmc"]), 4, "the scene's shadow_rays applies to the other methods");
}

#[test]
fn a_rule_for_another_map_is_refused_by_render_show_and_embed() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "a.pfm", 64, 32, (16, 10), false);
    let other = write_map(dir.path(), "b.pfm", 64, 32, (40, 20), false);
    let tri = write_tri(dir.path());
    let rule = build(dir.path(), &map, "r.json", &["-n", "8"]);
    let out = dir.path().join("o.exr");
    let png = dir.path().join("s.png");
    // Another size: the embedded 1024×512 map.
    let o = envquad(&[&["render", "--mesh", s(&tri), "--rule", s(&rule), "--method", "quad", "-q", "-o", s(&out)][..], &TINY[..]].concat());
    assert_one_line_error(&o, 4, &["embedded:rooitou_park_1k.hdr", "64×32", "1024×512"]);
    // The same size, another map: the totals differ.
    let o = envquad(&[&["render", "--mesh", s(&tri), "--env", s(&other), "--rule", s(&rule), "--method", "quad", "-q", "-o", s(&out)][..], &TINY[..]].concat());
    assert_one_line_error(&o, 4, &["r.json", "total ∫ L dω", "another map"]);
    assert_one_line_error(&envquad(&["show", s(&other), s(&rule), "-o", s(&png)]), 4, &["r.json", "total ∫ L dω"]);
    let o = envquad(&["embed", s(&other), s(&rule), "-o", s(&dir.path().join("e.exr"))]);
    assert_one_line_error(&o, 4, &["r.json", "total ∫ L dω", "--force"]);
    // The rule's own map passes everywhere.
    ok(&envquad(&[&["render", "--mesh", s(&tri), "--env", s(&map), "--rule", s(&rule), "--method", "quad", "-q", "-o", s(&out)][..], &TINY[..]].concat()));
    ok(&envquad(&["embed", s(&map), s(&rule), "-q", "-o", s(&dir.path().join("e.exr"))]));
    // A rule claiming another size is refused by show.
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
    v["source"]["width"] = 128.into();
    v["source"]["height"] = 64.into();
    let big = dir.path().join("big.json");
    std::fs::write(&big, v.to_string()).unwrap();
    assert_one_line_error(&envquad(&["show", s(&map), s(&big), "-o", s(&png)]), 4, &["a.pfm", "128×64", "64×32"]);
}

#[test]
fn show_draws_a_rotated_rule_in_its_recorded_frame() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "a.pfm", 64, 32, (16, 10), false);
    let rule = build(dir.path(), &map, "rot.json", &["-n", "8", "--rotate", "90"]);
    let (auto, given) = (dir.path().join("auto.png"), dir.path().join("given.png"));
    ok(&envquad(&["show", s(&map), s(&rule), "--width", "64", "-o", s(&auto)]));
    ok(&envquad(&["show", s(&map), s(&rule), "--width", "64", "--rotate", "90", "-o", s(&given)]));
    assert_eq!(std::fs::read(&auto).unwrap(), std::fs::read(&given).unwrap(), "without --rotate, show takes the rule's");
    let o = envquad(&["show", s(&map), s(&rule), "--rotate", "0", "-o", s(&given)]);
    assert_one_line_error(&o, 4, &["a.pfm", "rotated 90°", "rotated 0°"]);
}

#[test]
fn eval_warns_about_a_total_from_other_decoding_and_still_measures() {
    let dir = tempfile::tempdir().unwrap();
    let rule = build(dir.path(), Path::new(ASSET), "r.json", &["-n", "4"]);
    let o = envquad(&["eval", ASSET, s(&rule), "--no-voronoi", "--normals", "16"]);
    assert!(ok(&o).contains("ΣB error"));
    assert!(!stderr(&o).contains("warning"), "the rule's own map and decoding: {}", stderr(&o));
    let o = envquad(&["eval", ASSET, s(&rule), "--no-voronoi", "--normals", "16", "--rgbe", "truncate"]);
    assert!(ok(&o).contains("ΣB error"), "still evaluated");
    let e = stderr(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.starts_with("envquad: warning: ") && e.contains("r.json") && e.contains("other decoding") && e.contains("radiance (m+0.5)"), "{e}");
}

#[test]
fn binary_files_bom_embedded_rules_and_rule_file_names_in_errors() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "a.pfm", 64, 32, (16, 10), false);
    let rule = build(dir.path(), &map, "r.json", &["-n", "8"]);
    let csv = dir.path().join("x.csv");
    assert_one_line_error(&envquad(&["export", s(&map), "--to", "csv", "-o", s(&csv)]), 3, &["a.pfm", "not a rule file (JSON)"]);
    // eval takes a map written by embed as its rule.
    let emb = dir.path().join("e.exr");
    ok(&envquad(&["embed", s(&map), s(&rule), "-q", "-o", s(&emb)]));
    assert!(ok(&envquad(&["eval", s(&map), s(&emb), "--normals", "16"])).contains("rule            8"));
    assert_one_line_error(&envquad(&["eval", s(&map), s(&map)]), 3, &["a.pfm", "not a rule file (JSON)"]);
    // A UTF-8 byte-order mark is skipped.
    let bom = dir.path().join("bom.json");
    std::fs::write(&bom, [&[0xef, 0xbb, 0xbf][..], &std::fs::read(&rule).unwrap()].concat()).unwrap();
    ok(&envquad(&["eval", s(&map), s(&bom), "--normals", "16"]));
    // quad-interleaved with a single rule names the rule file.
    let tri = write_tri(dir.path());
    let out = dir.path().join("o.exr");
    let o = envquad(&[&["render", "--mesh", s(&tri), "--env", s(&map), "--rule", s(&rule), "--method", "quad-interleaved", "-o", s(&out)][..], &TINY[..]].concat());
    assert_one_line_error(&o, 4, &["r.json: quad-interleaved needs an interleaved rule"]);
    // A rule file with an unknown up axis: one line naming the file and the field.
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
    v["source"]["up"] = "x".into();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, v.to_string()).unwrap();
    assert_one_line_error(&envquad(&["eval", s(&map), s(&bad)]), 3, &["bad.json: source.up: 'x' is not an up axis"]);
}

/// Rotations are one angle modulo 360°: a rule built at 0° fits the map read at 360°, 720°
/// or −360°, and one built at 370° is the one built at 10° (the frame is built from the
/// reduced angle); a huge finite angle works, a non-finite one is refused.
#[test]
fn rotations_are_compared_and_used_modulo_360_degrees() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "a.pfm", 64, 32, (16, 10), false);
    let rule = build(dir.path(), &map, "r0.json", &["-n", "8"]);
    for turn in ["360", "720", "-360"] {
        let v: serde_json::Value = serde_json::from_str(&ok(&envquad(&["eval", s(&map), s(&rule), "--rotate", turn, "--json"]))).unwrap();
        assert_eq!(v["rules"][0]["n"], 8, "--rotate {turn}");
    }
    assert_one_line_error(&envquad(&["eval", s(&map), s(&rule), "--rotate", "10"]), 4, &["rotated 0°", "rotated 10°"]);
    let lights = |name: &str, rotate: &str| {
        let set = envquad::rule::read_rule_file(&build(dir.path(), &map, name, &["-n", "8", "--rotate", rotate])).unwrap();
        (set.source.rotate_deg, set.rules.into_iter().next().unwrap().lights)
    };
    let ((r10, l10), (r370, l370), (rm350, lm350)) = (lights("r10.json", "10"), lights("r370.json", "370"), lights("rm350.json", "-350"));
    assert_eq!((r10, r370, rm350), (10.0, 370.0, -350.0), "the rotation is recorded as given");
    assert_eq!(l10.len(), 8);
    for (a, b) in l10.iter().zip(&l370).chain(l10.iter().zip(&lm350)) {
        assert!((a.direction - b.direction).length() <= 1e-12, "{:?} {:?}", a.direction, b.direction);
        assert_eq!(a.weight_rgb, b.weight_rgb);
    }
    // The rule built at 370° fits the map read at 10°, and the other way round.
    ok(&envquad(&["eval", s(&map), s(&dir.path().join("r370.json")), "--rotate", "10", "--no-voronoi"]));
    ok(&envquad(&["eval", s(&map), s(&dir.path().join("r10.json")), "--rotate", "-350", "--no-voronoi"]));
    let (r, l) = lights("huge.json", "1e308");
    assert_eq!(r, 1e308);
    assert!(l.iter().all(|l| (l.direction.length() - 1.0).abs() < 1e-12 && l.weight_rgb[1] > 0.0));
    for bad in ["--rotate=inf", "--rotate=-inf", "--rotate=NaN"] {
        let o = envquad(&["build", s(&map), "-n", "4", bad, "-o", s(&dir.path().join("x.json"))]);
        assert_one_line_error(&o, 2, &["rotation must be a finite number of degrees"]);
    }
    assert!(!dir.path().join("x.json").exists());
}

#[test]
fn threads_zero_is_refused_everywhere_with_one_message() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "a.pfm", 64, 32, (16, 10), false);
    let rule = build(dir.path(), &map, "r.json", &["-n", "8"]);
    let tri = write_tri(dir.path());
    let out = dir.path().join("o.exr");
    let msg = ["invalid argument: threads must be at least 1"];
    assert_one_line_error(&envquad(&["build", s(&map), "-n", "4", "--threads", "0", "-o", s(&dir.path().join("x.json"))]), 2, &msg);
    assert_one_line_error(&envquad(&["eval", s(&map), s(&rule), "--threads", "0"]), 2, &msg);
    let o = envquad(&[&["render", "--mesh", s(&tri), "--env", s(&map), "--method", "rqmc", "--threads", "0", "-o", s(&out)][..], &TINY[..]].concat());
    assert_one_line_error(&o, 2, &msg);
}

#[test]
fn a_mesh_with_no_usable_triangle_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let nan = dir.path().join("nan.obj");
    std::fs::write(&nan, "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let out = dir.path().join("o.exr");
    let o = envquad(&[&["render", "--mesh", s(&nan), "--method", "rqmc", "-o", s(&out)][..], &TINY[..]].concat());
    assert_one_line_error(&o, 4, &["nan.obj", "none of its 1 triangle(s)", "non-finite or overflowing"]);
    assert!(!out.exists());
    let tri = write_tri(dir.path());
    let scene = dir.path().join("huge.toml");
    std::fs::write(&scene, format!("[camera]\nposition = [0, 0.5, 3]\nlook_at = [0, 0.5, 0]\n[[mesh]]\npath = \"{}\"\nscale = 1e300\n", s(&tri))).unwrap();
    let o = envquad(&[&["render", "--scene", s(&scene), "--method", "rqmc", "-o", s(&out)][..], &TINY[..]].concat());
    // Scaled by 1e300 the vertices are finite but far beyond what the BVH can hold.
    assert_one_line_error(&o, 4, &["tri.obj", "vertex 0", "beyond the 1e12 in magnitude"]);
}

#[test]
fn convert_rotate_and_up_resample_into_the_canonical_frame() {
    let dir = tempfile::tempdir().unwrap();
    // The bright pixel at u = 1/4 (+X), on the horizon row.
    let map = write_map(dir.path(), "a.pfm", 64, 32, (16, 16), false);
    let brightest = |p: &Path| {
        let img = envquad::io::read_image(p, &Default::default()).unwrap().image;
        let i = (0..img.data.len()).max_by(|&a, &b| img.data[a][0].total_cmp(&img.data[b][0])).unwrap();
        (i % img.width, i / img.width)
    };
    let rot = dir.path().join("rot.pfm");
    let line = ok(&envquad(&["convert", s(&map), s(&rot), "--width", "64", "--rotate", "90"]));
    assert!(line.contains("rotated 90°"), "{line}");
    // +90° turns +X into −Z: u = 0, the left (and right) edge.
    let (x, y) = brightest(&rot);
    assert!((x == 0 || x == 63) && y == 16, "({x}, {y})");
    // --up z: (x, y, z) → (x, z, −y). A bright pixel at +Z of the map (u = 1/2, horizon), a
    // Z-up map's zenith, goes to +Y: the top rows.
    let zmap = write_map(dir.path(), "z.pfm", 64, 32, (32, 16), false);
    let up = dir.path().join("up.pfm");
    ok(&envquad(&["convert", s(&zmap), s(&up), "--width", "64", "--up", "z"]));
    let (_, y) = brightest(&up);
    assert!(y <= 1, "row {y}");
    // Without either, the output is the input.
    let same = dir.path().join("same.pfm");
    let line = ok(&envquad(&["convert", s(&map), s(&same), "--width", "64"]));
    assert_eq!(brightest(&same), (16, 16));
    // ... bit for bit: the same projection and size copy the pixels, not resample them.
    let read = |p: &Path| envquad::io::read_image(p, &Default::default()).unwrap().image;
    assert!(read(&same) == read(&map), "same projection and size: pixels changed");
    assert!(line.contains("changed by +0.000% / +0.000% / +0.000%"), "{line}");
    // Also with the default width (the input's) and with --rotate 0.
    ok(&envquad(&["convert", s(&map), s(&same), "--rotate", "0"]));
    assert!(read(&same) == read(&map), "--rotate 0: pixels changed");
}

/// A W×H PFM written by hand ("PF", size, -1.0 = little-endian, float32 RGB, rows bottom to
/// top): dim grey, one bright pixel, and `bad` pixels (NaN, +Inf, −Inf, ...) in the top row.
fn write_pfm_with(dir: &Path, name: &str, w: usize, h: usize, bad: &[[f32; 3]]) -> PathBuf {
    let mut bytes = format!("PF\n{w} {h}\n-1.0\n").into_bytes();
    for row in (0..h).rev() {
        for x in 0..w {
            let px = if row == 0 && x < bad.len() {
                bad[x]
            } else if (x, row) == (20, 10) {
                [50.0, 40.0, 30.0]
            } else {
                [0.1, 0.2, 0.3]
            };
            for v in px {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A rule built with `--zero-nonfinite` records how many pixels were zeroed in its `source`
/// (as `clamped_negative_pixels`); a clean map's rule records 0; a rule file without the
/// field (older files) still reads, as 0.
#[test]
fn zeroed_nonfinite_pixels_are_recorded_in_the_rule_source() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let clean = write_pfm_with(d, "clean.pfm", 64, 32, &[]);
    let bad = write_pfm_with(d, "bad.pfm", 64, 32, &[[f32::NAN, 0.0, 0.0], [0.0, f32::INFINITY, 0.0], [1.0, 1.0, f32::NEG_INFINITY], [-1.0, 0.5, 0.5]]);
    let source = |rule: &Path| -> serde_json::Value { serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(rule).unwrap()).unwrap()["source"].clone() };
    let r_clean = build(d, &clean, "clean.json", &["-n", "4"]);
    assert_eq!(source(&r_clean)["zeroed_nonfinite_pixels"], 0);
    assert_one_line_error(&envquad(&["build", s(&bad), "-q", "-n", "4", "-o", s(&d.join("x.json"))]), 4, &["bad.pfm", "3 pixels are NaN or infinite", "--zero-nonfinite"]);
    let r_bad = build(d, &bad, "bad.json", &["-n", "4", "--zero-nonfinite"]);
    let src = source(&r_bad);
    assert_eq!(src["zeroed_nonfinite_pixels"], 3, "{src}");
    assert_eq!(src["clamped_negative_pixels"], 1, "{src}");
    let set = envquad::rule::read_rule_file(&r_bad).unwrap();
    assert_eq!((set.source.zeroed_nonfinite_pixels, set.source.clamped_negative_pixels), (3, 1));
    // An older file, without the field.
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&r_clean).unwrap()).unwrap();
    v["source"].as_object_mut().unwrap().remove("zeroed_nonfinite_pixels");
    let old = d.join("old.json");
    std::fs::write(&old, serde_json::to_string(&v).unwrap()).unwrap();
    assert_eq!(envquad::rule::read_rule_file(&old).unwrap().source.zeroed_nonfinite_pixels, 0);
    ok(&envquad(&["eval", s(&clean), s(&old)]));
}

/// A peer's rule whose rectangles are not rectangles of their grid (x0 > x1 panicked `show
/// --cells`) is refused where any rule file is read, naming the file and the rectangle.
#[test]
fn a_rule_file_with_a_bad_rectangle_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "a.pfm", 64, 32, (16, 10), false);
    let rule = build(dir.path(), &map, "mc.json", &["-n", "4", "--method", "median-cut"]);
    let png = dir.path().join("cells.png");
    ok(&envquad(&["show", s(&map), s(&rule), "--cells", "-o", s(&png)]));
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
    let (x0, x1) = (v["method"]["regions_px"]["rects"][0][0].clone(), v["method"]["regions_px"]["rects"][0][2].clone());
    (v["method"]["regions_px"]["rects"][0][0], v["method"]["regions_px"]["rects"][0][2]) = (x1, x0);
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, v.to_string()).unwrap();
    let out = dir.path().join("x.png");
    let o = envquad(&["show", s(&map), s(&bad), "--cells", "-o", s(&out)]);
    assert_one_line_error(&o, 3, &["bad.json", "method.regions_px.rects[0]", "is not a rectangle [x0, y0, x1, y1] of the 64x32 grid"]);
    assert!(!out.exists());
    // Every reader of rule files refuses it, not just show.
    assert_one_line_error(&envquad(&["eval", s(&map), s(&bad)]), 3, &["bad.json", "method.regions_px.rects[0]"]);
    assert_one_line_error(&envquad(&["export", s(&bad), "--to", "csv", "-o", s(&dir.path().join("l.csv"))]), 3, &["bad.json", "method.regions_px.rects[0]"]);
}
