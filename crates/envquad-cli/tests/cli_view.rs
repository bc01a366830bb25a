//! `envquad view MAP [RULE] -o DIR/`: the page's folder, and one-line errors that leave
//! nothing behind.

mod common;

use common::{assert_one_line_error, envquad, ok, s};
use std::path::{Path, PathBuf};

fn asset() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/rooitou_park_1k.hdr")
}

fn lights_in(page: &Path) -> usize {
    let text = std::fs::read_to_string(page.join("data.js")).unwrap();
    let json = &text[text.find('{').unwrap()..text.rfind(';').unwrap()];
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    v["lights"].as_array().unwrap().len()
}

#[test]
fn view_writes_the_page_with_or_without_a_rule() {
    let tmp = tempfile::tempdir().unwrap();
    let map = asset();
    let page = tmp.path().join("page");
    let out = ok(&envquad(&["view", s(&map), "-o", &format!("{}/", s(&page))]));
    assert!(out.contains("index.html") && out.contains("4 lights") && out.contains("residual sh2"), "{out}");
    assert_eq!(lights_in(&page), 4);
    for f in envquad::export::page::PAGE_FILES {
        assert!(page.join(f).is_file(), "{f}");
    }
    // With a rule: its lights (3), and the old page replaced.
    let rule = tmp.path().join("r.json");
    ok(&envquad(&["build", s(&map), "--lights", "3", "--residual", "sh2", "-o", s(&rule), "-q"]));
    ok(&envquad(&["view", s(&map), s(&rule), "-o", s(&page), "-q"]));
    assert_eq!(lights_in(&page), 3);
    // A plain (non-budget) rule: no residual, all its lights folded beyond k.
    let plain = tmp.path().join("p.json");
    ok(&envquad(&["build", s(&map), "-n", "32", "-o", s(&plain), "-q"]));
    let out = ok(&envquad(&["view", s(&map), s(&plain), "-o", s(&page)]));
    assert!(out.contains("32 lights") && out.contains("no residual"), "{out}");
}

#[test]
fn view_errors_are_one_line_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let map = asset();
    let page = tmp.path().join("page");
    let bad = tmp.path().join("bad.json");
    std::fs::write(&bad, b"{\"version\": 2, \"rules\": [").unwrap();
    assert_one_line_error(&envquad(&["view", s(&map), s(&bad), "-o", s(&page)]), 3, &["bad.json", "not valid JSON"]);
    assert!(!page.exists(), "a page was written for a bad rule");
    // A rule of another map.
    let other = tmp.path().join("other.json");
    ok(&envquad(&["build", s(&map), "-n", "4", "--rotate", "90", "-o", s(&other), "-q"]));
    let o = envquad(&["view", s(&map), s(&other), "-o", s(&page), "--rotate", "0"]);
    assert!(!o.status.success());
    assert_eq!(common::stderr(&o).trim_end().lines().count(), 1, "{}", common::stderr(&o));
    assert!(!page.exists());
    // -o a file, a folder of other things, a missing map.
    let file = tmp.path().join("f.txt");
    std::fs::write(&file, b"x").unwrap();
    assert_one_line_error(&envquad(&["view", s(&map), "-o", s(&file)]), 5, &["f.txt", "not a folder"]);
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
    let photos = tmp.path().join("photos");
    std::fs::create_dir(&photos).unwrap();
    std::fs::write(photos.join("a.jpg"), b"x").unwrap();
    assert_one_line_error(&envquad(&["view", s(&map), "-o", s(&photos)]), 5, &["photos", "refusing"]);
    let o = envquad(&["view", "no-such-map.hdr", "-o", s(&page)]);
    assert!(!o.status.success() && common::stderr(&o).contains("no-such-map.hdr"), "{}", common::stderr(&o));
    assert!(!page.exists());
    assert_one_line_error(&envquad(&["view", s(&map), "--lights", "0", "-o", s(&page)]), 2, &["--lights"]);
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().flatten().map(|e| e.file_name()).filter(|n| n.to_string_lossy().starts_with(".tmp")).collect();
    assert!(left.is_empty(), "{left:?}");
}
