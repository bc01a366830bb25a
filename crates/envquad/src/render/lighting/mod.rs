//! The interface between the integrator and the light: [`DirectLighting`].
//!
//! An estimator of direct illumination hands the integrator, for one shading point and one
//! eye ray, a list of candidate shadow rays `(ω_k, W_k)`. The integrator then evaluates
//!
//! ```text
//! L_o(x) ≈ Σ_k  W_k · V(x, ω_k) · ρ/π · max(0, ⟨n, ω_k⟩)
//! ```
//!
//! which is Kollig & Keller's Eq. (2) when `(ω_k, W_k) = (ω_i, B_i)` are the lights of a
//! quadrature rule, and the Monte Carlo estimate Eq. (1) when `ω_k` is drawn with density
//! `p` and `W_k = L(ω_k) / (S · p(ω_k))` for `S` samples. Candidates below the horizon
//! (`⟨n, ω_k⟩ ≤ 0`) are culled by the integrator without a shadow ray. The estimators know
//! nothing of rays or geometry; the integrator knows nothing of rules or maps.
//!
//! - [`QuadratureLighting`] (`quadrature.rs`): a single rule (§3), a randomly perturbed
//!   rule (§4.1), an interleaved rule (§4.2).
//! - [`RqmcLighting`] (`rqmc.rs`): randomized quasi-Monte Carlo with Owen-scrambled Sobol
//!   points, cosine-weighted or proportional to the map ([`EnvImportance`]).
//! - [`StratifiedLighting`] (`stratified.rs`): one shadow ray per cell of a rule, drawn
//!   proportionally to the luminance inside the cell and weighted by `L / p`: unbiased.
//! - [`EngineLighting`] (`engine.rs`): what a real-time engine does with a budgeted rule —
//!   its lights shadowed plus its residual's SH irradiance unshadowed
//!   ([`DirectLighting::unshadowed_irradiance`]).

mod engine;
mod env_importance;
mod quadrature;
mod rqmc;
mod stratified;

pub use engine::EngineLighting;
pub use env_importance::{EnvImportance, EnvSample};
pub use quadrature::{QuadratureLighting, QuadratureMode};
pub use rqmc::{RqmcLighting, RqmcSampling};
pub use stratified::StratifiedLighting;

use crate::random::Pcg32;
use crate::sphere::Vec3;

/// One candidate shadow ray: a direction toward the light and its weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the shading point toward the light, world frame.
    pub direction: Vec3,
    /// `W_k`: RGB radiance × solid angle (the map's units × sr), to be multiplied by
    /// `V · ρ/π · max(0, ⟨n, ω⟩)`.
    pub weight_rgb: [f64; 3],
}

/// Where and for which eye ray direct light is estimated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingPoint {
    /// The world position (before any ray offset).
    pub position: Vec3,
    /// The unit shading normal, on the side the eye ray came from.
    pub normal: Vec3,
    /// Index of the pixel in the image, `y · width + x`.
    pub pixel_index: u64,
    /// Index `j` of the eye ray within its pixel, `0 .. spp`.
    pub eye_index: usize,
    /// The render's seed (`RenderSettings::seed`), for estimators that scramble their
    /// points per pixel.
    pub seed: u64,
}

impl ShadingPoint {
    /// The pixel index folded to 32 bits, to seed a scramble per pixel.
    #[inline]
    pub fn pixel_key(&self) -> u32 {
        self.pixel_index as u32 ^ ((self.pixel_index >> 32) as u32).rotate_left(16)
    }
}

/// An estimator of direct illumination from an environment: see the module docs.
pub trait DirectLighting: Sync {
    /// The candidates for one evaluation at `point`: either a slice the estimator holds
    /// (a fixed rule) or candidates written into `scratch` (cleared by the caller). `rng` is
    /// the pixel's own random stream: an estimator that draws from it makes the image depend
    /// only on the seed and the pixel, never on the thread.
    fn samples<'s>(&'s self, point: &ShadingPoint, rng: &mut Pcg32, scratch: &'s mut Vec<LightSample>) -> &'s [LightSample];
    /// Irradiance `E(n)` (RGB, the map's units) that reaches `point` without any shadow ray,
    /// added to the shadowed sum before `ρ/π`: the unshadowed ambient term of an engine
    /// ([`EngineLighting`]); 0 for every estimator of the full integral.
    fn unshadowed_irradiance(&self, _point: &ShadingPoint) -> [f64; 3] {
        [0.0; 3]
    }
    /// The number of candidates per evaluation (the shadow rays per eye ray before culling).
    fn samples_per_evaluation(&self) -> usize;
    /// A short description for logs and sidecars, e.g. `"quadrature rule, 32 lights"`.
    fn describe(&self) -> String;
}
