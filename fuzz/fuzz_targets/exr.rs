//! OpenEXR through `envquad::io::read_image_bytes` (io/exr.rs and the `exr` crate): headers,
//! offset tables, every compression's decoder, channel choice, post-processing.
#![no_main]
use envquad::io::{read_image_bytes, ReadOptions};
use envquad_fuzz::{check_error, check_image};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.exr");
    match read_image_bytes(data, name, &ReadOptions::default()) {
        Ok(img) => check_image(&img),
        Err(e) => check_error(&e, name),
    }
});
