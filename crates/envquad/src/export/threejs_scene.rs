//! three.js: a scene that `THREE.ObjectLoader` parses as it is (JSON Object format 4), with
//! one shadow-casting `DirectionalLight` per light, its target, and — for a budgeted rule —
//! a `LightProbe` holding the residual's spherical harmonics.
//!
//! - Format: three.js `ObjectLoader.parse` (src/loaders/ObjectLoader.js): `metadata`
//!   (`type: "Object"`, `version: 4.7`) and `object`, a `Scene` whose `children` are the lights,
//!   their targets (`Object3D`s, bound by uuid in `bindLightTargets`) and the probe. Positions
//!   go in `matrix` (column-major, as `Object3D.toJSON` writes it).
//! - Frame: [`super::frame::THREEJS`] (the map as an `EquirectangularReflectionMapping`
//!   texture lines up with the lights); each light at `ω · distance`, its target at the origin.
//! - Intensity: `color × intensity = B` as in [`super::threejs`], except that the loader reads
//!   `color` as an sRGB hex number (`new Color(hex)` converts it to linear): the hex is the
//!   sRGB encoding of `B / max(B)` (8 bits a channel), and `intensity = Y(B) / Y(color)`, so the
//!   luminance is exact and the chromaticity within the 8-bit rounding (≤ 0.4% a channel
//!   relative, docs/EXPORTS.md); `userData.envquad.weight_rgb` keeps `B` exactly.
//! - `LightProbe`: `sh` holds 9 RGB radiance coefficients in three.js's basis and order
//!   (`SphericalHarmonics3`, the same as [`crate::sphere::sh2`]) turned into three.js's frame,
//!   with the deringing window applied (three.js convolves with the cosine itself:
//!   `shGetIrradianceAt` multiplies by π·Y₀, 2π/3·Y₁, π/4·Y₂), intensity 1. Its irradiance plus
//!   the lights' is the map's.
//! - Shadows: `castShadow: true`, a 2048² shadow map; the shadow camera keeps three.js's
//!   default (±5 units): fit it to the scene (`light.shadow.camera`).

use super::text::Sink;
use super::{ExportOptions, Selection};
use crate::image::luminance_f64;
use serde_json::json;

fn uuid(kind: u32, i: usize) -> String {
    format!("e0e0a000-0000-4000-8{kind:03x}-{i:012x}")
}

/// The sRGB transfer function (IEC 61966-2-1) and its inverse, as three.js's `ColorManagement`.
fn linear_to_srgb(c: f64) -> f64 {
    if c < 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}
fn srgb_to_linear(c: f64) -> f64 {
    if c < 0.04045 { c * 0.0773993808 } else { (c * 0.9478672986 + 0.0521327014).powf(2.4) }
}

/// `(hex, linear colour three.js decodes from it, intensity)` for weight `b`.
pub fn hex_colour_intensity(b: [f64; 3]) -> (u32, [f64; 3], f64) {
    let m = b.iter().cloned().fold(0.0, f64::max);
    if m <= 0.0 {
        return (0, [0.0; 3], 0.0);
    }
    let bytes = b.map(|c| (linear_to_srgb(c / m).clamp(0.0, 1.0) * 255.0).round() as u32);
    let lin = bytes.map(|v| srgb_to_linear(v as f64 / 255.0));
    (bytes[0] << 16 | bytes[1] << 8 | bytes[2], lin, luminance_f64(b) / luminance_f64(lin))
}

/// The scene JSON (one light, target or probe a line).
pub fn scene(sel: &Selection, opts: &ExportOptions, s: &mut Sink) {
    let frame = super::frame::THREEJS;
    let dist = opts.threejs_distance;
    let identity = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    s.push_str("{\n\"metadata\": ");
    s.json(&json!({ "version": 4.7, "type": "Object", "generator": opts.generator, "envquad": sel.describe() }));
    s.push_str(",\n\"object\": {\"uuid\": ");
    s.json(&uuid(0, 0));
    s.push_str(", \"type\": \"Scene\", \"name\": \"envquad lights\", \"layers\": 1, \"matrix\": ");
    s.json(&identity);
    s.push_str(", \"up\": [0, 1, 0],\n\"userData\": ");
    s.json(&json!({ "envquad": { "frame": "three.js world (+Y up, equirectUv: image centre +X): envquad (x, y, z) -> (z, y, -x)", "total_rgb": sel.total_rgb } }));
    s.push_str(",\n\"children\": [\n");
    let mut first = true;
    let mut sep = |s: &mut Sink| {
        if !first {
            s.push_str(",\n");
        }
        first = false;
    };
    for (i, l) in sel.lights.iter().enumerate() {
        let d = frame.to_tool(l.direction);
        let (hex, _, intensity) = hex_colour_intensity(l.weight_rgb);
        let mut m = identity;
        m[12] = d.x * dist;
        m[13] = d.y * dist;
        m[14] = d.z * dist;
        sep(s);
        s.json(&json!({
            "uuid": uuid(1, i), "type": "DirectionalLight", "name": format!("envquad_{i:04}"), "layers": 1, "matrix": m, "up": [0, 1, 0],
            "castShadow": true, "color": hex, "intensity": intensity, "target": uuid(2, i),
            "shadow": { "bias": -0.0005, "normalBias": 0.02, "mapSize": [2048, 2048] },
            "userData": { "envquad": { "rule": l.rule, "light": l.index, "weight_rgb": l.weight_rgb, "direction_to_light": d.to_array() } },
        }));
        sep(s);
        s.json(&json!({ "uuid": uuid(2, i), "type": "Object3D", "name": format!("envquad_{i:04} target"), "layers": 1, "matrix": identity, "up": [0, 1, 0] }));
    }
    if let Some(r) = &sel.residual {
        let sh = crate::sphere::sh2::rotated(&r.windowed_sh2(), &frame.tool_from_canonical);
        let flat: Vec<f64> = sh.iter().flatten().copied().collect();
        sep(s);
        s.json(&json!({
            "uuid": uuid(3, 0), "type": "LightProbe", "name": "envquad residual", "layers": 1, "matrix": identity, "up": [0, 1, 0],
            "color": 0xffffff, "intensity": 1, "sh": flat,
            "userData": { "envquad": { "residual": r.kind.name(), "total_rgb": r.total_rgb, "window": r.window, "note": "sh: radiance coefficients, three.js SphericalHarmonics3 basis and order, three.js frame, window applied" } },
        }));
    }
    s.push_str("\n]}\n}\n");
}
