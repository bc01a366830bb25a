//! Reading what real tools write and reading or writing through pipes: Radiance headers with
//! `EXPOSURE=0`, declared primaries and `--color-space`, the RGBE convention noted by
//! `export`, `-` for standard input and output, allocation failures, count arguments.

mod common;

use common::*;

use envquad::image::RgbImage;
use std::path::{Path, PathBuf};

/// A 16×8 lat-long map as a Radiance file with `header` lines (each ending in `\n`) before
/// the `FORMAT=` line: dim grey with a bright pixel.
fn write_hdr_with_header(dir: &Path, name: &str, header: &str) -> PathBuf {
    let (w, h) = (16, 8);
    let mut data = vec![[0.1f32, 0.2, 0.3]; w * h];
    data[2 * w + 5] = [50.0, 40.0, 30.0];
    let plain = dir.join(format!("plain_{name}"));
    envquad::io::write_image(&plain, &RgbImage::from_data(w, h, data)).unwrap();
    let bytes = std::fs::read(&plain).unwrap();
    let at = bytes.windows(7).position(|x| x == b"FORMAT=").unwrap();
    let p = dir.join(name);
    std::fs::write(&p, [&bytes[..at], header.as_bytes(), &bytes[at..]].concat()).unwrap();
    p
}

#[test]
fn freeimage_exposure_zero_warns_once_and_is_recorded_in_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_hdr_with_header(dir.path(), "fi.hdr", "# Made with FreeImage 3.9.3\nGAMMA=1\nEXPOSURE=0\n");
    let rule = dir.path().join("r.json");
    let o = envquad(&["build", s(&map), "-n", "4", "-q", "-o", s(&rule)]);
    ok(&o);
    let err = stderr(&o);
    assert_eq!(err.matches("EXPOSURE=0 ignored").count(), 1, "{err}");
    assert!(err.starts_with("envquad: warning: ") && err.contains("fi.hdr"), "{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule).unwrap()).unwrap();
    let notes = v["source"]["notes"].as_array().unwrap();
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(notes[0].as_str().unwrap().starts_with("EXPOSURE=0 ignored"), "{notes:?}");
    // The same map without the line: same pixels, so the same total.
    let plain = dir.path().join("plain_fi.hdr");
    let rule2 = dir.path().join("r2.json");
    ok(&envquad(&["build", s(&plain), "-n", "4", "-q", "-o", s(&rule2)]));
    let v2: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rule2).unwrap()).unwrap();
    assert_eq!(v["total_rgb"], v2["total_rgb"]);
    assert!(v2["source"].get("notes").is_none(), "{}", v2["source"]);
}
