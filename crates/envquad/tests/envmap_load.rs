//! `envmap::load`: projection detection (EXR attribute, aspect ratio), `--projection`
//! validation, six face files, SourceInfo, rotation and Z-up.

use envquad::envmap::{convert, load, stats, write_map, CubeFace, EnvMap, LoadOptions, Projection};
use envquad::image::RgbImage;
use envquad::io::{write_exr_envmap, write_pfm, ExrEnvmap};
use envquad::sphere::{angle_between, UpAxis, Vec3, WorldFromEnv};
use envquad::Error;
use std::path::{Path, PathBuf};

fn shared(rel: &str) -> Option<PathBuf> {
    envquad_testdata::shared_path(rel)
}

fn opts(projection: Option<Projection>) -> LoadOptions {
    LoadOptions { projection, ..Default::default() }
}

/// A small deterministic test image with a gradient (so orientation mistakes show).
fn gradient(w: usize, h: usize) -> RgbImage {
    let data = (0..w * h).map(|i| [(i % w) as f32 / w as f32 + 0.1, (i / w) as f32 / h as f32 + 0.1, 0.5]).collect();
    RgbImage::from_data(w, h, data)
}

fn write(dir: &Path, name: &str, img: &RgbImage) -> PathBuf {
    let p = dir.join(name);
    write_pfm(&p, img).unwrap();
    p
}

#[test]
fn detection_from_the_exr_envmap_attribute() {
    for (name, want) in [("projections/OrientationLatLong.exr", Projection::LatLong), ("projections/OrientationCube.exr", Projection::CubeStrip), ("projections/WavyLinesCube.exr", Projection::CubeStrip)] {
        let Some(p) = shared(name) else { return };
        let m = load(&p, &LoadOptions::default()).unwrap();
        assert_eq!(m.projection, want, "{name}");
        assert_eq!(m.source.format, "exr");
        assert!(m.source.file.ends_with(name.rsplit('/').next().unwrap()), "{:?}", m.source);
    }
    // A file whose attribute says cube, forced to lat-long: its 1:6 size does not fit.
    let Some(p) = shared("projections/OrientationCube.exr") else { return };
    let e = load(&p, &opts(Some(Projection::LatLong))).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::InvalidInput { .. }) && msg.contains("OrientationCube.exr") && msg.contains("512x3072") && msg.contains("2:1"), "{msg}");
}

#[test]
fn square_image_needs_an_explicit_projection() {
    let Some(p) = shared("projections/WavyLinesSphere.exr") else { return };
    let e = load(&p, &LoadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("WavyLinesSphere.exr") && msg.contains("--projection angular or --projection mirrorball"), "{msg}");
    for p_ in [Projection::Angular, Projection::MirrorBall] {
        let m = load(&p, &opts(Some(p_))).unwrap();
        assert_eq!((m.projection, m.width(), m.height()), (p_, 480, 480));
    }
}

#[test]
fn detection_by_aspect_ratio_and_override_validation() {
    let dir = tempfile::tempdir().unwrap();
    for (w, h, want) in [(64, 32, Projection::LatLong), (16, 96, Projection::CubeStrip), (64, 48, Projection::HorizontalCross), (48, 64, Projection::VerticalCross)] {
        let p = write(dir.path(), &format!("m{w}x{h}.pfm"), &gradient(w, h));
        let m = load(&p, &LoadOptions::default()).unwrap();
        assert_eq!(m.projection, want, "{w}x{h}");
        assert_eq!(m.source.format, "pfm");
        assert_eq!(m.source.file, p.display().to_string());
        assert_eq!(m.world_from_env, WorldFromEnv::default());
    }
    // Square: ambiguous.
    let sq = write(dir.path(), "sq.pfm", &gradient(32, 32));
    let msg = load(&sq, &LoadOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("sq.pfm") && msg.contains("square") && msg.contains("--projection angular or --projection mirrorball"), "{msg}");
    assert_eq!(load(&sq, &opts(Some(Projection::Angular))).unwrap().projection, Projection::Angular);
    // No known ratio.
    let odd = write(dir.path(), "odd.pfm", &gradient(50, 35));
    let msg = load(&odd, &LoadOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("odd.pfm") && msg.contains("50x35"), "{msg}");
    // Overrides are validated: a non-2:1 "lat-long" names the file and the size.
    let e = load(&odd, &opts(Some(Projection::LatLong))).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::InvalidInput { .. }), "{e:?}");
    assert!(msg.contains("odd.pfm") && msg.contains("50x35") && msg.contains("latlong") && msg.contains("2:1"), "{msg}");
    let msg = load(&sq, &opts(Some(Projection::LatLong))).unwrap_err().to_string();
    assert!(msg.contains("sq.pfm") && msg.contains("32x32"), "{msg}");
    // A valid override of a detectable ratio wins (a 4:3 image forced to... 4:3 cross only).
    let cross = write(dir.path(), "c.pfm", &gradient(64, 48));
    assert!(load(&cross, &opts(Some(Projection::CubeStrip))).is_err());
    // Non-finite rotation.
    let ll = write(dir.path(), "ll.pfm", &gradient(64, 32));
    let e = load(&ll, &LoadOptions { rotate_deg: f64::NAN, ..Default::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)), "{e:?}");
}

#[test]
fn zero_sized_and_missing_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("zero.pfm");
    std::fs::write(&p, b"PF\n0 0\n-1\n").unwrap();
    let msg = load(&p, &LoadOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("zero.pfm") && msg.contains("zero-sized"), "{msg}");
    let e = load(&dir.path().join("none.hdr"), &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    // And the size check itself, for callers building maps in memory.
    assert_eq!(Projection::LatLong.check_size(0, 0, "map").unwrap_err().to_string(), "map: zero-sized image (0x0)");
}

#[test]
fn all_black_map_loads_and_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "black.pfm", &RgbImage::new(16, 8));
    let m = load(&p, &LoadOptions::default()).unwrap();
    let s = stats(&m);
    assert!(s.all_black && s.black_pixels == 128 && s.total_rgb == [0.0; 3]);
}

/// Six face files named with every recognised tag style load into the same strip as the
/// strip itself; a missing sibling loads the one file alone.
#[test]
fn six_face_files_assemble_into_the_strip() {
    let dir = tempfile::tempdir().unwrap();
    // A cube with distinct content per face and orientation: convert a gradient lat-long.
    let ll = EnvMap::new(gradient(128, 64), Projection::LatLong);
    let cube = convert(&ll, Projection::CubeStrip, 16).unwrap();
    let sof = 16;
    let face = |f: CubeFace| RgbImage::from_data(sof, sof, cube.image.data[f as usize * sof * sof..(f as usize + 1) * sof * sof].to_vec());
    let styles: [(&str, [&str; 6]); 5] = [
        ("env_", ["px", "nx", "py", "ny", "pz", "nz"]),
        ("env-", ["posx", "negx", "posy", "negy", "posz", "negz"]),
        ("ENV.", ["PX", "NX", "PY", "NY", "PZ", "NZ"]),
        ("sky", ["px", "nx", "py", "ny", "pz", "nz"]),
        ("a_b_", ["PosX", "NegX", "PosY", "NegY", "PosZ", "NegZ"]),
    ];
    for (prefix, tags) in styles {
        let sub = dir.path().join(prefix.trim_end_matches(['_', '-', '.']));
        std::fs::create_dir_all(&sub).unwrap();
        let mut files = Vec::new();
        for (f, tag) in CubeFace::ALL.into_iter().zip(tags) {
            files.push(write(&sub, &format!("{prefix}{tag}.pfm"), &face(f)));
        }
        // Load through any of the six.
        for pick in [0usize, 3, 5] {
            let m = load(&files[pick], &LoadOptions::default()).unwrap_or_else(|e| panic!("{prefix}{}: {e}", tags[pick]));
            assert_eq!(m.projection, Projection::CubeStrip);
            assert_eq!(m.image, cube.image, "{prefix}{}: assembled strip differs", tags[pick]);
            assert!(m.source.file.contains("6") || m.source.file.contains("sibling"), "{:?}", m.source);
            assert_eq!(m.source.format, "pfm");
        }
        // Forcing another projection on a face set is refused.
        assert!(load(&files[0], &opts(Some(Projection::Angular))).is_err());
        assert!(load(&files[0], &opts(Some(Projection::CubeStrip))).is_ok());
    }
    // Mixed-case tags do not mix: "PosX" style found above via lower-case matching; a set
    // with one face missing is not a set.
    let lone = dir.path().join("lone");
    std::fs::create_dir_all(&lone).unwrap();
    for (f, tag) in CubeFace::ALL.into_iter().zip(["px", "nx", "py", "ny", "pz"]) {
        write(&lone, &format!("l_{tag}.pfm"), &face(f));
    }
    let msg = load(&lone.join("l_px.pfm"), &LoadOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("square"), "a lone face is loaded alone (and is square): {msg}");
    // Faces of different sizes are refused, naming the odd one.
    let bad = dir.path().join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    for (i, tag) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
        let n = if i == 4 { 8 } else { 16 };
        write(&bad, &format!("b_{tag}.pfm"), &gradient(n, n));
    }
    let msg = load(&bad.join("b_nx.pfm"), &LoadOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("b_pz.pfm") && msg.contains("same size"), "{msg}");
}

#[test]
fn face_files_have_the_documented_orientation() {
    // Each face file is the view toward its axis with the documented right/up vectors: check
    // through the assembled strip's pixel directions.
    let sof = 8usize;
    let strip = EnvMap::new(RgbImage::new(sof, 6 * sof), Projection::CubeStrip);
    let table = [
        (CubeFace::PosX, Vec3::X, Vec3::Z, Vec3::Y),
        (CubeFace::NegX, -Vec3::X, -Vec3::Z, Vec3::Y),
        (CubeFace::PosY, Vec3::Y, Vec3::X, Vec3::Z),
        (CubeFace::NegY, -Vec3::Y, Vec3::X, -Vec3::Z),
        (CubeFace::PosZ, Vec3::Z, -Vec3::X, Vec3::Y),
        (CubeFace::NegZ, -Vec3::Z, Vec3::X, Vec3::Y),
    ];
    for (f, axis, right, up) in table {
        let y0 = f as usize * sof;
        let centre_left = strip.pixel_direction(0, y0 + sof / 2).unwrap();
        let centre_right = strip.pixel_direction(sof - 1, y0 + sof / 2).unwrap();
        let top = strip.pixel_direction(sof / 2, y0).unwrap();
        let bottom = strip.pixel_direction(sof / 2, y0 + sof - 1).unwrap();
        assert!((centre_right - centre_left).dot(right) > 0.5, "{f:?}: right is not {right:?}");
        assert!((top - bottom).dot(up) > 0.5, "{f:?}: up is not {up:?}");
        assert!(((centre_right + centre_left).normalized() - axis).length() < 0.2, "{f:?}");
    }
}

/// Rotation: a lat-long map loaded with `rotate_deg = 90` has its brightest direction
/// rotated by 90° about +Y; with `up = Z` mapped by (x, y, z) → (x, z, −y).
#[test]
fn rotation_and_z_up_move_the_brightest_direction() {
    let dir = tempfile::tempdir().unwrap();
    // Synthetic: one bright pixel off the axes.
    let mut img = gradient(64, 32);
    *img.get_mut(9, 11) = [100.0; 3];
    let p = write(dir.path(), "bright.pfm", &img);
    let mut files = vec![p];
    if let Some(real) = shared("hdri/immenstadter_horn_1k.hdr") {
        files.push(real);
    }
    for p in files {
        let base = load(&p, &LoadOptions::default()).unwrap();
        let d0 = stats(&base).brightest_direction;
        let rot = load(&p, &LoadOptions { rotate_deg: 90.0, ..Default::default() }).unwrap();
        let d90 = stats(&rot).brightest_direction;
        // Right-handed +90° about +Y: (x, y, z) → (z, y, −x).
        let want = Vec3::new(d0.z, d0.y, -d0.x);
        assert!(angle_between(d90, want) < 1e-9, "{}: {d0:?} rotated 90° gave {d90:?}, want {want:?}", p.display());
        assert!((d90.y - d0.y).abs() < 1e-12, "rotation about +Y keeps the height");
        let azimuth = |d: Vec3| d.x.atan2(d.z);
        let turn = (azimuth(d90) - azimuth(d0)).rem_euclid(2.0 * std::f64::consts::PI).to_degrees();
        assert!((turn - 90.0).abs() < 1e-6, "turned by {turn}°");
        let zup = load(&p, &LoadOptions { up: UpAxis::Z, ..Default::default() }).unwrap();
        let dz = stats(&zup).brightest_direction;
        let want = Vec3::new(d0.x, d0.z, -d0.y);
        assert!(angle_between(dz, want) < 1e-9, "{}: Z-up {d0:?} gave {dz:?}, want {want:?}", p.display());
        // Both at once: first up, then the turn.
        let both = load(&p, &LoadOptions { up: UpAxis::Z, rotate_deg: 90.0, ..Default::default() }).unwrap();
        let db = stats(&both).brightest_direction;
        let want = Vec3::new(want.z, want.y, -want.x);
        assert!(angle_between(db, want) < 1e-9, "{}: {db:?} vs {want:?}", p.display());
        // The stats' brightest pixel itself does not move: only its direction.
        assert_eq!(stats(&rot).brightest_pixel, stats(&base).brightest_pixel);
    }
}

/// `write_map` records every projection in the EXR header (`envquadProjection`, and
/// `envmap` for lat-long and cube), `load` reads it back without `--projection` and with the
/// same pixels; an explicit `--projection` still wins; an attribute that does not fit the
/// image, names no projection or contradicts `envmap` is a one-line error naming the file.
#[test]
fn exr_projection_attribute_round_trips_every_projection() {
    let dir = tempfile::tempdir().unwrap();
    for (p, w, h) in [(Projection::LatLong, 16, 8), (Projection::CubeStrip, 4, 24), (Projection::HorizontalCross, 16, 12), (Projection::VerticalCross, 12, 16), (Projection::Angular, 8, 8), (Projection::MirrorBall, 8, 8)] {
        let path = dir.path().join(format!("{}.exr", p.name()));
        let map = EnvMap::new(gradient(w, h), p);
        write_map(&path, &map).unwrap();
        let back = load(&path, &LoadOptions::default()).unwrap();
        assert_eq!(back.projection, p, "{}", p.name());
        assert_eq!(back.image, map.image, "{}: pixels bit for bit", p.name());
        let meta = envquad::io::read_image(&path, &Default::default()).unwrap().meta;
        assert_eq!(meta.exr_projection.as_deref(), Some(p.name()));
        let envmap = match p {
            Projection::LatLong => Some(ExrEnvmap::LatLong),
            Projection::CubeStrip => Some(ExrEnvmap::Cube),
            _ => None,
        };
        assert_eq!(meta.exr_envmap, envmap, "{}", p.name());
    }
    // An explicit --projection wins over the attribute.
    let ang = dir.path().join("angular.exr");
    assert_eq!(load(&ang, &opts(Some(Projection::MirrorBall))).unwrap().projection, Projection::MirrorBall);
    // The attribute against the image's shape.
    let bad = dir.path().join("bad.exr");
    write_exr_envmap(&bad, &gradient(8, 8), None, Some("latlong")).unwrap();
    let e = load(&bad, &LoadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::InvalidInput { .. }) && msg.contains("bad.exr") && msg.contains("envquadProjection attribute says latlong") && msg.contains("8x8") && msg.contains("2:1"), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    // A name envquad does not know.
    write_exr_envmap(&bad, &gradient(8, 8), None, Some("fisheye")).unwrap();
    let e = load(&bad, &LoadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::Format { .. }) && msg.contains("bad.exr") && msg.contains("unknown projection 'fisheye'"), "{msg}");
    // The attribute against OpenEXR's envmap.
    write_exr_envmap(&bad, &gradient(4, 24), Some(ExrEnvmap::LatLong), Some("cube")).unwrap();
    let msg = load(&bad, &LoadOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("bad.exr") && msg.contains("says cube but its envmap attribute says latlong"), "{msg}");
    // Without any attribute a square EXR stays ambiguous, as before.
    write_exr_envmap(&bad, &gradient(8, 8), None, None).unwrap();
    assert!(load(&bad, &LoadOptions::default()).unwrap_err().to_string().contains("--projection angular or --projection mirrorball"));
}
