//! PFM (io/pfm.rs) through both of its readers: `read_image_bytes` on the bytes, and
//! `read_image` on the same bytes written to a file, which for a file over 4 KiB reads the
//! pixel rows straight from the file (`pfm::read_rows`). The two must agree: the same
//! image, or both an error.
#![no_main]
use envquad::io::{read_image, read_image_bytes, ReadOptions};
use envquad_fuzz::{check_error, check_image};
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

/// One scratch file per fuzzing process, rewritten for every input, in the folder
/// `ENVQUAD_FUZZ_SCRATCH` (fuzz/run.sh makes one in /dev/shm and removes it) or else in
/// /dev/shm: in memory, as a disk file system may flush a file truncated and rewritten
/// (ext4's auto_da_alloc), which made the target 20 times slower.
fn scratch() -> &'static PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let shm = std::path::Path::new("/dev/shm");
        let base = match std::env::var_os("ENVQUAD_FUZZ_SCRATCH") {
            Some(d) => PathBuf::from(d),
            None if shm.is_dir() => shm.to_path_buf(),
            None => std::env::temp_dir(),
        };
        let dir = base.join(format!("envquad-fuzz-pfm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch directory");
        dir.join("fuzz.pfm")
    })
}

fuzz_target!(|data: &[u8]| {
    let path = scratch();
    let opts = ReadOptions::default();
    let from_bytes = read_image_bytes(data, path, &opts);
    match &from_bytes {
        Ok(img) => check_image(img),
        Err(e) => check_error(e, path),
    }
    std::fs::write(path, data).expect("write scratch file");
    let from_file = read_image(path, &opts);
    match (&from_bytes, &from_file) {
        (Ok(a), Ok(b)) => assert!(a == b, "read_image and read_image_bytes read different images"),
        (Err(_), Err(e)) => check_error(e, path),
        (a, b) => panic!("read_image_bytes gave {:?} but read_image gave {:?}", a.as_ref().map(|i| &i.meta), b.as_ref().map(|i| &i.meta)),
    }
});
