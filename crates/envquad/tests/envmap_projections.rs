//! Properties every projection must have: exact solid angles summing to 4π, unit
//! directions, pixel ↔ direction round trips, cube faces on their axes.

use envquad::envmap::{CubeFace, EnvMap, Projection, SolidAngleTable};
use envquad::image::RgbImage;
use envquad::sphere::{angle_between, Vec3, FULL_SPHERE_SR};

/// Sizes per projection, including odd face sizes and odd disc sizes.
fn sizes(p: Projection) -> Vec<(usize, usize)> {
    match p {
        Projection::LatLong => vec![(2, 1), (6, 3), (14, 7), (64, 32), (1024, 512)],
        Projection::CubeStrip => vec![(1, 6), (3, 18), (5, 30), (64, 384), (256, 1536)],
        Projection::HorizontalCross => vec![(4, 3), (12, 9), (20, 15), (256, 192)],
        Projection::VerticalCross => vec![(3, 4), (9, 12), (15, 20), (192, 256)],
        Projection::Angular | Projection::MirrorBall => vec![(1, 1), (2, 2), (5, 5), (64, 64), (101, 101), (512, 512)],
    }
}

/// A few deterministic points inside pixel `(x, y)`: the centre and four off-centre ones.
fn points_in_pixel(x: usize, y: usize) -> [(f64, f64); 5] {
    let (x, y) = (x as f64, y as f64);
    [(x + 0.5, y + 0.5), (x + 0.1, y + 0.2), (x + 0.9, y + 0.3), (x + 0.37, y + 0.95), (x + 0.71, y + 0.05)]
}

#[test]
fn solid_angles_sum_to_four_pi() {
    for p in Projection::ALL {
        for (w, h) in sizes(p) {
            p.check_size(w, h, "test").unwrap_or_else(|e| panic!("{p:?} {w}x{h}: {e}"));
            let t = SolidAngleTable::new(p, w, h);
            let total = t.total_sr();
            let rel = (total - FULL_SPHERE_SR).abs() / FULL_SPHERE_SR;
            assert!(rel < 1e-6, "{p:?} {w}x{h}: Σ Ω = {total}, relative error {rel:e}");
            // In fact all are exact to rounding:
            assert!(rel < 1e-11, "{p:?} {w}x{h}: Σ Ω = {total}, relative error {rel:e}");
            assert!(t.sr.iter().all(|&s| s >= 0.0), "{p:?} {w}x{h}: negative pixel solid angle");
        }
    }
}

#[test]
fn solid_angle_matches_density_integral() {
    // The per-pixel closed forms against a fine midpoint rule of the density (Jacobian) on
    // pixels fully on the sphere (the rule cannot resolve the disc's rim, so rim pixels are
    // covered by the Σ = 4π test instead).
    for p in Projection::ALL {
        let (w, h) = match p {
            Projection::LatLong => (16, 8),
            Projection::CubeStrip => (4, 24),
            Projection::HorizontalCross => (16, 12),
            Projection::VerticalCross => (12, 16),
            _ => (9, 9),
        };
        let n = 200;
        for y in 0..h {
            for x in 0..w {
                let exact = p.pixel_solid_angle(w, h, x, y);
                let (fx, fy) = (x as f64, y as f64);
                let corners = [(fx + 1e-6, fy + 1e-6), (fx + 1.0 - 1e-6, fy + 1e-6), (fx + 1e-6, fy + 1.0 - 1e-6), (fx + 1.0 - 1e-6, fy + 1.0 - 1e-6)];
                let all_on = corners.iter().all(|&(cx, cy)| p.solid_angle_density(w, h, cx, cy) > 0.0);
                if !all_on || exact == 0.0 {
                    continue;
                }
                let mut s = 0.0;
                for j in 0..n {
                    for i in 0..n {
                        s += p.solid_angle_density(w, h, x as f64 + (i as f64 + 0.5) / n as f64, y as f64 + (j as f64 + 0.5) / n as f64);
                    }
                }
                s /= (n * n) as f64;
                assert!((s - exact).abs() < 2e-5 * exact, "{p:?} {w}x{h} ({x},{y}): midpoint {s} exact {exact}");
            }
        }
    }
}

#[test]
fn directions_are_unit_and_round_trip() {
    for p in Projection::ALL {
        for (w, h) in sizes(p) {
            // Every pixel for small maps, a strided subset for big ones.
            let step = (w.max(h) / 48).max(1);
            for y in (0..h).step_by(step) {
                for x in (0..w).step_by(step) {
                    let on = p.pixel_solid_angle(w, h, x, y) > 0.0;
                    assert_eq!(p.pixel_centre_direction(w, h, x, y).is_some(), on, "{p:?} {w}x{h} ({x},{y}): direction iff solid angle > 0");
                    for (px, py) in points_in_pixel(x, y) {
                        let Some(d) = p.pixel_direction(w, h, px, py) else { continue };
                        assert!((d.length() - 1.0).abs() < 1e-12, "{p:?} {w}x{h} ({px},{py}): |d| = {}", d.length());
                        let (qx, qy) = p.direction_to_pixel(w, h, d);
                        let d2 = p.pixel_direction(w, h, qx, qy).unwrap_or_else(|| panic!("{p:?} {w}x{h}: ({px},{py}) -> {d:?} -> ({qx},{qy}) off the sphere"));
                        let err = angle_between(d, d2);
                        assert!(err < 1e-9, "{p:?} {w}x{h}: ({px},{py}) -> {d:?} -> ({qx},{qy}) -> {d2:?}: {err:e} rad");
                        // Away from seams and singular points the pixel position itself
                        // comes back: lat-long away from the poles, everything else away from
                        // the disc rim (a single direction there).
                        let unique = match p {
                            Projection::LatLong => d.y.abs() < 0.999,
                            Projection::Angular => d.z < 0.999,
                            Projection::MirrorBall => d.z > -0.999,
                            _ => true,
                        };
                        if unique {
                            let pos_err = (qx - px).abs().max((qy - py).abs());
                            assert!(pos_err < 1e-7 * w.max(h) as f64, "{p:?} {w}x{h}: ({px},{py}) -> ({qx},{qy})");
                        }
                        // The pixel a direction falls in carries sphere.
                        let (ix, iy) = ((qx.floor() as usize).min(w - 1), (qy.floor() as usize).min(h - 1));
                        assert!(p.pixel_solid_angle(w, h, ix, iy) > 0.0, "{p:?} {w}x{h}: {d:?} lands on off-sphere pixel ({ix},{iy})");
                    }
                }
            }
        }
    }
}

#[test]
fn random_directions_land_on_the_sphere_and_return() {
    // The inverse direction: direction → pixel → direction, for directions all over.
    let dirs = envquad::sphere::spherical_fibonacci(2000);
    for p in Projection::ALL {
        for (w, h) in sizes(p) {
            if w * h < 16 {
                continue;
            }
            for &d in &dirs {
                let (qx, qy) = p.direction_to_pixel(w, h, d);
                assert!(qx >= 0.0 && qx <= w as f64 && qy >= 0.0 && qy <= h as f64, "{p:?} {w}x{h}: {d:?} -> ({qx},{qy})");
                let d2 = p.pixel_direction(w, h, qx, qy).unwrap_or_else(|| panic!("{p:?}: {d:?} -> ({qx},{qy}) off the sphere"));
                assert!(angle_between(d, d2) < 1e-9, "{p:?} {w}x{h}: {d:?} -> ({qx},{qy}) -> {d2:?}");
            }
        }
    }
}

#[test]
fn cube_face_centres_point_along_their_axes() {
    let sof = 16usize;
    for p in [Projection::CubeStrip, Projection::HorizontalCross, Projection::VerticalCross] {
        let (w, h) = match p {
            Projection::CubeStrip => (sof, 6 * sof),
            Projection::HorizontalCross => (4 * sof, 3 * sof),
            _ => (3 * sof, 4 * sof),
        };
        let mut seen = Vec::new();
        for row in 0..h / sof {
            for col in 0..w / sof {
                let c = ((col as f64 + 0.5) * sof as f64, (row as f64 + 0.5) * sof as f64);
                if let Some(d) = p.pixel_direction(w, h, c.0, c.1) {
                    let face = CubeFace::ALL.into_iter().find(|f| (d - f.axis()).length() < 1e-12).unwrap_or_else(|| panic!("{p:?}: cell ({col},{row}) centre {d:?} is not an axis"));
                    seen.push((face, col, row));
                }
            }
        }
        assert_eq!(seen.len(), 6, "{p:?}: {seen:?}");
        if p == Projection::CubeStrip {
            // OpenEXR order top to bottom: +X, −X, +Y, −Y, +Z, −Z.
            let order: Vec<CubeFace> = seen.iter().map(|s| s.0).collect();
            assert_eq!(order, CubeFace::ALL.to_vec());
        }
    }
}

#[test]
fn disc_maps_centre_and_rim() {
    let w = 64;
    // Angular: centre forward (−Z), rim backward (+Z).
    let c = Projection::Angular.pixel_direction(w, w, 32.0, 32.0).unwrap();
    assert!((c + Vec3::Z).length() < 1e-15);
    let rim = Projection::Angular.pixel_direction(w, w, 32.0, 0.0).unwrap();
    assert!((rim - Vec3::Z).length() < 1e-12);
    // Mirror ball: centre toward the camera (+Z), rim behind the ball (−Z).
    let c = Projection::MirrorBall.pixel_direction(w, w, 32.0, 32.0).unwrap();
    assert!((c - Vec3::Z).length() < 1e-15);
    let rim = Projection::MirrorBall.pixel_direction(w, w, 0.0, 32.0).unwrap();
    assert!((rim + Vec3::Z).length() < 1e-12);
    // Corners carry nothing.
    for p in [Projection::Angular, Projection::MirrorBall] {
        assert_eq!(p.pixel_solid_angle(w, w, 0, 0), 0.0);
        assert!(p.pixel_centre_direction(w, w, 0, 0).is_none());
    }
}

#[test]
fn envmap_pixel_of_direction_is_consistent() {
    for p in Projection::ALL {
        let (w, h) = sizes(p)[2];
        let map = EnvMap::try_new(RgbImage::new(w, h), p, "test").unwrap();
        for y in 0..h {
            for x in 0..w {
                if let Some(d) = map.pixel_direction(x, y) {
                    assert!(map.pixel_solid_angle_sr(x, y) > 0.0);
                    let (x2, y2) = map.pixel_of_direction(d);
                    // A pixel's representative direction lies in that pixel, except for
                    // the lat-long poles / disc rim where directions coincide.
                    if (x2, y2) != (x, y) {
                        let d2 = map.pixel_direction(x2, y2).unwrap();
                        let scale = map.pixel_solid_angle_sr(x, y).sqrt().max(map.pixel_solid_angle_sr(x2, y2).sqrt());
                        assert!(angle_between(d, d2) < 2.0 * scale, "{p:?} ({x},{y}) -> ({x2},{y2})");
                    }
                }
            }
        }
    }
    assert!(EnvMap::try_new(RgbImage::new(10, 4), Projection::LatLong, "m.hdr").is_err());
}

/// A projection serializes (`info --json`, `stats`) as the name `--projection` takes, and
/// reads back from it; other spellings are refused.
#[test]
fn projections_serialize_as_their_command_line_names() {
    let names = ["latlong", "cube", "hcross", "vcross", "angular", "mirrorball"];
    for (p, name) in Projection::ALL.into_iter().zip(names) {
        assert_eq!(p.name(), name);
        assert_eq!(serde_json::to_value(p).unwrap(), serde_json::json!(name));
        assert_eq!(serde_json::from_value::<Projection>(serde_json::json!(name)).unwrap(), p);
        assert_eq!(Projection::parse(name).unwrap(), p);
    }
    for old in ["lat-long", "cube-strip", "horizontal-cross", "mirror-ball"] {
        let e = serde_json::from_value::<Projection>(serde_json::json!(old)).unwrap_err().to_string();
        assert!(e.contains(&format!("unknown projection '{old}'")), "{e}");
    }
}
