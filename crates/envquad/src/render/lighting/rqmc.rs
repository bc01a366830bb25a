//! The paper's baseline: Eq. (1) with `S` shadow rays per eye ray from a randomized
//! low-discrepancy sequence (Owen-scrambled Sobol points, one independent scramble per eye
//! ray).

use super::{DirectLighting, EnvImportance, LightSample, ShadingPoint};
use crate::envmap::EnvMap;
use crate::error::{Error, Result};
use crate::random::Pcg32;
use crate::render::sampling::{hash_combine, square_to_cosine_hemisphere, OwenSobol};
use crate::sphere::Frame;
use std::f64::consts::PI;

/// How the `S` directions are distributed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RqmcSampling {
    /// Cosine-weighted over the hemisphere of the shading normal, `p = cos θ / π`.
    Cosine,
    /// Proportional to the map's luminance ([`EnvImportance`]); directions below the
    /// horizon are culled by the integrator.
    Env,
}

impl RqmcSampling {
    /// `"cosine"` or `"env"`.
    pub fn name(self) -> &'static str {
        match self {
            RqmcSampling::Cosine => "cosine",
            RqmcSampling::Env => "env",
        }
    }
}

/// Randomized quasi-Monte Carlo direct lighting.
#[derive(Clone, Debug)]
pub struct RqmcLighting<'a> {
    map: &'a EnvMap,
    importance: Option<EnvImportance<'a>>,
    samples: usize,
    seed: u32,
}

impl<'a> RqmcLighting<'a> {
    /// `samples` directions per evaluation by `sampling` from `map`; `seed` picks the
    /// scrambles. Errors: [`Error::InvalidArgument`] for 0 samples; for env sampling, those
    /// of [`EnvImportance::new`].
    pub fn new(map: &'a EnvMap, sampling: RqmcSampling, samples: usize, seed: u64) -> Result<Self> {
        if samples == 0 || samples > u32::MAX as usize {
            return Err(Error::invalid_argument(format!("the number of shadow rays must be in 1..2^32, got {samples}")));
        }
        let importance = match sampling {
            RqmcSampling::Cosine => None,
            RqmcSampling::Env => Some(EnvImportance::new(map)?),
        };
        Ok(RqmcLighting { map, importance, samples, seed: (crate::random::splitmix64(seed ^ 0x005e_ed0f_50b0) >> 32) as u32 })
    }
    /// The sampling strategy.
    pub fn sampling(&self) -> RqmcSampling {
        if self.importance.is_some() {
            RqmcSampling::Env
        } else {
            RqmcSampling::Cosine
        }
    }
}

impl DirectLighting for RqmcLighting<'_> {
    fn samples<'s>(&'s self, point: &ShadingPoint, _rng: &mut Pcg32, out: &'s mut Vec<LightSample>) -> &'s [LightSample] {
        // One Owen scramble per (pixel, eye ray): the S points of an eye ray form a
        // scrambled (0, m, 2)-net when S = 2^m.
        let s = hash_combine(hash_combine(self.seed, point.pixel_key()), point.eye_index as u32);
        let seq = OwenSobol::new(s);
        let inv_s = 1.0 / self.samples as f64;
        match &self.importance {
            None => {
                let frame = Frame::from_normal(point.normal);
                for k in 0..self.samples {
                    let local = square_to_cosine_hemisphere(seq.point::<2>(k as u32));
                    if local.z <= 1e-12 {
                        continue;
                    }
                    let d = frame.to_world(local);
                    let l = self.map.radiance(d);
                    // W = L / (S p), p = cos θ / π.
                    let w = PI * inv_s / local.z;
                    out.push(LightSample { direction: d, weight_rgb: l.map(|c| c as f64 * w) });
                }
            }
            Some(imp) => {
                // In chunks, so that the distribution look-ups of a chunk overlap in memory.
                const CHUNK: usize = 32;
                let mut us = [[0.0f64; 2]; CHUNK];
                let mut scratch = Vec::with_capacity(CHUNK);
                for start in (0..self.samples).step_by(CHUNK) {
                    let n = CHUNK.min(self.samples - start);
                    for (k, u) in us[..n].iter_mut().enumerate() {
                        *u = seq.point::<2>((start + k) as u32);
                    }
                    imp.sample_many(&us[..n], &mut scratch, |e| {
                        let w = inv_s / e.pdf_sr;
                        out.push(LightSample { direction: e.direction, weight_rgb: e.radiance_rgb.map(|c| c as f64 * w) });
                    });
                }
            }
        }
        out
    }
    fn samples_per_evaluation(&self) -> usize {
        self.samples
    }
    fn describe(&self) -> String {
        format!("randomized quasi-Monte Carlo ({} sampling, Owen-scrambled Sobol), S = {}", self.sampling().name(), self.samples)
    }
}
