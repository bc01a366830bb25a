//! Radiance .hdr through `envquad::io::read_image_bytes` (io/hdr.rs): header lines, FORMAT,
//! EXPOSURE, resolution strings (all eight orientations), flat, RLE and old-RLE scan lines.
//! The input's length picks the RGBE convention and the NaN policy, so both are fuzzed.
#![no_main]
use envquad::io::{read_image_bytes, ColorSpace, NonFinitePolicy, ReadOptions, RgbeConvention};
use envquad_fuzz::{check_error, check_image};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.hdr");
    let opts = ReadOptions {
        nonfinite: if data.len() % 2 == 0 { NonFinitePolicy::Error } else { NonFinitePolicy::Zero },
        rgbe: if data.len() % 4 < 2 { RgbeConvention::default() } else { RgbeConvention::Truncate },
        // Every working space, so that declared PRIMARIES= are converted too.
        color: ColorSpace::ALL[(data.len() / 8) % ColorSpace::ALL.len()],
    };
    match read_image_bytes(data, name, &opts) {
        Ok(img) => check_image(&img),
        Err(e) => check_error(&e, name),
    }
});
