//! The image loop: eye rays through jittered sub-pixel positions, closest hits, and direct
//! light from a [`DirectLighting`] estimator with one shadow ray per candidate.

use super::accel::SceneAccel;
use super::lighting::{DirectLighting, LightSample, ShadingPoint};
use crate::envmap::EnvMap;
use crate::error::{Error, Result};
use crate::image::RgbImage;
use crate::random::Pcg32;
use crate::scene::Scene;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What camera rays that hit nothing show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Background {
    /// Black.
    None,
    /// The environment map's radiance in the ray's direction.
    #[default]
    Env,
}

impl Background {
    /// Parses `"none"` or `"env"`.
    pub fn parse(s: &str) -> Result<Background> {
        match s {
            "none" => Ok(Background::None),
            "env" => Ok(Background::Env),
            _ => Err(Error::invalid_argument(format!("unknown background '{s}' (expected none or env)"))),
        }
    }
    /// `"none"` or `"env"`.
    pub fn name(self) -> &'static str {
        match self {
            Background::None => "none",
            Background::Env => "env",
        }
    }
}

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Eye rays per pixel, at stratified jittered positions in the pixel.
    pub spp: usize,
    /// The seed: the image depends only on it (and the inputs), bit for bit, whatever the
    /// number of threads.
    pub seed: u64,
    /// What missed camera rays show.
    pub background: Background,
    /// Skip candidates with `⟨n, ω⟩ ≤ 0` without a shadow ray (they contribute 0 anyway).
    /// Only tests turn it off.
    pub cull_below_horizon: bool,
    /// Worker threads; `None` uses rayon's default pool.
    pub threads: Option<usize>,
    /// Set from another thread to stop the render before its next pixel ([`Error::Cancelled`]).
    pub cancel: Option<crate::cancel::CancelFlag>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings { spp: 16, seed: 1, background: Background::Env, cull_below_horizon: true, threads: None, cancel: None }
    }
}

/// Counts and timing of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RenderStats {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Eye (camera) rays traced.
    pub eye_rays: u64,
    /// Eye rays that hit no surface (they show the background).
    pub eye_rays_missed: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Shadow-ray candidates culled below the horizon (no ray traced).
    pub shadow_rays_culled: u64,
    /// Wall-clock seconds of the image loop.
    pub seconds: f64,
    /// Threads used.
    pub threads: usize,
}

impl RenderStats {
    /// Million rays (eye + shadow) per second.
    pub fn mrays_per_s(&self) -> f64 {
        (self.eye_rays + self.shadow_rays) as f64 / self.seconds.max(1e-9) / 1e6
    }
    /// Shadow rays traced per pixel.
    pub fn shadow_rays_per_pixel(&self) -> f64 {
        self.shadow_rays as f64 / (self.width * self.height).max(1) as f64
    }
    /// The fraction of shadow-ray candidates that were culled.
    pub fn culled_fraction(&self) -> f64 {
        let all = self.shadow_rays + self.shadow_rays_culled;
        if all == 0 {
            0.0
        } else {
            self.shadow_rays_culled as f64 / all as f64
        }
    }
    fn add(&mut self, o: &RenderStats) {
        self.eye_rays += o.eye_rays;
        self.eye_rays_missed += o.eye_rays_missed;
        self.shadow_rays += o.shadow_rays;
        self.shadow_rays_culled += o.shadow_rays_culled;
    }
}

/// A rendered image with its statistics.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// Linear RGB radiance.
    pub image: RgbImage,
    /// Counts and timing.
    pub stats: RenderStats,
}

/// `spp = rows × cols` with `rows` the largest divisor of `spp` not above `√spp`: a 4×4
/// grid for 16, 2×4 for 8, 1×7 strips for 7. Every count is exactly stratified.
fn strata(spp: usize) -> (usize, usize) {
    let mut rows = (spp as f64).sqrt() as usize;
    while rows > 1 && spp % rows != 0 {
        rows -= 1;
    }
    let rows = rows.max(1);
    (rows, spp / rows)
}

/// Renders `scene` lit by `lighting`, showing `env` behind it (when asked for).
///
/// Pixel `(x, y)` gets two random streams of [`Pcg32`] for `seed`: stream `2·(y·W + x)` for
/// its sub-pixel positions and stream `2·(y·W + x) + 1` for the estimator. So the eye rays
/// of a pixel are the same for every method at the same seed and spp (errors between
/// methods are then lighting errors, not anti-aliasing noise), and rows may be rendered in
/// any order on any number of threads with a bitwise identical result.
///
/// `progress` is called with the number of rows finished so far; [`RenderSettings::cancel`]
/// set from another thread stops the render (within a pixel) with [`Error::Cancelled`]. Errors: an empty image or
/// `spp` 0 ([`Error::InvalidArgument`]); a map whose size does not fit its projection or
/// a bad camera ([`Error::InvalidInput`]).
pub fn render(
    scene: &Scene,
    accel: &SceneAccel,
    lighting: &dyn DirectLighting,
    env: &EnvMap,
    settings: &RenderSettings,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> Result<RenderOutput> {
    let (w, h) = (scene.width, scene.height);
    if w == 0 || h == 0 {
        return Err(Error::invalid_argument(format!("cannot render a {w}x{h} image")));
    }
    if settings.spp == 0 {
        return Err(Error::invalid_argument("spp (eye rays per pixel) must be at least 1"));
    }
    env.check_shape()?;
    let cam = scene.camera.rays(w, h)?;
    let (rows_s, cols_s) = strata(settings.spp);
    let done = AtomicUsize::new(0);
    let run = || -> (Vec<Vec<[f32; 3]>>, RenderStats, usize) {
        let rows: Vec<(Vec<[f32; 3]>, RenderStats)> = (0..h)
            .into_par_iter()
            .map(|y| {
                let mut stats = RenderStats::default();
                if crate::cancel::is_cancelled(&settings.cancel) {
                    return (Vec::new(), stats);
                }
                let mut row = Vec::with_capacity(w);
                let mut samples: Vec<LightSample> = Vec::with_capacity(lighting.samples_per_evaluation());
                for x in 0..w {
                    if crate::cancel::is_cancelled(&settings.cancel) {
                        return (Vec::new(), stats);
                    }
                    let pix = (y * w + x) as u64;
                    let mut eye_rng = Pcg32::new(settings.seed, 2 * pix);
                    let mut light_rng = Pcg32::new(settings.seed, 2 * pix + 1);
                    let mut acc = [0.0f64; 3];
                    for j in 0..settings.spp {
                        let (cx, cy) = (j % cols_s, j / cols_s);
                        let px = x as f64 + (cx as f64 + eye_rng.next_f64()) / cols_s as f64;
                        let py = y as f64 + (cy as f64 + eye_rng.next_f64()) / rows_s as f64;
                        let dir = cam.direction(px, py);
                        stats.eye_rays += 1;
                        let Some(hit) = accel.intersect(cam.origin(), dir) else {
                            stats.eye_rays_missed += 1;
                            if settings.background == Background::Env {
                                let l = env.radiance(dir);
                                for c in 0..3 {
                                    acc[c] += l[c] as f64;
                                }
                            }
                            continue;
                        };
                        let n = hit.shading_normal;
                        let origin = accel.offset_origin(&hit);
                        samples.clear();
                        let point = ShadingPoint { position: hit.position, normal: n, pixel_index: pix, eye_index: j, seed: settings.seed };
                        let candidates = lighting.samples(&point, &mut light_rng, &mut samples);
                        // Eq. (2): Σ_k W_k V(x, ω_k) ρ/π ⟨n, ω_k⟩⁺, the ρ/π applied once below.
                        let mut sum = [0.0f64; 3];
                        for s in candidates {
                            let cos = n.dot(s.direction);
                            if cos <= 0.0 && settings.cull_below_horizon {
                                stats.shadow_rays_culled += 1;
                                continue;
                            }
                            stats.shadow_rays += 1;
                            if !accel.occluded(origin, s.direction) {
                                let c = cos.max(0.0);
                                for k in 0..3 {
                                    sum[k] += s.weight_rgb[k] * c;
                                }
                            }
                        }
                        // The unshadowed ambient term of engine lighting (0 otherwise).
                        let ambient = lighting.unshadowed_irradiance(&point);
                        for k in 0..3 {
                            acc[k] += hit.albedo[k] / PI * (sum[k] + ambient[k]);
                        }
                    }
                    let inv = 1.0 / settings.spp as f64;
                    row.push(acc.map(|v| (v * inv) as f32));
                }
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(p) = progress {
                    p(n);
                }
                (row, stats)
            })
            .collect();
        let mut total = RenderStats::default();
        let mut out = Vec::with_capacity(h);
        for (row, s) in rows {
            total.add(&s);
            out.push(row);
        }
        (out, total, rayon::current_num_threads())
    };
    let t0 = std::time::Instant::now();
    let (rows, mut stats, threads) = crate::threads::with_threads(settings.threads, run)?;
    if crate::cancel::is_cancelled(&settings.cancel) {
        return Err(Error::Cancelled);
    }
    stats.seconds = t0.elapsed().as_secs_f64();
    stats.threads = threads;
    stats.width = w;
    stats.height = h;
    let image = RgbImage::from_data(w, h, rows.into_iter().flatten().collect());
    Ok(RenderOutput { image, stats })
}

#[cfg(test)]
mod tests {
    use super::strata;

    #[test]
    fn strata_factor_spp() {
        assert_eq!(strata(16), (4, 4));
        assert_eq!(strata(8), (2, 4));
        assert_eq!(strata(7), (1, 7));
        assert_eq!(strata(1), (1, 1));
        assert_eq!(strata(12), (3, 4));
    }
}
