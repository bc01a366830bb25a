//! `envquad eval`, `envquad compare` and the peers through `envquad build`, end to end on the
//! repository's own map (no ../shared needed).

mod common;

use common::*;


const MAP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/rooitou_park_1k.hdr");

#[test]
fn peers_build_and_eval_agrees_with_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    for method in ["median-cut", "variance-min", "incremental"] {
        let rule = dir.path().join(format!("{method}.json"));
        let r = rule.to_str().unwrap();
        let out = ok(&envquad(&["build", MAP, "-n", "24", "--method", method, "-o", r]));
        assert!(out.contains(&format!("24 lights ({method})")), "{out}");
        let v: serde_json::Value = serde_json::from_slice(&envquad(&["eval", MAP, r, "--json", "--normals", "512"]).stdout).unwrap();
        let m = &v["rules"][0];
        assert_eq!(m["n"], 24);
        assert!(m["sum_rel_error"].as_f64().unwrap() < 1e-9);
        let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
        let stored = file["stats"]["max_weight"].as_f64().unwrap();
        assert!((m["max_weight"].as_f64().unwrap() / stored - 1.0).abs() < 1e-12);
        let dev = m["voronoi_weight_deviation"].as_f64().unwrap();
        if method == "incremental" {
            assert!(dev < 1e-9, "{dev}");
        } else {
            assert!(file["method"]["regions_px"]["rects"].as_array().unwrap().len() == 24);
        }
        let table = ok(&envquad(&["eval", MAP, r, "--normals", "256"]));
        assert!(table.contains("irradiance error at 256 spherical Fibonacci normals"), "{table}");
    }
    // --history belongs to the relaxation methods.
    let r = dir.path().join("x.json");
    let o = envquad(&["build", MAP, "-n", "8", "--method", "median-cut", "--history", "h.csv", "-o", r.to_str().unwrap()]);
    assert_one_line_error(&o, 2, &["--history"]);
    assert!(!r.exists());
}

#[test]
fn eval_refuses_another_map() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    ok(&envquad(&["build", MAP, "-n", "8", "-o", rule.to_str().unwrap()]));
    let o = envquad(&["eval", MAP, rule.to_str().unwrap(), "--rotate", "90"]);
    assert_one_line_error(&o, 4, &["--rotate"]);
    let o = envquad(&["eval", MAP, rule.to_str().unwrap(), "--normals", "0"]);
    assert_one_line_error(&o, 2, &["normal"]);
}

#[test]
fn compare_writes_tables_csv_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let o = envquad(&["compare", MAP, "-n", "8,16", "--methods", "incremental,median-cut", "--figure5", "2x4", "--rounds", "1", "--normals", "256", "--out", out.to_str().unwrap(), "-q"]);
    ok(&o);
    let csv = std::fs::read_to_string(out.join("quality.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 1 + 2 * 2, "{csv}");
    assert!(rows[1].contains(",incremental,8,") && rows[4].contains(",median-cut,16,"), "{csv}");
    let fig5 = std::fs::read_to_string(out.join("figure5.csv")).unwrap();
    assert_eq!(fig5.lines().count(), 1 + 2, "rounds 0 and 1: {fig5}");
    for p in ["max_weight", "irradiance", "decentration", "build_time", "figure5_weight", "figure5_decentration"] {
        for ext in ["png", "svg"] {
            let f = out.join(format!("plots/rooitou_park_1k_{p}.{ext}"));
            assert!(f.metadata().map(|m| m.len() > 1000).unwrap_or(false), "{} missing", f.display());
        }
    }
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("## Figure 3") && md.contains("× median cut"), "{md}");
}

#[test]
fn compare_rejects_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let o = envquad(&["compare", MAP, "--methods", "incremental,nonsense", "--out", out.to_str().unwrap()]);
    assert_one_line_error(&o, 2, &["nonsense"]);
    let o = envquad(&["compare", MAP, "--figure5", "16by32", "--out", out.to_str().unwrap()]);
    assert_one_line_error(&o, 2, &["--figure5"]);
    let o = envquad(&["compare", MAP, "--render-scene", "only-a-mesh.ply", "--figure5", "none", "-n", "4", "--methods", "median-cut", "--out", out.to_str().unwrap()]);
    assert_one_line_error(&o, 2, &["--render-scene"]);
}

#[test]
fn compare_renders_the_figure6_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let o = envquad(&[
        "compare", MAP, "-n", "8", "--methods", "median-cut", "--figure5", "none", "--normals", "64", "--render", "--resolution", "40x30", "--spp", "1",
        "--reference-rays", "8", "--out", out.to_str().unwrap(), "-q",
    ]);
    ok(&o);
    let csv = std::fs::read_to_string(out.join("render.csv")).unwrap();
    let names: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(1).unwrap()).collect();
    assert_eq!(
        names,
        ["rqmc (env sampling)", "rqmc (cosine: the paper's)", "median cut lights", "variance-min lights", "single rule (quad)", "perturbed rule", "interleaved rule", "reference"],
        "{csv}"
    );
    // Every method but the reference has an error against it, and the renders are on disk.
    for line in csv.lines().skip(1) {
        let rmse = line.split(',').nth(7).unwrap();
        assert_eq!(rmse.is_empty(), line.contains(",reference,"), "{line}");
    }
    for f in ["rqmc", "median_cut", "quad_interleaved", "reference"] {
        assert!(out.join(format!("renders/spot_rooitou_park_1k/{f}.png")).is_file(), "{f}");
    }
}

#[test]
fn a_map_name_with_a_comma_stays_one_csv_field() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("park, 1k.hdr");
    std::fs::copy(MAP, &map).unwrap();
    let out = dir.path().join("cmp");
    ok(&envquad(&["compare", map.to_str().unwrap(), "-n", "4", "--methods", "median-cut", "--figure5", "none", "--normals", "16", "--out", out.to_str().unwrap(), "-q"]));
    let csv = std::fs::read_to_string(out.join("quality.csv")).unwrap();
    let row = csv.lines().nth(1).unwrap();
    assert!(row.starts_with(&format!("\"{}\",median-cut,4,", map.display())), "{row}");
}

#[test]
fn steering_is_chosen_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    for st in ["exact", "coarse", "auto"] {
        ok(&envquad(&["build", MAP, "-n", "12", "--steering", st, "-o", rule.to_str().unwrap(), "-q"]));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
        assert_eq!(v["method"]["steering"], st);
        assert_eq!(v["stats"]["converged"], true);
    }
    let o = envquad(&["build", MAP, "-n", "12", "--steering", "sloppy", "-o", rule.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn schedule_is_chosen_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    for (flag, want) in [(None, "fixed"), (Some("scaled"), "scaled"), (Some("fixed"), "fixed")] {
        let mut args = vec!["build", MAP, "-n", "40", "-o", rule.to_str().unwrap(), "-q"];
        if let Some(f) = flag {
            args.extend(["--schedule", f]);
        }
        ok(&envquad(&args));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
        assert_eq!(v["method"]["schedule"], want);
        assert_eq!(v["stats"]["converged"], true);
        assert!(v["stats"]["max_decentration_deg"].as_f64().unwrap() <= v["method"]["threshold_deg"].as_f64().unwrap() * (1.0 + 1e-9));
    }
    let o = envquad(&["build", MAP, "-n", "12", "--schedule", "loose", "-o", rule.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

/// `compare --render` renders Spot under each map it is given (not under the embedded map),
/// each scene with the demo's side-by-side figure, and names the folder once: `cmp/`, not `cmp//`.
#[test]
fn compare_renders_the_given_maps_with_a_figure() {
    let dir = tempfile::tempdir().unwrap();
    let turned = dir.path().join("turned.exr");
    ok(&envquad(&["convert", MAP, s(&turned), "--rotate", "90", "--width", "256", "-q"]));
    let out = dir.path().join("cmp");
    let out_slash = format!("{}/", out.display());
    let o = envquad(&[
        "compare", s(&turned), MAP, "-n", "8", "--methods", "median-cut", "--figure5", "none", "--normals", "64", "--render", "--resolution", "40x30", "--spp", "1",
        "--reference-rays", "8", "--out", &out_slash, "-q",
    ]);
    let text = ok(&o);
    assert!(text.contains(&format!("wrote to {}/: ", out.display())) && !text.contains("//"), "{text}");
    let csv = std::fs::read_to_string(out.join("render.csv")).unwrap();
    let scenes: std::collections::BTreeSet<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(scenes.into_iter().collect::<Vec<_>>(), ["spot_rooitou_park_1k", "spot_turned"], "{csv}");
    let side: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("renders/spot_turned/quad.json")).unwrap()).unwrap();
    assert_eq!(side["map"], turned.display().to_string());
    assert_eq!(side["mesh"], "embedded:spot.obj");
    for scene in ["spot_turned", "spot_rooitou_park_1k"] {
        let fig = out.join(format!("renders/{scene}/figure6.png"));
        let bytes = std::fs::read(&fig).unwrap_or_else(|e| panic!("{}: {e}", fig.display()));
        assert!(bytes.starts_with(b"\x89PNG"), "{}", fig.display());
        // Eight renders and the rules: three panels of 40 pixels a row, three rows.
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert!(w >= 3 * 40 && h >= 3 * 30, "{w}x{h}");
    }
    // The two scenes are lit by different maps.
    let a = envquad::io::read_image(&out.join("renders/spot_turned/reference.exr"), &Default::default()).unwrap().image;
    let b = envquad::io::read_image(&out.join("renders/spot_rooitou_park_1k/reference.exr"), &Default::default()).unwrap().image;
    assert!(envquad::render::compare(&a, &b).unwrap().relative_mse > 1e-3);
}
