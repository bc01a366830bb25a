//! End-to-end tests of the `envquad` binary: outputs, one-line errors, exit codes, no
//! partial files.

mod common;

use common::*;

use std::path::PathBuf;

fn shared(rel: &str) -> Option<PathBuf> {
    envquad_testdata::shared_path(rel)
}

#[test]
fn info_on_the_embedded_map() {
    let o = envquad(&["info", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["width"], 1024);
    assert_eq!(v["height"], 512);
    assert_eq!(v["projection"], "latlong");
    let total = v["total_rgb"][1].as_f64().unwrap();
    assert!(total > 9.0 && total < 10.5, "total green {total}");
    let o = envquad(&["info"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("brightest direction"));
}

/// `info --json` names the projection as the table, the rule file and `--projection` do,
/// for every projection (a constant map written in each shape, read with `--projection`).
#[test]
fn info_json_names_projections_as_the_table_and_projection_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (name, w, h) in [("latlong", 16, 8), ("cube", 4, 24), ("hcross", 16, 12), ("vcross", 12, 16), ("angular", 8, 8), ("mirrorball", 8, 8)] {
        let p = dir.path().join(format!("{name}.pfm"));
        envquad::io::write_image(&p, &envquad::image::RgbImage::from_data(w, h, vec![[1.0; 3]; w * h])).unwrap();
        let o = envquad(&["info", s(&p), "--json", "--projection", name]);
        let v: serde_json::Value = serde_json::from_str(&ok(&o)).unwrap();
        assert_eq!(v["projection"], name, "{name}");
        let table = ok(&envquad(&["info", s(&p), "--projection", name]));
        let line = table.lines().find(|l| l.starts_with("projection")).unwrap();
        assert_eq!(line.split_whitespace().nth(1), Some(name), "{line}");
    }
}

#[test]
fn build_show_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    let hist = dir.path().join("h.csv");
    let o = envquad(&["build", "-n", "24", "-o", rule.to_str().unwrap(), "--history", hist.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let set = envquad::rule::read_rule_file(&rule).unwrap();
    assert_eq!(set.rules.len(), 1);
    assert_eq!(set.rules[0].lights.len(), 24);
    assert_eq!(set.source.file, "embedded:rooitou_park_1k.hdr");
    let csv = std::fs::read_to_string(&hist).unwrap();
    assert_eq!(csv.lines().count(), 1 + 24, "header plus one row per n");
    let png = dir.path().join("r.png");
    let asset = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
    let o = envquad(&["show", asset, rule.to_str().unwrap(), "-o", png.to_str().unwrap(), "--cells", "--width", "256"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn interleaved_build_writes_m_rules_and_composite() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("i.json");
    let o = envquad(&["build", "--method", "interleaved", "-n", "8", "-m", "3", "-o", rule.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let set = envquad::rule::read_rule_file(&rule).unwrap();
    assert_eq!(set.rules.len(), 3);
    assert_eq!(set.composite.unwrap().lights.len(), 24);
}

/// The summary of a build states the rule file's own figures: for an interleaved rule the
/// separate rules' and the composite's, with the rounds, and the iteration cap of its initial
/// rule when that was reached; for an incremental rule its decentration against θ_T.
#[test]
fn build_summaries_state_the_rule_files_figures() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("i.json");
    let o = envquad(&["build", "--method", "interleaved", "-n", "8", "-m", "3", "--rounds", "2", "-o", rule.to_str().unwrap()]);
    let line = ok(&o);
    let stats = envquad::rule::read_rule_file(&rule).unwrap().stats;
    let (sep, comp) = (stats["max_weight"].as_f64().unwrap(), stats["composite"]["max_weight"].as_f64().unwrap());
    assert!(line.contains(&format!("separate rules: max weight {sep:.4e}")), "{line}");
    assert!(line.contains(&format!("composite of 24: max weight {comp:.4e}")), "{line}");
    assert!(line.contains("after 2 rounds (θ_T") && !line.contains("note:"), "{line}");
    let o = envquad(&["build", "--method", "interleaved", "-n", "8", "-m", "3", "--max-iterations", "1", "-o", rule.to_str().unwrap()]);
    assert!(ok(&o).contains("note: the iteration cap (1) was reached before every decentration of the initial rule fell below θ_T"), "{}", ok(&o));
    let o = envquad(&["build", "-n", "12", "-o", rule.to_str().unwrap()]);
    let line = ok(&o);
    let stats = envquad::rule::read_rule_file(&rule).unwrap().stats;
    let dec = stats["max_decentration_deg"].as_f64().unwrap();
    assert!(line.contains(&format!("12 lights (incremental), max weight {:.4e}", stats["max_weight"].as_f64().unwrap())), "{line}");
    assert!(line.contains(&format!("max decentration {dec:.3}° (θ_T")) && !line.contains("note:"), "{line}");
}

#[test]
fn bad_inputs_give_one_line_errors_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.json");
    let out_s = out.to_str().unwrap();
    // Missing file.
    let o = envquad(&["build", "/nonexistent/map.hdr", "-o", out_s]);
    assert_one_line_error(&o, 5, &["/nonexistent/map.hdr"]);
    // Wrong magic.
    let junk = dir.path().join("junk.hdr");
    std::fs::write(&junk, b"this is not an image").unwrap();
    let o = envquad(&["info", junk.to_str().unwrap()]);
    assert_one_line_error(&o, 3, &["junk.hdr"]);
    // Truncated real map.
    if let Some(real) = shared("hdri/forest_slope_1k.hdr") {
        let bytes = std::fs::read(real).unwrap();
        let cut = dir.path().join("cut.hdr");
        std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
        let o = envquad(&["build", cut.to_str().unwrap(), "-o", out_s]);
        assert_one_line_error(&o, 3, &["cut.hdr"]);
    }
    // N = 0 and N above the lit pixels.
    let o = envquad(&["build", "-n", "0", "-o", out_s]);
    assert_one_line_error(&o, 2, &["invalid value '0' for '--lights <N>'", "the count must be a positive whole number (at least 1), got 0"]);
    if let Some(spot) = shared("hdri/spot1Lux.hdr") {
        let o = envquad(&["build", spot.to_str().unwrap(), "-n", "4", "-o", out_s]);
        assert_one_line_error(&o, 4, &["spot1Lux.hdr"]);
    }
    // Non-2:1 lat-long override.
    if let Some(cube) = shared("projections/WavyLinesCube.exr") {
        let o = envquad(&["info", cube.to_str().unwrap(), "--projection", "latlong"]);
        assert_one_line_error(&o, 4, &["WavyLinesCube.exr"]);
    }
    // A rule file with a wrong version.
    let bad_rule = dir.path().join("bad.json");
    std::fs::write(&bad_rule, r#"{"format":"envquad.rule","version":7}"#).unwrap();
    let asset = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
    let o = envquad(&["show", asset, bad_rule.to_str().unwrap(), "-o", dir.path().join("x.png").to_str().unwrap()]);
    assert_one_line_error(&o, 3, &["unsupported version 7"]);
    // Output into a missing directory.
    let o = envquad(&["build", "-n", "4", "-o", "/nonexistent-dir/r.json"]);
    assert_one_line_error(&o, 5, &["/nonexistent-dir/r.json"]);
    assert!(!out.exists(), "no output after errors");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(leftovers.iter().all(|n| !n.to_string_lossy().contains(".tmp")), "temp files left: {leftovers:?}");
}

/// `info` on a black map says that no pixel is lit instead of naming pixel (0, 0).
#[test]
fn info_on_a_black_map_names_no_brightest_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let black = dir.path().join("black.pfm");
    envquad::io::write_pfm(&black, &envquad::image::RgbImage::new(64, 32)).unwrap();
    let text = ok(&envquad(&["info", black.to_str().unwrap()]));
    let line = text.lines().find(|l| l.starts_with("brightest direction")).unwrap();
    assert_eq!(line, "brightest direction     none: no pixel is lit");
    assert!(text.contains("black pixels            2048  (the map is all black)"), "{text}");
    let lit = ok(&envquad(&["info"]));
    assert!(lit.lines().any(|l| l.starts_with("brightest direction     (") && l.contains("at pixel (")), "{lit}");
}

/// `info`'s table has one key column: every value starts in the same column (the
/// luminance row was three characters wider than the others), also with the optional row
/// of zeroed NaN/Inf pixels.
#[test]
fn info_values_start_in_one_column() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("nan.pfm");
    let mut img = envquad::image::RgbImage::new(64, 32);
    img.data.iter_mut().for_each(|p| *p = [0.5, 0.25, 0.125]);
    img.data[7] = [f32::NAN, 0.0, 0.0];
    envquad::io::write_pfm(&map, &img).unwrap();
    let text = ok(&envquad(&["info", map.to_str().unwrap(), "--zero-nonfinite"]));
    // A value starts after the first run of two or more spaces (keys have single spaces).
    let column = |l: &str| -> usize {
        let key = l.split("  ").next().unwrap();
        let rest = &l[key.len()..];
        key.chars().count() + (rest.len() - rest.trim_start().len())
    };
    let columns: Vec<(usize, &str)> = text.lines().map(|l| (column(l), l)).collect();
    assert!(columns.len() >= 11 && text.contains("zeroed NaN/Inf"), "{text}");
    assert!(columns.iter().all(|(c, _)| *c == columns[0].0), "{columns:#?}");
}

/// `show`'s summary says what it drew: every rule of an interleaved file, or the one --rule
/// chose ("rule 2 of 3, 8 lights"), with nouns in the singular for one.
#[test]
fn show_summary_names_the_rule_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let asset = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
    let (inter, single, png) = (dir.path().join("i.json"), dir.path().join("s.json"), dir.path().join("x.png"));
    ok(&envquad(&["build", asset, "--method", "interleaved", "-n", "8", "-m", "3", "--rounds", "1", "-q", "-o", inter.to_str().unwrap()]));
    ok(&envquad(&["build", asset, "-n", "1", "-q", "-o", single.to_str().unwrap()]));
    let show = |rule: &std::path::Path, extra: &[&str]| ok(&envquad(&[&["show", asset, rule.to_str().unwrap(), "--width", "64", "-o", png.to_str().unwrap()][..], extra].concat()));
    let p = png.display();
    assert_eq!(show(&inter, &[]).trim_end(), format!("wrote {p} (64x32, 3 rules of 8 lights)"));
    assert_eq!(show(&inter, &["--rule", "2"]).trim_end(), format!("wrote {p} (64x32, rule 2 of 3, 8 lights)"));
    assert_eq!(show(&single, &[]).trim_end(), format!("wrote {p} (64x32, 1 rule of 1 light)"));
    let o = envquad(&["show", asset, inter.to_str().unwrap(), "--rule", "3", "-o", png.to_str().unwrap()]);
    assert_one_line_error(&o, 2, &["--rule 3", "i.json has 3 rules (0 to 2)"]);
}

#[test]
fn all_black_map_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let black = dir.path().join("black.pfm");
    envquad::io::write_pfm(&black, &envquad::image::RgbImage::new(64, 32)).unwrap();
    let o = envquad(&["build", black.to_str().unwrap(), "-o", dir.path().join("r.json").to_str().unwrap()]);
    assert_one_line_error(&o, 4, &["the map is black"]);
}

/// The three per-channel changes of ∫ L dω, in %, that `convert` prints.
fn reported_changes(line: &str) -> [f64; 3] {
    let rest = line.split("changed by ").nth(1).unwrap_or_else(|| panic!("no change in {line:?}"));
    let v: Vec<f64> = rest.split(" / ").take(3).map(|t| t.trim().trim_end_matches(" (R/G/B)").trim_end_matches('%').parse().unwrap()).collect();
    [v[0], v[1], v[2]]
}

/// `convert` to an angular or mirror-ball .exr records the projection (envquadProjection):
/// the output reads back without `--projection`, and its ∫ L dω is the one convert reported.
#[test]
fn angular_and_mirror_ball_exr_read_back_without_projection() {
    let Some(src) = shared("hdri/rooitou_park_1k.hdr") else { return };
    let dir = tempfile::tempdir().unwrap();
    let total = |p: &std::path::Path| -> (String, [f64; 3]) {
        let v: serde_json::Value = serde_json::from_str(&ok(&envquad(&["info", s(p), "--json"]))).unwrap();
        let t = &v["total_rgb"];
        (v["projection"].as_str().unwrap().to_string(), [0, 1, 2].map(|c| t[c].as_f64().unwrap()))
    };
    let (_, t0) = total(&src);
    for name in ["angular", "mirrorball"] {
        let out = dir.path().join(format!("{name}.exr"));
        let line = ok(&envquad(&["convert", s(&src), s(&out), "--to", name, "--width", "512"]));
        let reported = reported_changes(&line);
        let (projection, t1) = total(&out);
        assert_eq!(projection, name);
        for c in 0..3 {
            let change = (t1[c] - t0[c]) / t0[c] * 100.0;
            // The same total convert measured (printed to 0.001%), and a small one.
            assert!((change - reported[c]).abs() <= 0.0006, "{name} channel {c}: read back {change:+.5}%, convert said {:+.3}%", reported[c]);
            assert!(change.abs() < 0.5, "{name} channel {c}: {change:+.4}%");
        }
    }
}

/// `convert` prints the change of ∫ L dω of the file it wrote. RGBE rounds every pixel (on
/// this map by +0.4%, +30% and +0.8%: a mantissa of 128, 0 and 64 read back with
/// Radiance's +0.5), and the change printed for an .hdr is the one `info` measures on the
/// file, not the +0.000% of the float pixels; an .exr holds them exactly; a .png preview
/// prints no change at all.
#[test]
fn convert_reports_the_total_of_the_file_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("m.pfm");
    let mut img = envquad::image::RgbImage::new(64, 32);
    img.data.iter_mut().for_each(|p| *p = [1.0, 0.003, 0.5]);
    envquad::io::write_pfm(&src, &img).unwrap();
    let total = |p: &std::path::Path| -> [f64; 3] {
        let v: serde_json::Value = serde_json::from_str(&ok(&envquad(&["info", s(p), "--json"]))).unwrap();
        [0, 1, 2].map(|c| v["total_rgb"][c].as_f64().unwrap())
    };
    let t0 = total(&src);
    let hdr = dir.path().join("m.hdr");
    let line = ok(&envquad(&["convert", s(&src), s(&hdr), "--width", "64"]));
    let reported = reported_changes(&line);
    let t1 = total(&hdr);
    for c in 0..3 {
        let change = (t1[c] - t0[c]) / t0[c] * 100.0;
        assert!((change - reported[c]).abs() <= 0.0006, "channel {c}: info says {change:+.5}%, convert said {:+.3}%", reported[c]);
    }
    assert!(reported[1] > 10.0, "{line}");
    assert!(line.contains("total ∫ L dω of the file as written (RGBE-quantized) changed by"), "{line}");
    let exr = dir.path().join("m.exr");
    let line = ok(&envquad(&["convert", s(&src), s(&exr), "--width", "64"]));
    assert_eq!(reported_changes(&line), [0.0; 3], "{line}");
    let png = dir.path().join("m.png");
    let line = ok(&envquad(&["convert", s(&src), s(&png), "--width", "64"]));
    assert!(line.contains("a tone-mapped 8-bit preview") && !line.contains("changed by"), "{line}");
}

/// `convert` refuses outputs too narrow to keep ∫ L dω (`--to angular --width 1` lost 50% and
/// exited 0): a one-line error naming the minimum, no file; at the minimum the change is
/// below 1% (measured in `envmap::min_output_width`).
#[test]
fn convert_refuses_widths_below_the_projections_minimum() {
    let asset = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.pfm");
    for (name, min, step) in [("latlong", 64, 2), ("cube", 16, 1), ("hcross", 64, 4), ("vcross", 48, 3), ("angular", 32, 1), ("mirrorball", 40, 1)] {
        for w in [step, min - step] {
            let o = envquad(&["convert", asset, s(&out), "--to", name, "--width", &w.to_string()]);
            assert_one_line_error(&o, 2, &[&format!("--width {w}"), &format!("the {name} output must be at least {min} pixels wide")]);
            assert!(!out.exists(), "{name} {w}");
        }
        let line = ok(&envquad(&["convert", asset, s(&out), "--to", name, "--width", &min.to_string()]));
        for c in reported_changes(&line) {
            assert!(c.abs() < 1.0, "{name} at {min}: {line}");
        }
        std::fs::remove_file(&out).unwrap();
    }
}

/// `info` says whether a map carries a rule in its header (`envquad embed`): a row of the
/// table and `embedded_rule` in the JSON, `none` / null for a map without one; and
/// `brightest_direction` is an array [x, y, z], as a light's direction in a rule file.
#[test]
fn info_reports_an_embedded_rule_and_the_brightest_direction_as_an_array() {
    let dir = tempfile::tempdir().unwrap();
    let map = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
    let rule = dir.path().join("r.json");
    let with = dir.path().join("with_rule.exr");
    ok(&envquad(&["build", map, "-n", "8", "-m", "3", "--method", "interleaved", "-o", s(&rule), "-q"]));
    ok(&envquad(&["embed", map, s(&rule), "-o", s(&with), "-q"]));
    let text = ok(&envquad(&["info", s(&with)]));
    let row = text.lines().find(|l| l.starts_with("embedded rule")).unwrap_or_else(|| panic!("{text}"));
    assert!(row.contains("interleaved (3 rules of 8 lights, attribute envquadRule"), "{row}");
    let v: serde_json::Value = serde_json::from_slice(&envquad(&["info", s(&with), "--json"]).stdout).unwrap();
    assert_eq!(v["embedded_rule"], serde_json::json!({ "attribute": "envquadRule", "method": "interleaved", "rules": 3, "lights_per_rule": 8 }));
    let d: Vec<f64> = v["brightest_direction"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(d.len(), 3, "{}", v["brightest_direction"]);
    assert!(((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - 1.0).abs() < 1e-12, "{d:?}");
    // It is the centre of the brightest pixel (README "Conventions": θ = πv, φ = 2πu).
    let (x, y) = (v["brightest_pixel"][0].as_f64().unwrap(), v["brightest_pixel"][1].as_f64().unwrap());
    let (theta, phi) = (std::f64::consts::PI * (y + 0.5) / 512.0, std::f64::consts::TAU * (x + 0.5) / 1024.0);
    let want = [phi.sin() * theta.sin(), theta.cos(), -phi.cos() * theta.sin()];
    assert!(d.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9), "{d:?} against {want:?}");
    // A map without a rule, and the embedded map.
    let plain = ok(&envquad(&["info", map]));
    assert!(plain.lines().any(|l| l.starts_with("embedded rule") && l.ends_with("none")), "{plain}");
    let v: serde_json::Value = serde_json::from_slice(&envquad(&["info", "--json"]).stdout).unwrap();
    assert!(v["embedded_rule"].is_null() && v["brightest_direction"].as_array().map(|a| a.len()) == Some(3), "{v}");
}

/// `convert -q` is accepted like the other subcommands' `-q`: the file is written, nothing printed.
#[test]
fn convert_quiet_prints_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let map = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");
    for flag in ["-q", "--quiet"] {
        for ext in ["exr", "png"] {
            let out = dir.path().join(format!("out{flag}.{ext}"));
            let o = envquad(&["convert", map, s(&out), "--width", "256", flag]);
            assert_eq!(ok(&o), "", "{flag} {ext}");
            assert!(stderr(&o).is_empty() && std::fs::metadata(&out).unwrap().len() > 0, "{}", stderr(&o));
        }
    }
    // Without it, the summary line.
    assert!(ok(&envquad(&["convert", map, s(&dir.path().join("loud.exr")), "--width", "256"])).contains("total ∫ L dω changed by"));
}
