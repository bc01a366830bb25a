//! What a real-time engine does with a budgeted rule ([`crate::construct::budget`]): `K`
//! shadowed directional lights plus the residual's irradiance **unshadowed**.
//!
//! At a shading point with normal `n` the integrator evaluates
//!
//! ```text
//! L_o(x) = ρ/π · ( Σ_k B_k V(x, ω_k) max(0, ⟨n, ω_k⟩)  +  max(0, E_sh(n)) )
//! ```
//!
//! with `E_sh(n) = Σ_l Â_l w_l Σ_m c_lm Y_lm(n)` the irradiance of the residual's order-2 SH
//! under its band window `w` ([`crate::sphere::sh2::irradiance`], Ramamoorthi & Hanrahan
//! 2001), clamped at 0 per channel as engines' shaders do (Filament's `max(irradiance, 0)`):
//! a residual from a non-negative map under [`crate::sphere::sh2::IRRADIANCE_WINDOW`] is never
//! negative, but a baseline's residual with a light's own projection subtracted may be. No
//! visibility enters the residual term: the image is an engine's frame (shadow maps for the
//! `K` lights, image-based light for the rest), not the converged image.

use super::{DirectLighting, LightSample, ShadingPoint};
use crate::error::{Error, Result};
use crate::random::Pcg32;
use crate::rule::RuleSet;
use crate::sphere::sh2::{irradiance, Sh2Rgb};

/// `K` shadowed lights plus the unshadowed SH irradiance of a residual (module doc).
#[derive(Clone, Debug)]
pub struct EngineLighting {
    lights: Vec<LightSample>,
    sh2_rgb: Sh2Rgb,
    window: [f64; 3],
}

impl EngineLighting {
    /// From the lights and the residual's radiance SH `sh2_rgb` (not windowed) with `window`.
    pub fn new(lights: Vec<LightSample>, sh2_rgb: Sh2Rgb, window: [f64; 3]) -> Self {
        EngineLighting { lights, sh2_rgb, window }
    }
    /// From a rule file's contents: the lights of its (single) rule and its residual's SH and
    /// window; a rule without a residual gives the lights alone. [`Error::InvalidInput`] for
    /// an interleaved rule (an engine has one set of lights) or a file without a rule.
    pub fn from_rule_set(set: &RuleSet) -> Result<Self> {
        let first = set.rules.first().ok_or_else(|| Error::invalid_input("rule", "the rule file holds no rule"))?;
        if set.is_interleaved() {
            return Err(Error::invalid_input("rule", "engine lighting needs a single rule (an engine has one set of lights); this rule file is interleaved"));
        }
        let lights = first.lights.iter().map(|l| LightSample { direction: l.direction, weight_rgb: l.weight_rgb }).collect();
        Ok(match &set.residual {
            Some(r) => EngineLighting::new(lights, r.sh2_rgb, r.window),
            None => EngineLighting::new(lights, [[0.0; 3]; 9], [1.0; 3]),
        })
    }
    /// The shadowed lights.
    pub fn lights(&self) -> &[LightSample] {
        &self.lights
    }
}

impl DirectLighting for EngineLighting {
    fn samples<'s>(&'s self, _point: &ShadingPoint, _rng: &mut Pcg32, _scratch: &'s mut Vec<LightSample>) -> &'s [LightSample] {
        &self.lights
    }
    fn unshadowed_irradiance(&self, point: &ShadingPoint) -> [f64; 3] {
        irradiance(&self.sh2_rgb, self.window, point.normal).map(|e| e.max(0.0))
    }
    fn samples_per_evaluation(&self) -> usize {
        self.lights.len()
    }
    fn describe(&self) -> String {
        format!("engine: {} shadowed lights + unshadowed SH2 residual", self.lights.len())
    }
}
