//! glTF 2.0: `KHR_lights_punctual` directional lights, one per node, and a budgeted rule's
//! residual as an `EXT_lights_image_based` light ([`super::gltf_ibl`]).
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

//! - Image-based light: `extensions.EXT_lights_image_based.lights[0]` (`name`, `intensity`,
//!   `rotation`, `irradianceCoefficients`, `specularImageSize`, `specularImages`: mips × 6
//!   indices into `images`), used by the scene (`scenes[0].extensions.EXT_lights_image_based.light`);
//!   each image a `data:image/png;base64,` URI, so the document stays one file, written
//!   atomically like every export.

use super::frame::quat_from_z_to;
use super::gltf_ibl::GltfIbl;
use super::text::Sink;
use super::{ExportOptions, Selection};
use base64::Engine as _;
use serde_json::json;

/// The glTF JSON text (`.gltf`, no buffers), one light and one node per line, written as it
/// is made (a 400 000-light document is never a JSON value in memory).
pub fn document(sel: &Selection, opts: &ExportOptions, s: &mut Sink) {
    document_with(sel, opts, None, s)
}

/// [`document`] plus, when `ibl` is given, the image-based light (module doc).
pub fn document_with(sel: &Selection, opts: &ExportOptions, ibl: Option<&GltfIbl>, s: &mut Sink) {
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
    s.push_str(if ibl.is_some() { ",\n\"extensionsUsed\": [\"KHR_lights_punctual\", \"EXT_lights_image_based\"]" } else { ",\n\"extensionsUsed\": [\"KHR_lights_punctual\"]" });
    s.push_str(",\n\"extensions\": {\"KHR_lights_punctual\": {\"lights\": [\n");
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
    s.push_str("]}");
    if let Some(ibl) = ibl {
        let per_mip = 6;
        let images: Vec<Vec<usize>> = (0..ibl.mips.len()).map(|m| (0..per_mip).map(|f| m * per_mip + f).collect()).collect();
        s.push_str(",\n\"EXT_lights_image_based\": {\"lights\": [");
        s.json(&json!({
            "name": "envquad residual",
            "intensity": ibl.intensity,
            "rotation": [0.0, 0.0, 0.0, 1.0],
            "irradianceCoefficients": ibl.irradiance_coefficients.to_vec(),
            "specularImageSize": ibl.size,
            "specularImages": images,
            "extras": {
                "envquad": "a budgeted rule's residual: the light the lights leave out, unshadowed",
                "specular": ibl.source,
                "ggx_alpha_per_mip": ibl.alphas,
                "scale": ibl.scale,
                "irradianceCoefficients": "irradiance E(n) / scale in Babylon.js's SphericalHarmonics basis and order (l00, l1_1, l10, l11, l2_2, l2_1, l20, l21, l22; Condon-Shortley sign on m = +-1), glTF frame: E(n) = intensity * sum e_i Y_i(n)",
                "images": "RGBD PNG (rgb^2.2 / a, Babylon's fromRGBD) of radiance / scale; faces +X, -X, +Y, -Y, +Z, -Z in the OpenGL cube map layout",
            },
        }));
        s.push_str("]}");
    }
    s.push_str("},\n\"scene\": 0,\n\"scenes\": [");
    let mut scene = json!({"name": "envquad lights", "nodes": [0]});
    if ibl.is_some() {
        scene["extensions"] = json!({"EXT_lights_image_based": {"light": 0}});
    }
    s.json(&scene);
    s.push_str("],\n\"nodes\": [\n{\"name\": \"envquad lights\", \"children\": [");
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
    s.push_str("\n]");
    if let Some(ibl) = ibl {
        const FACES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];
        s.push_str(",\n\"images\": [\n");
        for (m, faces) in ibl.mips.iter().enumerate() {
            for (f, png) in faces.iter().enumerate() {
                if m + f > 0 {
                    s.push_str(",\n");
                }
                let uri = format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png));
                s.json(&json!({ "name": format!("envquad_specular_mip{m}_{}", FACES[f]), "uri": uri }));
            }
        }
        s.push_str("\n]");
    }
    s.push_str("\n}\n");
}
