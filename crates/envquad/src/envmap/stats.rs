//! Summary statistics of an environment map (`envquad info`, `--json`).
//!
//! Luminance is Rec. 709 ([`crate::image::luminance`]). Only pixels that carry part of the
//! sphere (solid angle > 0) count; the empty cells of a cross and the corners of a disc map
//! are reported separately as `off_sphere_pixels`.

use super::{EnvMap, Projection};
use crate::image::{luminance, luminance_f64};
use crate::sphere::{Vec3, FULL_SPHERE_SR};
use rayon::prelude::*;

/// What [`stats`] reports. Serialises to JSON with these field names.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MapStats {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// The map's projection.
    pub projection: Projection,
    /// Pixels that carry part of the sphere.
    pub sphere_pixels: u64,
    /// Pixels that carry none (empty cross cells, outside the disc of a disc map).
    pub off_sphere_pixels: u64,
    /// Sphere pixels with zero luminance.
    pub black_pixels: u64,
    /// True when no sphere pixel has non-zero luminance (the builder refuses such maps).
    pub all_black: bool,
    /// Smallest luminance of a sphere pixel.
    pub min_luminance: f64,
    /// Solid-angle-weighted mean luminance, `∫ Y dω / 4π` (the average radiance over the
    /// sphere, independent of the projection's pixel distribution).
    pub mean_luminance: f64,
    /// Largest luminance of a pixel.
    pub max_luminance: f64,
    /// Median luminance over sphere pixels, by solid angle (half the sphere is darker); from
    /// a 4096-bin log histogram, so within a bin width (≤ 0.7% for a 40-stop map).
    pub median_luminance: f64,
    /// `∫ L dω` per channel (map units × sr), exact per-pixel solid angles.
    pub total_rgb: [f64; 3],
    /// `∫ Y dω` (Rec. 709 luminance of `total_rgb`).
    pub total_luminance: f64,
    /// `max / min` over sphere pixels with non-zero luminance; 0 for an all-black map.
    pub dynamic_range: f64,
    /// A robust dynamic range: `max / (1st percentile)` of the non-zero luminances of sphere
    /// pixels, counted by pixels; ignores a few near-black outliers. 0 for an all-black map.
    /// (Histogram-based like the median.)
    pub dynamic_range_p1: f64,
    /// Fraction of `∫ Y dω` carried by the brightest pixels that together cover 1% of the
    /// sphere's solid angle (near 0.01 for a uniform sky, near 1 for a sun-dominated map).
    /// (Histogram-based like the median.)
    pub energy_fraction_brightest_1pct: f64,
    /// Direction (canonical frame, after `world_from_env`) of the centre of the brightest
    /// pixel. For an all-black map, that of the first sphere pixel.
    pub brightest_direction: Vec3,
    /// The brightest pixel `(x, y)` (highest luminance; the first in row-major order on ties).
    pub brightest_pixel: (usize, usize),
}

/// Number of log-luminance bins for the median, the 1st percentile and the brightest-1%
/// energy: over the map's own range `[min non-zero, max]`, so a bin is at most
/// `range_in_stops / 4096` stops wide (≤ 0.7% relative for a 40-stop map).
const BINS: usize = 4096;

/// Per-row (then merged) sums of the first pass.
#[derive(Clone, Copy)]
struct Pass1 {
    sphere: u64,
    black: u64,
    black_sr: f64,
    min: f64,
    max: f64,
    /// Row-major index of the brightest pixel (first on ties).
    brightest: usize,
    min_nonzero: f64,
}

impl Pass1 {
    const EMPTY: Pass1 = Pass1 { sphere: 0, black: 0, black_sr: 0.0, min: f64::INFINITY, max: -1.0, brightest: usize::MAX, min_nonzero: f64::INFINITY };
    /// Merges `o`, which covers later rows than `self`.
    fn merge(mut self, o: Pass1) -> Pass1 {
        self.sphere += o.sphere;
        self.black += o.black;
        self.black_sr += o.black_sr;
        self.min = self.min.min(o.min);
        if o.max > self.max {
            self.max = o.max;
            self.brightest = o.brightest;
        }
        self.min_nonzero = self.min_nonzero.min(o.min_nonzero);
        self
    }
}

/// A log-luminance histogram of the non-zero sphere pixels: per bin the pixel count, solid
/// angle and `∫ Y dω`.
#[derive(Clone)]
struct Hist {
    count: Vec<u64>,
    sr: Vec<f64>,
    energy: Vec<f64>,
}

impl Hist {
    fn new() -> Hist {
        Hist { count: vec![0; BINS], sr: vec![0.0; BINS], energy: vec![0.0; BINS] }
    }
    fn merge(mut self, o: Hist) -> Hist {
        for i in 0..BINS {
            self.count[i] += o.count[i];
            self.sr[i] += o.sr[i];
            self.energy[i] += o.energy[i];
        }
        self
    }
}

/// Rows per block of the histogram pass: few enough blocks (128 for a 16k map) that their
/// histograms (96 KiB each) can be kept and merged in order.
const HIST_ROWS: usize = 64;

/// Computes [`MapStats`] in two parallel passes over the rows (deterministic: rows are
/// merged in order). Memory is O(rows + bins), not O(pixels), so it suits 16k maps; the
/// median, the 1st percentile and the brightest-1% energy come from a 4096-bin
/// log-luminance histogram (each is the geometric centre of its bin, except that values
/// falling in the first or last bin are reported exactly as the minimum or maximum).
pub fn stats(map: &EnvMap) -> MapStats {
    let (w, h) = (map.width(), map.height());
    let p1 = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut r = Pass1::EMPTY;
            for x in 0..w {
                let sr = map.pixel_solid_angle_sr(x, y);
                if sr <= 0.0 {
                    continue;
                }
                let l = luminance(map.image.get(x, y));
                r.sphere += 1;
                r.min = r.min.min(l);
                if l > r.max {
                    r.max = l;
                    r.brightest = y * w + x;
                }
                if l > 0.0 {
                    r.min_nonzero = r.min_nonzero.min(l);
                } else {
                    r.black += 1;
                    r.black_sr += sr;
                }
            }
            r
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold(Pass1::EMPTY, Pass1::merge);
    let total_rgb = map.total_rgb();
    let total_luminance = luminance_f64(total_rgb);
    let all_black = p1.max <= 0.0;
    let (min_l, max_l) = if p1.sphere == 0 { (0.0, 0.0) } else { (p1.min, p1.max.max(0.0)) };
    let dynamic_range = if all_black { 0.0 } else { max_l / p1.min_nonzero };

    let (mut median, mut p1_lum, mut top_fraction) = (0.0, 0.0, 0.0);
    if !all_black {
        let lo = p1.min_nonzero.log2();
        let span = (max_l.log2() - lo).max(1e-12);
        let bin = |l: f64| (((l.log2() - lo) / span * BINS as f64) as usize).min(BINS - 1);
        // Fixed blocks of rows, merged in order: a rayon `reduce` would add the blocks in an
        // order that depends on the threads, and the sums in the last digits with it.
        let hist = (0..h.div_ceil(HIST_ROWS))
            .into_par_iter()
            .map(|block| {
                let mut hst = Hist::new();
                for y in block * HIST_ROWS..((block + 1) * HIST_ROWS).min(h) {
                    for x in 0..w {
                        let sr = map.pixel_solid_angle_sr(x, y);
                        let l = luminance(map.image.get(x, y));
                        if sr > 0.0 && l > 0.0 {
                            let b = bin(l);
                            hst.count[b] += 1;
                            hst.sr[b] += sr;
                            hst.energy[b] += l * sr;
                        }
                    }
                }
                hst
            })
            .reduce(Hist::new, Hist::merge);
        // The luminance standing for bin b: its geometric centre, clamped to the data range.
        let value = |b: usize| {
            if b == 0 {
                p1.min_nonzero
            } else if b == BINS - 1 {
                max_l
            } else {
                (lo + (b as f64 + 0.5) / BINS as f64 * span).exp2()
            }
        };
        // Median by solid angle, black pixels counted as 0.
        let total_sr = p1.black_sr + hist.sr.iter().sum::<f64>();
        if p1.black_sr < 0.5 * total_sr {
            let mut acc = p1.black_sr;
            for b in 0..BINS {
                acc += hist.sr[b];
                if acc >= 0.5 * total_sr {
                    median = value(b);
                    break;
                }
            }
        }
        // 1st percentile of the non-zero luminances, by pixel count.
        let n: u64 = hist.count.iter().sum();
        let want = (n - 1) / 100 + 1; // the ⌈1%⌉-th smallest
        let mut acc = 0;
        for b in 0..BINS {
            acc += hist.count[b];
            if acc >= want {
                p1_lum = value(b);
                break;
            }
        }
        // Energy of the brightest pixels covering 1% of the sphere (the bin that crosses
        // 1% is taken in proportion to its solid angle).
        let target = 0.01 * total_sr;
        let (mut sr_acc, mut e_acc) = (0.0, 0.0);
        for b in (0..BINS).rev() {
            if sr_acc + hist.sr[b] >= target {
                e_acc += hist.energy[b] * (target - sr_acc) / hist.sr[b];
                break;
            }
            sr_acc += hist.sr[b];
            e_acc += hist.energy[b];
        }
        let total_y: f64 = hist.energy.iter().sum();
        top_fraction = if total_y > 0.0 { (e_acc / total_y).min(1.0) } else { 0.0 };
    }
    let dynamic_range_p1 = if all_black { 0.0 } else { max_l / p1_lum };
    let brightest = if p1.brightest == usize::MAX { 0 } else { p1.brightest };
    let (bx, by) = if w > 0 { (brightest % w, brightest / w) } else { (0, 0) };
    let brightest_direction = map.pixel_direction(bx, by).unwrap_or(Vec3::ZERO);
    MapStats {
        width: w,
        height: h,
        projection: map.projection,
        sphere_pixels: p1.sphere,
        off_sphere_pixels: (w * h) as u64 - p1.sphere,
        black_pixels: p1.black,
        all_black,
        min_luminance: min_l,
        mean_luminance: total_luminance / FULL_SPHERE_SR,
        max_luminance: max_l,
        median_luminance: median,
        total_rgb,
        total_luminance,
        dynamic_range,
        dynamic_range_p1,
        energy_fraction_brightest_1pct: top_fraction,
        brightest_direction,
        brightest_pixel: (bx, by),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::RgbImage;
    use crate::sphere::WorldFromEnv;

    /// The statistics are the same bits on any number of threads (the histogram's blocks
    /// are merged in order, not by rayon's thread-dependent reduction tree).
    #[test]
    fn statistics_do_not_depend_on_the_thread_count() {
        let (w, h) = (512, 256);
        let mut rng = crate::random::Pcg32::new(7, 0);
        let data = (0..w * h).map(|_| [(rng.next_f64() * 3.0).exp2() as f32 * 0.1, rng.next_f64() as f32, (rng.next_f64() * 9.0).exp2() as f32]).collect();
        let map = EnvMap::new(RgbImage::from_data(w, h, data), Projection::LatLong);
        let on = |t: usize| serde_json::to_string(&crate::threads::with_threads(Some(t), || stats(&map)).unwrap()).unwrap();
        let one = on(1);
        for t in [2, 3, 8] {
            assert_eq!(on(t), one, "{t} threads");
        }
    }

    #[test]
    fn delta_map() {
        let mut img = RgbImage::new(32, 16);
        img.data.iter_mut().for_each(|p| *p = [0.5; 3]);
        *img.get_mut(8, 8) = [100.0, 100.0, 100.0];
        *img.get_mut(3, 3) = [0.0; 3];
        let map = EnvMap::new(img, Projection::LatLong);
        let s = stats(&map);
        assert_eq!(s.brightest_pixel, (8, 8));
        assert_eq!(s.black_pixels, 1);
        assert_eq!(s.sphere_pixels, 512);
        assert!(!s.all_black);
        assert!((s.max_luminance - 100.0).abs() < 1e-4 && s.min_luminance == 0.0);
        assert!((s.dynamic_range - 200.0).abs() < 1e-3, "{}", s.dynamic_range);
        assert!((s.median_luminance - 0.5).abs() < 1e-6);
        assert!((s.brightest_direction - map.pixel_direction(8, 8).unwrap()).length() < 1e-15);
        assert!((s.total_luminance - s.mean_luminance * FULL_SPHERE_SR).abs() < 1e-9);
        // Rotating the map rotates the brightest direction.
        let mut rot = map.clone();
        rot.world_from_env = WorldFromEnv::new(crate::sphere::UpAxis::Y, 90.0);
        let s2 = stats(&rot);
        assert!((s2.brightest_direction - rot.world_from_env.apply(s.brightest_direction)).length() < 1e-12);
        let json = serde_json::to_string(&s).unwrap();
        assert!(json.contains("\"brightest_pixel\":[8,8]") && json.contains("\"projection\":\"latlong\""), "{json}");
    }

    /// The histogram-based numbers against a brute-force sort, on a map with 30 stops of
    /// range and a black patch.
    #[test]
    fn histogram_statistics_match_brute_force() {
        let (w, h) = (96, 48);
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let data: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                if i % 17 == 0 {
                    [0.0; 3]
                } else {
                    let l = (30.0 * next() - 10.0).exp2() as f32;
                    [l, l, l]
                }
            })
            .collect();
        let map = EnvMap::new(RgbImage::from_data(w, h, data), Projection::LatLong);
        let s = stats(&map);
        let mut px: Vec<(f64, f64)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| (luminance(map.image.get(x, y)), map.pixel_solid_angle_sr(x, y))).collect();
        px.sort_by(|a, b| a.0.total_cmp(&b.0));
        let total_sr: f64 = px.iter().map(|p| p.1).sum();
        let mut acc = 0.0;
        let median = px.iter().find(|p| {
            acc += p.1;
            acc >= 0.5 * total_sr
        }).unwrap().0;
        let nonzero: Vec<f64> = px.iter().filter(|p| p.0 > 0.0).map(|p| p.0).collect();
        let p1 = nonzero[(nonzero.len() - 1) / 100];
        let (mut top_sr, mut top_e) = (0.0, 0.0);
        for &(l, sr) in px.iter().rev() {
            if top_sr + sr >= 0.01 * total_sr {
                top_e += l * (0.01 * total_sr - top_sr);
                break;
            }
            top_sr += sr;
            top_e += l * sr;
        }
        let total_y: f64 = px.iter().map(|p| p.0 * p.1).sum();
        // One 4096th of 30 stops is 0.5%; allow two bins.
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 0.011;
        assert!(close(s.median_luminance, median), "median {} vs {median}", s.median_luminance);
        assert!(close(s.dynamic_range_p1, s.max_luminance / p1), "p1 {} vs {}", s.dynamic_range_p1, s.max_luminance / p1);
        assert!(close(s.energy_fraction_brightest_1pct, top_e / total_y), "top {} vs {}", s.energy_fraction_brightest_1pct, top_e / total_y);
        assert_eq!(s.black_pixels, (0..w * h).filter(|i| i % 17 == 0).count() as u64);
        assert!((s.dynamic_range - s.max_luminance / nonzero[0]).abs() < 1e-9 * s.dynamic_range);
    }

    #[test]
    fn all_black_and_disc_maps() {
        let map = EnvMap::new(RgbImage::new(16, 16), Projection::Angular);
        let s = stats(&map);
        assert!(s.all_black && s.dynamic_range == 0.0 && s.max_luminance == 0.0);
        assert!(s.off_sphere_pixels > 0 && s.sphere_pixels + s.off_sphere_pixels == 256);
        assert_eq!(s.black_pixels, s.sphere_pixels);
        serde_json::to_string(&s).unwrap();
    }
}
