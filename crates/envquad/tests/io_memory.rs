//! Peak heap memory of reading large images: a PFM costs the image, an OpenEXR the file's
//! bytes plus the image (about half of what reading the whole PFM file first, or decoding
//! OpenEXR pixels to planes, copying and then interleaving them — three full copies alive at
//! once — would cost). Pixels read through a file are the same as decoded from bytes.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use envquad::image::RgbImage;
use envquad::io::{read_image, read_image_bytes, write_exr, write_pfm, ReadOptions};

struct Counting;

static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = NOW.fetch_add(layout.size(), Ordering::SeqCst) + layout.size();
            PEAK.fetch_max(now, Ordering::SeqCst);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            let now = NOW.fetch_add(layout.size(), Ordering::SeqCst) + layout.size();
            PEAK.fetch_max(now, Ordering::SeqCst);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        NOW.fetch_sub(layout.size(), Ordering::SeqCst);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Heap bytes allocated at the peak of `f`, above what was allocated before it.
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = NOW.load(Ordering::SeqCst);
    PEAK.store(before, Ordering::SeqCst);
    let out = f();
    (out, PEAK.load(Ordering::SeqCst) - before)
}

/// One test for both formats, so that nothing else allocates much while a peak is measured
/// (the other test here allocates a few KiB).
#[test]
fn reading_pfm_and_exr_keeps_one_copy_of_the_pixels() {
    let (w, h) = (1024, 512);
    let data = (0..w * h).map(|i| [(i % 977) as f32 * 0.25, ((i * 7) % 1013) as f32 + 0.5, (i as f32).sqrt()]).collect();
    let image = RgbImage::from_data(w, h, data);
    let image_bytes = w * h * 12;
    let dir = tempfile::tempdir().unwrap();
    let opts = ReadOptions::default();

    let pfm = dir.path().join("big.pfm");
    write_pfm(&pfm, &image).unwrap();
    let (loaded, peak) = peak_of(|| read_image(&pfm, &opts).unwrap());
    assert_eq!(loaded.image, image);
    let bytes = std::fs::read(&pfm).unwrap();
    assert_eq!(read_image_bytes(&bytes, &pfm, &opts).unwrap(), loaded);
    drop((loaded, bytes));
    // The image, a 1 MiB read buffer and one row.
    assert!(peak <= image_bytes + (3 << 20) / 2, "reading a PFM peaked at {peak} bytes for a {image_bytes}-byte image");

    let exr = dir.path().join("big.exr");
    write_exr(&exr, &image).unwrap();
    let file_bytes = std::fs::metadata(&exr).unwrap().len() as usize;
    let (loaded, peak) = peak_of(|| read_image(&exr, &opts).unwrap());
    assert_eq!(loaded.image, image);
    drop(loaded);
    // The file, the image, and the blocks being decompressed (about 2 MiB here; the old
    // reader's three copies were 3× the image).
    let limit = file_bytes + image_bytes + image_bytes / 2;
    assert!(peak <= limit, "reading an OpenEXR peaked at {peak} bytes for a {file_bytes}-byte file of a {image_bytes}-byte image (limit {limit})");
}

/// A PFM read row by row from its file (gray, big-endian, scale 2, a header with extra
/// whitespace) gives the pixels and errors decoding its bytes gives.
#[test]
fn pfm_rows_read_from_the_file_match_the_bytes() {
    let (w, h) = (40usize, 30usize);
    let mut bytes = b"Pf \n 40\t30\n2.0\n".to_vec();
    for i in 0..w * h {
        bytes.extend_from_slice(&((i as f32) * 0.125 + 0.5).to_be_bytes());
    }
    let dir = tempfile::tempdir().unwrap();
    let opts = ReadOptions::default();
    let path = dir.path().join("gray.pfm");
    std::fs::write(&path, &bytes).unwrap();
    let loaded = read_image(&path, &opts).unwrap();
    assert_eq!(loaded, read_image_bytes(&bytes, &path, &opts).unwrap());
    assert_eq!(loaded.image.get(0, h - 1), [1.0; 3]);
    assert_eq!(loaded.meta.channels, "Y");
    for extra in [&b"x"[..], &[]] {
        let mut bad = bytes.clone();
        if extra.is_empty() {
            bad.truncate(bad.len() - 3);
        } else {
            bad.extend_from_slice(extra);
        }
        std::fs::write(&path, &bad).unwrap();
        let from_file = read_image(&path, &opts).unwrap_err().to_string();
        assert_eq!(from_file, read_image_bytes(&bad, &path, &opts).unwrap_err().to_string());
    }
}
