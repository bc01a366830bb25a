//! Colour-managed input: OpenEXR `chromaticities` and Radiance `PRIMARIES=` converted to the
//! working space (`ReadOptions::color`), checked against RGB→XYZ and Bradford matrices
//! derived here, independently of `io/color.rs`, from the primaries' xy (SMPTE RP 177's
//! normalised primary matrix; Bradford's cone matrix from Lam 1985 / ICC.1 Annex E).

use std::io::Cursor;
use std::path::Path;

use envquad::io::{read_image_bytes, ColorSpace, ReadOptions};
use exr::meta::attribute::Chromaticities as ExrChroma;
use exr::prelude::*;

type M3 = [[f64; 3]; 3];

/// (red, green, blue, white) xy.
type Xy = [[f64; 2]; 4];

const SRGB_D65: Xy = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06], [0.3127, 0.3290]];
const SRGB_D50: Xy = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06], [0.3457, 0.3585]];
const AP0: Xy = [[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.0770], [0.32168, 0.33767]];
const AP1: Xy = [[0.713, 0.293], [0.165, 0.830], [0.128, 0.044], [0.32168, 0.33767]];

fn det(m: &M3) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Solves m·x = b by Cramer's rule.
fn solve(m: &M3, b: [f64; 3]) -> [f64; 3] {
    let d = det(m);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut mk = *m;
        for i in 0..3 {
            mk[i][k] = b[i];
        }
        *xk = det(&mk) / d;
    }
    x
}

/// The inverse, column by column with [`solve`].
fn inverse(m: &M3) -> M3 {
    let cols: Vec<[f64; 3]> = (0..3).map(|k| solve(m, std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 }))).collect();
    std::array::from_fn(|i| std::array::from_fn(|j| cols[j][i]))
}

fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

fn xyz_of(x: f64, y: f64) -> [f64; 3] {
    [x / y, 1.0, (1.0 - x - y) / y]
}

/// RP 177: columns are the primaries' XYZ at Y = 1 scaled by S = P⁻¹ W.
fn npm(c: &Xy) -> M3 {
    let cols: Vec<[f64; 3]> = c[..3].iter().map(|p| xyz_of(p[0], p[1])).collect();
    let p: M3 = std::array::from_fn(|i| std::array::from_fn(|j| cols[j][i]));
    let s = solve(&p, xyz_of(c[3][0], c[3][1]));
    std::array::from_fn(|i| std::array::from_fn(|j| p[i][j] * s[j]))
}

fn bradford(src_white: [f64; 2], dst_white: [f64; 2]) -> M3 {
    let b: M3 = [[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367], [0.0389, -0.0685, 1.0296]];
    let cone = |w: [f64; 2]| {
        let v = xyz_of(w[0], w[1]);
        [0, 1, 2].map(|i| b[i][0] * v[0] + b[i][1] * v[1] + b[i][2] * v[2])
    };
    let (s, d) = (cone(src_white), cone(dst_white));
    let diag: M3 = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { d[i] / s[i] } else { 0.0 }));
    mat_mul(&inverse(&b), &mat_mul(&diag, &b))
}

fn expected_matrix(src: &Xy, dst: &Xy) -> M3 {
    mat_mul(&inverse(&npm(dst)), &mat_mul(&bradford(src[3], dst[3]), &npm(src)))
}

/// Desaturated colours (no channel leaves [0, ∞) in any of the conversions tested) and white.
fn pixels() -> Vec<[f32; 3]> {
    vec![[1.0, 1.0, 1.0], [0.6, 0.5, 0.4], [0.3, 0.35, 0.4], [2.0, 1.8, 1.9], [0.05, 0.06, 0.055], [10.0, 9.0, 8.5], [0.5, 0.55, 0.45], [1.2, 1.0, 1.1]]
}

/// A 4×2 float EXR of [`pixels`] declaring `c` (or nothing).
fn exr_with(c: Option<&Xy>) -> Vec<u8> {
    let px = pixels();
    let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
        let p = px[pos.y() * 4 + pos.x()];
        (p[0], p[1], p[2])
    });
    let layer = Layer::new((4, 2), LayerAttributes::default(), Encoding::UNCOMPRESSED, channels);
    let mut image = Image::from_layer(layer);
    image.attributes.chromaticities = c.map(|c| {
        let v = |p: [f64; 2]| Vec2(p[0] as f32, p[1] as f32);
        ExrChroma { red: v(c[0]), green: v(c[1]), blue: v(c[2]), white: v(c[3]) }
    });
    let mut out = Cursor::new(Vec::new());
    image.write().to_buffered(&mut out).unwrap();
    out.into_inner()
}

/// Reads `bytes` into `space` and checks every pixel against `m` applied to the stored one
/// (`src` as the file stores it: f32 coordinates, so the oracle uses the same roundings).
fn check(bytes: &[u8], name: &str, space: ColorSpace, m: &M3) -> envquad::io::LoadedImage {
    let li = read_image_bytes(bytes, Path::new(name), &ReadOptions { color: space, ..Default::default() }).unwrap();
    for (got, p) in li.image.data.iter().zip(pixels()) {
        let p = p.map(f64::from);
        for i in 0..3 {
            let want = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2];
            assert!(want >= 0.0, "{name}: test colour leaves the gamut: {want}");
            assert!((got[i] as f64 - want).abs() <= 2e-6 * want.abs().max(1e-3), "{name} → {space:?}: channel {i} got {} want {want} ({m:?})", got[i]);
        }
    }
    assert_eq!(li.meta.clamped_negative_pixels, 0, "{name}");
    li
}

/// `c` with its coordinates rounded to `f32`, as an EXR stores them.
fn as_stored(c: &Xy) -> Xy {
    c.map(|p| p.map(|v| v as f32 as f64))
}

#[test]
fn declared_chromaticities_are_converted_to_rec709_with_bradford() {
    for (name, c) in [("srgb_d50.exr", SRGB_D50), ("ap0.exr", AP0), ("ap1.exr", AP1)] {
        let m = expected_matrix(&as_stored(&c), &SRGB_D65);
        let li = check(&exr_with(Some(&c)), name, ColorSpace::Rec709, &m);
        let rec = li.meta.color.as_ref().expect("recorded");
        assert_eq!(rec.working_space, "rec709");
        assert!(rec.conversion.contains("Bradford adaptation"), "{name}: {}", rec.conversion);
        let d = rec.declared.unwrap();
        assert!((d.white[0] - c[3][0]).abs() < 1e-6 && (d.red[1] - c[0][1]).abs() < 1e-6, "{d:?}");
        // The file's white reads as white.
        for v in li.image.data[0] {
            assert!((v - 1.0).abs() < 1e-5, "{name}: white → {:?}", li.image.data[0]);
        }
    }
}

#[test]
fn published_acescg_to_srgb_matrix() {
    // The ACEScg → linear sRGB (Bradford) matrix as published with the ACES tools (5 digits).
    let published: M3 = [[1.70505, -0.62179, -0.08326], [-0.13026, 1.14080, -0.01055], [-0.02400, -0.12897, 1.15297]];
    let m = expected_matrix(&AP1, &SRGB_D65);
    for i in 0..3 {
        for j in 0..3 {
            assert!((m[i][j] - published[i][j]).abs() < 2e-4, "{m:?}");
        }
    }
    check(&exr_with(Some(&AP1)), "ap1.exr", ColorSpace::Rec709, &expected_matrix(&as_stored(&AP1), &SRGB_D65));
}

#[test]
fn working_spaces_acescg_aces2065_and_as_is() {
    // Undeclared files are Rec.709: into ACEScg with the Rec.709 → AP1 matrix.
    check(&exr_with(None), "plain.exr", ColorSpace::AcesCg, &expected_matrix(&SRGB_D65, &AP1));
    check(&exr_with(Some(&AP0)), "ap0.exr", ColorSpace::AcesCg, &expected_matrix(&as_stored(&AP0), &AP1));
    check(&exr_with(Some(&AP1)), "ap1.exr", ColorSpace::Aces2065_1, &expected_matrix(&as_stored(&AP1), &AP0));
    let identity: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let li = check(&exr_with(Some(&AP0)), "ap0.exr", ColorSpace::AsIs, &identity);
    assert_eq!(li.meta.color.unwrap().working_space, "as-is");
    // Nothing declared, Rec.709: nothing recorded, pixels untouched.
    let li = check(&exr_with(None), "plain.exr", ColorSpace::Rec709, &identity);
    assert_eq!(li.meta.color, None);
    // Declared Rec.709: recorded, untouched.
    let li = check(&exr_with(Some(&SRGB_D65)), "srgb.exr", ColorSpace::Rec709, &identity);
    assert!(li.meta.color.unwrap().matrix.is_none());
}

/// A Radiance file of [`pixels`] quantized, with `primaries` in its header.
fn hdr_with(primaries: &str) -> (Vec<u8>, Vec<[f32; 3]>) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.hdr");
    envquad::io::write_hdr(&p, &envquad::image::RgbImage::from_data(4, 2, pixels())).unwrap();
    let plain = std::fs::read(&p).unwrap();
    let stored = read_image_bytes(&plain, Path::new("a.hdr"), &ReadOptions::default()).unwrap().image.data;
    let at = plain.windows(7).position(|w| w == b"FORMAT=").unwrap();
    ([&plain[..at], primaries.as_bytes(), &plain[at..]].concat(), stored)
}

#[test]
fn radiance_primaries_line_is_applied_and_bad_ones_warned() {
    let (bytes, stored) = hdr_with("PRIMARIES=0.7347 0.2653 0.0 1.0 0.0001 -0.0770 0.32168 0.33767\n");
    let li = read_image_bytes(&bytes, Path::new("ap0.hdr"), &ReadOptions::default()).unwrap();
    let m = expected_matrix(&AP0, &SRGB_D65);
    for (got, p) in li.image.data.iter().zip(&stored) {
        for i in 0..3 {
            let want = m[i][0] * p[0] as f64 + m[i][1] * p[1] as f64 + m[i][2] * p[2] as f64;
            assert!((got[i] as f64 - want).abs() <= 2e-6 * want.abs().max(1e-3), "got {} want {want}", got[i]);
        }
    }
    // Photoshop's all-zero line declares nothing; a malformed or degenerate one is a warning.
    let (bytes, stored) = hdr_with("PRIMARIES=0 0 0 0 0 0 0 0\n");
    let li = read_image_bytes(&bytes, Path::new("ps.hdr"), &ReadOptions::default()).unwrap();
    assert_eq!((li.meta.color, li.meta.warnings.len()), (None, 0));
    assert_eq!(li.image.data, stored);
    for bad in ["PRIMARIES=0.64 0.33 0.3\n", "PRIMARIES=0.1 0.1 0.2 0.2 0.3 0.3 0.3127 0.329\n"] {
        let (bytes, stored) = hdr_with(bad);
        let li = read_image_bytes(&bytes, Path::new("bad.hdr"), &ReadOptions::default()).unwrap();
        assert_eq!(li.meta.warnings.len(), 1, "{bad}: {:?}", li.meta.warnings);
        assert_eq!(li.image.data, stored, "{bad}");
    }
}

