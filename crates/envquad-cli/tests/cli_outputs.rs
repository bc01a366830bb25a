//! Output safety, end to end: no output replaces an input or another output, outputs that are
//! FIFOs or links are handled, a failing command leaves nothing behind, and arguments that
//! would only fail (or exhaust memory) half-way are refused before any work. Every input is
//! made by the test (no ../shared needed).

mod common;

use common::*;

use std::path::{Path, PathBuf};

/// A 64×32 lat-long PFM: a dim sky with a bright patch (2048 lit pixels).
fn small_map(dir: &Path, name: &str) -> PathBuf {
    let (w, h) = (64, 32);
    let data = (0..w * h).map(|i| if (i % w) < 4 && (i / w) < 4 { [50.0, 40.0, 30.0] } else { [0.2, 0.3, 0.5] }).collect();
    let p = dir.join(name);
    envquad::io::write_pfm(&p, &envquad::image::RgbImage::from_data(w, h, data)).unwrap();
    p
}

/// A rule of 8 lights for `map`, at `dir/name`.
fn small_rule(dir: &Path, map: &Path, name: &str) -> PathBuf {
    let rule = dir.join(name);
    ok(&envquad(&["build", s(map), "-n", "8", "-o", s(&rule), "-q"]));
    rule
}

/// The names in `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

const RENDER: [&str; 8] = ["--resolution", "20x15", "--spp", "1", "--shadow-rays", "4", "--method", "quad"];

#[test]
fn an_output_that_is_also_an_input_is_refused_and_the_input_kept() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = small_map(d, "m.pfm");
    let rule = small_rule(d, &map, "r.json");
    let (map_bytes, rule_bytes) = (std::fs::read(&map).unwrap(), std::fs::read(&rule).unwrap());
    let same = "is also an input";
    assert_one_line_error(&envquad(&["build", "-o", s(&map), s(&map)]), 2, &["m.pfm", same, "choose another output path"]);
    assert_one_line_error(&envquad(&["convert", s(&map), s(&map)]), 2, &["m.pfm", same]);
    // The same file under another spelling, through a symbolic link and through a hard link.
    let sub = d.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let dotted = sub.join("../m.pfm");
    assert_one_line_error(&envquad(&["convert", s(&map), s(&dotted)]), 2, &["sub/../m.pfm", same]);
    let link = d.join("link.pfm");
    std::os::unix::fs::symlink("m.pfm", &link).unwrap();
    assert_one_line_error(&envquad(&["convert", s(&map), s(&link)]), 2, &["link.pfm", same]);
    let hard = d.join("hard.pfm");
    std::fs::hard_link(&map, &hard).unwrap();
    assert_one_line_error(&envquad(&["convert", s(&map), s(&hard)]), 2, &["hard.pfm", same]);
    assert_one_line_error(&envquad(&["export", s(&rule), "--to", "csv", "-o", s(&rule)]), 2, &["r.json", same, "the rule"]);
    // show's picture over its rule (a rule file may be called anything).
    let png_rule = d.join("rule.png");
    std::fs::copy(&rule, &png_rule).unwrap();
    assert_one_line_error(&envquad(&["show", s(&map), s(&png_rule), "-o", s(&png_rule)]), 2, &["rule.png", same]);
    // Two outputs at one path.
    let x = d.join("x.json");
    assert_one_line_error(&envquad(&["build", s(&map), "-n", "4", "-o", s(&x), "--history", s(&x)]), 2, &["--history", "x.json", "-o writes to the same file"]);
    assert!(!x.exists());
    // render: the image over its map, and a sidecar (OUT.json) over its rule.
    let mesh = write_box(d);
    let exr = d.join("e.exr");
    ok(&envquad(&["convert", s(&map), s(&exr)]));
    let exr_bytes = std::fs::read(&exr).unwrap();
    assert_one_line_error(&envquad(&["embed", s(&exr), s(&rule), "-o", s(&exr)]), 2, &["e.exr", same, "the map"]);
    let mut args = vec!["render", "--mesh", s(&mesh), "--env", s(&exr), "-o", s(&exr)];
    args.extend(RENDER);
    assert_one_line_error(&envquad(&args), 2, &["e.exr", same, "--env"]);
    let r_exr = d.join("r.exr");
    let mut args = vec!["render", "--mesh", s(&mesh), "--env", s(&map), "--rule", s(&rule), "-o", s(&r_exr)];
    args.extend(RENDER);
    assert_one_line_error(&envquad(&args), 2, &["JSON sidecar", "r.json", same, "--rule"]);
    assert!(!r_exr.exists() && !d.join("r.png").exists());
    assert_eq!(std::fs::read(&map).unwrap(), map_bytes, "the map was changed");
    assert_eq!(std::fs::read(&rule).unwrap(), rule_bytes, "the rule was changed");
    assert_eq!(std::fs::read(&exr).unwrap(), exr_bytes, "the EXR map was changed");
}

#[test]
fn a_fifo_output_is_refused_and_a_link_is_followed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = small_map(d, "m.pfm");
    let fifo = d.join("fifo");
    match std::process::Command::new("mkfifo").arg(&fifo).status() {
        Ok(st) if st.success() => {
            let o = envquad(&["build", s(&map), "-n", "4", "-o", s(&fifo), "-q"]);
            assert_one_line_error(&o, 5, &["fifo", "FIFO", "not a regular file"]);
            use std::os::unix::fs::FileTypeExt;
            assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO became a file");
            // A render whose sidecar is a FIFO writes nothing at all.
            std::fs::rename(&fifo, d.join("img.json")).unwrap();
            let mesh = write_box(d);
            let mut args = vec!["render", "--mesh", s(&mesh), "--env", s(&map), "-o"];
            let img = d.join("img.exr");
            args.push(s(&img));
            args.extend(RENDER);
            assert_one_line_error(&envquad(&args), 5, &["img.json", "FIFO"]);
            assert!(!img.exists() && !d.join("img.png").exists());
        }
        _ => eprintln!("skipping the FIFO part: mkfifo unavailable"),
    }
    let target = d.join("real.json");
    let link = d.join("link.json");
    std::os::unix::fs::symlink("real.json", &link).unwrap();
    ok(&envquad(&["build", s(&map), "-n", "4", "-o", s(&link), "-q"]));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link was replaced by a file");
    assert_eq!(envquad::rule::read_rule_file(&target).unwrap().rules[0].lights.len(), 4, "the rule went to the link's target");
    assert!(entries(d).iter().all(|n| !n.contains(".tmp-")), "{:?}", entries(d));
}

#[test]
fn a_command_that_fails_on_one_output_writes_none() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = small_map(d, "m.pfm");
    // build: the history's folder is missing.
    let rule = d.join("hh.json");
    let o = envquad(&["build", s(&map), "-n", "4", "-o", s(&rule), "--history", s(&d.join("nodir/h.csv")), "-q"]);
    assert_one_line_error(&o, 5, &["nodir/h.csv", "does not exist"]);
    assert!(!rule.exists(), "the rule was written although the history could not be");
    // render: a folder where the PNG sidecar goes.
    let mesh = write_box(d);
    std::fs::create_dir(d.join("rr.png")).unwrap();
    let out = d.join("rr.exr");
    let mut args = vec!["render", "--mesh", s(&mesh), "--env", s(&map), "-o", s(&out)];
    args.extend(RENDER);
    assert_one_line_error(&envquad(&args), 5, &["rr.png", "is a directory"]);
    assert!(!out.exists() && !d.join("rr.json").exists(), "{:?}", entries(d));
    assert_eq!(entries(d), vec!["box.obj", "m.pfm", "rr.png"]);
}

#[test]
fn compare_and_demo_refuse_bad_arguments_before_creating_their_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = small_map(d, "m.pfm");
    let black = d.join("black.pfm");
    envquad::io::write_pfm(&black, &envquad::image::RgbImage::new(64, 32)).unwrap();
    let out = d.join("out");
    let compare = |extra: &[&str]| {
        let mut args = vec!["compare", "-q", "--out", s(&out), "--methods", "median-cut"];
        args.extend(extra);
        envquad(&args)
    };
    let m = s(&map);
    let missing = d.join("missing.pfm");
    assert_one_line_error(&compare(&["-n", "8", s(&missing)]), 5, &["missing.pfm"]);
    assert_one_line_error(&compare(&["-n", "8", "--normals", "0", m]), 2, &["--normals"]);
    assert_one_line_error(&compare(&["-n", "8", "--figure5", "4x3000", m]), 4, &["m.pfm", "--figure5", "N = 3000", "2048"]);
    assert_one_line_error(&compare(&["-n", "3000", m]), 4, &["m.pfm", "N = 3000", "lit pixels (2048)"]);
    assert_one_line_error(&compare(&["-n", "8", s(&black)]), 4, &["black.pfm", "the map is black"]);
    let scene = format!("{},{m}", d.join("nomesh.obj").display());
    assert_one_line_error(&compare(&["-n", "8", "--figure5", "none", "--render-scene", &scene, m]), 5, &["nomesh.obj"]);
    assert_one_line_error(&compare(&["-n", "8", "--figure5", "none", "--render", "--spp", "0", m]), 2, &["--spp"]);
    assert_one_line_error(&compare(&["-n", "8", "--figure5", "none", "--render", "--reference-rays", "0", m]), 2, &["--reference-rays"]);
    assert!(!out.exists(), "compare created {out:?} before refusing");
    let o = envquad(&["demo", "--quick", "-q", "--reference-rays", "0", "--out", s(&out)]);
    assert_one_line_error(&o, 2, &["--reference-rays", "got 0"]);
    assert!(!out.exists(), "demo created {out:?} before refusing");
    // N above the lit pixels for some N only: those are skipped, the rest measured.
    let o = compare(&["-n", "8,3000", "--figure5", "none", m]);
    assert!(o.status.success(), "{}", stderr(&o));
    let quality = std::fs::read_to_string(out.join("quality.csv")).unwrap();
    assert_eq!(quality.lines().count(), 2, "header and N = 8: {quality}");
    assert!(quality.lines().nth(1).unwrap().contains(",median-cut,8,"), "{quality}");
}

#[test]
fn huge_or_unusable_picture_sizes_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = small_map(d, "m.pfm");
    let rule = small_rule(d, &map, "r.json");
    let big = d.join("o.pfm");
    let o = envquad(&["convert", s(&map), s(&big), "--width", "100000"]);
    assert_one_line_error(&o, 2, &["--width 100000", "100000x50000", "2^28"]);
    let o = envquad(&["convert", s(&map), s(&big), "--to", "cube", "--width", "8192"]);
    assert_one_line_error(&o, 2, &["8192x49152", "2^28"]);
    assert!(!big.exists());
    let show = |out: &Path, extra: &[&str]| {
        let mut args = vec!["show", s(&map), s(&rule), "-o", s(out)];
        args.extend(extra);
        envquad(&args)
    };
    let png = d.join("s.png");
    assert_one_line_error(&show(&png, &["--width", "100000"]), 2, &["--width", "16384", "100000"]);
    assert_one_line_error(&show(&png, &["--width", "3"]), 2, &["--width", "between 16 and", "got 3"]);
    for bad in ["nan", "inf", "-inf"] {
        let flag = format!("--exposure={bad}");
        assert_one_line_error(&show(&png, &[&flag]), 2, &["--exposure", "finite"]);
    }
    for name in ["s.exr", "s.jpg", "s"] {
        assert_one_line_error(&show(&d.join(name), &[]), 2, &[name, ".png"]);
    }
    assert!(!png.exists());
    // The smallest width is drawn as asked, and the extension is case-insensitive.
    let upper = d.join("S.PNG");
    assert!(ok(&show(&upper, &["--width", "16"])).contains("(16x8,"));
    assert!(std::fs::read(&upper).unwrap().starts_with(b"\x89PNG"));
    let mesh = write_box(d);
    let out = d.join("img.exr");
    let mut args = vec!["render", "--mesh", s(&mesh), "--env", s(&map), "-o", s(&out), "--exposure", "nan"];
    args.extend(RENDER);
    assert_one_line_error(&envquad(&args), 2, &["--exposure", "finite"]);
    assert!(!out.exists());
}

#[test]
fn bench_refuses_a_map_too_small_and_a_bad_figure3_path_before_timing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = small_map(d, "m.pfm");
    let o = envquad(&["bench", s(&map), "--no-large", "--repeat", "1"]);
    assert_one_line_error(&o, 4, &["m.pfm", "N = 3000", "lit pixels (2048)"]);
    assert!(!stdout(&o).contains("| map |"), "the table was started: {}", stdout(&o));
    let t = std::time::Instant::now();
    let o = envquad(&["bench", "--no-large", "--repeat", "1", "--figure3", s(&d.join("nodir/f3.csv"))]);
    assert_one_line_error(&o, 5, &["nodir/f3.csv", "does not exist"]);
    assert!(stdout(&o).is_empty(), "{}", stdout(&o));
    assert!(t.elapsed().as_secs() < 20, "bench ran before checking --figure3");
}
