//! `envquad build --lights K --residual sh2|map|none`: the rule file's residual, the
//! residual map beside it, and the one-line errors.

mod common;

use common::{assert_one_line_error, envquad, ok, s};

#[test]
fn budget_writes_rule_and_residual_map() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("sky.json");
    let out = ok(&envquad(&["build", "--lights", "4", "--residual", "map", "-o", s(&rule)]));
    assert!(out.contains("4 lights (budget K = 4") && out.contains("sky.residual.exr"), "{out}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
    assert_eq!(v["version"], 2);
    assert_eq!(v["method"]["name"], "budget");
    assert_eq!(v["residual"]["kind"], "map");
    assert_eq!(v["residual"]["map"], "sky.residual.exr");
    // Σ lights + residual = total, per channel.
    for c in 0..3 {
        let lights: f64 = v["rules"][0]["lights"].as_array().unwrap().iter().map(|l| l["weight"][c].as_f64().unwrap()).sum();
        let (res, total) = (v["residual"]["total"][c].as_f64().unwrap(), v["total"][c].as_f64().unwrap());
        assert!((lights + res - total).abs() <= 1e-9 * total, "{lights} + {res} vs {total}");
    }
    let residual = envquad::envmap::load(&dir.path().join("sky.residual.exr"), &Default::default()).unwrap();
    let t = residual.total_rgb();
    let res0 = v["residual"]["total"][0].as_f64().unwrap();
    assert!((t[0] - res0).abs() < 1e-5 * res0, "the residual map's ∫ L dω {t:?} vs the rule's {res0} (f32 pixels)");
    // The rule reads back (export reads it).
    let o = envquad(&["export", s(&rule), "--to", "csv", "-o", s(&dir.path().join("l.csv"))]);
    ok(&o);
    assert!(common::stderr(&o).contains("its residual") && common::stderr(&o).contains("threejs-scene"), "{}", common::stderr(&o));
    assert!(common::stderr(&o).contains("--to babylon"), "{}", common::stderr(&o));
    for (to, file) in [("threejs-scene", "l.json"), ("babylon", "l.babylon")] {
        let o = envquad(&["export", s(&rule), "--to", to, "-o", s(&dir.path().join(file))]);
        ok(&o);
        assert!(!common::stderr(&o).contains("its residual"), "{to}: {}", common::stderr(&o));
    }
    // The Babylon scene: one shadow generator per light and the residual's mean in the HemisphericLight.
    let b: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("l.babylon")).unwrap()).unwrap();
    assert_eq!(b["shadowGenerators"].as_array().unwrap().len(), 4);
    let hemi = b["lights"].as_array().unwrap().iter().find(|l| l["type"] == 3).unwrap();
    for c in 0..3 {
        let mean = (hemi["diffuse"][c].as_f64().unwrap() + hemi["groundColor"][c].as_f64().unwrap()) / 2.0;
        let want = v["residual"]["total"][c].as_f64().unwrap() / (4.0 * std::f64::consts::PI);
        assert!((mean - want).abs() <= 1e-9 * want, "channel {c}: {mean} vs {want}");
    }
    // sh2 with --residual-out elsewhere: refused; a named residual map is used.
    let other = dir.path().join("r.hdr");
    ok(&envquad(&["build", "-n", "2", "--residual", "map", "--residual-out", s(&other), "-o", s(&rule), "-q"]));
    assert!(other.exists());
}

#[test]
fn budget_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("r.json");
    let r = s(&rule);
    assert_one_line_error(&envquad(&["build", "--lights", "0", "--residual", "sh2", "-o", r]), 2, &["--lights", "at least 1"]);
    assert_one_line_error(&envquad(&["build", "--lights", "4", "--residual", "sh3", "-o", r]), 2, &["--residual", "sh2, map, none"]);
    assert_one_line_error(&envquad(&["build", "--residual", "sh2", "--residual-out", "x.exr", "-o", r]), 2, &["--residual-out", "only --residual map"]);
    assert_one_line_error(&envquad(&["build", "--residual", "map", "--residual-out", "x.png", "-o", r]), 2, &["x.png", ".exr, .hdr or .pfm"]);
    assert_one_line_error(&envquad(&["build", "--residual", "sh2", "--method", "lloyd", "-o", r]), 2, &["--method lloyd", "does not use it"]);
    assert_one_line_error(&envquad(&["build", "--residual-out", "x.exr", "-o", r]), 2, &["add --residual"]);
    assert!(!rule.exists(), "nothing written on an error");
}

/// A budgeted rule renders as an engine draws it: `render --rule BUDGET.json` picks
/// `engine` (its sidecar says so), `--method quad` gives the same image, and quad-interleaved
/// refuses it naming the rule file; the default F follows K (`round(16/K)` within 1…8) and
/// `--cells median-cut` is recorded.
#[test]
fn budget_renders_as_an_engine() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("rt.json");
    ok(&envquad(&["build", "--lights", "2", "--residual", "sh2", "-o", s(&rule), "-q"]));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
    assert_eq!(v["method"]["cells_per_light"], 8);
    assert_eq!(v["method"]["cells"], "incremental");
    let (a, b) = (dir.path().join("a.exr"), dir.path().join("b.exr"));
    let mesh = common::write_box(dir.path());
    let common_args = ["--mesh", s(&mesh), "--resolution", "16x12", "--spp", "1", "-q"];
    let mut args = vec!["render", "--rule", s(&rule), "-o", s(&a)];
    args.extend(common_args);
    ok(&envquad(&args));
    let side: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("a.json")).unwrap()).unwrap();
    assert_eq!(side["method"], "engine", "{side}");
    let mut args = vec!["render", "--rule", s(&rule), "--method", "quad", "-o", s(&b)];
    args.extend(common_args);
    ok(&envquad(&args));
    let (ia, ib) = (envquad::io::read_image(&a, &Default::default()).unwrap(), envquad::io::read_image(&b, &Default::default()).unwrap());
    assert_eq!(ia.image.data, ib.image.data, "quad renders a budgeted rule as engine does");
    let mut args = vec!["render", "--rule", s(&rule), "--method", "quad-interleaved", "-o", s(&b)];
    args.extend(common_args);
    assert_one_line_error(&envquad(&args), 4, &["rt.json", "residual", "--method engine"]);
    ok(&envquad(&["build", "--lights", "8", "--residual", "sh2", "--cells", "median-cut", "-o", s(&rule), "-q"]));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
    assert_eq!(v["method"]["cells_per_light"], 2);
    assert_eq!(v["method"]["cells"], "median-cut");
}
