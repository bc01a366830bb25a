//! Scene files (scene/file.rs, docs/RENDER.md) through `envquad::scene::SceneDescription::parse`:
//! TOML syntax, unknown keys, field types and ranges. Meshes are not loaded (that is the
//! `ply` and `obj` targets' work).
#![no_main]
use envquad::scene::SceneDescription;
use envquad_fuzz::{check_error, text};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some(text) = text(data) else { return };
    let name = Path::new("fuzz/scene.toml");
    match SceneDescription::parse(text, name) {
        Ok(scene) => {
            if let Some((w, h)) = scene.resolution {
                assert!((1..=16384).contains(&w) && (1..=16384).contains(&h), "resolution {w}x{h} accepted");
            }
        }
        Err(e) => check_error(&e, name),
    }
});
