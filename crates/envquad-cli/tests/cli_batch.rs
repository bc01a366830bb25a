//! `envquad build MAP… -o FOLDER/`, end to end: the rules equal those of single builds bit
//! for bit whatever `--jobs`, a map that fails is reported while the others are built, and
//! what would go wrong for every map is refused before any work. The maps are made by the
//! test; one real map from ../shared joins them when it is there.

mod common;

use common::*;

use std::path::{Path, PathBuf};

/// A 64×32 lat-long PFM: a dim sky with a bright 4×4 patch at column `x0` (2048 lit pixels).
fn patch_map(dir: &Path, name: &str, x0: usize) -> PathBuf {
    let (w, h) = (64, 32);
    let data = (0..w * h).map(|i| if (x0..x0 + 4).contains(&(i % w)) && (8..12).contains(&(i / w)) { [50.0, 40.0, 30.0] } else { [0.2, 0.3, 0.5] }).collect();
    let p = dir.join(name);
    envquad::io::write_pfm(&p, &envquad::image::RgbImage::from_data(w, h, data)).unwrap();
    p
}

/// The names in `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// A rule file's rules (directions, weights, cones), without the stats that hold timings.
fn rules_of(path: &Path) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    serde_json::json!([v["rules"], v["composite"], v["total"]])
}

#[test]
fn a_folder_of_maps_gives_the_rules_of_single_builds_whatever_the_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut maps = vec![patch_map(d, "a.pfm", 3), patch_map(d, "b.pfm", 30), patch_map(d, "c.pfm", 58)];
    if let Some(real) = envquad_testdata::shared_path("hdri/forest_slope_1k.hdr") {
        maps.push(real);
    }
    let stems: Vec<String> = maps.iter().map(|m| m.file_stem().unwrap().to_string_lossy().into_owned()).collect();
    // Single builds, each on all threads.
    for (m, stem) in maps.iter().zip(&stems) {
        let (rule, hist) = (d.join(format!("{stem}.single.json")), d.join(format!("{stem}.single.csv")));
        ok(&envquad(&["build", s(m), "-n", "24", "-q", "-o", s(&rule), "--history", s(&hist)]));
    }
    let mut args: Vec<&str> = vec!["build", "-n", "24", "--threads", "2"];
    args.extend(maps.iter().map(|m| s(m)));
    for jobs in ["1", "2"] {
        let (out, hist) = (d.join(format!("rules{jobs}")), d.join(format!("hist{jobs}")));
        let mut a = args.clone();
        a.extend(["-j", jobs, "-o", s(&out), "--history", s(&hist)]);
        let text = ok(&envquad(&a));
        let n = maps.len();
        assert_eq!(text.lines().count(), n + 1, "a line per map and a summary: {text}");
        let last = text.lines().last().unwrap();
        assert!(last.starts_with(&format!("built {n} rules of {n} maps into ")) && last.contains(&format!("{jobs} map")), "{last}");
        let json: Vec<String> = stems.iter().map(|s| format!("{s}.json")).collect();
        let mut sorted = json.clone();
        sorted.sort();
        assert_eq!(entries(&out), sorted, "one rule per map, nothing else left in the folder");
        for stem in &stems {
            assert!(text.contains(&format!("{}: 24 lights (incremental)", out.join(format!("{stem}.json")).display())), "{text}");
            assert_eq!(rules_of(&out.join(format!("{stem}.json"))), rules_of(&d.join(format!("{stem}.single.json"))), "{stem}, -j {jobs}");
            let csv = std::fs::read_to_string(hist.join(format!("{stem}.csv"))).unwrap();
            assert_eq!(csv, std::fs::read_to_string(d.join(format!("{stem}.single.csv"))).unwrap(), "{stem}'s history, -j {jobs}");
        }
    }
}

#[test]
fn a_map_that_fails_is_reported_and_the_others_are_built() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = patch_map(d, "good.pfm", 10);
    let garbage = d.join("garbage.hdr");
    std::fs::write(&garbage, b"not a picture").unwrap();
    let black = d.join("black.pfm");
    envquad::io::write_pfm(&black, &envquad::image::RgbImage::new(64, 32)).unwrap();
    let out = d.join("rules");
    let o = envquad(&["build", "-n", "8", s(&garbage), s(&good), s(&black), "-o", s(&out), "-j", "2"]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 3, "one line per failed map and one for the command: {err}");
    assert!(lines.iter().any(|l| l.starts_with("envquad: ") && l.contains("garbage.hdr") && l.contains("Radiance")), "{err}");
    assert!(lines.iter().any(|l| l.starts_with("envquad: ") && l.contains("black.pfm") && l.contains("the map is black")), "{err}");
    assert!(lines[2].starts_with("envquad: 2 of 3 maps: could not be built"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(stdout(&o).lines().last().unwrap().starts_with("built 1 rule of 3 maps into ") && stdout(&o).contains("(2 failed)"), "{}", stdout(&o));
    assert_eq!(entries(&out), vec!["good.json"], "the good map's rule and no half-written file");
}

#[test]
fn skip_existing_builds_only_the_missing_rules() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (a, b) = (patch_map(d, "a.pfm", 3), patch_map(d, "b.pfm", 40));
    let out = d.join("rules");
    ok(&envquad(&["build", "-n", "8", "-q", s(&a), "-o", &format!("{}/", out.display())]));
    assert_eq!(entries(&out), vec!["a.json"], "a trailing '/' names a folder, made when missing");
    // A stand-in for a.json that a rebuild would replace.
    std::fs::write(out.join("a.json"), "kept").unwrap();
    let text = ok(&envquad(&["build", "-n", "8", s(&a), s(&b), "-o", s(&out), "--skip-existing"]));
    assert!(text.starts_with("skipped 1 map whose rule file exists (--skip-existing)\n"), "{text}");
    assert!(text.contains("built 1 rule of 2 maps into ") && text.contains("(1 skipped)"), "{text}");
    assert_eq!(std::fs::read_to_string(out.join("a.json")).unwrap(), "kept");
    assert_eq!(entries(&out), vec!["a.json", "b.json"]);
    // Without the flag the existing rule is rebuilt; one map and an existing folder is the
    // folder form too.
    ok(&envquad(&["build", "-n", "8", "-q", s(&a), "-o", s(&out)]));
    assert_ne!(std::fs::read_to_string(out.join("a.json")).unwrap(), "kept");
    assert_eq!(entries(&out), vec!["a.json", "b.json"]);
}

#[test]
fn what_would_fail_for_every_map_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("x")).unwrap();
    std::fs::create_dir(d.join("y")).unwrap();
    let (a, b) = (patch_map(&d.join("x"), "m.pfm", 3), patch_map(&d.join("y"), "m.pfm", 40));
    let out = d.join("rules");
    // Two maps of the same name would write the same rule.
    assert_one_line_error(&envquad(&["build", s(&a), s(&b), "-o", s(&out)]), 2, &["x/m.pfm", "y/m.pfm", "would both write", "rules/m.json"]);
    assert!(!out.exists(), "refused before the folder is made");
    // -o names an existing file where the folder should be; it is left as it was.
    let file = d.join("rules.json");
    std::fs::write(&file, "mine").unwrap();
    let c = patch_map(d, "c.pfm", 20);
    assert_one_line_error(&envquad(&["build", s(&a), s(&c), "-o", s(&file)]), 2, &["-o", "rules.json", "with 2 maps it names a folder", "this is a file"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    assert_one_line_error(&envquad(&["build", s(&a), s(&c), "-o", s(&out), "--history", s(&file)]), 2, &["--history", "rules.json", "names a folder"]);
    // A rule that would replace one of the maps.
    let trap = d.join("trap");
    std::fs::create_dir(&trap).unwrap();
    std::os::unix::fs::symlink(&c, trap.join("m.json")).unwrap();
    assert_one_line_error(&envquad(&["build", s(&a), s(&c), "-o", s(&trap)]), 2, &["trap/m.json", "also an input"]);
    assert_one_line_error(&envquad(&["build", s(&a), s(&c), "-o", s(&out), "-j", "0"]), 2, &["--jobs must be at least 1"]);
    // None of these built anything.
    assert_eq!(entries(&out), Vec::<String>::new());
}
