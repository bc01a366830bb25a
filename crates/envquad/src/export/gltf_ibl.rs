//! A budgeted rule's residual as a glTF `EXT_lights_image_based` light: its irradiance
//! coefficients and its GGX-prefiltered specular cube, RGBD PNGs (KhronosGroup/glTF
//! extensions/2.0/Vendor/EXT_lights_image_based/README.md).
//!
//! - **Irradiance coefficients.** The spec asks for "spherical harmonic coefficients for
//!   irradiance up to l=2 … a 9x3 array" and fixes neither basis nor scale; Babylon.js, the
//!   reference loader, reads them with `SphericalHarmonics.FromArray` (order `l00, l1_1, l10,
//!   l11, l2_2, l2_1, l20, l21, l22`, Condon–Shortley-signed basis), × `intensity`, then
//!   `convertIrradianceToLambertianRadiance` (÷ π). So they are irradiance in that basis:
//!   `e_i = s_i Â_l w_l c_i` (`s_i` = [`super::babylon::BABYLON_SH_SIGN`], `Â = (π, 2π/3, π/4)`,
//!   `w` the residual's window, `c` the residual's radiance coefficients turned into glTF's
//!   frame), so that `Σ e_i s_i Y_i(n) = E(n)` — π times the `babylon` export's harmonics.
//! - **Specular images.** `SPECULAR_SIZE`² faces, `SPECULAR_MIPS` mips (64, 32, 16: the last
//!   is roughness 1, the 16² the spec suggests), [`super::prefilter`] per mip, the faces in
//!   [`super::cube`]'s layout, each an RGBD PNG ([`super::rgbd`]). From the residual map
//!   (`--residual map`): the map's radiance averaged over each texel. From an sh2 residual
//!   (no radiance image): the windowed SH irradiance / π, `E(n)/π` — non-negative for every
//!   map by the window, the radiance a Lambertian surface reflects, i.e. the specular light of
//!   a fully rough surface, the same at every mip up to the (small) prefilter blur; an SH
//!   radiance itself goes negative behind bright regions and RGBD cannot hold it. Its mips
//!   are prefiltered exactly by scaling its bands ([`sh_mip_chain`]), a map's by the texel
//!   sum of [`super::prefilter`].
//! - **Scale.** RGBD holds values up to 255 and keeps ~1 % only above 1, so the images and
//!   coefficients are divided by `scale = max texel / 255` and `intensity` (Babylon: the
//!   texture's `level` and the SH factor) is `lux_per_unit × scale`: what renders is
//!   `lux_per_unit ×` the residual.
//! - **Frame.** glTF's, as the lights (`super::frame::GLTF`); `rotation` is the identity.

use super::cube::Cube;
use super::{frame, prefilter, rgbd, ExportOptions};
use crate::envmap::EnvMap;
use crate::rule::{Residual, ResidualKind};
use crate::sphere::sh2::{self, Sh2Rgb};
use crate::sphere::{Vec3, WorldFromEnv};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Texels along mip 0's edge.
pub const SPECULAR_SIZE: usize = 64;
/// Mips written (64², 32², 16²).
pub const SPECULAR_MIPS: usize = 3;
/// Stratified samples per texel edge when a map is averaged onto mip 0 (6 × 6 a texel: a
/// 1024 × 512 map's pixel is 0.35°, a 64² texel up to 1.4°).
const SUPERSAMPLE: usize = 6;

/// What an `EXT_lights_image_based` light is made of.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfIbl {
    /// `irradianceCoefficients`: 9 × RGB, Babylon's order and signed basis, irradiance ÷ `scale`.
    pub irradiance_coefficients: Sh2Rgb,
    /// `intensity` = lux per unit × `scale`.
    pub intensity: f64,
    /// The factor the images and coefficients are divided by (module doc).
    pub scale: f64,
    /// `specularImageSize`.
    pub size: usize,
    /// GGX α of each mip.
    pub alphas: Vec<f64>,
    /// The PNG bytes of each mip's six faces (+X, −X, +Y, −Y, +Z, −Z).
    pub mips: Vec<[Vec<u8>; 6]>,
    /// What the images hold, in words.
    pub source: String,
}

/// The residual's coefficients in Babylon's irradiance convention (module doc), glTF frame;
/// `sh` is the residual's radiance SH in envquad's canonical frame (already turned by the
/// export's rotation, as [`super::Selection::residual`] holds it).
pub fn irradiance_coefficients(sh: &Sh2Rgb, window: [f64; 3]) -> Sh2Rgb {
    let sh_gltf = sh2::rotated(sh, &frame::GLTF.tool_from_canonical);
    let mut e = super::babylon::babylon_harmonics(&sh_gltf, window);
    for c in e.iter_mut() {
        for v in c.iter_mut() {
            *v *= PI;
        }
    }
    e
}

/// The mip-0 radiance cube of `residual` in glTF's frame: the residual map's radiance (`map`,
/// read in the rule's frame, `world_from_rule` the export's rotation) or, for an sh2
/// residual, `E(n)/π` of its windowed SH (module doc). `None` for `--residual none`.
pub fn base_cube(residual: &Residual, map: Option<&EnvMap>, world_from_rule: &WorldFromEnv) -> Option<Cube> {
    match (residual.kind, map) {
        (ResidualKind::Map, Some(map)) => {
            let m = super::rotation_matrix(world_from_rule);
            // rule = Mᵀ · world (M orthogonal), world = GLTF⁻¹ · cube direction.
            Some(Cube::from_map(SPECULAR_SIZE, SUPERSAMPLE, map, |d| {
                let w = frame::GLTF.to_canonical(d);
                Vec3::new(m[0][0] * w.x + m[1][0] * w.y + m[2][0] * w.z, m[0][1] * w.x + m[1][1] * w.y + m[2][1] * w.z, m[0][2] * w.x + m[1][2] * w.y + m[2][2] * w.z)
            }))
        }
        (ResidualKind::None, _) => None,
        _ => Some(sh_cube(residual, SPECULAR_SIZE, [1.0; 3])),
    }
}

/// The mips of an sh2 residual's `E(n)/π` (module doc), each GGX-prefiltered exactly: the
/// function has bands ≤ 2 only, so its prefilter with mip `i`'s `α_i` is the same function
/// with band `l` scaled by [`prefilter::sh_band_factors`]`(α_i)[l]` (Funk–Hecke), evaluated
/// at each mip's texel centres — no texel quadrature, `O(texels)`. `None` for
/// `--residual none`.
pub fn sh_mip_chain(residual: &Residual) -> Option<Vec<Cube>> {
    if residual.kind == ResidualKind::None {
        return None;
    }
    Some(
        (0..SPECULAR_MIPS)
            .map(|i| {
                sh_cube(residual, SPECULAR_SIZE >> i, prefilter::sh_band_factors(prefilter::mip_alpha(i, SPECULAR_MIPS, SPECULAR_SIZE)))
            })
            .collect(),
    )
}

/// A `size`² cube of an sh2 residual's `E(n)/π` (module doc) in glTF's frame, band `l` of
/// its windowed SH scaled by `band_factors[l]` (all 1: the residual itself).
fn sh_cube(residual: &Residual, size: usize, band_factors: [f64; 3]) -> Cube {
    let window = [0, 1, 2].map(|l| residual.window[l] * band_factors[l]);
    Cube::from_fn(size, |d| sh2::irradiance(&residual.sh2_rgb, window, frame::GLTF.to_canonical(d)).map(|e| (e / PI).max(0.0)))
}

/// The `EXT_lights_image_based` light of `residual` (module doc): `map` is the residual map
/// for a `--residual map` rule (the caller reads it; `None` uses the SH), `world_from_rule`
/// the export's rotation. `None` for `--residual none`.
pub fn build(residual: &Residual, map: Option<&EnvMap>, world_from_rule: &WorldFromEnv, opts: &ExportOptions) -> Option<GltfIbl> {
    let from_map = residual.kind == ResidualKind::Map && map.is_some();
    let chain = if from_map { prefilter::mip_chain(&base_cube(residual, map, world_from_rule)?, SPECULAR_MIPS) } else { sh_mip_chain(residual)? };
    let max = chain.iter().map(Cube::max_value).fold(0.0, f64::max);
    let scale = if max > 0.0 && max.is_finite() { max / rgbd::RGBD_MAX } else { 1.0 };
    let mut coefficients = irradiance_coefficients(&residual.sh2_rgb, residual.window);
    for c in coefficients.iter_mut() {
        for v in c.iter_mut() {
            *v /= scale;
        }
    }
    let mips = chain
        .iter()
        .map(|c| {
            let faces: Vec<Vec<u8>> = (0..6).into_par_iter().map(|f| rgbd::face_png(&c.faces[f].iter().map(|t| t.map(|v| v / scale)).collect::<Vec<_>>(), c.size)).collect();
            faces.try_into().expect("six faces")
        })
        .collect();
    let source = if from_map { "the residual map's radiance, GGX-prefiltered per mip" } else { "the residual's windowed SH irradiance / pi (an sh2 residual has no radiance image), GGX-prefiltered per mip" };
    Some(GltfIbl {
        irradiance_coefficients: coefficients,
        intensity: opts.lux_per_unit * scale,
        scale,
        size: SPECULAR_SIZE,
        alphas: (0..SPECULAR_MIPS).map(|i| prefilter::mip_alpha(i, SPECULAR_MIPS, SPECULAR_SIZE)).collect(),
        mips,
        source: source.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sphere::spherical_fibonacci;

    /// Babylon's reading of the coefficients (signed basis, ÷ π) gives the rule's windowed
    /// irradiance / π at glTF normals that are the canonical normals under `frame::GLTF`.
    #[test]
    fn coefficients_round_trip_through_babylons_convention() {
        let c = super::super::babylon::tests::sample_sh();
        let e = irradiance_coefficients(&c, sh2::IRRADIANCE_WINDOW);
        for n in spherical_fibonacci(100) {
            let y = sh2::basis(frame::GLTF.to_tool(n));
            let want = sh2::irradiance(&c, sh2::IRRADIANCE_WINDOW, n);
            for k in 0..3 {
                let got: f64 = (0..9).map(|i| e[i][k] * super::super::babylon::BABYLON_SH_SIGN[i] * y[i]).sum();
                assert!((got - want[k]).abs() < 1e-12 * want[k].abs().max(1.0), "{n:?}");
            }
        }
    }
}
