//! Babylon.js: a `.babylon` scene that `SceneLoader` loads as it is, with one
//! `DirectionalLight` and one `ShadowGenerator` per light and — for a budgeted rule — the
//! residual as a `HemisphericLight` plus its full spherical harmonics in `metadata`.
//!
//! - Format: the JSON `.babylon` file read by `@babylonjs/core`
//!   (Loading/Plugins/babylonFileLoader.ts `loadAssetContainer`): `lights` (`Light.Parse`,
//!   `type` 1 directional, 3 hemispheric), `shadowGenerators` (`ShadowGenerator.Parse`, bound
//!   to its light by `lightId`), `metadata` (copied to `scene.metadata`), and
//!   `useRightHandedSystem: true`.
//! - Frame: right-handed, +Y up, the same as [`super::frame::THREEJS`] (and glTF's); with
//!   `useRightHandedSystem` Babylon keeps those coordinates. A directional light's
//!   `direction` is the way its light travels, `−ω`; its `position` (`ω · distance`) only
//!   places the shadow camera.
//! - Intensity: `diffuse × intensity = B` with `intensity = max(B)`, `diffuse = B / max(B)`
//!   (linear, as the PBR shader multiplies them: pbrDirectLightingFunctions
//!   `computeDiffuseLighting` = `diffuseTerm · NdotL · lightColor`, `diffuseTerm = 1/π` for
//!   Lambert), so a white Lambertian surface facing the light reflects `B / π`, as under the
//!   map as environment. `specular` = `diffuse`.
//! - Residual: a `.babylon` file carries spherical harmonics only inside an environment
//!   texture (`environmentTexture` is a file, a `.env` or a cube texture; its
//!   `sphericalPolynomial` is computed from the texture's pixels or read from the `.env`
//!   header, never from the scene JSON). So the scene holds (1) a `HemisphericLight`
//!   "envquad residual" that Babylon renders as it is, exact in bands 0 and 1 along its
//!   direction (below), and (2) `metadata.envquad.sphericalHarmonics`: 9 RGB coefficients
//!   in Babylon's `SphericalHarmonics` convention, for `SphericalPolynomial.FromHarmonics(
//!   SphericalHarmonics.FromArray(...))` to put on an environment texture (docs/EXPORTS.md).
//!   Babylon's basis (Maths/sphericalPolynomial.ts `SH3ylmBasisConstants`) has the
//!   Condon–Shortley sign: `l1_1, l11, l2_1, l21` are the negatives of three.js's, and the
//!   coefficients a texture holds are Lambertian radiance (`convertIncidentRadianceToIrradiance`
//!   then `convertIrradianceToLambertianRadiance`): `b_i = s_i Â_l w_l c_i / π`, `s_i = −1`
//!   for those four, so `Σ b_i Y_i(n) = E(n) / π`.
//! - The hemispheric light: Babylon's PBR shader gives `mix(groundColor, diffuse, ½ + ½ n·d)`
//!   (pbrDirectLightingSetupFunctions `computeHemisphericPreLightingInfo`,
//!   `computeHemisphericDiffuseLighting`: no 1/π), i.e. `a + s (n·d)` with
//!   `a = (diffuse + ground)/2`, `s = (diffuse − ground)/2`. Per channel `a_k = w₀ Y₀ c₀ₖ`
//!   (the mean of `E/π`, exact: the residual's energy), `d` the luminance-weighted band-1
//!   irradiance direction and `s_k` the channel's band-1 irradiance along `d`, capped at
//!   `a_k` so the ground colour is never negative. Band 2 and the band-1 parts across `d`
//!   are not in it.

use super::text::Sink;
use super::{ExportOptions, Selection};
use crate::image::REC709_LUMINANCE;
use crate::rule::Residual;
use crate::sphere::sh2::{self, Sh2Rgb, COSINE_LOBE, Y0};
use serde_json::json;
use std::f64::consts::PI;

/// Babylon's sign of each three.js-basis coefficient (Condon–Shortley phase on m = ±1).
pub const BABYLON_SH_SIGN: [f64; 9] = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0];

/// The residual as Babylon `SphericalHarmonics` of Lambertian radiance, `[i][channel]`, in
/// Babylon's order `l00, l1_1, l10, l11, l2_2, l2_1, l20, l21, l22`; `sh_tool` is the
/// residual's coefficients already in the scene's frame (not windowed).
pub fn babylon_harmonics(sh_tool: &Sh2Rgb, window: [f64; 3]) -> Sh2Rgb {
    let mut out = *sh_tool;
    for (i, c) in out.iter_mut().enumerate() {
        let s = BABYLON_SH_SIGN[i] * COSINE_LOBE[sh2::band(i)] * window[sh2::band(i)] / PI;
        for v in c.iter_mut() {
            *v *= s;
        }
    }
    out
}

/// `(direction toward the sky colour, sky colour, ground colour)` of the hemispheric light
/// for SH `sh_tool` (scene frame, not windowed) under `window` (module doc).
pub fn hemispheric(sh_tool: &Sh2Rgb, window: [f64; 3]) -> ([f64; 3], [f64; 3], [f64; 3]) {
    // E(n)/π = Y0 w0 c0 + (2/3) w1 Y1 (c3, c1, c2)·n + band 2.
    let y1 = sh2::basis(crate::sphere::Vec3::new(1.0, 0.0, 0.0))[3];
    let a: [f64; 3] = std::array::from_fn(|k| window[0] * Y0 * sh_tool[0][k]);
    let v: [[f64; 3]; 3] = std::array::from_fn(|k| [sh_tool[3][k], sh_tool[1][k], sh_tool[2][k]].map(|c| COSINE_LOBE[1] / PI * window[1] * y1 * c));
    let mut d = [0.0; 3];
    for (k, vk) in v.iter().enumerate() {
        for j in 0..3 {
            d[j] += REC709_LUMINANCE[k] * vk[j];
        }
    }
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let d = if n > 0.0 && n.is_finite() { d.map(|x| x / n) } else { [0.0, 1.0, 0.0] };
    let s: [f64; 3] = std::array::from_fn(|k| (v[k][0] * d[0] + v[k][1] * d[1] + v[k][2] * d[2]).clamp(-a[k].max(0.0), a[k].max(0.0)));
    (d, std::array::from_fn(|k| a[k] + s[k]), std::array::from_fn(|k| a[k] - s[k]))
}

fn residual_parts(r: &Residual) -> (Sh2Rgb, Sh2Rgb) {
    let sh_tool = sh2::rotated(&r.sh2_rgb, &super::frame::THREEJS.tool_from_canonical);
    (sh_tool, babylon_harmonics(&sh_tool, r.window))
}

/// The `.babylon` scene JSON (one light or shadow generator a line).
pub fn scene(sel: &Selection, opts: &ExportOptions, s: &mut Sink) {
    let frame = super::frame::THREEJS;
    let dist = opts.threejs_distance;
    s.push_str("{\n\"producer\": ");
    s.json(&json!({ "name": "envquad", "version": env!("CARGO_PKG_VERSION"), "exporter_version": opts.generator }));
    s.push_str(",\n\"useRightHandedSystem\": true, \"autoClear\": true, \"clearColor\": [0, 0, 0], \"ambientColor\": [0, 0, 0], \"gravity\": [0, -9.81, 0],\n\"metadata\": ");
    let mut meta = json!({ "description": sel.describe(), "frame": "right-handed, +Y up (useRightHandedSystem): the three.js / glTF frame, envquad (x, y, z) -> (z, y, -x)", "total_rgb": sel.total_rgb });
    if let Some(r) = &sel.residual {
        let (_, bab) = residual_parts(r);
        meta["residual"] = json!({ "kind": r.kind.name(), "total_rgb": r.total_rgb, "window": r.window });
        meta["sphericalHarmonics"] = json!(bab.to_vec());
        meta["sphericalHarmonicsNote"] = json!("Babylon SphericalHarmonics.FromArray order l00, l1_1, l10, l11, l2_2, l2_1, l20, l21, l22; Lambertian radiance (irradiance / pi, window applied), Babylon's signed basis; SphericalPolynomial.FromHarmonics of it is an environment texture's sphericalPolynomial. It is the same light as the HemisphericLight 'envquad residual' (bands 0-1 only): use one, not both");
    }
    s.json(&json!({ "envquad": meta }));
    s.push_str(",\n\"cameras\": [], \"meshes\": [], \"materials\": [],\n\"lights\": [\n");
    for (i, l) in sel.lights.iter().enumerate() {
        let d = frame.to_tool(l.direction);
        let (colour, strength) = l.colour_strength();
        if i > 0 {
            s.push_str(",\n");
        }
        s.json(&json!({
            "name": format!("envquad_{i:04}"), "id": format!("envquad_{i:04}"), "uniqueId": 1000 + i, "type": 1,
            "direction": [-d.x, -d.y, -d.z], "position": [d.x * dist, d.y * dist, d.z * dist],
            "diffuse": colour, "specular": colour, "intensity": strength, "shadowEnabled": true,
            "metadata": { "envquad": { "rule": l.rule, "light": l.index, "weight_rgb": l.weight_rgb } },
        }));
    }
    if let Some(r) = &sel.residual {
        let (sh_tool, _) = residual_parts(r);
        let (d, sky, ground) = hemispheric(&sh_tool, r.window);
        s.push_str(",\n");
        s.json(&json!({
            "name": "envquad residual", "id": "envquad residual", "uniqueId": 999, "type": 3,
            "direction": d, "diffuse": sky, "groundColor": ground, "specular": [0, 0, 0], "intensity": 1,
            "metadata": { "envquad": { "residual": r.kind.name(), "total_rgb": r.total_rgb, "note": "bands 0 and 1 of the residual's irradiance / pi along direction; the full SH: scene metadata.envquad.sphericalHarmonics" } },
        }));
    }
    s.push_str("\n],\n\"shadowGenerators\": [\n");
    for i in 0..sel.lights.len() {
        if i > 0 {
            s.push_str(",\n");
        }
        s.json(&json!({ "lightId": format!("envquad_{i:04}"), "mapSize": 2048, "bias": 0.00005, "normalBias": 0.02, "usePercentageCloserFiltering": true, "filteringQuality": 1, "darkness": 0, "renderList": [] }));
    }
    s.push_str("\n]\n}\n");
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::sphere::{spherical_fibonacci, Vec3};

    pub(crate) fn sample_sh() -> Sh2Rgb {
        // A non-negative radiance: a constant plus two deltas, projected exactly.
        let mut c = [[0.0; 3]; 9];
        c[0] = [2.0, 3.0, 4.0];
        for (d, w) in [(Vec3::new(0.6, 0.8, 0.0), [1.0, 0.5, 0.2]), (Vec3::new(0.0, -0.6, 0.8), [0.1, 0.4, 0.9])] {
            for (i, y) in sh2::basis(d).into_iter().enumerate() {
                for k in 0..3 {
                    c[i][k] += w[k] * y;
                }
            }
        }
        c
    }

    /// Babylon's signed basis applied to the exported harmonics gives the rule's E(n)/π.
    #[test]
    fn babylon_harmonics_reconstruct_irradiance_over_pi() {
        let c = sample_sh();
        let b = babylon_harmonics(&c, sh2::IRRADIANCE_WINDOW);
        for n in spherical_fibonacci(200) {
            let y = sh2::basis(n);
            let want = sh2::irradiance(&c, sh2::IRRADIANCE_WINDOW, n);
            for k in 0..3 {
                let got: f64 = (0..9).map(|i| b[i][k] * BABYLON_SH_SIGN[i] * y[i]).sum::<f64>() * PI;
                assert!((got - want[k]).abs() < 1e-12 * want[k].abs().max(1.0), "{n:?}: {got} vs {}", want[k]);
            }
        }
    }

    /// The hemispheric light keeps the mean irradiance / π per channel, its ground colour is
    /// never negative, and it is exact for a radiance of bands 0 and 1 whose channels share
    /// one band-1 direction.
    #[test]
    fn hemispheric_light_keeps_the_mean_and_band_one() {
        let c = sample_sh();
        let (d, sky, ground) = hemispheric(&c, sh2::IRRADIANCE_WINDOW);
        for k in 0..3 {
            assert!(((sky[k] + ground[k]) / 2.0 - Y0 * c[0][k]).abs() < 1e-15, "{k}");
            assert!(ground[k] >= 0.0, "{ground:?}");
        }
        assert!((d.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
        let mut lin = [[0.0; 3]; 9];
        lin[0] = [1.0, 2.0, 3.0];
        lin[2] = [0.1, 0.2, 0.3]; // +z band 1, the same direction in every channel
        let (d, sky, ground) = hemispheric(&lin, [1.0; 3]);
        for n in spherical_fibonacci(50) {
            let t = n.x * d[0] + n.y * d[1] + n.z * d[2];
            let want = sh2::irradiance(&lin, [1.0; 3], n);
            for k in 0..3 {
                let got = ground[k] + (sky[k] - ground[k]) * (0.5 + 0.5 * t);
                assert!((got * PI - want[k]).abs() < 1e-12, "{n:?}");
            }
        }
    }
}
