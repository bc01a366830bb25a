//! The `envquad view` page (`export::page`): its data are the rule's (directions in three.js's
//! frame, weights, the residual's windowed SH), the folder holds every file with three.js
//! verbatim, the total is exact, and the folder is written all or nothing.

mod common;

use envquad::construct::budget::{build_budget, BudgetParams};
use envquad::export::frame::THREEJS;
use envquad::export::page::{data::page_order, write_view, ViewOptions, DATA_PREFIX, PAGE_FILES, THREE_VERSION};
use envquad::export::{select_lights, RuleChoice, Selection};
use envquad::sphere::sh2::{self, Y0};
use envquad::sphere::{Vec3, WorldFromEnv};
use serde_json::Value;
use std::path::Path;

fn sun_map() -> envquad::envmap::EnvMap {
    let sun = Vec3::new(0.5, 0.6, -0.3).normalized();
    let cos_r = 2.5f64.to_radians().cos();
    common::synthetic(256, |d| if d.dot(sun) >= cos_r { [4000.0, 3600.0, 3000.0] } else if d.y > 0.0 { [0.3, 0.4, 0.6] } else { [0.1, 0.09, 0.08] })
}

fn page(dir: &Path) -> (envquad::envmap::EnvMap, Selection) {
    let map = sun_map();
    let out = build_budget(&map, &BudgetParams { k: 4, ..Default::default() }).unwrap();
    let sel = select_lights(&out.rules, RuleChoice::Default, &WorldFromEnv::default()).unwrap();
    write_view(dir, &map, &sel, &ViewOptions::default()).unwrap();
    (map, sel)
}

fn read_data(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("data.js")).unwrap();
    let start = text.find(DATA_PREFIX).expect("data.js assigns envquadViewData") + DATA_PREFIX.len();
    serde_json::from_str(text[start..].trim_end().strip_suffix(';').unwrap()).unwrap()
}

fn vec3(v: &Value) -> [f64; 3] {
    [0, 1, 2].map(|i| v[i].as_f64().unwrap())
}

#[test]
fn page_data_round_trip_the_rule() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("view");
    let (_, sel) = page(&dir);
    let data = read_data(&dir);
    let lights = data["lights"].as_array().unwrap();
    assert_eq!(lights.len(), sel.lights.len());
    // Heaviest first; each light exactly the rule's, in both frames.
    for (l, &i) in lights.iter().zip(&page_order(&sel)) {
        let r = &sel.lights[i];
        assert_eq!(vec3(&l["weight_rgb"]), r.weight_rgb);
        assert_eq!(vec3(&l["direction_canonical"]), r.direction.to_array());
        assert_eq!(vec3(&l["direction_threejs"]), THREEJS.to_tool(r.direction).to_array());
        let (u, v) = envquad::sphere::uv_from_direction(r.direction);
        assert_eq!((l["u"].as_f64().unwrap(), l["v"].as_f64().unwrap()), (u, v));
    }
    let y = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    for w in lights.windows(2) {
        assert!(y(vec3(&w[0]["weight_rgb"])) >= y(vec3(&w[1]["weight_rgb"])), "not heaviest first");
    }
    // The heaviest light is the sun.
    let sun = Vec3::new(0.5, 0.6, -0.3).normalized();
    let [x, y0, z] = vec3(&lights[0]["direction_canonical"]);
    assert!(Vec3::new(x, y0, z).dot(sun) > 0.5f64.to_radians().cos());
    // The residual: the rule's SH as they are, and windowed in three.js's frame.
    let r = sel.residual.as_ref().unwrap();
    let three = sh2::rotated(&r.windowed_sh2(), &THREEJS.tool_from_canonical);
    for j in 0..9 {
        assert_eq!(vec3(&data["residual"]["sh2_canonical"][j]), r.sh2_rgb[j], "coefficient {j}");
        assert_eq!(vec3(&data["residual"]["sh2_threejs_windowed"][j]), three[j], "coefficient {j}");
    }
    assert_eq!(data["residual"]["kind"], "sh2");
    // Σ lights + √(4π) c₀ of the probe = ∫ L dω (k = K: nothing folded).
    let total = vec3(&data["total_rgb"]);
    for c in 0..3 {
        let lights_sum: f64 = lights.iter().map(|l| l["weight_rgb"][c].as_f64().unwrap()).sum();
        let probe = data["residual"]["sh2_threejs_windowed"][0][c].as_f64().unwrap() / Y0;
        assert!((lights_sum + probe - total[c]).abs() <= 1e-9 * total[c], "channel {c}: {lights_sum} + {probe} vs {}", total[c]);
    }
    // Folding light i into the probe keeps the total: its delta's c₀ is B Y₀ (window w₀ = 1).
    assert_eq!(data["residual"]["window"][0], 1.0);
    // The exposure maps the whole rule's up-facing irradiance to the documented display value.
    let e_up = envquad::export::page::data::irradiance_all_lights(&sel, Vec3::Y);
    let d = &data["display"];
    let shown = d["exposure"].as_f64().unwrap() * d["albedo"].as_f64().unwrap() * y(e_up) / std::f64::consts::PI;
    assert!((shown - d["display_ground"].as_f64().unwrap()).abs() < 1e-12, "{shown}");
    assert_eq!(d["tone_mapping"], "linear");
    assert_eq!(data["k_max"], lights.len().min(16));
}

#[test]
fn page_folder_holds_every_file_with_three_verbatim() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("view");
    page(&dir);
    for f in PAGE_FILES {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let n = walk(&dir);
    assert_eq!(n, PAGE_FILES.len(), "the folder holds other files than PAGE_FILES");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for src in ["three-0.187.0/three.core.classic.js", "three-0.187.0/three.module.classic.js", "data.js", "view.js", "map.png"] {
        assert!(html.contains(&format!("src=\"{src}\"")), "index.html does not load {src}");
    }
    assert!(!html.contains("{{"), "a placeholder is left in index.html");
    // The classic wrappers hold three.js's modules verbatim (as JSON strings).
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vendor/three-0.187.0");
    for (wrapper, name) in [("three.core.classic.js", "three.core.js"), ("three.module.classic.js", "three.module.js")] {
        let text = std::fs::read_to_string(dir.join("three-0.187.0").join(wrapper)).unwrap();
        let key = format!("[\"{name}\"] = ");
        let start = text.find(&key).unwrap() + key.len();
        let src: String = serde_json::from_str(text[start..].trim_end().strip_suffix(';').unwrap()).unwrap();
        assert_eq!(src, std::fs::read_to_string(root.join("build").join(name)).unwrap(), "{name} is not three.js's");
    }
    let module = std::fs::read_to_string(root.join("build/three.module.js")).unwrap();
    assert!(module.contains("from './three.core.js'") && !module.contains("from \"./three.core.js\""), "index.html rewrites the specifier './three.core.js' only");
    assert!(module.contains("REVISION") && THREE_VERSION == "0.187.0");
    assert!(std::fs::read_to_string(dir.join("three-0.187.0/LICENSE")).unwrap().contains("MIT"));
    let png = std::fs::read(dir.join("map.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

fn walk(dir: &Path) -> usize {
    std::fs::read_dir(dir).unwrap().flatten().map(|e| if e.path().is_dir() { walk(&e.path()) } else { 1 }).sum()
}

#[test]
fn page_is_written_all_or_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("view");
    page(&dir);
    let before = std::fs::read_to_string(dir.join("data.js")).unwrap();
    // A second page replaces the first whole; no temporary folder is left.
    let map = sun_map();
    let out = build_budget(&map, &BudgetParams { k: 2, ..Default::default() }).unwrap();
    let sel = select_lights(&out.rules, RuleChoice::Default, &WorldFromEnv::default()).unwrap();
    write_view(&dir, &map, &sel, &ViewOptions::default()).unwrap();
    assert_ne!(std::fs::read_to_string(dir.join("data.js")).unwrap(), before);
    assert_eq!(read_data(&dir)["lights"].as_array().unwrap().len(), sel.lights.len());
    let names: Vec<String> = std::fs::read_dir(tmp.path()).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["view"], "left behind: {names:?}");
    // A folder with other things in it is refused, untouched.
    let other = tmp.path().join("photos");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("a.jpg"), b"x").unwrap();
    let e = write_view(&other, &map, &sel, &ViewOptions::default()).unwrap_err().to_string();
    assert!(e.contains("photos") && e.contains("refusing"), "{e}");
    assert_eq!(std::fs::read_dir(&other).unwrap().count(), 1);
    // A file where the folder should be, a missing parent: refused, nothing written.
    let file = tmp.path().join("file");
    std::fs::write(&file, b"x").unwrap();
    let e = write_view(&file, &map, &sel, &ViewOptions::default()).unwrap_err().to_string();
    assert!(e.contains("not a folder"), "{e}");
    let e = write_view(&tmp.path().join("no/such/view"), &map, &sel, &ViewOptions::default()).unwrap_err().to_string();
    assert!(e.contains("parent folder does not exist"), "{e}");
    // A failure while writing (an exposure no picture takes) leaves the old page as it was.
    let bad = ViewOptions { map_exposure_stops: Some(f32::NAN), ..Default::default() };
    let kept = std::fs::read_to_string(dir.join("data.js")).unwrap();
    assert!(write_view(&dir, &map, &sel, &bad).is_err());
    assert_eq!(std::fs::read_to_string(dir.join("data.js")).unwrap(), kept);
    let names: Vec<String> = std::fs::read_dir(tmp.path()).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).filter(|n| n.starts_with(".tmp")).collect();
    assert!(names.is_empty(), "left behind: {names:?}");
}
