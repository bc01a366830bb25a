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
/// output texel sums over every source texel that can reach it (`O(texels²)`, texels in
/// parallel). The source is held as arrays a face row long, each row with the cone that
/// bounds its texels' directions: a row wholly below the output texel's horizon
/// (`r · l ≤ 0` for all its texels, where the kernel is 0) is skipped, about half of them.
/// Within a row the kernel is evaluated and summed in f32, [`LANES`] lanes at a time, so
/// that the compiler uses vector instructions; each row's sums are added in f64. The f32
/// rounding (about 1e-6 relative, tested against the plain f64 loop) is far below what the
/// 8-bit RGBD images keep (about 1 %).
pub fn prefilter(src: &Cube, alpha: f64) -> Cube {
    let n = src.size;
    let rows = source_rows(src);
    let a2 = (alpha * alpha) as f32;
    let out: Vec<[f64; 3]> = (0..6 * n * n)
        .into_par_iter()
        .map(|k| {
            let (f, i) = (k / (n * n), k % (n * n));
            let r = texel_direction(f, i % n, i / n, n);
            let r32 = [r.x as f32, r.y as f32, r.z as f32];
            let mut sum = [0.0f64; 4];
            for row in &rows {
                if r.dot(row.centre) <= -row.sin_radius {
                    continue;
                }
                let s = row.sums(r32, a2);
                for c in 0..4 {
                    sum[c] += s[c];
                }
            }
            [sum[0] / sum[3], sum[1] / sum[3], sum[2] / sum[3]]
        })
        .collect();
    let face = |f: usize| out[f * n * n..(f + 1) * n * n].to_vec();
    Cube { size: n, faces: [face(0), face(1), face(2), face(3), face(4), face(5)] }
}

/// Lanes of [`prefilter`]'s sums within a row.
const LANES: usize = 8;

/// One face row of a source cube, structure of arrays, f32 (padded to [`LANES`] with texels
/// of zero solid angle), and the cone around `centre` of half-angle `asin(sin_radius)` that
/// holds its texels' directions.
struct SourceRow {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    /// Solid angle, sr.
    sa: Vec<f32>,
    /// Radiance, per channel.
    e: [Vec<f32>; 3],
    centre: crate::sphere::Vec3,
    /// `sin` of the cone's half-angle plus a margin (above 1 when the half-angle reaches 90°).
    sin_radius: f64,
}

impl SourceRow {
    /// The row's `Σ w L` per channel and `Σ w`, `w = D(h) max(r·l, 0) dω` ([`kernel`] × the
    /// texel's solid angle, without its branch: 0 below the horizon).
    #[inline]
    fn sums(&self, r: [f32; 3], a2: f32) -> [f64; 4] {
        let mut acc = [[0.0f32; LANES]; 4];
        for o in (0..self.x.len()).step_by(LANES) {
            let (x, y, z, sa) = (&self.x[o..o + LANES], &self.y[o..o + LANES], &self.z[o..o + LANES], &self.sa[o..o + LANES]);
            let (e0, e1, e2) = (&self.e[0][o..o + LANES], &self.e[1][o..o + LANES], &self.e[2][o..o + LANES]);
            for j in 0..LANES {
                let cos_rl = r[0] * x[j] + r[1] * y[j] + r[2] * z[j];
                let t = 0.5 * (1.0 + cos_rl) * (a2 - 1.0) + 1.0;
                let w = a2 / (t * t) * cos_rl.max(0.0) * sa[j];
                acc[0][j] += w * e0[j];
                acc[1][j] += w * e1[j];
                acc[2][j] += w * e2[j];
                acc[3][j] += w;
            }
        }
        acc.map(|a| a.iter().map(|&v| v as f64).sum())
    }
}

/// The rows of `src` as [`SourceRow`]s.
fn source_rows(src: &Cube) -> Vec<SourceRow> {
    let n = src.size;
    let padded = n.div_ceil(LANES) * LANES;
    let mut rows = Vec::with_capacity(6 * n);
    for f in 0..6 {
        for y in 0..n {
            let dirs: Vec<crate::sphere::Vec3> = (0..n).map(|x| texel_direction(f, x, y, n)).collect();
            // The cone: the texel centres are within acos(min_cos) of `centre`; a margin for
            // rounding; no cone (never skipped) when it reaches 90°.
            let sum = dirs.iter().fold(crate::sphere::Vec3::ZERO, |s, &d| s + d);
            let (centre, sin_radius) = match sum.try_normalized() {
                Some(centre) => {
                    let min_cos = dirs.iter().map(|&d| centre.dot(d)).fold(1.0, f64::min);
                    (centre, if min_cos > 0.0 { (1.0 - min_cos * min_cos).max(0.0).sqrt() + 1e-9 } else { 1.0 + 1e-9 })
                }
                None => (crate::sphere::Vec3::ZERO, 1.0 + 1e-9),
            };
            let mut row = SourceRow { x: vec![0.0; padded], y: vec![0.0; padded], z: vec![0.0; padded], sa: vec![0.0; padded], e: [vec![0.0; padded], vec![0.0; padded], vec![0.0; padded]], centre, sin_radius };
            for (x, d) in dirs.iter().enumerate() {
                let l = src.faces[f][y * n + x];
                (row.x[x], row.y[x], row.z[x], row.sa[x]) = (d.x as f32, d.y as f32, d.z as f32, texel_solid_angle(x, y, n) as f32);
                for c in 0..3 {
                    row.e[c][x] = l[c] as f32;
                }
            }
            rows.push(row);
        }
    }
    rows
}

/// The GGX lobe's Funk–Hecke factors for the bands `l = 0, 1, 2`: `g_l = λ_l / λ_0` with
/// `λ_l = 2π ∫ K(t) P_l(t) dt` over `t = r · l ∈ [0, 1]` (`K` = [`kernel`], `P_l` the
/// Legendre polynomials). The prefilter of a function of bands ≤ 2 with coefficients `c_i`
/// is exactly `Σ g_l c_i Y_i`: the convolution with a kernel of `r · l` scales each band
/// (Funk–Hecke), and the normalization `∫ K` is `λ_0`. The integrals are done with
/// 16-point Gauss–Legendre rules on intervals of `u = 1 − t` that double from `α²/4` (the
/// lobe is `α²` wide in `u`) to 1, where the rational kernel is smooth: exact to rounding.
/// `g = (1, 2/3, 1/4)` at `α = 1` (the cosine lobe), and → 1 as `α → 0`.
pub fn sh_band_factors(alpha: f64) -> [f64; 3] {
    let rule = crate::envmap::disc::gauss_legendre_01(16);
    let mut edges = vec![0.0];
    let mut e = (alpha * alpha / 4.0).min(0.25);
    while e < 1.0 {
        edges.push(e);
        e *= 2.0;
    }
    edges.push(1.0);
    let mut m = [0.0f64; 3];
    for span in edges.windows(2) {
        let (u0, u1) = (span[0], span[1]);
        for &(x, w) in &rule {
            let t = 1.0 - (u0 + (u1 - u0) * x);
            let k = kernel(t, alpha) * w * (u1 - u0);
            m[0] += k;
            m[1] += k * t;
            m[2] += k * 0.5 * (3.0 * t * t - 1.0);
        }
    }
    [1.0, m[1] / m[0], m[2] / m[0]]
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

    /// The lobe's mean `Σ K(r·l) w L / Σ K(r·l) w` over weighted points `(l, L, w)`: what
    /// every oracle here sums.
    fn lobe_mean(r: Vec3, alpha: f64, points: impl IntoIterator<Item = (Vec3, [f64; 3], f64)>) -> [f64; 3] {
        let (mut sum, mut wsum) = ([0.0; 3], 0.0);
        for (l, v, weight) in points {
            let w = kernel(r.dot(l), alpha) * weight;
            for c in 0..3 {
                sum[c] += w * v[c];
            }
            wsum += w;
        }
        sum.map(|s| s / wsum)
    }

    /// The brute-force oracle: the same integral over `n` Fibonacci directions of the
    /// continuous radiance `f` (not of the cube's texels).
    fn fibonacci_oracle(r: Vec3, alpha: f64, n: usize, f: impl Fn(Vec3) -> [f64; 3]) -> [f64; 3] {
        lobe_mean(r, alpha, spherical_fibonacci(n).into_iter().map(|l| (l, f(l), 1.0)))
    }

    fn oracle(r: Vec3, alpha: f64) -> [f64; 3] {
        fibonacci_oracle(r, alpha, 200_000, radiance)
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

    /// The plain loop over every source texel: the oracle of [`prefilter`]'s rows, lanes and
    /// horizon test.
    fn prefilter_plain(src: &Cube, alpha: f64) -> Cube {
        let n = src.size;
        let texels: Vec<(Vec3, [f64; 3], f64)> = (0..6).flat_map(|f| (0..n * n).map(move |i| (f, i % n, i / n))).map(|(f, x, y)| (texel_direction(f, x, y, n), src.faces[f][y * n + x], texel_solid_angle(x, y, n))).collect();
        Cube::from_texels(n, |f, x, y| lobe_mean(texel_direction(f, x, y, n), alpha, texels.iter().copied()))
    }

    /// [`prefilter`] (rows skipped below the horizon, f32 lanes) equals the plain f64 loop
    /// to f32 rounding, sizes 4, 6 and 16, α from a texel's width to 1: worst relative
    /// difference measured 1.9e-6, asserted 1e-5.
    #[test]
    fn prefilter_equals_the_plain_loop() {
        let mut worst: f64 = 0.0;
        for n in [4, 6, 16] {
            let cube = Cube::from_fn(n, radiance);
            for alpha in [1.0 / 64.0, 0.125, 0.5, 1.0] {
                let (fast, plain) = (prefilter(&cube, alpha), prefilter_plain(&cube, alpha));
                for (a, b) in fast.faces.iter().flatten().zip(plain.faces.iter().flatten()) {
                    for c in 0..3 {
                        worst = worst.max((a[c] - b[c]).abs() / b[c].abs());
                    }
                }
            }
        }
        eprintln!("worst relative difference {worst:.1e}");
        assert!(worst < 1e-5, "{worst}");
    }

    /// The band factors: the cosine lobe's `(1, 2/3, 1/4)` at α = 1, → 1 for a narrow lobe;
    /// and `Σ g_l c_i Y_i` equals the oracle's integral of an order-2 SH function (400 000
    /// Fibonacci directions) at six texels for α = 1/8, 0.3 and 1: worst relative error
    /// measured 1.4e-7 (the oracle's own), asserted 2e-5; the texel sum of a 32² cube of the
    /// same function is off by up to 3.0e-4.
    #[test]
    fn band_factors_prefilter_sh_exactly() {
        let g = sh_band_factors(1.0);
        assert!((g[0] - 1.0).abs() < 1e-15 && (g[1] - 2.0 / 3.0).abs() < 1e-13 && (g[2] - 0.25).abs() < 1e-13, "{g:?}");
        let g = sh_band_factors(1e-3);
        assert!(g[1] > 1.0 - 1e-4 && g[2] > 1.0 - 1e-4 && g[1] < 1.0 && g[2] < 1.0, "{g:?}");
        let c: crate::sphere::sh2::Sh2Rgb = [[1.0, 0.8, 0.6], [0.3, -0.2, 0.1], [0.25, 0.2, -0.15], [-0.2, 0.1, 0.3], [0.1, 0.05, -0.1], [-0.12, 0.08, 0.02], [0.15, -0.1, 0.05], [0.05, 0.12, -0.08], [-0.1, 0.06, 0.1]];
        let f = |d: Vec3| crate::sphere::sh2::radiance(&c, d);
        let cube = Cube::from_fn(32, f);
        for alpha in [0.125, 0.3, 1.0] {
            let g = sh_band_factors(alpha);
            let texel_sum = prefilter(&cube, alpha);
            let (mut worst_sh, mut worst_texels): (f64, f64) = (0.0, 0.0);
            for (face, x, y) in [(0, 0, 0), (1, 5, 20), (2, 16, 16), (3, 31, 2), (4, 9, 30), (5, 22, 11)] {
                let r = texel_direction(face, x, y, 32);
                let want = fibonacci_oracle(r, alpha, 400_000, f);
                let y_r = crate::sphere::sh2::basis(r);
                for k in 0..3 {
                    let got: f64 = (0..9).map(|i| g[crate::sphere::sh2::band(i)] * c[i][k] * y_r[i]).sum();
                    worst_sh = worst_sh.max((got - want[k]).abs() / want[k].abs());
                    worst_texels = worst_texels.max((texel_sum.faces[face][y * 32 + x][k] - want[k]).abs() / want[k].abs());
                }
            }
            eprintln!("alpha {alpha}: band factors {g:?}, worst relative error {worst_sh:.1e} (texel sum {worst_texels:.1e})");
            assert!(worst_sh < 2e-5, "alpha {alpha}: {worst_sh}");
        }
    }

    /// A constant stays constant, and the lobe's mips follow Babylon's α: 1/S at mip 0, 1 at the last.
    #[test]
    fn constants_and_alphas() {
        let p = prefilter(&Cube::from_fn(8, |_| [2.0, 3.0, 4.0]), 0.4);
        for v in p.faces.iter().flatten() {
            for (c, want) in v.iter().zip([2.0, 3.0, 4.0]) {
                assert!((c - want).abs() < 1e-6 * want, "{c} vs {want}");
            }
        }
        assert!((mip_alpha(0, 3, 64) - 1.0 / 64.0).abs() < 1e-15);
        assert!((mip_alpha(1, 3, 64) - 0.125).abs() < 1e-15);
        assert!((mip_alpha(2, 3, 64) - 1.0).abs() < 1e-15);
    }
}
