//! Test-only helper: where the real data is (`../shared/data` beside the checkout, or the
//! folder `ENVQUAD_SHARED_DATA` names), and a record of every test that skipped its
//! real-data part because the data is missing.
//!
//! A test asks [`shared_path`] for a file or folder under the data folder. When it is
//! there it gets the path; when not, the test's name goes into
//! `target/<profile>/real-data-skips/`, a line `skipping the real-data part of TEST: … not
//! found` goes to stderr, and the test gets `None` (it then checks what it can without).
//! `scripts/test` counts the record after `cargo test` and prints one line,
//! "N tests skipped their real-data part: ../shared/data not found", so a skip is never
//! hidden behind `ok`.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The data folder: `ENVQUAD_SHARED_DATA` if set, else `../shared/data` beside the checkout.
/// It may not exist.
pub fn shared_data_dir() -> PathBuf {
    match std::env::var_os("ENVQUAD_SHARED_DATA") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data")),
    }
}

/// `rel` under the data folder (`""` for the folder itself), or `None` after recording that
/// the calling test skipped its real-data part.
pub fn shared_path(rel: &str) -> Option<PathBuf> {
    let dir = shared_data_dir();
    let p = if rel.is_empty() { dir } else { dir.join(rel) };
    if p.exists() {
        Some(p)
    } else {
        record_skip(&p);
        None
    }
}

/// The name of the running test (libtest names each test's thread after it).
fn test_name() -> String {
    std::thread::current().name().unwrap_or("main").to_string()
}

/// Appends the calling test's name to `target/<profile>/real-data-skips/<binary>.txt` and
/// says so on stderr. Failing to write the record never fails the test.
pub fn record_skip(missing: &Path) {
    let name = test_name();
    eprintln!("skipping the real-data part of {name}: {} not found", missing.display());
    let Ok(exe) = std::env::current_exe() else { return };
    // target/<profile>/deps/<binary>: the record sits in target/<profile>.
    let Some(profile_dir) = exe.parent().and_then(Path::parent) else { return };
    let dir = profile_dir.join("real-data-skips");
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let bin = exe.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(dir.join(format!("{bin}.txt"))) {
        let _ = writeln!(f, "{bin} {name}");
    }
}
