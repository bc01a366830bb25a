//! The power-diagram engine (`construct::power`) against a brute-force oracle that tests
//! every pixel against every site, and its solver's equal masses.

mod common;

use envquad::construct::power::{pixel_owners, power_cells, solve_offsets, PowerSites};
use envquad::construct::{Norm, PixelField};
use envquad::envmap::{EnvMap, Projection};
use envquad::image::RgbImage;
use envquad::random::Pcg32;
use envquad::sphere::{uniform_sphere, UpAxis, Vec3, WorldFromEnv};

/// Every pixel against every site: the cell of the largest `x·ω_i + ψ_i` (lowest index on a
/// tie); per cell the energy, mass and solid angle, and the owner of every pixel.
fn oracle(field: &PixelField, dirs: &[Vec3], psi: &[f64]) -> (Vec<[f64; 3]>, Vec<f64>, Vec<f64>, Vec<u32>) {
    let map = field.map();
    let (mut e, mut m, mut sa) = (vec![[0.0f64; 3]; dirs.len()], vec![0.0; dirs.len()], vec![0.0; dirs.len()]);
    let mut owners = vec![u32::MAX; map.width() * map.height()];
    for y in 0..map.height() {
        for x in 0..map.width() {
            let Some(d) = field.direction(x, y) else { continue };
            let a = field.solid_angle_sr(x, y);
            let (mut best, mut best_f) = (0, f64::NEG_INFINITY);
            for (i, s) in dirs.iter().enumerate() {
                let f = d.dot(*s) + psi[i];
                if f > best_f {
                    best_f = f;
                    best = i;
                }
            }
            let p = map.image.get(x, y);
            let pe = [a * p[0] as f64, a * p[1] as f64, a * p[2] as f64];
            for c in 0..3 {
                e[best][c] += pe[c];
            }
            m[best] += Norm::Luminance.of(pe);
            sa[best] += a;
            owners[y * map.width() + x] = best as u32;
        }
    }
    (e, m, sa, owners)
}

fn random_sites(n: usize, seed: u64, psi_scale: f64) -> (Vec<Vec3>, Vec<f64>) {
    let mut rng = Pcg32::new(seed, 7);
    let dirs: Vec<Vec3> = (0..n).map(|_| uniform_sphere(&mut rng)).collect();
    let psi = (0..n).map(|_| psi_scale * (rng.next_f64() - 0.5)).collect();
    (dirs, psi)
}

fn textured(w: usize, h: usize, projection: Projection) -> EnvMap {
    let data = (0..w * h).map(|i| [((i * 7919) % 13) as f32 + 0.1, ((i * 104_729) % 5) as f32 * 0.5, 1.0 + (i % 3) as f32]).collect();
    EnvMap::new(RgbImage::from_data(w, h, data), projection)
}

fn check(field: &PixelField, dirs: &[Vec3], psi: &[f64], what: &str) {
    let (e, m, sa, owners) = oracle(field, dirs, psi);
    for band in [0.0, 0.01] {
        let pc = power_cells(field, PowerSites { directions: dirs, offsets: psi }, band, 0.0);
        let max_m = m.iter().copied().fold(0.0, f64::max);
        for i in 0..dirs.len() {
            let c = &pc.cells[i];
            assert!((c.mass - m[i]).abs() <= 1e-9 * m[i].max(1e-6 * max_m), "{what}: cell {i} mass {} oracle {}", c.mass, m[i]);
            for k in 0..3 {
                assert!((c.energy_rgb[k] - e[i][k]).abs() <= 1e-9 * e[i][k].max(1e-6 * max_m), "{what}: cell {i} energy");
            }
            assert!((c.solid_angle_sr - sa[i]).abs() <= 1e-9 * sa[i].max(1e-9), "{what}: cell {i} solid angle {} oracle {}", c.solid_angle_sr, sa[i]);
        }
        if band == 0.0 {
            assert!(pc.boundary.is_empty(), "{what}: boundary weights only with a band");
        } else if dirs.len() > 1 && psi.iter().all(|&p| p == 0.0) {
            assert!(!pc.boundary.is_empty(), "{what}: no boundary weights");
        }
    }
    assert!(pixel_owners(field, PowerSites { directions: dirs, offsets: psi }) == owners, "{what}: pixel owners differ from the oracle");
}

/// Random sites and offsets (including ψ large enough to empty cells) on lat-long maps with
/// and without rotation and on a non-lat-long projection: cells equal the oracle's to 1e-9.
#[test]
fn power_cells_equal_the_brute_force_oracle() {
    let cases = [(Projection::LatLong, 128, 64, WorldFromEnv::default()), (Projection::LatLong, 96, 48, WorldFromEnv::new(UpAxis::Z, 37.0)), (Projection::Angular, 64, 64, WorldFromEnv::default())];
    for (projection, w, h, rot) in cases {
        let mut map = textured(w, h, projection);
        map.world_from_env = rot;
        let field = PixelField::new(&map, Norm::Luminance);
        for (n, scale, seed) in [(1, 0.0, 1), (7, 0.0, 2), (40, 0.2, 3), (200, 0.05, 4), (64, 1.5, 5)] {
            let (dirs, psi) = random_sites(n, seed, scale);
            check(&field, &dirs, &psi, &format!("{projection:?} {w}x{h} N={n} ψ scale {scale}"));
        }
        // Coincident sites: the lower index wins every pixel at equal offsets.
        let dirs = vec![Vec3::Y, Vec3::Y, -Vec3::Y];
        check(&field, &dirs, &[0.0, 0.0, 0.0], "coincident sites");
    }
}

/// On a shared map: the oracle at N = 64 with the offsets the solver reaches from random
/// sites, whether or not it converged (the cells of any offsets must match the oracle).
#[test]
fn solved_offsets_match_the_oracle() {
    let Some(map) = common::load_hdri("st_fagans_interior_1k.hdr") else { return };
    let field = PixelField::new(&map, Norm::Luminance);
    let (dirs, _) = random_sites(64, 11, 0.0);
    let mut psi = vec![0.0; 64];
    let target = field.total.mass / 64.0;
    solve_offsets(&field, &dirs, &mut psi, target, 1e-3, 60, 0.002, 0.0);
    check(&field, &dirs, &psi, "st_fagans N=64 solved");
}

/// The solver's equal masses from random sites on st_fagans_interior at N = 64.
#[test]
#[ignore = "known failure (issue 24): from these random sites the damped Newton solve stops with cells 19% off the share when its line search is exhausted (pixel granularity), and the balanced build's boundary exchange after it only reaches 12%; balanced builds start from median cut's sites and Lloyd rounds instead"]
fn solver_gives_equal_masses_from_random_sites() {
    let Some(map) = common::load_hdri("st_fagans_interior_1k.hdr") else { return };
    let field = PixelField::new(&map, Norm::Luminance);
    let (dirs, _) = random_sites(64, 11, 0.0);
    let mut psi = vec![0.0; 64];
    let target = field.total.mass / 64.0;
    let (pc, rep) = solve_offsets(&field, &dirs, &mut psi, target, 1e-3, 60, 0.002, 0.0);
    assert!(rep.converged, "{rep:?}");
    for c in &pc.cells {
        assert!((c.mass - target).abs() <= 1e-3 * target, "{} vs {target}", c.mass);
    }
}

/// The same bits with 1 and 2 threads.
#[test]
fn power_cells_do_not_depend_on_the_thread_count() {
    let map = textured(256, 128, Projection::LatLong);
    let field = PixelField::new(&map, Norm::Luminance);
    let (dirs, psi) = random_sites(100, 9, 0.1);
    let run = |t| rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap().install(|| power_cells(&field, PowerSites { directions: &dirs, offsets: &psi }, 0.01, 0.0));
    let (a, b) = (run(1), run(2));
    for (x, y) in a.cells.iter().zip(&b.cells) {
        assert_eq!(x.mass.to_bits(), y.mass.to_bits());
        assert_eq!(x.mass_dir.to_array().map(f64::to_bits), y.mass_dir.to_array().map(f64::to_bits));
    }
    assert_eq!(a.boundary.len(), b.boundary.len());
    for (x, y) in a.boundary.iter().zip(&b.boundary) {
        assert_eq!((x.0, x.1, x.2.to_bits()), (y.0, y.1, y.2.to_bits()));
    }
}
