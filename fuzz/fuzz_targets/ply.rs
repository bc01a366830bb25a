//! PLY meshes through `envquad::scene::parse_mesh_bytes` (scene/ply.rs), then the checks and
//! whole-mesh methods every loaded mesh goes through (`envquad_fuzz::check_mesh`).
#![no_main]
use envquad::scene::parse_mesh_bytes;
use envquad_fuzz::{check_error, check_mesh};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.ply");
    match parse_mesh_bytes(data, name) {
        Ok(mesh) => check_mesh(&mesh, name),
        Err(e) => check_error(&e, name),
    }
});
