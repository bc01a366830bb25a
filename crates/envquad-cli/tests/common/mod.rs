//! Helpers shared by the CLI's end-to-end tests: run the binary, read its output, check that
//! an error is one line naming the problem.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `envquad` with `args`.
pub fn envquad(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_envquad")).args(args).output().expect("envquad runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Asserts success; returns stdout.
pub fn ok(o: &Output) -> String {
    assert!(o.status.success(), "failed: {}", stderr(o));
    stdout(o)
}

/// A path as the `&str` an argument list wants.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The error is one line starting `envquad: `, names every one of `what`, is no panic, and
/// the status is `code`.
pub fn assert_one_line_error(o: &Output, code: i32, what: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "status for error: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e:?}");
    assert!(e.starts_with("envquad: "), "{e}");
    for w in what {
        assert!(e.contains(w), "error {e:?} should name {w:?}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

/// A unit box standing on the ground plane (y = 0), as OBJ, at `dir/box.obj`.
pub fn write_box(dir: &Path) -> PathBuf {
    let p = dir.join("box.obj");
    let mut s = String::new();
    for i in 0..8 {
        s.push_str(&format!("v {} {} {}\n", (i & 1) as f64 - 0.5, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64 - 0.5));
    }
    for q in [[1, 2, 4, 3], [5, 7, 8, 6], [1, 5, 6, 2], [3, 4, 8, 7], [1, 3, 7, 5], [2, 6, 8, 4]] {
        s.push_str(&format!("f {} {} {} {}\n", q[0], q[1], q[2], q[3]));
    }
    std::fs::write(&p, s).unwrap();
    p
}
