//! SH-only lighting with Filament's dominant-direction light (google/filament,
//! filament/src/details/IndirectLight.cpp: `FIndirectLight::getDirectionEstimate` and
//! `getColorEstimate`, after "Extracting dominant light from spherical harmonics",
//! Gamasutra 2011).
//!
//! - **Direction**: Filament takes the l = 1 band of its irradiance SH, weights the channels
//!   by Rec. 709 luminance (0.2126, 0.7152, 0.0722) and normalizes; in envquad's basis
//!   ([`crate::sphere::sh2`]: `Y₁₋₁ ∝ y, Y₁₀ ∝ z, Y₁₁ ∝ x`, no Condon–Shortley sign, so
//!   Filament's `-normalize(-sh[3], -sh[1], sh[2])` sign dance disappears) the direction
//!   toward the light is `normalize(Σ_c lum_c (c₃, c₁, c₂)_c)` of the map's radiance SH
//!   (the band-1 irradiance factor `2π/3` is common to the three and drops out).
//! - **Colour and intensity**: Filament evaluates its SH irradiance at the normal facing the
//!   light, `dot(Ld, Le) · π` = `E_sh(ω)`, clamps it at 0 and returns it as the light's
//!   illuminance (colour × intensity): here `B = max(0, E_sh(ω))` per channel, with the
//!   rule's standard band window ([`crate::sphere::sh2::IRRADIANCE_WINDOW`]).
//! - **Ambient**: the map's SH minus that light's own projection, `c − B ⊗ Y(ω)`, so that the
//!   light is not counted twice (`Σ B + residual = ∫ L dω` exactly; the residual may be
//!   negative in places, and the renderer clamps its irradiance at 0 as engines do).

use super::{baseline_set, light};
use crate::construct::budget::residual::project_sh2;
use crate::envmap::EnvMap;
use crate::image::REC709_LUMINANCE;
use crate::rule::RuleSet;
use crate::sphere::sh2::{basis, irradiance, IRRADIANCE_WINDOW};
use crate::sphere::Vec3;

/// The method name in the rule set.
pub const NAME: &str = "filament-sh";

/// Filament's `getDirectionEstimate` of radiance SH `c` (module doc): the unit direction
/// toward the dominant light; `+Y` (up) for a map without a band-1 term.
pub fn direction_estimate(c: &crate::sphere::sh2::Sh2Rgb) -> Vec3 {
    let lum = |i: usize| (0..3).map(|k| REC709_LUMINANCE[k] * c[i][k]).sum::<f64>();
    let v = Vec3::new(lum(3), lum(1), lum(2));
    if v.length() > 0.0 {
        v.normalized()
    } else {
        Vec3::new(0.0, 1.0, 0.0)
    }
}

/// The Filament-style rule of `map`: one light at the dominant direction with Filament's
/// colour estimate, and the rest of the SH as the residual (module doc).
pub fn filament_sh(map: &EnvMap) -> RuleSet {
    let (total, c) = project_sh2(map);
    let d = direction_estimate(&c);
    let b = irradiance(&c, IRRADIANCE_WINDOW, d).map(|e| e.max(0.0));
    let y = basis(d);
    let mut rest = c;
    for i in 0..9 {
        for k in 0..3 {
            rest[i][k] -= b[k] * y[i];
        }
    }
    let res_total = [total[0] - b[0], total[1] - b[1], total[2] - b[2]];
    baseline_set(map, NAME, vec![light(d, b, 0.0)], res_total, rest, &[])
}
