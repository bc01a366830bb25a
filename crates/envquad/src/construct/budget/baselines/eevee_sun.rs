//! Blender EEVEE's world sun extraction (Blender 4.2+, World ▸ Settings ▸ Sun ▸ Threshold,
//! `bpy.types.World.sun_threshold`: "if non-zero, the maximum value for world contribution
//! that will be recorded inside the world light probe; the excess contribution is converted
//! to a sun light"), as its shaders implement it
//! (source/blender/draw/engines/eevee/shaders/eevee_lightprobe_sphere_remap_comp.glsl and
//! `sun_extraction`, `colorspace::brightness_clamp_max`):
//!
//! - every texel's radiance `L` is clamped keeping its hue, `L_c = L · min(1, T / max_k |L_k|)`
//!   (`brightness_clamp_max`); the world probe and its SH keep `L_c`;
//! - the excess `L − L_c` becomes one sun: colour (its `B`) `Σ (L − L_c) dω`, direction the
//!   normalized `Σ x dω ‖L − L_c‖₂` (Euclidean norm of RGB, as the shader's `length`).
//!
//! Here every pixel of the map is a texel with its exact solid angle (EEVEE resamples the
//! world to an octahedral probe first), the residual is the SH2 of `L_c` (EEVEE keeps the
//! whole probe for diffuse light; its own diffuse uses L1 SH), and `T` defaults to Blender's
//! default threshold, 10.

use super::{baseline_set, light};
use crate::envmap::{EnvMap, PixelGeometry};
use crate::rule::RuleSet;
use crate::sphere::sh2::{basis, Sh2Rgb};
use crate::sphere::Vec3;
use serde_json::json;

/// Blender's default `World.sun_threshold`.
pub const BLENDER_DEFAULT_THRESHOLD: f64 = 10.0;

/// The method name in the rule set.
pub const NAME: &str = "eevee-sun";

/// The EEVEE-style rule of `map` at threshold `t` (module doc): at most one light (none when
/// no pixel exceeds `t`), the clamped rest as the residual.
pub fn eevee_sun(map: &EnvMap, t: f64) -> RuleSet {
    let (w, h) = (map.width(), map.height());
    let geo = PixelGeometry::new(map);
    let (mut sun, mut sun_dir, mut sun_sr) = ([0.0f64; 3], Vec3::ZERO, 0.0);
    let (mut res_total, mut sh2): ([f64; 3], Sh2Rgb) = ([0.0; 3], [[0.0; 3]; 9]);
    for y in 0..h {
        for x in 0..w {
            let p = map.image.data[y * w + x];
            let Some(d) = geo.direction(x, y) else { continue };
            let a = geo.solid_angle_sr(x, y);
            let l = p.map(|v| v as f64);
            let peak = l.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let s = (t / peak.max(1e-8)).clamp(0.0, 1.0);
            let clamped = l.map(|v| v * s);
            let excess = [l[0] - clamped[0], l[1] - clamped[1], l[2] - clamped[2]];
            let norm = (excess[0] * excess[0] + excess[1] * excess[1] + excess[2] * excess[2]).sqrt();
            if norm > 0.0 {
                for k in 0..3 {
                    sun[k] += excess[k] * a;
                }
                sun_dir += d * (a * norm);
                sun_sr += a;
            }
            let yb = basis(d);
            for k in 0..3 {
                res_total[k] += clamped[k] * a;
                for i in 0..9 {
                    sh2[i][k] += clamped[k] * a * yb[i];
                }
            }
        }
    }
    let lights = if sun_dir.length() > 0.0 { vec![light(sun_dir.normalized(), sun, sun_sr)] } else { Vec::new() };
    baseline_set(map, NAME, lights, res_total, sh2, &[("sun_threshold", json!(t))])
}
