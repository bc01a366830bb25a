//! Radiance .hdr reading and writing: real maps, orientations, RLE variants, EXPOSURE,
//! XYZE, the RGBE decoding conventions, truncation.

use std::path::{Path, PathBuf};

use envquad::image::RgbImage;
use envquad::io::{read_image, read_image_bytes, write_hdr, FileFormat, ReadOptions, RgbeConvention};
use envquad::Error;

fn shared_data() -> Option<PathBuf> {
    envquad_testdata::shared_path("")
}

const MAPS: [&str; 13] = [
    "adams_place_bridge_1k.hdr",
    "dikhololo_night_1k.hdr",
    "empty_warehouse_01_1k.hdr",
    "forest_slope_1k.hdr",
    "immenstadter_horn_1k.hdr",
    "kiara_1_dawn_1k.hdr",
    "lebombo_1k.hdr",
    "potsdamer_platz_1k.hdr",
    "rooitou_park_1k.hdr",
    "spot1Lux.hdr",
    "st_fagans_interior_1k.hdr",
    "studio_small_03_1k.hdr",
    "venice_sunset_1k.hdr",
];

fn opts(rgbe: RgbeConvention) -> ReadOptions {
    ReadOptions { rgbe, ..Default::default() }
}

/// A deterministic HDR test image: values from 1e-3 to 1e4, coloured, with black pixels.
fn synthetic(w: usize, h: usize) -> RgbImage {
    let mut img = RgbImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let t = (x + y * w) as f32 / (w * h) as f32;
            let v = 10f32.powf(-3.0 + 7.0 * t);
            *img.get_mut(x, y) = if (x * 7 + y * 3) % 11 == 0 { [0.0; 3] } else { [v, v * 0.5, v * (0.1 + 0.8 * (x % 5) as f32 / 4.0)] };
        }
    }
    img
}

/// Pixels that RGBE holds exactly under the Radiance convention: (m + 0.5) · 2^(e − 136).
fn rgbe_exact(w: usize, h: usize) -> RgbImage {
    let mut img = RgbImage::new(w, h);
    for (i, p) in img.data.iter_mut().enumerate() {
        let e = 120 + (i % 17) as i32;
        let s = 2f32.powi(e - 136);
        *p = [(200.5 - i as f32 % 50.0) * s, (128.5 + (i * 7 % 100) as f32) * s, (0.5 + (i * 13 % 200) as f32) * s];
    }
    img
}

fn flat_hdr_file(header_extra: &str, resolution: &str, pixels: &[[u8; 4]]) -> Vec<u8> {
    let mut b = format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n{header_extra}\n{resolution}\n").into_bytes();
    for p in pixels {
        b.extend_from_slice(p);
    }
    b
}

#[test]
fn all_shared_maps_load_at_1024x512() {
    let Some(data) = shared_data() else { return };
    for name in MAPS {
        let path = data.join("hdri").join(name);
        let li = read_image(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((li.image.width, li.image.height), (1024, 512), "{name}");
        assert_eq!(li.meta.format, FileFormat::Hdr);
        assert_eq!(li.meta.channels, "RGB");
        assert_eq!(li.meta.rgbe_decoding.as_deref(), Some("radiance (m+0.5)*2^(e-136)"));
        assert_eq!(li.meta.clamped_negative_pixels, 0, "{name}");
        let peak = li.image.data.iter().map(|&p| envquad::image::luminance(p)).fold(0.0, f64::max);
        eprintln!("{name}: compression {:?}, exposure {:?}, peak luminance {peak:.4e}", li.meta.compression, li.meta.exposure);
        assert!(peak > 1.0, "{name}: peak {peak}");
    }
}

#[test]
fn spot1lux_has_exactly_one_lit_pixel_at_row_213_col_597() {
    let Some(data) = shared_data() else { return };
    let li = read_image(&data.join("hdri/spot1Lux.hdr"), &ReadOptions::default()).unwrap();
    let lit: Vec<(usize, usize)> = (0..li.image.height)
        .flat_map(|y| (0..li.image.width).map(move |x| (x, y)))
        .filter(|&(x, y)| li.image.get(x, y) != [0.0; 3])
        .collect();
    assert_eq!(lit, vec![(597, 213)], "lit pixels (x, y)");
    let p = li.image.get(597, 213);
    eprintln!("spot1Lux pixel (597, 213) = {p:?}");
    assert!(envquad::image::luminance(p) > 1e4, "{p:?}");
}

#[test]
fn rgbe_conventions_differ_by_a_fraction_of_a_percent_on_a_real_map() {
    let Some(data) = shared_data() else { return };
    let path = data.join("hdri/adams_place_bridge_1k.hdr");
    let rad = read_image(&path, &opts(RgbeConvention::Radiance)).unwrap();
    let tru = read_image(&path, &opts(RgbeConvention::Truncate)).unwrap();
    assert_eq!(tru.meta.rgbe_decoding.as_deref(), Some("truncate m*2^(e-136)"));
    let total = |img: &RgbImage| img.data.iter().flatten().map(|&v| v as f64).sum::<f64>();
    let (t_rad, t_tru) = (total(&rad.image), total(&tru.image));
    let rel = (t_rad - t_tru) / t_tru;
    eprintln!("adams_place_bridge_1k.hdr: sum of all channel values radiance {t_rad:.6e}, truncate {t_tru:.6e}, relative difference {:.4}%", rel * 100.0);
    assert!((0.002..=0.01).contains(&rel), "relative difference {rel}");
    // Per pixel, the conventions differ by exactly half a mantissa step, never more than
    // 0.5/128 of the pixel's largest channel.
    for (a, b) in rad.image.data.iter().zip(&tru.image.data) {
        let m = a.iter().cloned().fold(0.0, f32::max);
        for c in 0..3 {
            assert!(a[c] >= b[c] && a[c] - b[c] <= m * (0.5 / 128.0) * 1.0001, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn real_map_survives_read_write_read_bit_exactly() {
    let Some(data) = shared_data() else { return };
    let dir = tempfile::tempdir().unwrap();
    for conv in [RgbeConvention::Radiance, RgbeConvention::Truncate] {
        let a = read_image(&data.join("hdri/venice_sunset_1k.hdr"), &opts(conv)).unwrap();
        let out = dir.path().join("venice.hdr");
        write_hdr(&out, &a.image).unwrap();
        let b = read_image(&out, &opts(conv)).unwrap();
        assert_eq!(b.meta.compression.as_deref(), Some("RLE"));
        let differing = a.image.data.iter().zip(&b.image.data).filter(|(p, q)| p != q).count();
        assert_eq!(differing, 0, "{conv:?}: pixels changed by write+read");
        // The RLE is effective on a real map (the original is 1.40 MB).
        let size = std::fs::metadata(&out).unwrap().len();
        assert!(size < 1024 * 512 * 4 * 9 / 10, "written file {size} bytes");
    }
}

#[test]
fn synthetic_roundtrip_within_rgbe_quantization() {
    let dir = tempfile::tempdir().unwrap();
    for (w, h) in [(37, 23), (5, 3), (40000, 1)] {
        // 40000 wide: beyond the RLE limit of 32767, written flat.
        let img = synthetic(w, h);
        let path = dir.path().join(format!("s{w}x{h}.hdr"));
        write_hdr(&path, &img).unwrap();
        let back = read_image(&path, &ReadOptions::default()).unwrap();
        assert_eq!((back.image.width, back.image.height), (w, h));
        let expect_comp = if (8..=32767).contains(&w) { "RLE" } else { "flat" };
        assert_eq!(back.meta.compression.as_deref(), Some(expect_comp));
        let mut worst_max_channel = 0.0f64;
        for (s, d) in img.data.iter().zip(&back.image.data) {
            let m = s.iter().cloned().fold(0.0, f32::max) as f64;
            if m == 0.0 {
                assert_eq!(*d, [0.0; 3]);
                continue;
            }
            for c in 0..3 {
                let err = (d[c] as f64 - s[c] as f64).abs();
                assert!(err <= 0.01 * m, "{s:?} -> {d:?}");
                if s[c] as f64 == m {
                    worst_max_channel = worst_max_channel.max(err / m);
                }
            }
        }
        eprintln!("{w}x{h}: worst relative error of the largest channel {:.3e}", worst_max_channel);
        // The truncating encoder plus mid-interval decoding err by at most half a step of
        // the largest channel's 8-bit mantissa (≥ 128): 1/256, well under the 1% asked for.
        assert!(worst_max_channel <= 1.0 / 256.0 + 1e-6, "{worst_max_channel}");
    }
    // Pixels representable in RGBE come back exactly.
    let img = rgbe_exact(19, 11);
    let path = dir.path().join("exact.hdr");
    write_hdr(&path, &img).unwrap();
    assert_eq!(read_image(&path, &ReadOptions::default()).unwrap().image, img);
}

/// File scanline order of a 3x2 image for each resolution string, as (x, y) with y = 0 the
/// top row, spelled out by hand from the Radiance definition (Y points up, `-Y` = top first;
/// the first axis is the slow one).
const ORIENTATIONS: [(&str, [(usize, usize); 6]); 8] = [
    ("-Y 2 +X 3", [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)]),
    ("-Y 2 -X 3", [(2, 0), (1, 0), (0, 0), (2, 1), (1, 1), (0, 1)]),
    ("+Y 2 +X 3", [(0, 1), (1, 1), (2, 1), (0, 0), (1, 0), (2, 0)]),
    ("+Y 2 -X 3", [(2, 1), (1, 1), (0, 1), (2, 0), (1, 0), (0, 0)]),
    ("+X 3 -Y 2", [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)]),
    ("+X 3 +Y 2", [(0, 1), (0, 0), (1, 1), (1, 0), (2, 1), (2, 0)]),
    ("-X 3 -Y 2", [(2, 0), (2, 1), (1, 0), (1, 1), (0, 0), (0, 1)]),
    ("-X 3 +Y 2", [(2, 1), (2, 0), (1, 1), (1, 0), (0, 1), (0, 0)]),
];

#[test]
fn all_eight_orientations_place_pixels_top_row_first() {
    // Pixel (x, y) holds mantissas (10x + 1, 10y + 1, 7) at exponent 136 (scale 1).
    let rgbe = |(x, y): (usize, usize)| [10 * x as u8 + 1, 10 * y as u8 + 1, 7, 136];
    let expected = |x: usize, y: usize| [10.0 * x as f32 + 1.5, 10.0 * y as f32 + 1.5, 7.5];
    for (res, order) in ORIENTATIONS {
        let pixels: Vec<[u8; 4]> = order.iter().map(|&xy| rgbe(xy)).collect();
        let bytes = flat_hdr_file("", res, &pixels);
        let li = read_image_bytes(&bytes, Path::new("orient.hdr"), &ReadOptions::default()).unwrap_or_else(|e| panic!("{res}: {e}"));
        assert_eq!((li.image.width, li.image.height), (3, 2), "{res}");
        for y in 0..2 {
            for x in 0..3 {
                assert_eq!(li.image.get(x, y), expected(x, y), "{res}: pixel ({x}, {y})");
            }
        }
    }
}

/// Replaces the resolution line of a file written by `write_hdr`.
fn with_resolution(bytes: &[u8], old: &str, new: &str) -> Vec<u8> {
    let pat = format!("\n{old}\n");
    let at = bytes.windows(pat.len()).position(|w| w == pat.as_bytes()).expect("resolution line");
    let mut out = bytes[..at].to_vec();
    out.extend_from_slice(format!("\n{new}\n").as_bytes());
    out.extend_from_slice(&bytes[at + pat.len()..]);
    out
}

#[test]
fn orientations_with_rle_scanlines() {
    // 11x9: both scanline lengths allow RLE. Each case writes a rearranged image with the
    // standard header, then relabels the resolution line so the reader must undo it.
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (11, 9);
    let img = rgbe_exact(w, h);
    let standard = |im: &RgbImage| {
        let p = dir.path().join("tmp.hdr");
        write_hdr(&p, im).unwrap();
        std::fs::read(&p).unwrap()
    };
    let flipped_v = RgbImage::from_data(w, h, (0..h).rev().flat_map(|y| img.data[y * w..(y + 1) * w].to_vec()).collect());
    let mirrored = RgbImage::from_data(w, h, (0..h).flat_map(|y| img.data[y * w..(y + 1) * w].iter().rev().cloned().collect::<Vec<_>>()).collect());
    // Transposed: its row k is the original column k, top to bottom.
    let transposed = RgbImage::from_data(h, w, (0..w).flat_map(|x| (0..h).map(move |y| (x, y))).map(|(x, y)| img.get(x, y)).collect());
    let cases: Vec<(Vec<u8>, String)> = vec![
        (with_resolution(&standard(&flipped_v), &format!("-Y {h} +X {w}"), &format!("+Y {h} +X {w}")), "+Y".into()),
        (with_resolution(&standard(&mirrored), &format!("-Y {h} +X {w}"), &format!("-Y {h} -X {w}")), "-X".into()),
        (with_resolution(&standard(&transposed), &format!("-Y {w} +X {h}"), &format!("+X {w} -Y {h}")), "+X -Y".into()),
    ];
    for (bytes, what) in cases {
        let li = read_image_bytes(&bytes, Path::new("o.hdr"), &ReadOptions::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(li.meta.compression.as_deref(), Some("RLE"), "{what}");
        assert_eq!(li.image, img, "{what}");
    }
}

#[test]
fn exposure_lines_divide_pixel_values() {
    let dir = tempfile::tempdir().unwrap();
    let img = rgbe_exact(9, 4);
    let p = dir.path().join("e.hdr");
    write_hdr(&p, &img).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let insert = |lines: &str| {
        let s = bytes.windows(7).position(|w| w == b"FORMAT=").unwrap();
        let mut out = bytes[..s].to_vec();
        out.extend_from_slice(lines.as_bytes());
        out.extend_from_slice(&bytes[s..]);
        out
    };
    let one = read_image_bytes(&insert("EXPOSURE=2\n"), Path::new("e2.hdr"), &ReadOptions::default()).unwrap();
    assert_eq!(one.meta.exposure, Some(2.0));
    let two = read_image_bytes(&insert("EXPOSURE=2\nEXPOSURE= 3.0\n"), Path::new("e6.hdr"), &ReadOptions::default()).unwrap();
    assert_eq!(two.meta.exposure, Some(6.0));
    for i in 0..img.data.len() {
        for c in 0..3 {
            assert_eq!(one.image.data[i][c], img.data[i][c] / 2.0);
            assert!((two.image.data[i][c] - img.data[i][c] / 6.0).abs() <= img.data[i][c] * 1e-6);
        }
    }
    assert_eq!(read_image(&p, &ReadOptions::default()).unwrap().meta.exposure, None);
}

#[test]
fn xyze_is_converted_to_rec709() {
    // D65 white scaled to Y = 1 → RGB (1, 1, 1); pure X → negative green and blue, clamped.
    // XYZE mantissas at e = 129 (scale 1/128): X = 0.95 ≈ (121 + 0.5)/128, Z = 1.0859 ≈ 138.5/128.
    let pix = [[121u8, 127, 138, 129], [127, 0, 0, 129], [0, 0, 0, 0]];
    let bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 3\n".to_vec();
    let bytes = [bytes, pix.concat()].concat();
    let li = read_image_bytes(&bytes, Path::new("x.hdr"), &ReadOptions::default()).unwrap();
    assert_eq!(li.meta.channels, "XYZ");
    let white = li.image.get(0, 0);
    for c in white {
        assert!((c - 1.0).abs() < 0.01, "{white:?}");
    }
    let x_only = li.image.get(1, 0);
    assert!(x_only[0] > 3.0 && x_only[1] == 0.0 && x_only[2] > 0.0, "{x_only:?}");
    assert_eq!(li.meta.clamped_negative_pixels, 1);
}

#[test]
fn old_style_rle_and_mixed_scanlines() {
    // 8x2: row 0 new-RLE, row 1 old-style (one pixel + repeat of 7).
    let mut b = b"#?RGBE\n\n-Y 2 +X 8\n".to_vec();
    b.extend_from_slice(&[2, 2, 0, 8]);
    for v in [100u8, 50, 25, 130] {
        b.extend_from_slice(&[128 + 8, v]);
    }
    b.extend_from_slice(&[64, 32, 16, 131, 1, 1, 1, 7]);
    let li = read_image_bytes(&b, Path::new("old.hdr"), &ReadOptions::default()).unwrap();
    assert_eq!(li.meta.compression.as_deref(), Some("old-RLE+RLE"));
    let s0 = 2f32.powi(130 - 136);
    let s1 = 2f32.powi(131 - 136);
    for x in 0..8 {
        assert_eq!(li.image.get(x, 0), [100.5 * s0, 50.5 * s0, 25.5 * s0]);
        assert_eq!(li.image.get(x, 1), [64.5 * s1, 32.5 * s1, 16.5 * s1]);
    }
}

#[test]
fn truncated_real_map_names_file_and_scanline() {
    let Some(data) = shared_data() else { return };
    let bytes = std::fs::read(data.join("hdri/lebombo_1k.hdr")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("half_of_lebombo.hdr");
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    let e = read_image(&p, &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Format { .. }), "{e:?}");
    let msg = e.to_string();
    eprintln!("{msg}");
    assert!(msg.contains("half_of_lebombo.hdr") && msg.contains("truncated"), "{msg}");
    let k: usize = msg.split("scanline ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(msg.contains(&format!("scanline {k} of 512")) && (128..=384).contains(&k), "{msg}");
    // Every cut point fails cleanly (no panic, an error naming the file).
    for cut in (0..bytes.len()).step_by(bytes.len() / 97) {
        let e = read_image_bytes(&bytes[..cut], Path::new("cut.hdr"), &ReadOptions::default()).unwrap_err();
        assert!(e.to_string().contains("cut.hdr"), "{e}");
    }
}

#[test]
fn corrupt_rle_is_a_format_error() {
    let mut b = b"#?RADIANCE\n\n-Y 1 +X 8\n".to_vec();
    b.extend_from_slice(&[2, 2, 0, 9]); // claims 9 pixels in an 8-pixel scanline
    b.extend_from_slice(&[0; 40]);
    let e = read_image_bytes(&b, Path::new("c.hdr"), &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Format { .. }) && e.to_string().contains("scanline 1 of 1"), "{e}");
    let mut b = b"#?RADIANCE\n\n-Y 1 +X 8\n".to_vec();
    b.extend_from_slice(&[2, 2, 0, 8, 128 + 9, 1]); // a run of 9 overruns 8
    b.extend_from_slice(&[0; 40]);
    let e = read_image_bytes(&b, Path::new("c.hdr"), &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("overruns"), "{e}");
}

#[test]
fn absurd_and_zero_sizes_fail_before_allocating() {
    for (res, want) in [
        ("-Y 100000 +X 100000", "exceeds the limit"),
        ("-Y 0 +X 100", "zero-sized image"),
        ("+X 0 -Y 0", "zero-sized image"),
        ("-Y 16000 +X 16000", "at least 4 per scanline"),
        ("-Y 99999999999999999999 +X 1", "bad resolution line"),
    ] {
        let b = flat_hdr_file("", res, &[[1, 2, 3, 128]; 4]);
        let e = read_image_bytes(&b, Path::new("big.hdr"), &ReadOptions::default()).unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "{res}: {e:?}");
        assert!(e.to_string().contains(want) && e.to_string().contains("big.hdr"), "{res}: {e}");
    }
}

#[test]
fn writer_refuses_nonfinite_and_empty() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.hdr");
    let mut img = synthetic(4, 4);
    img.data[3] = [f32::NAN, 0.0, 0.0];
    let e = write_hdr(&p, &img).unwrap_err();
    assert!(matches!(e, Error::InvalidInput { .. }) && e.to_string().contains("1 NaN"), "{e}");
    assert!(matches!(write_hdr(&p, &RgbImage::new(0, 3)), Err(Error::InvalidArgument(_))));
    assert!(!p.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// Headers as real tools write them, reconstructed from each writer's source (FreeImage's
/// `PluginHDR.cpp`, ImageMagick's `coders/hdr.c`, Blender's `radiance_hdr.cc`, Bruce Walter's
/// `rgbe.c` as used by OpenImageIO, Radiance's `rpict`/`pfilt`) or from files they wrote:
/// (writer, header up to the resolution line, the EXPOSURE product, warnings expected).
fn header_corpus() -> Vec<(&'static str, String, Option<f64>, usize)> {
    let res = "-Y 4 +X 9\n";
    vec![
        ("FreeImage 3.9", format!("#?RADIANCE\n# Made with FreeImage 3.9.3\nFORMAT=32-bit_rle_rgbe\nGAMMA=1\nEXPOSURE=0\n\n{res}"), None, 1),
        ("Photoshop", format!("#?RADIANCE\n# Made with Adobe Photoshop\nGAMMA=1\nPRIMARIES=0 0 0 0 0 0 0 0\nFORMAT=32-bit_rle_rgbe\n\n{res}"), None, 0),
        ("HDRShop", format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n{res}"), None, 0),
        ("PTGui", format!("#?RADIANCE\n# Made with PTGui\nSOFTWARE=PTGui 12.24\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.000000\n\n{res}"), Some(1.0), 0),
        ("Blender", format!("#?RADIANCE\n# Created with Blender\nEXPOSURE=          1.0000000000000\nFORMAT=32-bit_rle_rgbe\n\n{res}"), Some(1.0), 0),
        ("Blender, CRLF", format!("#?RADIANCE\n# Created with Blender\nEXPOSURE=          2.0000000000000\nFORMAT=32-bit_rle_rgbe\n\n{res}").replace('\n', "\r\n"), Some(2.0), 0),
        ("ImageMagick", format!("#?RADIANCE\n#comment\nGAMMA=1\nPRIMARIES=0.64 0.33 0.3 0.6 0.15 0.06 0.3127 0.329\nFORMAT=32-bit_rle_rgbe\n\n{res}"), None, 0),
        ("OpenImageIO (rgbe.c)", format!("#?RGBE\nGAMMA=1\nEXPOSURE=1\nFORMAT=32-bit_rle_rgbe\n\n{res}"), Some(1.0), 0),
        (
            "Radiance rpict | pfilt",
            format!(
                "#?RADIANCE\noconv sky.rad scene.rad\nrpict -vta -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180 -x 9 -y 4\nVIEW= -vta -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180\nSOFTWARE= RADIANCE 5.4a\nFORMAT=32-bit_rle_rgbe\n\tpfilt -e 4 -1\nEXPOSURE=4.000000e+00\nPIXASPECT=1.000\nCOLORCORR= 1 1 1\nexposure = 0.125\n\n{res}"
            ),
            Some(0.5),
            0,
        ),
        ("a blank line inside the header", format!("#?RADIANCE\n# comment\n\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=0\nEXPOSURE=-2\nEXPOSURE=4\n\n\n{res}"), Some(4.0), 1),
    ]
}

#[test]
fn headers_real_tools_write_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let img = rgbe_exact(9, 4);
    let p = dir.path().join("plain.hdr");
    write_hdr(&p, &img).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let res = b"-Y 4 +X 9\n";
    let pixels = &bytes[bytes.windows(res.len()).position(|w| w == res).unwrap() + res.len()..];
    for (writer, header, exposure, warnings) in header_corpus() {
        let file = [header.as_bytes(), pixels].concat();
        let li = read_image_bytes(&file, Path::new("tool.hdr"), &ReadOptions::default()).unwrap_or_else(|e| panic!("{writer}: {e}"));
        assert_eq!(li.meta.exposure, exposure, "{writer}");
        assert_eq!(li.meta.warnings.len(), warnings, "{writer}: {:?}", li.meta.warnings);
        let e = exposure.unwrap_or(1.0) as f32;
        for (i, (got, want)) in li.image.data.iter().zip(&img.data).enumerate() {
            for c in 0..3 {
                // Division by a power of two is exact.
                assert_eq!(got[c], want[c] / e, "{writer}: pixel {i} channel {c}");
            }
        }
    }
}

#[test]
fn freeimage_exposure_zero_is_ignored_with_one_warning() {
    let file = flat_hdr_file("GAMMA=1\nEXPOSURE=0\nEXPOSURE=0\n", "-Y 1 +X 1", &[[128, 64, 0, 129]]);
    let li = read_image_bytes(&file, Path::new("fi.hdr"), &ReadOptions::default()).unwrap();
    assert_eq!(li.meta.exposure, None);
    assert_eq!(li.meta.warnings, vec!["EXPOSURE=0, EXPOSURE=0 ignored: EXPOSURE must be a positive number (some writers, e.g. FreeImage, put 0 for none); pixel values taken as stored".to_string()]);
    assert_eq!(li.image.data[0], [128.5 / 128.0, 64.5 / 128.0, 0.5 / 128.0]);
    // Unreadable and non-finite values are ignored the same way.
    for bad in ["EXPOSURE=abc", "EXPOSURE=nan", "EXPOSURE=inf", "EXPOSURE="] {
        let file = flat_hdr_file(&format!("{bad}\n"), "-Y 1 +X 1", &[[128, 64, 0, 129]]);
        let li = read_image_bytes(&file, Path::new("fi.hdr"), &ReadOptions::default()).unwrap();
        assert_eq!((li.meta.exposure, li.meta.warnings.len()), (None, 1), "{bad}");
    }
}
