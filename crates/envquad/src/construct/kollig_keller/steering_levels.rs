//! Coarser copies of a lat-long map that steer the incremental scheme's early insertions.
//!
//! While the rule has few directions its cells hold tens of thousands of pixels, and every
//! Lloyd step of one direction sweeps a boundary thousands of pixels long — at N = 256 on a
//! 1024×512 map the steps before n = 64 took 60% of the build. The early rules are only way
//! stations (each later insertion disturbs them again), so they are relaxed on the map halved
//! as often as keeps every mean cell above [`STEERING_PIXELS_PER_CELL`] pixels; the rule moves
//! to the next finer map as n grows and reaches the map itself long before N. Each halving
//! keeps the energy of every 2×2 block exactly (radiance weighted by the pixels' exact solid
//! angles), so the coarse cells' weights are those of the same cells on the full map up to the
//! pixels along their boundaries. The relaxation on the map itself and the final pass are
//! exact as before, so the final weights and the convergence test do not depend on this.

use rayon::prelude::*;
use crate::envmap::{latlong_row_solid_angle, EnvMap, Projection};
use crate::image::RgbImage;

/// The least number of pixels of a mean cell (of area 4π/n) of the map a rule of n
/// directions is relaxed on, unless that is the map itself: n is steered on the coarsest
/// halving with at least this many pixels per direction.
///
/// Chosen by the mean max-weight ratio over N = 128, 160, 192, 256, 320, 384, 512, 768, 1024,
/// 2048, 3000 on five shared maps (55 builds, with `tolerance_on`'s floor; 2026-12-15):
/// 512 pixels 1.173 (max 1.521) in 25.6 s, **256: 1.174 (max 1.551) in 19.1 s**, 192:
/// 1.177 in 17.3 s, 128: 1.190 (max 1.76) in 15.4 s. Without the floor, whose coarse levels
/// chase a tolerance below their pixels, 512 is the better choice (over N = 40…512: 256 gave
/// 1.298 against 1.293, at a smaller saving).
pub const STEERING_PIXELS_PER_CELL: usize = 256;

/// Rules of fewer directions are steered on the map itself: they take at most 0.2 s on a
/// 1024×512 map without halvings, and halvings cost them more — over N = 16…256 on five
/// shared maps the mean max-weight ratio rose from 1.340 to 1.382 (venice_sunset N = 32:
/// 1.35 → 1.86), over N = 128…1024 only from 1.181 to 1.195.
pub const HALVINGS_MIN_N: usize = 128;

/// The tolerance of the relaxation on the halving `level_map` when the rule's schedule asks
/// for `theta_n` (radians): never below the angular size of one of its pixels (the larger of
/// its column width at the equator, `2π/W`, and its row height, `π/H`).
///
/// A halving's cell and the same cell on the map itself have centroids a fraction of a
/// halving pixel apart (the 2×2 blocks along the boundary), and a step of one direction
/// hands over whole blocks, so a tolerance below a pixel chases the blocks' granularity:
/// work that the relaxation on the finer map redoes anyway. With N = 3000 on a 1024×512 map
/// (θ_T = 0.21°, pixels of 0.70° on the 512×256 halving) st_fagans_interior made 32 000 of
/// its 100 000 moves, 0.72 of 2.37 s, on that halving; with the floor the build takes
/// 1.99 s, rooitou_park 1.92 → 1.47 s, forest_slope 1.57 → 1.37 s, studio_small_03 2.05 →
/// 2.12 s, the same max-weight ratios at N = 3000. Over N = 128…1024 on five shared maps
/// the mean ratio went from 1.194 to 1.192 (max 1.578 → 1.521), the summed time −12%; a floor
/// of half a pixel gave 1.197, of two pixels 1.199 with a max of 1.88 (both measured with the
/// floor on the insertions only; 2026-12-15).
pub(crate) fn tolerance_on(level_map: &EnvMap, theta_n: f64) -> f64 {
    let (w, h) = (level_map.width().max(1) as f64, level_map.height().max(1) as f64);
    theta_n.max((std::f64::consts::TAU / w).max(std::f64::consts::PI / h))
}

/// The lat-long map `map` at half the resolution: each pixel the solid-angle-weighted mean of
/// a 2×2 block, so the block's energy is kept. `None` unless `map` is lat-long with even sides.
pub(crate) fn halve(map: &EnvMap) -> Option<EnvMap> {
    let (w, h) = (map.width(), map.height());
    if map.projection != Projection::LatLong || w % 2 != 0 || h % 2 != 0 || w < 4 || h < 2 {
        return None;
    }
    let (hw, hh) = (w / 2, h / 2);
    let mut data = vec![[0.0f32; 3]; hw * hh];
    // Rows in parallel: each output pixel is computed on its own, so the result does not
    // depend on the threads.
    data.par_chunks_mut(hw).enumerate().for_each(|(y, row)| {
        let (s0, s1) = (latlong_row_solid_angle(w, h, 2 * y), latlong_row_solid_angle(w, h, 2 * y + 1));
        let (r0, r1) = (&map.image.data[2 * y * w..(2 * y + 1) * w], &map.image.data[(2 * y + 1) * w..(2 * y + 2) * w]);
        let norm = 1.0 / (2.0 * (s0 + s1));
        for (x, px) in row.iter_mut().enumerate() {
            for (c, out) in px.iter_mut().enumerate() {
                let e = s0 * (r0[2 * x][c] as f64 + r0[2 * x + 1][c] as f64) + s1 * (r1[2 * x][c] as f64 + r1[2 * x + 1][c] as f64);
                *out = (e * norm) as f32;
            }
        }
    });
    let mut half = EnvMap::new(RgbImage::from_data(hw, hh, data), Projection::LatLong);
    half.world_from_env = map.world_from_env;
    half.source = map.source.clone();
    Some(half)
}

/// The halvings of `map` worth steering on: `[½, ¼, …]`, down to the coarsest that still has
/// [`STEERING_PIXELS_PER_CELL`] pixels for a single direction.
pub(crate) fn coarse_levels(map: &EnvMap) -> Vec<EnvMap> {
    let mut levels: Vec<EnvMap> = Vec::new();
    while let Some(next) = halve(levels.last().unwrap_or(map)).filter(|m| m.width() * m.height() >= STEERING_PIXELS_PER_CELL) {
        levels.push(next);
    }
    levels
}

/// How many of the coarsest levels — given as pixel counts, finest (the map itself) first —
/// a rule of `n` directions skips: the index of the coarsest level with at least
/// [`STEERING_PIXELS_PER_CELL`] pixels per direction, 0 when none has.
pub(crate) fn level_for(pixels: &[usize], n: usize) -> usize {
    (0..pixels.len()).rev().find(|&l| pixels[l] >= STEERING_PIXELS_PER_CELL * n.max(1)).unwrap_or(0)
}

/// The most directions the level `level` (of `pixels`, finest first) steers for a rule of
/// `target` directions: as many as have [`STEERING_PIXELS_PER_CELL`] pixels each, and never
/// more than half of `target` — the last doubling of every rule is relaxed on the map itself.
pub(crate) fn last_steered_on(pixels: &[usize], level: usize, target: usize) -> usize {
    if level == 0 {
        return target;
    }
    (pixels[level] / STEERING_PIXELS_PER_CELL).min(target.div_ceil(2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::{Norm, PixelField};

    #[test]
    fn halving_keeps_every_blocks_energy() {
        let (w, h) = (32, 16);
        let data = (0..w * h).map(|i| [((i * 37) % 11) as f32, (i % 5) as f32 * 0.25, if i % 9 == 0 { 100.0 } else { 0.0 }]).collect();
        let map = EnvMap::new(RgbImage::from_data(w, h, data), Projection::LatLong);
        let half = halve(&map).unwrap();
        assert_eq!((half.width(), half.height()), (16, 8));
        let (full, coarse) = (PixelField::new(&map, Norm::Luminance), PixelField::new(&half, Norm::Luminance));
        for c in 0..3 {
            let (a, b) = (full.total.energy_rgb[c], coarse.total.energy_rgb[c]);
            assert!((a - b).abs() <= 1e-6 * a.abs().max(1e-30), "channel {c}: {a} vs {b}");
        }
        // One block: the energy of its four pixels.
        let e = |m: &EnvMap, x: usize, y: usize| m.image.get(x, y)[0] as f64 * latlong_row_solid_angle(m.width(), m.height(), y);
        let block = e(&map, 6, 4) + e(&map, 7, 4) + e(&map, 6, 5) + e(&map, 7, 5);
        assert!((e(&half, 3, 2) - block).abs() <= 1e-6 * block);
        assert!(halve(&EnvMap::new(RgbImage::from_data(3, 2, vec![[1.0; 3]; 6]), Projection::LatLong)).is_none());
    }

    #[test]
    fn levels_and_their_choice() {
        let map = EnvMap::new(RgbImage::from_data(1024, 512, vec![[1.0; 3]; 1024 * 512]), Projection::LatLong);
        let levels = coarse_levels(&map);
        let dims: Vec<_> = levels.iter().map(|m| (m.width(), m.height())).collect();
        assert_eq!(dims, [(512, 256), (256, 128), (128, 64), (64, 32), (32, 16)]);
        let mut pixels = vec![1024 * 512];
        pixels.extend(levels.iter().map(|m| m.width() * m.height()));
        // 256 pixels a direction: n ≤ 2 on 32×16, ≤ 8 on 64×32, …, ≤ 512 on 512×256.
        for (n, level) in [(1, 5), (2, 5), (3, 4), (8, 4), (9, 3), (32, 3), (33, 2), (128, 2), (129, 1), (512, 1), (513, 0), (5000, 0)] {
            assert_eq!(level_for(&pixels, n), level, "n = {n}");
        }
        // Never more than half of N off the map itself, and no more than the level can hold.
        assert_eq!(last_steered_on(&pixels, 1, 3000), 512);
        assert_eq!(last_steered_on(&pixels, 1, 256), 128);
        assert_eq!(last_steered_on(&pixels, 3, 3000), 32);
        assert_eq!(last_steered_on(&pixels, 0, 3000), 3000);
        // Tolerances: a pixel of the halving at least, the schedule's when that is larger.
        let px = std::f64::consts::TAU / 512.0;
        assert_eq!(tolerance_on(&levels[0], 0.2f64.to_radians()), px);
        assert_eq!(tolerance_on(&levels[0], 1.0f64.to_radians()), 1.0f64.to_radians());
        assert_eq!(tolerance_on(&levels[1], 0.2f64.to_radians()), 2.0 * px);
    }
}
