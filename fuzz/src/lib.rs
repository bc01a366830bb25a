//! Checks shared by the fuzz targets (`fuzz_targets/`, docs/FUZZING.md).
//!
//! A target feeds its input to one of envquad's public readers; a panic, an abort, a
//! libFuzzer timeout (`-timeout`) or an allocation past `-rss_limit_mb` is a finding. Beyond
//! "does not crash", each target asserts what the reader promises (README, "Rules of the
//! house"): an error is one line that names the file, and a value read is well-formed
//! (an image's pixels are finite, non-negative and as many as its size says; a mesh's
//! indices are in range). An assertion failing here panics, so it is reported as a crash.

use envquad::io::LoadedImage;
use envquad::scene::TriangleMesh;
use envquad::Error;
use std::path::Path;

/// Asserts that `e` is a one-line message naming `name` (every variant but
/// `InvalidArgument`, which no reader returns, carries the file).
pub fn check_error(e: &Error, name: &Path) {
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "error message spans several lines: {msg:?}");
    assert!(msg.contains(&name.display().to_string()), "error message does not name {}: {msg:?}", name.display());
    assert!(!matches!(e, Error::InvalidArgument(_)), "a reader returned InvalidArgument: {msg:?}");
}

/// Asserts what `read_image_bytes` promises of a successfully read image.
pub fn check_image(img: &LoadedImage) {
    let im = &img.image;
    assert!(im.width > 0 && im.height > 0, "empty image {}x{}", im.width, im.height);
    assert!((im.width as u64) * (im.height as u64) <= envquad::io::MAX_PIXELS, "image {}x{} over MAX_PIXELS", im.width, im.height);
    assert_eq!(im.data.len(), im.width * im.height, "pixel count vs size {}x{}", im.width, im.height);
    if let Some(p) = im.data.iter().find(|p| !p.iter().all(|c| c.is_finite() && *c >= 0.0)) {
        panic!("pixel {p:?} is not finite and non-negative");
    }
}

/// Asserts what the mesh readers promise, and runs the mesh's cheap whole-mesh methods
/// (bounds, normals) that every later use of a loaded mesh starts with.
pub fn check_mesh(mesh: &TriangleMesh, name: &Path) {
    if let Err(e) = mesh.check_indices(&name.display().to_string()) {
        panic!("a mesh reader returned out-of-range indices: {e}");
    }
    if let Some((lo, hi)) = mesh.bounds() {
        assert!(lo.is_finite() && hi.is_finite() && lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z, "bad bounds {lo:?} {hi:?}");
    }
    let normals = mesh.vertex_normals();
    assert_eq!(normals.len(), mesh.positions.len());
    assert!(normals.iter().all(|n| n.is_finite()), "non-finite vertex normal");
}

/// The text of a text format's input, or `None` for bytes that are not UTF-8 (the readers
/// that take `&str` are only reached through a UTF-8 check, which is not what is fuzzed).
pub fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}
