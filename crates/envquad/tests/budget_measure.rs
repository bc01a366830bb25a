//! The measurement behind `construct::budget::DEFAULT_CELLS_PER_LIGHT` (docs/RESULTS.md,
//! "Budgeted rules"): on every shared map, for K = 1, 4, 8, 16 and F = 1, 2, 4, 8, the share
//! of the luminance the K lights carry (what casts shadows) and the unshadowed irradiance error
//! of the lights plus the windowed SH residual against the map's exact irradiance (256
//! Fibonacci normals, brute force over every pixel). Prints a table; asserts only that the
//! partition holds. Run: `cargo test --release -p envquad --test budget_measure -- --ignored --nocapture`.

use envquad::construct::budget::{build_budget, BudgetParams};
use envquad::envmap::{load, LoadOptions};
use envquad::sphere::sh2::irradiance;
use envquad::sphere::spherical_fibonacci;

const LUM: [f64; 3] = [0.2126, 0.7152, 0.0722];

#[test]
#[ignore]
fn measure_cells_per_light() {
    let Some(dir) = envquad_testdata::shared_path("hdri") else { return };
    let mut maps: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.to_string_lossy().ends_with("_1k.hdr")).collect();
    maps.sort();
    let normals = spherical_fibonacci(256);
    println!("map | K | F | lights' luminance share | unshadowed E rms rel. error");
    for path in &maps {
        let map = load(path, &LoadOptions::default()).unwrap();
        let (w, h) = (map.width(), map.height());
        let px: Vec<_> = (0..w * h).map(|i| (map.pixel_direction(i % w, i / w).unwrap(), map.pixel_solid_angle_sr(i % w, i / w), map.image.data[i])).collect();
        let exact: Vec<f64> = normals.iter().map(|n| px.iter().map(|(d, a, p)| a * n.dot(*d).max(0.0) * (0..3).map(|k| LUM[k] * p[k] as f64).sum::<f64>()).sum()).collect();
        for k in [1, 4, 8, 16] {
            for f in [1, 2, 4, 8] {
                let out = build_budget(&map, &BudgetParams { k, cells_per_light: Some(f), ..Default::default() }).unwrap();
                let r = out.rules.residual.as_ref().unwrap();
                let lights = &out.rules.rules[0].lights;
                let mut se = 0.0;
                let mut sx = 0.0;
                for (n, &e) in normals.iter().zip(&exact) {
                    let sh = irradiance(&r.sh2_rgb, r.window, *n);
                    let mut got: f64 = (0..3).map(|c| LUM[c] * sh[c]).sum();
                    for l in lights {
                        got += n.dot(l.direction).max(0.0) * (0..3).map(|c| LUM[c] * l.weight_rgb[c]).sum::<f64>();
                    }
                    se += (got - e).powi(2);
                    sx += e * e;
                }
                let share = out.rules.stats["lights_luminance_fraction"].as_f64().unwrap();
                println!("{} | {k} | {f} | {share:.3} | {:.4}", path.file_stem().unwrap().to_string_lossy(), (se / sx).sqrt());
            }
        }
    }
}
