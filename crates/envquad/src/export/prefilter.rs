//! GGX prefiltering of a cube map for image-based specular light: the "prefiltered
//! environment map" of the split-sum approximation (Karis, "Real Shading in Unreal Engine 4",
//! SIGGRAPH 2013 course notes, §"Image based lighting"), computed as the exact convolution
//! over the source texels rather than by importance sampling.
//!
//! With Karis's assumption `n = v = r` (the texel's direction), importance sampling the GGX
//! half vector and weighting each sample by `n·l` estimates
//! `P(r) = ∫ L(l) D(h) max(r·l, 0) dω_l / ∫ D(h) max(r·l, 0) dω_l`, `h = (r + l)/|r + l|`
//! (the sample density of `l` is `D(h) (n·h) / (4 v·h) = D(h)/4` when `n = v`). This module
//! sums that integral over every source texel, each with its exact solid angle, so there is
//! no sampling noise and nothing to tune. `D` is the GGX / Trowbridge–Reitz distribution
//! `D = α² / (π ((n·h)² (α² − 1) + 1)²)` (Walter et al. 2007, Eq. 33), with
//! `(n·h)² = (1 + r·l)/2`; its constant factor cancels.
//!
//! Roughness per mip follows Babylon.js, whose glTF loader reads `EXT_lights_image_based`:
//! the loader sets `lodGenerationScale = (N − 1)/log₂ S` for `N` mips of size `S`
//! (@babylonjs/loaders glTF/2.0/Extensions/EXT_lights_image_based.ts) and the PBR shader picks
//! `lod = log₂(S α) · lodGenerationScale` (@babylonjs/core Shaders/ShadersInclude/pbrIBLFunctions
//! `getLodFromAlphaG`), so mip `i` holds GGX `α_i = S^(i/(N−1) − 1)` — the α Babylon's own
//! prefilter uses per level (`HDRFiltering`: `2^(lod/lodGenerationScale)/S`). Babylon's α is
//! the square of its perceptual roughness, so mip `N − 1` is roughness 1.

use super::cube::{texel_direction, texel_solid_angle, Cube};
use rayon::prelude::*;

/// GGX `α` of mip `i` of `levels` mips whose mip 0 is `size` texels wide (module doc).
pub fn mip_alpha(i: usize, levels: usize, size: usize) -> f64 {
    if levels <= 1 {
        return 1.0;
    }
    (size as f64).powf(i as f64 / (levels - 1) as f64 - 1.0)
}

/// The GGX kernel up to a constant: `D(h) max(r·l, 0)` for `cos_rl = r·l`.
#[inline]
pub fn kernel(cos_rl: f64, alpha: f64) -> f64 {
    if cos_rl <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let nh2 = 0.5 * (1.0 + cos_rl);
    let t = nh2 * (a2 - 1.0) + 1.0;
    a2 / (t * t) * cos_rl
}

/// `src` convolved with the GGX lobe of `alpha` (module doc), at `src`'s own size: every
/// output texel sums over every source texel (`O(texels²)`, texels in parallel).
pub fn prefilter(src: &Cube, alpha: f64) -> Cube {
    let n = src.size;
    let texels: Vec<([f64; 3], [f64; 3], f64)> = (0..6)
        .flat_map(|f| (0..n * n).map(move |i| (f, i % n, i / n)))
        .map(|(f, x, y)| (texel_direction(f, x, y, n).to_array(), src.faces[f][y * n + x], texel_solid_angle(x, y, n)))
        .collect();
    let out: Vec<[f64; 3]> = (0..6 * n * n)
        .into_par_iter()
        .map(|k| {
            let (f, i) = (k / (n * n), k % (n * n));
            let r = texel_direction(f, i % n, i / n, n).to_array();
            let mut sum = [0.0; 3];
            let mut wsum = 0.0;
            for (d, l, sa) in &texels {
                let c = r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
                let w = kernel(c, alpha) * sa;
                if w > 0.0 {
                    sum[0] += w * l[0];
                    sum[1] += w * l[1];
                    sum[2] += w * l[2];
                    wsum += w;
                }
            }
            sum.map(|s| s / wsum)
        })
        .collect();
    let face = |f: usize| out[f * n * n..(f + 1) * n * n].to_vec();
    Cube { size: n, faces: [face(0), face(1), face(2), face(3), face(4), face(5)] }
}

/// The mip chain of `base` (mip 0, `size` S) for `levels` mips: mip 0 is `base` itself (its
/// `α₀ = 1/S` lobe is narrower than a texel), mip `i ≥ 1` the box-downsampled cube of size
/// `S/2^i` prefiltered with `α_i` at that size. `base.size` must be divisible by `2^(levels−1)`.
pub fn mip_chain(base: &Cube, levels: usize) -> Vec<Cube> {
    let mut out = vec![base.clone()];
    let mut level = base.clone();
    for i in 1..levels {
        level = level.downsampled();
        out.push(prefilter(&level, mip_alpha(i, levels, base.size)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sphere::{spherical_fibonacci, Vec3};

    fn radiance(d: Vec3) -> [f64; 3] {
        let a = Vec3::new(0.3, 0.8, -0.52).normalized();
        let b = Vec3::new(-0.7, -0.1, 0.7).normalized();
        [(4.0 * (d.dot(a) - 1.0)).exp() * 5.0 + 0.2, (12.0 * (d.dot(b) - 1.0)).exp() * 3.0 + 0.1 * (1.0 + d.y), 0.5 + 0.4 * d.x * d.z]
    }

    /// The brute-force oracle: the same integral over 200 000 Fibonacci directions of the
    /// continuous radiance (not of the cube's texels).
    fn oracle(r: Vec3, alpha: f64) -> [f64; 3] {
        let mut sum = [0.0; 3];
        let mut wsum = 0.0;
        for l in spherical_fibonacci(200_000) {
            let w = kernel(r.dot(l), alpha);
            let v = radiance(l);
            for c in 0..3 {
                sum[c] += w * v[c];
            }
            wsum += w;
        }
        sum.map(|s| s / wsum)
    }

    /// The cube prefilter (radiance sampled at texel centres, a 16² cube: one texel 5.6°)
    /// against the oracle at 24 texels (4 on every face, corners included), for the roughness
    /// of each mip of a 64² chain of 3 mips (α = 1/8 and 1) and α = 0.3: worst relative
    /// errors measured 2.9e-3, 2.7e-3 and 2.2e-3 (the texel quadrature of a lobe 2.5 texels
    /// wide at α = 1/8, of the cosine's clamp at α = 1); tolerances 6e-3, 5e-3, 4e-3.
    #[test]
    fn prefilter_matches_a_brute_force_oracle() {
        let cube = Cube::from_fn(16, radiance);
        for (alpha, tol) in [(mip_alpha(1, 3, 64), 0.006), (0.3, 0.005), (mip_alpha(2, 3, 64), 0.004)] {
            let p = prefilter(&cube, alpha);
            let mut worst: f64 = 0.0;
            for f in 0..6 {
                for (x, y) in [(0, 0), (3, 7), (8, 8), (15, 2)] {
                    let got = p.faces[f][y * 16 + x];
                    let want = oracle(texel_direction(f, x, y, 16), alpha);
                    for c in 0..3 {
                        worst = worst.max((got[c] - want[c]).abs() / want[c]);
                    }
                }
            }
            eprintln!("alpha {alpha}: worst relative error {worst:.2e}");
            assert!(worst < tol, "alpha {alpha}: worst relative error {worst}");
        }
    }

    /// A constant stays constant, and the lobe's mips follow Babylon's α: 1/S at mip 0, 1 at the last.
    #[test]
    fn constants_and_alphas() {
        let p = prefilter(&Cube::from_fn(8, |_| [2.0, 3.0, 4.0]), 0.4);
        for v in p.faces.iter().flatten() {
            for (c, want) in v.iter().zip([2.0, 3.0, 4.0]) {
                assert!((c - want).abs() < 1e-12);
            }
        }
        assert!((mip_alpha(0, 3, 64) - 1.0 / 64.0).abs() < 1e-15);
        assert!((mip_alpha(1, 3, 64) - 0.125).abs() < 1e-15);
        assert!((mip_alpha(2, 3, 64) - 1.0).abs() < 1e-15);
    }
}
