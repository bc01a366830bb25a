//! `envquad export RULE --to gltf` of a budgeted rule: the residual as an
//! `EXT_lights_image_based` light, from the residual map or the SH; a missing residual map is
//! a one-line error naming it, and nothing is written.

mod common;

use common::{assert_one_line_error, envquad, ok, s};

fn ibl(doc: &serde_json::Value) -> &serde_json::Value {
    &doc["extensions"]["EXT_lights_image_based"]["lights"][0]
}

#[test]
fn gltf_export_of_a_budgeted_rule_carries_the_residual() {
    let dir = tempfile::tempdir().unwrap();
    for kind in ["map", "sh2", "none"] {
        let rule = dir.path().join(format!("{kind}.json"));
        ok(&envquad(&["build", "--lights", "4", "--residual", kind, "-o", s(&rule), "-q"]));
        let out = dir.path().join(format!("{kind}.gltf"));
        let o = envquad(&["export", s(&rule), "--to", "gltf", "-o", s(&out), "--json"]);
        ok(&o);
        let summary: serde_json::Value = serde_json::from_str(common::stdout(&o).trim()).unwrap();
        let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(doc["extensions"]["KHR_lights_punctual"]["lights"].as_array().unwrap().len(), 4, "{kind}");
        if kind == "none" {
            assert!(doc["extensions"].get("EXT_lights_image_based").is_none() && summary["image_based_light"].is_null(), "{kind}");
            assert!(common::stderr(&o).contains("its residual"), "{kind}: {}", common::stderr(&o));
            continue;
        }
        assert!(!common::stderr(&o).contains("its residual"), "{kind}: {}", common::stderr(&o));
        let l = ibl(&doc);
        assert_eq!(l["specularImageSize"], 64, "{kind}");
        assert_eq!(l["specularImages"].as_array().unwrap().len(), 3, "{kind}");
        assert_eq!(summary["image_based_light"]["mips"], 3);
        assert!(l["extras"]["specular"].as_str().unwrap().contains(if kind == "map" { "residual map" } else { "SH irradiance" }), "{kind}: {}", l["extras"]["specular"]);
        // l00 × intensity = π c₀ = π residual.total / √(4π) (Babylon's irradiance convention, window 1 on band 0).
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
        for c in 0..3 {
            let got = l["irradianceCoefficients"][0][c].as_f64().unwrap() * l["intensity"].as_f64().unwrap();
            let want = std::f64::consts::PI * v["residual"]["total"][c].as_f64().unwrap() / (4.0 * std::f64::consts::PI).sqrt();
            assert!((got - want).abs() <= 1e-9 * want, "{kind} channel {c}: {got} vs {want}");
        }
    }
}

#[test]
fn gltf_export_without_its_residual_map_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rule = dir.path().join("sky.json");
    ok(&envquad(&["build", "--lights", "4", "--residual", "map", "-o", s(&rule), "-q"]));
    let map = dir.path().join("sky.residual.exr");
    std::fs::rename(&map, dir.path().join("elsewhere.exr")).unwrap();
    let out = dir.path().join("sky.gltf");
    std::fs::write(&out, "old").unwrap();
    assert_one_line_error(&envquad(&["export", s(&rule), "--to", "gltf", "-o", s(&out)]), 4, &["sky.residual.exr", "missing", "sky.json"]);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old", "the old file is left as it was");
    // A residual map that is no image: the reader's one-line error, naming it.
    std::fs::write(&map, "not an exr").unwrap();
    let o = envquad(&["export", s(&rule), "--to", "gltf", "-o", s(&dir.path().join("new.gltf"))]);
    let e = common::stderr(&o);
    assert!(o.status.code() != Some(0) && e.trim_end().lines().count() == 1 && e.contains("sky.residual.exr") && !e.contains("panicked"), "{e}");
    assert!(!dir.path().join("new.gltf").exists());
    // The other targets do not need the map.
    ok(&envquad(&["export", s(&rule), "--to", "babylon", "-o", s(&dir.path().join("b.babylon")), "-q"]));
}
