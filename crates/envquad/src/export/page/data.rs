//! The page's data (`data.js`): the lights, the residual's SH, the display settings, in both
//! envquad's canonical frame and three.js's ([`crate::export::frame::THREEJS`]).
//!
//! Everything the page shows comes from here; `view.js` only rearranges it (the first `k`
//! lights as shadowed `DirectionalLight`s, the rest folded into the `LightProbe`, module doc
//! of [`super`]).

use crate::envmap::EnvMap;
use crate::export::frame::THREEJS;
use crate::export::Selection;
use crate::image::luminance_f64;
use crate::rule::Residual;
use crate::sphere::uv_from_direction;
use crate::sphere::sh2::{self, Sh2Rgb, IRRADIANCE_WINDOW};
use crate::sphere::Vec3;
use serde_json::{json, Value};

/// Albedo of the ground plane and of the mesh (grey Lambertian `MeshLambertMaterial`s).
pub const ALBEDO: f64 = 0.5;

/// The linear display value an unshadowed ground point gets under the whole map:
/// `exposure = DISPLAY_GROUND / (ALBEDO · Y(E_up) / π)`, fixed for every `k` (with
/// `Y(∫ L dω)/4` for `Y(E_up)` where that is over 20 times `Y(E_up)`).
pub const DISPLAY_GROUND: f64 = 0.3;

/// The most shadowed lights the page offers (the slider's top; the rest stay in the probe).
pub const MAX_SHADOWED: usize = 16;

/// The lights of `sel` in the order the page takes them: heaviest luminance first (ties in
/// rule order). The page's `k` lights are the first `k` of this order.
pub fn page_order(sel: &Selection) -> Vec<usize> {
    let mut order: Vec<usize> = (0..sel.lights.len()).collect();
    order.sort_by(|&a, &b| luminance_f64(sel.lights[b].weight_rgb).total_cmp(&luminance_f64(sel.lights[a].weight_rgb)));
    order
}

/// The irradiance of the whole rule at unit normal `n` (canonical frame): every light a delta,
/// `Σ B_i max(0, ω_i·n)`, plus the residual's windowed SH irradiance.
pub fn irradiance_all_lights(sel: &Selection, n: Vec3) -> [f64; 3] {
    let mut e = sel.residual.as_ref().map_or([0.0; 3], |r| sh2::irradiance(&r.sh2_rgb, r.window, n));
    for l in &sel.lights {
        let c = l.direction.dot(n).max(0.0);
        for k in 0..3 {
            e[k] += l.weight_rgb[k] * c;
        }
    }
    e
}

fn sh_json(c: &Sh2Rgb) -> Value {
    json!(c.iter().map(|v| v.to_vec()).collect::<Vec<_>>())
}

/// The JSON object `data.js` assigns to `globalThis.envquadViewData`.
///
/// `map_png`: the tone-mapped map's file name, its size and exposure in stops.
pub fn view_data(map: &EnvMap, sel: &Selection, rule_label: &str, map_png: (&str, usize, usize, f32), generator: &str) -> Value {
    let order = page_order(sel);
    let total_y = luminance_f64(sel.total_rgb);
    let lights: Vec<Value> = order
        .iter()
        .map(|&i| {
            let l = &sel.lights[i];
            let (u, v) = uv_from_direction(l.direction);
            json!({
                "rule": l.rule, "index": l.index,
                "direction_canonical": l.direction.to_array(),
                "direction_threejs": THREEJS.to_tool(l.direction).to_array(),
                "weight_rgb": l.weight_rgb,
                "share": if total_y > 0.0 { luminance_f64(l.weight_rgb) / total_y } else { 0.0 },
                "u": u, "v": v,
            })
        })
        .collect();
    let none = Residual::new(crate::rule::ResidualKind::None, [0.0; 3], [[0.0; 3]; sh2::SH2_COUNT], None);
    let r = sel.residual.as_ref().unwrap_or(&none);
    let sh_three = sh2::rotated(&r.windowed_sh2(), &THREEJS.tool_from_canonical);
    let e_up = irradiance_all_lights(sel, Vec3::Y);
    // A map that barely lights the ground (lit from below) is exposed for the mean irradiance
    // over all orientations, ∫ L dω / 4, instead.
    let quarter = luminance_f64(sel.total_rgb) / 4.0;
    let e_ref = if luminance_f64(e_up) >= 0.05 * quarter { luminance_f64(e_up) } else { quarter };
    let exposure = DISPLAY_GROUND / (ALBEDO * e_ref / std::f64::consts::PI).max(f64::MIN_POSITIVE);
    let k_max = sel.lights.len().min(MAX_SHADOWED);
    json!({
        "generator": generator,
        "map": { "file": map.source.file, "width": map.width(), "height": map.height(), "image": map_png.0, "image_width": map_png.1, "image_height": map_png.2, "image_exposure_stops": map_png.3 },
        "rule": rule_label,
        "frame": "three.js world (+Y up, equirectUv: image centre +X): envquad (x, y, z) -> (z, y, -x)",
        "total_rgb": sel.total_rgb,
        "lights": lights,
        "residual": {
            "kind": if sel.residual.is_some() { r.kind.name() } else { "absent" },
            "total_rgb": r.total_rgb,
            "window": if sel.residual.is_some() { r.window } else { IRRADIANCE_WINDOW },
            "sh2_canonical": sh_json(&r.sh2_rgb),
            "sh2_threejs_windowed": sh_json(&sh_three),
        },
        "k_max": k_max,
        "k_default": k_max.min(4),
        "display": {
            "tone_mapping": "linear", "exposure": exposure, "albedo": ALBEDO, "display_ground": DISPLAY_GROUND,
            "irradiance_up_rgb": e_up,
        },
    })
}
