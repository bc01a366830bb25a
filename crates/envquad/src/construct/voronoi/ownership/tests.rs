//! Tests of the ownership: owners and sums against brute force after every kind of move.

use crate::sphere::uniform_sphere;
use crate::construct::norm::Norm;
use crate::construct::voronoi::relax::Relaxer;
use super::*;
use crate::envmap::{EnvMap, Projection};
use crate::image::RgbImage;
use crate::random::Pcg32;
use crate::sphere::{exp_map, Frame, UpAxis, WorldFromEnv};

/// Brute force: every pixel to the site with the largest dot product (ties to the lower
/// index), summed per site.
fn oracle(field: &PixelField, sites: &[Vec3]) -> (Vec<Option<u32>>, Vec<Moments>) {
    let (w, h) = (field.map().width(), field.map().height());
    let mut owner = vec![None; w * h];
    let mut m = vec![Moments::default(); sites.len()];
    for y in 0..h {
        for x in 0..w {
            let Some(d) = field.direction(x, y) else { continue };
            let mut best = 0usize;
            for (j, s) in sites.iter().enumerate() {
                if d.dot(*s) > d.dot(sites[best]) {
                    best = j;
                }
            }
            owner[y * w + x] = Some(best as u32);
            m[best].add_pixel(d, field.solid_angle_sr(x, y), field.map().image.get(x, y), field.norm());
        }
    }
    (owner, m)
}

/// After every insertion and move (small steps, jumps across the sphere, a site moved
/// onto another's bisector region), each pixel's owner and each site's sums equal the
/// brute-force assignment — on lat-long maps with and without a rotation and on an
/// angular map (pixels off the sphere), with black regions and a one-pixel sun; also
/// after rebuilding the ownership from the sites and, on the lat-long maps, for the moves
/// of a flat ownership.
#[test]
fn owners_and_moments_match_brute_force_after_every_move() {
    let cases = [
        (Projection::LatLong, 64, 32, WorldFromEnv::default()),
        (Projection::LatLong, 48, 24, WorldFromEnv::new(UpAxis::Z, 37.0)),
        (Projection::Angular, 32, 32, WorldFromEnv::default()),
    ];
    for (projection, w, h, rot) in cases {
        let data = (0..w * h)
            .map(|i| if i % 7 == 3 { [0.0; 3] } else if i == 300 { [500.0, 400.0, 300.0] } else { [((i * 7919) % 13) as f32, 0.5, ((i * 31) % 3) as f32] })
            .collect();
        let mut map = EnvMap::new(RgbImage::from_data(w, h, data), projection);
        map.world_from_env = rot;
        let field = PixelField::new(&map, Norm::Luminance);
        let mut rng = Pcg32::new(7, 1);
        let mut r = Relaxer::new(&field, vec![uniform_sphere(&mut rng)], 24);
        let mut own = Ownership::new(&field);
        let mut changed = Vec::new();
        let mut checked = 0;
        for step in 0..130 {
            changed.clear();
            if step == 40 {
                // Rebuilt from scratch: the same owners and sums, and moves go on from there.
                own = Ownership::from_sites(&field, &r.sites);
            } else if step == 60 && projection == Projection::LatLong {
                // From here on the moves scan the pixels of a flat ownership: until step
                // 75 only the columns of the cells' polygons (`Traversal::scan_band`, for
                // any cell size), then those of the cap around them (on these small maps),
                // from step 90 on they walk the ends of the mover's runs (`scan_walk`).
                own.flatten(&field);
                assert!(own.is_flat());
                own.band_min_rows = 0.0;
                own.walk = false;
            } else if step == 75 {
                own.band_min_rows = BAND_MIN_ROWS;
            } else if step == 90 {
                own.walk = true;
            } else if r.len() < 24 && step % 3 == 0 {
                r.insert_owned(&mut own, uniform_sphere(&mut rng), 0, &mut changed);
            } else {
                let i = (rng.next_u32() as usize) % r.len();
                let to = match step % 4 {
                    // A jump anywhere.
                    0 => uniform_sphere(&mut rng),
                    // Halfway towards another site.
                    1 => (r.sites[i] + r.sites[(i + 1) % r.len()]).try_normalized().unwrap_or(r.sites[i]),
                    // A small step.
                    _ => {
                        let f = Frame::from_normal(r.sites[i]);
                        exp_map(r.sites[i], f.s * (0.05 * rng.next_f64()) + f.t * (0.05 * rng.next_f64() - 0.025))
                    }
                };
                r.move_owned(&mut own, i, to, &mut changed);
            }
            let (owner, m) = oracle(&field, &r.sites);
            for y in 0..h as u32 {
                for x in 0..w as u32 {
                    assert_eq!(own.owner_of(&field, x, y), owner[y as usize * w + x as usize], "{projection:?} step {step}: owner of pixel ({x}, {y})");
                }
            }
            let tol = 1e-12 * field.total.mass;
            for (j, (a, b)) in own.moments.iter().zip(&m).enumerate() {
                assert_eq!(a.lit_pixels, b.lit_pixels, "{projection:?} step {step}: lit pixels of site {j}");
                assert!((a.mass - b.mass).abs() <= tol && (a.mass_dir - b.mass_dir).length() <= tol, "{projection:?} step {step}: site {j} mass {} vs {}", a.mass, b.mass);
                for c in 0..3 {
                    assert!((a.energy_rgb[c] - b.energy_rgb[c]).abs() <= 1e-12 * field.total.energy_rgb[c].max(1.0));
                }
                assert!((a.solid_angle_sr - b.solid_angle_sr).abs() <= 1e-12);
            }
            checked += 1;
        }
        assert_eq!(checked, 130);
        assert_eq!(r.len(), 24, "{projection:?}: all sites inserted");
        if projection == Projection::LatLong {
            assert!(own.walk_stats.0 >= 10, "{projection:?}: {} moves walked", own.walk_stats.0);
        }
    }
}

/// Every walked move of real builds — forest_slope N = 1000 (where a cell at the south pole
/// once reached round the back of its rows past a walk) and rooitou_park N = 2000 with a
/// rotation — is followed by a scan of its whole cap, which must hand over nothing more.
/// Skipped without ../shared.
#[test]
fn walked_moves_of_real_builds_miss_nothing() {
    let Some(dir) = envquad_testdata::shared_path("hdri") else { return };
    walk::VERIFY_WALKS.store(true, std::sync::atomic::Ordering::Relaxed);
    for (name, n, rot) in [("forest_slope_1k.hdr", 1000, WorldFromEnv::default()), ("rooitou_park_1k.hdr", 2000, WorldFromEnv::new(UpAxis::Y, 33.0))] {
        let img = crate::io::read_image(&dir.join(name), &Default::default()).expect("shared map loads");
        let mut map = EnvMap::new(img.image, Projection::LatLong);
        map.world_from_env = rot;
        let params = crate::construct::BuildParams { n, threads: Some(1), ..Default::default() };
        let out = crate::construct::build(&map, &params, None).expect("the build succeeds");
        assert_eq!(out.rules.rules[0].lights.len(), n, "{name}");
    }
    walk::VERIFY_WALKS.store(false, std::sync::atomic::Ordering::Relaxed);
}

/// Lloyd steps of many small cells, the regime the walk is for (`Traversal::scan_walk`):
/// after every move each pixel's owner equals the brute-force one — on a lat-long map with
/// and without a rotation (cells across the seam and at the poles), with a black band and a
/// few very bright pixels. Most moves are walked, and some end with the full scan a new
/// neighbour calls for. The same moves scanned over the cells' polygons
/// (`Traversal::scan_band`) or over the whole cap (`Traversal::scan`) give the same sums
/// bit for bit: the hand-overs are summed in one order whatever the scan.
#[test]
fn walked_moves_match_brute_force() {
    for rot in [WorldFromEnv::default(), WorldFromEnv::new(UpAxis::Z, 23.0)] {
        let (w, h) = (160, 80);
        let data = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                if (30..34).contains(&y) {
                    [0.0; 3]
                } else if i % 997 == 5 {
                    [300.0, 200.0, 100.0]
                } else {
                    [1.0 + ((x * 7 + y * 13) % 11) as f32, 0.5 + (x % 5) as f32, 1.0]
                }
            })
            .collect();
        let mut map = EnvMap::new(RgbImage::from_data(w, h, data), Projection::LatLong);
        map.world_from_env = rot;
        let field = PixelField::new(&map, Norm::Luminance);
        let mut rng = Pcg32::new(11, 3);
        let n = 120;
        let sites: Vec<Vec3> = (0..n).map(|_| uniform_sphere(&mut rng)).collect();
        // (walk, band_min_rows): walked, band scans for every cell, whole caps.
        let mut finals = Vec::new();
        for (walk, band_min_rows) in [(true, BAND_MIN_ROWS), (false, 0.0), (false, f64::INFINITY)] {
            let mut r = Relaxer::new(&field, sites.clone(), n);
            let mut own = Ownership::from_sites(&field, &sites);
            own.flatten(&field);
            (own.walk, own.band_min_rows) = (walk, band_min_rows);
            let mut changed = Vec::new();
            for step in 0..600 {
                let i = step % n;
                let Some(c) = own.moments[i].centroid() else { continue };
                changed.clear();
                r.move_owned(&mut own, i, c, &mut changed);
                if walk && (step % 3 == 0 || step >= 480) {
                    let (owner, _) = oracle(&field, &r.sites);
                    for y in 0..h {
                        for x in 0..w {
                            assert_eq!(own.owner_of(&field, x as u32, y as u32), owner[y * w + x], "step {step}: owner of pixel ({x}, {y})");
                        }
                    }
                }
            }
            if walk {
                let (walked, rescanned) = own.walk_stats;
                assert!(walked >= 400, "{walked} of 600 moves walked");
                assert!(rescanned >= 1 && rescanned < walked / 5, "{rescanned} of {walked} walked moves rescanned");
            } else {
                assert_eq!(own.walk_stats.0, 0);
            }
            finals.push((r.sites.clone(), own.moments.clone()));
        }
        assert!(finals[1] == finals[0], "band scans: other sums than walks");
        assert!(finals[2] == finals[0], "cap scans: other sums than walks");
    }
}
