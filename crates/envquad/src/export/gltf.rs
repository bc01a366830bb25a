//! glTF 2.0: `KHR_lights_punctual` directional lights, one per node.
//!
//! - `KHR_lights_punctual` (KhronosGroup/glTF extensions/2.0/Khronos/KHR_lights_punctual/
//!   README.md): a directional light "emits light in the direction of the local −z axis" of
//!   the node it is attached to; `color` is linear RGB; `intensity` of a directional light is
//!   illuminance in lux (lm/m²).
//! - Each light's node has `rotation` (a unit quaternion `[x, y, z, w]`) taking +Z to the
//!   direction toward the light; all light nodes are children of one root node.
//! - Frame: glTF is right-handed with +Y up but defines no environment map; glTF viewers
//!   (the Khronos sample renderer, three.js) put a lat-long image's centre on +X, and
//!   [`super::frame::GLTF`] follows them. `--rotate 90` gives the OpenEXR/USD placement.
//! - Intensity: `intensity = K · max(B)`, `color = B / max(B)`, so that the light's luminous
//!   illuminance `Y(color) · intensity = K · Y(B)`, with `K` =
//!   [`super::ExportOptions::lux_per_unit`]: 1 when map values are luminance in cd/m² (then
//!   `B` is in lux; the convention of pbrt-v4 and UsdLux, and what makes three.js's
//!   `GLTFLoader` lights match the same map as `scene.environment`), 683 lm/W for a
//!   radiometric map in W/(m²·sr).

use super::frame::quat_from_z_to;
use super::text::Sink;
use super::{ExportOptions, Selection};
use serde_json::json;

/// The glTF JSON text (`.gltf`, no buffers), one light and one node per line, written as it
/// is made (a 400 000-light document is never a JSON value in memory).
pub fn document(sel: &Selection, opts: &ExportOptions, s: &mut Sink) {
    let frame = super::frame::GLTF;
    let n = sel.lights.len();
    let asset = json!({
        "version": "2.0",
        "generator": opts.generator,
        "extras": {
            "envquad": sel.describe(),
            "frame": "glTF viewers' lat-long placement (image centre +X, +Y up): envquad (x, y, z) -> (z, y, -x)",
            "lux_per_unit": opts.lux_per_unit,
            "intensity": "intensity = lux_per_unit * max(B), color = B / max(B); B = rule weight, map units x sr",
        },
    });
    s.push_str("{\n\"asset\": ");
    s.json(&asset);
    s.push_str(",\n\"extensionsUsed\": [\"KHR_lights_punctual\"],\n\"extensions\": {\"KHR_lights_punctual\": {\"lights\": [\n");
    for (i, l) in sel.lights.iter().enumerate() {
        let d = frame.to_tool(l.direction);
        let (c, strength) = l.colour_strength();
        s.json(&json!({
            "type": "directional",
            "name": format!("envquad_{i:04}"),
            "color": c,
            "intensity": strength * opts.lux_per_unit,
            "extras": { "rule": l.rule, "light": l.index, "weight_rgb": l.weight_rgb, "direction_to_light": d.to_array() },
        }));
        s.push_str(if i + 1 < n { ",\n" } else { "\n" });
    }
    s.push_str("]}},\n\"scene\": 0,\n\"scenes\": [{\"name\": \"envquad lights\", \"nodes\": [0]}],\n\"nodes\": [\n{\"name\": \"envquad lights\", \"children\": [");
    for i in 1..=n {
        s.push_str(&i.to_string());
        if i < n {
            s.push(',');
        }
    }
    s.push_str("]}");
    for (i, l) in sel.lights.iter().enumerate() {
        let d = frame.to_tool(l.direction);
        s.push_str(",\n");
        s.json(&json!({
            "name": format!("envquad_{i:04}"),
            "rotation": quat_from_z_to(d),
            "extensions": { "KHR_lights_punctual": { "light": i } },
        }));
    }
    s.push_str("\n]\n}\n");
}
