//! OpenEXR's own environment-map test images (openexr-images, MultiResolution/) against
//! envquad's projections: the axis markers of the Orientation maps land on the canonical
//! axes, and converting the cube versions to lat-long reproduces the lat-long versions.
//!
//! Data: `/work/shared/data/projections` (see MANIFEST.md there); every test skips with a
//! message when the data is missing.

use envquad::envmap::{convert, load, EnvMap, LoadOptions, Projection};
use envquad::image::RgbImage;
use envquad::sphere::{angle_between, Vec3};
use std::path::{Path, PathBuf};

fn data(name: &str) -> Option<PathBuf> {
    envquad_testdata::shared_path(&format!("projections/{name}"))
}

fn load_default(p: &Path) -> EnvMap {
    load(p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The maroon L of one face: corner direction and how far each arm reaches (gnomonic
/// coordinates toward the two other positive axes).
#[derive(Debug)]
struct Marker {
    /// `None` when an arm is missing (no pixel runs toward one of the positive axes).
    corner: Option<Vec3>,
    reach_b: f64,
    reach_c: f64,
    /// Solid-angle share of the marker's pixels lying toward a negative axis (t < −0.05):
    /// ≈ 0, since the arms grow toward the positive axes only (a few stray anti-aliased
    /// letter pixels near +Y in the lat-long file make 0.4%).
    negative_share: f64,
}

/// The axis markers of OrientationLatLong.exr / OrientationCube.exr: on each cube face a
/// dark red "L" whose corner sits on the face's axis and whose arms run toward the two other
/// positive axes (labelled in the image; see README-openexr-images.rst). Pixels are taken in
/// the canonical frame through the map's own projection; each L's corner is found from the
/// arms: the arm toward axis b lies on the line t_c = const and vice versa.
fn markers(map: &EnvMap, skip: Option<Vec3>) -> Vec<(Vec3, Marker)> {
    let axes = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let basis = [Vec3::X, Vec3::Y, Vec3::Z];
    let mut pix: Vec<Vec<(Vec3, f64)>> = vec![Vec::new(); 6];
    for y in 0..map.height() {
        for x in 0..map.width() {
            let p = map.image.get(x, y);
            // Dark red: the L's colour, ≈ (0.2, 0.03, 0.03); excludes the pale pink grid lines.
            let maroon = p[0] > 0.05 && p[0] < 0.6 && p[1] < 0.45 * p[0] && p[2] < 0.45 * p[0];
            let sr = map.pixel_solid_angle_sr(x, y);
            if !maroon || sr <= 0.0 {
                continue;
            }
            let d = map.pixel_direction(x, y).unwrap();
            let k = (0..6).max_by(|&a, &b| d.dot(axes[a]).total_cmp(&d.dot(axes[b]))).unwrap();
            pix[k].push((d, sr));
        }
    }
    let mut out = Vec::new();
    for (k, a) in axes.iter().enumerate() {
        if skip == Some(*a) {
            continue;
        }
        let (b, c) = (basis[(k / 2 + 1) % 3], basis[(k / 2 + 2) % 3]);
        let t = |d: Vec3| (d.dot(b) / d.dot(*a), d.dot(c) / d.dot(*a));
        let (mut sb, mut wb, mut sc, mut wc) = (0.0, 0.0, 0.0, 0.0);
        let (mut reach_b, mut reach_c, mut neg, mut total) = (0.0f64, 0.0f64, 0.0, 0.0);
        for &(d, sr) in &pix[k] {
            let (tb, tc) = t(d);
            reach_b = reach_b.max(tb);
            reach_c = reach_c.max(tc);
            total += sr;
            if tb < -0.05 || tc < -0.05 {
                neg += sr;
            }
            if tb > 0.1 {
                // on the arm toward b: its line gives the corner's t_c
                sc += tc * sr;
                wc += sr;
            }
            if tc > 0.1 {
                sb += tb * sr;
                wb += sr;
            }
        }
        let corner = (wb > 0.0 && wc > 0.0).then(|| (*a + b * (sb / wb) + c * (sc / wc)).normalized());
        out.push((*a, Marker { corner, reach_b, reach_c, negative_share: neg / total }));
    }
    out
}

/// Checks every marker except the one on `skip` (the rim direction of a disc map, where a
/// whole circle of pixels collapses to one direction and the L is smeared beyond recognition).
fn check_markers(what: &str, map: &EnvMap, max_corner_deg: f64, skip: Option<Vec3>) {
    for (axis, m) in markers(map, skip) {
        let corner = m.corner.unwrap_or_else(|| panic!("{what}: marker of {axis:?} has an arm missing: {m:?}"));
        let err = angle_between(axis, corner).to_degrees();
        eprintln!("{what}: marker at {axis:?}: corner off by {err:.3}°, arms reach {:.2} / {:.2}, negative share {:.4}", m.reach_b, m.reach_c, m.negative_share);
        assert!(err < max_corner_deg, "{what}: marker of {axis:?} has its corner {err:.2}° away ({m:?})");
        // Both arms run toward the other positive axes (a mirrored or rotated face would
        // send one toward a negative axis).
        assert!(m.reach_b > 0.25 && m.reach_c > 0.25, "{what}: marker of {axis:?}: {m:?}");
        assert!(m.negative_share < 0.02, "{what}: marker of {axis:?} extends toward a negative axis: {m:?}");
    }
}

#[test]
fn orientation_markers_land_on_the_canonical_axes() {
    let (Some(ll), Some(cube)) = (data("OrientationLatLong.exr"), data("OrientationCube.exr")) else { return };
    let ll = load_default(&ll);
    let cube = load_default(&cube);
    assert_eq!(ll.projection, Projection::LatLong);
    assert_eq!(cube.projection, Projection::CubeStrip);
    // Measured: corners within 0.19° (lat-long file, whose pixels sit up to half a pixel
    // = 0.17° off ours, see cube_to_latlong_reproduces_openexr_latlong) and 0.09° (cube
    // file) of the axes, ≤ 0.31° after conversions; the bound allows for the lines' width.
    check_markers("OrientationLatLong.exr", &ll, 0.5, None);
    check_markers("OrientationCube.exr", &cube, 0.5, None);
    // And after converting the cube (whose lines are 3 pixels wide, a maroon core in black)
    // at resolutions that keep the lines dark enough to be told from the white background:
    // 512-pixel faces, a 1024 lat-long, 1024-pixel discs. (The lat-long file's lines are
    // 1-2 pixels wide, too thin to keep their colour through up-sampling to a cube; its
    // geometry is checked by the image comparisons below.)
    check_markers("OrientationCube.exr → lat-long", &convert(&cube, Projection::LatLong, 1024).unwrap(), 0.5, None);
    for (p, width, skip) in [
        (Projection::HorizontalCross, 2048, None),
        (Projection::VerticalCross, 1536, None),
        (Projection::Angular, 1024, Some(Vec3::Z)),
        (Projection::MirrorBall, 1024, Some(-Vec3::Z)),
    ] {
        check_markers(&format!("OrientationCube.exr → {}", p.name()), &convert(&cube, p, width).unwrap(), 0.5, skip);
    }
}

/// Relative RMSE `√(Σ|a−b|² / Σ|b|²)` over RGB and the fraction of pixels whose RGB error
/// exceeds 10% of the reference pixel's magnitude.
fn compare(a: &RgbImage, b: &RgbImage) -> (f64, f64) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let (mut se, mut sr, mut big) = (0.0, 0.0, 0usize);
    for (p, q) in a.data.iter().zip(&b.data) {
        let (mut e2, mut r2) = (0.0f64, 0.0f64);
        for c in 0..3 {
            e2 += (p[c] as f64 - q[c] as f64).powi(2);
            r2 += (q[c] as f64).powi(2);
        }
        se += e2;
        sr += r2;
        if e2 > 0.01 * r2 {
            big += 1;
        }
    }
    ((se / sr).sqrt(), big as f64 / a.data.len() as f64)
}

/// Re-places an image made in OpenEXR's edge-centred convention (ImfEnvmap.cpp: pixel
/// centres at `position / (size − 1)`, per lat-long image or per cube face) into envquad's
/// continuous one (centres at `(i + ½) / size`), by bilinear interpolation within each
/// `bw × bh` block. Used only to measure how much of the difference to OpenEXR's reference
/// images is that half-pixel convention and how much is envquad's geometry.
fn openexr_to_continuous(img: &RgbImage, bw: usize, bh: usize) -> RgbImage {
    let mut out = RgbImage::new(img.width, img.height);
    for by in (0..img.height).step_by(bh) {
        for y in 0..bh {
            let fy = (y as f64 + 0.5) / bh as f64 * (bh - 1) as f64;
            let (y0, ty) = (fy.floor() as usize, fy - fy.floor());
            let y1 = (y0 + 1).min(bh - 1);
            for x in 0..bw {
                let fx = (x as f64 + 0.5) / bw as f64 * (bw - 1) as f64;
                let (x0, tx) = (fx.floor() as usize, fx - fx.floor());
                let x1 = (x0 + 1).min(bw - 1);
                let g = |xx: usize, yy: usize| img.get(xx, by + yy);
                for (c, o) in out.get_mut(x, by + y).iter_mut().enumerate() {
                    let top = g(x0, y0)[c] as f64 * (1.0 - tx) + g(x1, y0)[c] as f64 * tx;
                    let bot = g(x0, y1)[c] as f64 * (1.0 - tx) + g(x1, y1)[c] as f64 * tx;
                    *o = (top * (1.0 - ty) + bot * ty) as f32;
                }
            }
        }
    }
    out
}

/// Local misalignment of `a` against the reference `b`, in pixels: the least-squares shift
/// `s` with `a(x) ≈ b(x − s)` (linearised, `a − b ≈ −s·∇b`, on the green channel) for each of
/// `tiles_x × tiles_y` tiles. A wrong geometry shows up as shifts of a pixel or more (or
/// nonsense); blur and line-width differences do not shift.
fn tile_shifts(a: &RgbImage, b: &RgbImage, tiles_x: usize, tiles_y: usize) -> Vec<(f64, f64)> {
    let (w, h) = (a.width, a.height);
    let mut out = Vec::new();
    for ty in 0..tiles_y {
        for tx in 0..tiles_x {
            let (mut sxx, mut sxy, mut syy, mut bx, mut by) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for y in (ty * h / tiles_y).max(1)..((ty + 1) * h / tiles_y).min(h - 1) {
                for x in (tx * w / tiles_x).max(1)..((tx + 1) * w / tiles_x).min(w - 1) {
                    let g = |xx: usize, yy: usize| b.get(xx, yy)[1] as f64;
                    let (gx, gy) = ((g(x + 1, y) - g(x - 1, y)) / 2.0, (g(x, y + 1) - g(x, y - 1)) / 2.0);
                    let e = a.get(x, y)[1] as f64 - g(x, y);
                    sxx += gx * gx;
                    sxy += gx * gy;
                    syy += gy * gy;
                    bx -= e * gx;
                    by -= e * gy;
                }
            }
            let det = sxx * syy - sxy * sxy;
            out.push(((syy * bx - sxy * by) / det, (sxx * by - sxy * bx) / det));
        }
    }
    out
}

/// Cube → lat-long of OpenEXR's cube maps against its lat-long maps of the same scene.
///
/// Geometry: once both files' pixels are re-placed from OpenEXR's edge-centred convention
/// (`openexr_to_continuous`), the converted cube and the reference lat-long agree to within
/// 0.1 px in every tile of an 8 × 4 grid (measured ≤ 0.10 px Orientation, ≤ 0.04 px
/// WavyLines); as stored the tiles are shifted by up to the expected ±0.5 px, growing
/// toward the image edges — exactly the half-pixel convention difference. Asserted: < 0.15 px.
///
/// Image error (relative RMSE, fraction of pixels off by > 10%), measured:
///
/// | comparison | Orientation | WavyLines |
/// |---|---|---|
/// | cube → lat-long, as stored | 0.069, 0.138 | 0.351, 0.317 |
/// | same, both files re-placed | 0.023, 0.032 | 0.267, 0.316 |
/// | lat-long → cube vs the cube, re-placed | 0.052, 0.113 | 0.117, 0.193 |
/// | re-placed, both down-sampled to a 256×128 lat-long | 0.010, 0.011 | 0.178, 0.210 |
///
/// These maps are thin sharp lines, so what is left is resampling blur at line edges (the
/// cubic B-spline reconstruction of `convert` has σ ≈ 0.58 input pixel) and, for
/// WavyLines, lines drawn with a constant width in each file's own pixels: 256-pixel cube
/// faces (0.45° per pixel at a face centre, 0.15° at a corner) against a 1024-wide lat-long
/// (0.35°), which no resampling can make equal. Bounds are set just above the measured values.
#[test]
fn cube_to_latlong_reproduces_openexr_latlong() {
    let cases = [
        ("OrientationCube.exr", "OrientationLatLong.exr", [(0.075, 0.145), (0.025, 0.035), (0.056, 0.12), (0.011, 0.012)]),
        ("WavyLinesCube.exr", "WavyLinesLatLong.exr", [(0.36, 0.325), (0.275, 0.325), (0.125, 0.2), (0.185, 0.22)]),
    ];
    for (cube_name, ll_name, bounds) in cases {
        let (Some(cp), Some(lp)) = (data(cube_name), data(ll_name)) else { return };
        let cube = load_default(&cp);
        let ll = load_default(&lp);
        let sof = cube.width();

        let conv = convert(&cube, Projection::LatLong, ll.width()).unwrap();
        let raw = compare(&conv.image, &ll.image);

        let mut cube_c = cube.clone();
        cube_c.image = openexr_to_continuous(&cube.image, sof, sof);
        let mut ll_c = ll.clone();
        ll_c.image = openexr_to_continuous(&ll.image, ll.width(), ll.height());
        let conv_c = convert(&cube_c, Projection::LatLong, ll.width()).unwrap();
        let replaced = compare(&conv_c.image, &ll_c.image);
        let back_c = convert(&ll_c, Projection::CubeStrip, sof).unwrap();
        let to_cube = compare(&back_c.image, &cube_c.image);
        let small = compare(&convert(&conv_c, Projection::LatLong, 256).unwrap().image, &convert(&ll_c, Projection::LatLong, 256).unwrap().image);

        eprintln!("{cube_name} vs {ll_name}: relative RMSE, fraction > 10%:");
        eprintln!("  cube → lat-long as stored      {:.4} {:.4}", raw.0, raw.1);
        eprintln!("  same, OpenEXR pixels re-placed {:.4} {:.4}", replaced.0, replaced.1);
        eprintln!("  lat-long → cube, re-placed     {:.4} {:.4}", to_cube.0, to_cube.1);
        eprintln!("  re-placed, both at 256x128     {:.4} {:.4}", small.0, small.1);
        for (got, (rmse, frac), what) in [(raw, bounds[0], "as stored"), (replaced, bounds[1], "re-placed"), (to_cube, bounds[2], "to cube"), (small, bounds[3], "256x128")] {
            assert!(got.0 < rmse && got.1 < frac, "{cube_name} {what}: relative RMSE {:.4} (bound {rmse}), fraction > 10% {:.4} (bound {frac})", got.0, got.1);
        }

        let shifts = tile_shifts(&conv_c.image, &ll_c.image, 8, 4);
        let worst = shifts.iter().map(|s| s.0.abs().max(s.1.abs())).fold(0.0, f64::max);
        let worst_raw = tile_shifts(&conv.image, &ll.image, 8, 4).iter().map(|s| s.0.abs().max(s.1.abs())).fold(0.0, f64::max);
        eprintln!("  largest tile shift: {worst:.3} px re-placed, {worst_raw:.3} px as stored");
        assert!(worst < 0.15, "{cube_name}: converted cube misaligned with {ll_name} by up to {worst:.3} px: {shifts:?}");
        assert!(worst_raw < 0.6, "{cube_name}: as stored, shifts beyond the half-pixel convention difference: {worst_raw:.3} px");
    }
}

/// A deliberately mis-oriented cube does not pass: mirroring one face breaks the image
/// bounds, the local alignment and the markers.
#[test]
fn a_misoriented_cube_is_caught() {
    let (Some(cp), Some(lp)) = (data("OrientationCube.exr"), data("OrientationLatLong.exr")) else { return };
    let cube = load_default(&cp);
    let ll = load_default(&lp);
    let sof = cube.width();
    let mut bad = cube.clone();
    // Mirror the +Z face (index 4) left to right.
    for y in 4 * sof..5 * sof {
        bad.image.data[y * sof..(y + 1) * sof].reverse();
    }
    let conv = convert(&bad, Projection::LatLong, ll.width()).unwrap();
    let (rmse, frac) = compare(&conv.image, &ll.image);
    eprintln!("mirrored +Z face: relative RMSE {rmse:.4}, fraction > 10% {frac:.4}");
    assert!(rmse > 0.075 || frac > 0.145, "a mirrored face must fail the bounds of cube_to_latlong_reproduces_openexr_latlong");
    let bad_marker = markers(&bad, None).into_iter().find(|(a, _)| *a == Vec3::Z).unwrap().1;
    eprintln!("mirrored +Z face: marker {bad_marker:?}");
    // Its arm toward +X now runs toward −X.
    assert!(bad_marker.corner.is_none() && bad_marker.negative_share > 0.2, "{bad_marker:?}");
}

/// Lat-long → cube → lat-long of OpenEXR's lat-long maps at matching resolutions.
/// Measured relative RMSE / fraction > 10%: Orientation 0.059 / 0.152, WavyLines
/// 0.335 / 0.339 (thin lines blurred twice); bounds just above. Energy kept to 1e-3.
#[test]
fn latlong_cube_latlong_round_trip() {
    for (name, sof, bound) in [("OrientationLatLong.exr", 512, (0.063, 0.16)), ("WavyLinesLatLong.exr", 256, (0.345, 0.35))] {
        let Some(p) = data(name) else { return };
        let ll = load_default(&p);
        let cube = convert(&ll, Projection::CubeStrip, sof).unwrap();
        let back = convert(&cube, Projection::LatLong, ll.width()).unwrap();
        let (rmse, frac) = compare(&back.image, &ll.image);
        eprintln!("{name}: lat-long → cube {sof} → lat-long: relative RMSE {rmse:.4}, fraction > 10% {frac:.4}");
        assert!(rmse < bound.0 && frac < bound.1, "{name}: {rmse} {frac}");
        let t0 = ll.total_rgb();
        let t1 = back.total_rgb();
        for c in 0..3 {
            assert!((t1[c] / t0[c] - 1.0).abs() < 1e-3, "{name}: energy {t0:?} → {t1:?}");
        }
        // No shift either (no convention difference involved here).
        let worst = tile_shifts(&back.image, &ll.image, 8, 4).iter().map(|s| s.0.abs().max(s.1.abs())).fold(0.0, f64::max);
        eprintln!("  largest tile shift {worst:.3} px");
        assert!(worst < 0.1, "{name}: round trip shifted by {worst:.3} px");
    }
}
