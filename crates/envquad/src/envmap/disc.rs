//! Exact integrals of a radial density over a rectangle clipped to the unit disc, for the
//! disc projections (angular map, mirror ball).
//!
//! For a density `f(r)` on the plane, Green's theorem turns the area integral into a
//! boundary integral: with `G(r) = ∫₀^r f(ρ) ρ dρ` and `g(s) = G(√s)/s`,
//!
//! ```text
//! ∫∫_D f(|p|) dA = ∮_{∂D} G(r) dψ = ∮_{∂D} g(|p|²) (x dy − y dx),
//! ```
//!
//! because `d(G(r) dψ) = G'(r) dr ∧ dψ = f(r) r dr ∧ dψ = f dA`, and `g(|p|²)(x dy − y dx)`
//! is the same 1-form written without the polar singularity (it is smooth at the origin
//! when `G(r) = O(r²)`), so `D` may contain the origin. For `D = rectangle ∩ unit disc`
//! the boundary is a set of straight pieces of the rectangle's edges, where
//! `x dy − y dx = (p₀ × p₁) dt` and the integrand `g` is smooth (Gauss–Legendre), plus arcs
//! of the unit circle, where `x dy − y dx = dψ` and `g = G(1)`, contributing `G(1) Δψ`.
//! For a constant density `g` is constant and the whole integral is closed form.

use std::f64::consts::PI;
use std::sync::OnceLock;

/// A radial density described by `g(s) = G(√s)/s` (see the module docs).
pub(crate) trait RadialDensity {
    /// `g(s)` for `s = r² ≥ 0`.
    fn g(&self, s: f64) -> f64;
    /// `G(1)`, the arc weight.
    fn g_rim(&self) -> f64;
    /// True when `g` is constant (closed-form straight pieces).
    fn is_constant(&self) -> bool;
}

/// Gauss–Legendre nodes and weights on `[0, 1]` for `n` points, by Newton iteration on
/// the Legendre polynomial (Golub–Welsch is not needed for these small `n`).
pub(crate) fn gauss_legendre_01(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // Initial guess (Abramowitz & Stegun 22.16.6 style), then Newton.
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            // p1 = P_n(x), p0 = P_{n-1}(x)
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (1.0 - x), 0.5 * w));
    }
    out
}

/// Rules with 3, 5, 8 and 16 points, built once.
fn rules() -> &'static [Vec<(f64, f64)>; 4] {
    static RULES: OnceLock<[Vec<(f64, f64)>; 4]> = OnceLock::new();
    RULES.get_or_init(|| [gauss_legendre_01(3), gauss_legendre_01(5), gauss_legendre_01(8), gauss_legendre_01(16)])
}

/// `∫` of the 1-form `g(|p|²)(x dy − y dx)` along the straight segment `p → q`.
#[inline]
fn segment<D: RadialDensity>(d: &D, p: (f64, f64), q: (f64, f64)) -> f64 {
    let cross = p.0 * q.1 - p.1 * q.0;
    if cross == 0.0 {
        return 0.0;
    }
    if d.is_constant() {
        return cross * d.g(0.0);
    }
    let (ex, ey) = (q.0 - p.0, q.1 - p.1);
    let len = (ex * ex + ey * ey).sqrt();
    // g is analytic in the position (an entire function of r² for the angular map), so
    // Gauss–Legendre converges geometrically in the segment length. With these point counts
    // Σ Ω = 4π to ~1e-13 relative at every map size tested (3 points at length 0.02, a
    // 101-pixel map, still left 8e-9; the error of n points scales as length^(2n)).
    let rule = &rules()[if len < 0.004 {
        0
    } else if len < 0.04 {
        1
    } else if len < 0.5 {
        2
    } else {
        3
    }];
    let mut s = 0.0;
    for &(t, w) in rule {
        let (x, y) = (p.0 + t * ex, p.1 + t * ey);
        s += w * d.g(x * x + y * y);
    }
    cross * s
}

/// Total angle (radians) of the part of the unit circle inside the rectangle.
fn arc_angle_inside(x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let mut cuts: Vec<f64> = Vec::with_capacity(10);
    cuts.push(0.0);
    cuts.push(2.0 * PI);
    let wrap = |a: f64| if a < 0.0 { a + 2.0 * PI } else { a };
    for xc in [x0, x1] {
        if xc.abs() < 1.0 {
            let a = xc.acos();
            cuts.push(a);
            cuts.push(wrap(-a));
        }
    }
    for yc in [y0, y1] {
        if yc.abs() < 1.0 {
            let a = yc.asin();
            cuts.push(wrap(a));
            cuts.push(PI - a);
        }
    }
    cuts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut total = 0.0;
    for w in cuts.windows(2) {
        if w[1] > w[0] {
            let m = 0.5 * (w[0] + w[1]);
            let (x, y) = (m.cos(), m.sin());
            if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
                total += w[1] - w[0];
            }
        }
    }
    total
}

/// True when the rectangle `[x0, x1] × [y0, y1]` meets the open unit disc.
#[inline]
pub(crate) fn rect_meets_disc(x0: f64, y0: f64, x1: f64, y1: f64) -> bool {
    let nx = 0.0f64.clamp(x0, x1);
    let ny = 0.0f64.clamp(y0, y1);
    nx * nx + ny * ny < 1.0
}

/// `∫∫ f dA` over `[x0, x1] × [y0, y1] ∩ {|p| ≤ 1}` (x0 ≤ x1, y0 ≤ y1), exact up to the
/// Gauss–Legendre error of the straight pieces (none for a constant density).
pub(crate) fn rect_disc_integral<D: RadialDensity>(d: &D, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    if !rect_meets_disc(x0, y0, x1, y1) {
        return 0.0;
    }
    // Counter-clockwise corners.
    let c = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let inside = |p: (f64, f64)| p.0 * p.0 + p.1 * p.1 <= 1.0;
    if c.iter().all(|&p| inside(p)) {
        return (0..4).map(|i| segment(d, c[i], c[(i + 1) % 4])).sum();
    }
    // Clip each edge to the disc from the same half-chord `√(1 − c²)` of its line that
    // `arc_angle_inside` cuts the circle at, so segments and arcs always join up — solving
    // the quadratic per edge instead leaves √(rounding) slivers at tangent edges (a
    // 2.5e-8 error on a pixel of a 101² map touching the rim at one point).
    let half_chord = |c: f64| if c.abs() < 1.0 { Some(((1.0 - c) * (1.0 + c)).sqrt()) } else { None };
    let mut total = 0.0;
    if let Some(s) = half_chord(y0) {
        let (lo, hi) = (x0.max(-s), x1.min(s));
        if hi > lo {
            total += segment(d, (lo, y0), (hi, y0)); // bottom, left to right
        }
    }
    if let Some(s) = half_chord(x1) {
        let (lo, hi) = (y0.max(-s), y1.min(s));
        if hi > lo {
            total += segment(d, (x1, lo), (x1, hi)); // right, upwards
        }
    }
    if let Some(s) = half_chord(y1) {
        let (lo, hi) = (x0.max(-s), x1.min(s));
        if hi > lo {
            total += segment(d, (hi, y1), (lo, y1)); // top, right to left
        }
    }
    if let Some(s) = half_chord(x0) {
        let (lo, hi) = (y0.max(-s), y1.min(s));
        if hi > lo {
            total += segment(d, (x0, hi), (x0, lo)); // left, downwards
        }
    }
    total + d.g_rim() * arc_angle_inside(x0, y0, x1, y1)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Constant;
    impl RadialDensity for Constant {
        fn g(&self, _s: f64) -> f64 {
            0.5 // f = 1: G = r²/2
        }
        fn g_rim(&self) -> f64 {
            0.5
        }
        fn is_constant(&self) -> bool {
            true
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        for (k, rule) in rules().iter().enumerate() {
            let n = rule.len();
            let wsum: f64 = rule.iter().map(|p| p.1).sum();
            assert!((wsum - 1.0).abs() < 1e-14, "rule {k}");
            // exact for degree 2n-1
            let deg = 2 * n - 1;
            let s: f64 = rule.iter().map(|&(t, w)| w * t.powi(deg as i32)).sum();
            assert!((s - 1.0 / (deg as f64 + 1.0)).abs() < 1e-14, "n={n}: {s}");
        }
    }

    #[test]
    fn area_of_rect_and_disc_pieces() {
        // Whole disc.
        assert!((rect_disc_integral(&Constant, -1.0, -1.0, 1.0, 1.0) - PI).abs() < 1e-14);
        assert!((rect_disc_integral(&Constant, -2.0, -3.0, 5.0, 1.5) - PI).abs() < 1e-14);
        // Quadrant.
        assert!((rect_disc_integral(&Constant, 0.0, 0.0, 1.0, 1.0) - PI / 4.0).abs() < 1e-14);
        // Interior rectangle.
        assert!((rect_disc_integral(&Constant, -0.1, 0.2, 0.3, 0.5) - 0.12).abs() < 1e-15);
        // Outside.
        assert_eq!(rect_disc_integral(&Constant, 0.8, 0.8, 1.0, 1.0), 0.0);
        // Half-plane piece: x ∈ [0.5, 1]: segment area = acos(0.5) - 0.5·sqrt(0.75).
        let cap = (0.5f64).acos() - 0.5 * 0.75f64.sqrt();
        assert!((rect_disc_integral(&Constant, 0.5, -1.0, 1.0, 1.0) - cap).abs() < 1e-14);
        // A rectangle straddling the rim against a fine grid count.
        let (x0, y0, x1, y1) = (0.55, 0.6, 0.8, 0.85);
        let n = 2000;
        let mut hits = 0u64;
        for i in 0..n {
            for j in 0..n {
                let x = x0 + (x1 - x0) * (i as f64 + 0.5) / n as f64;
                let y = y0 + (y1 - y0) * (j as f64 + 0.5) / n as f64;
                if x * x + y * y <= 1.0 {
                    hits += 1;
                }
            }
        }
        let grid = hits as f64 / (n * n) as f64 * (x1 - x0) * (y1 - y0);
        let exact = rect_disc_integral(&Constant, x0, y0, x1, y1);
        assert!((grid - exact).abs() < 2e-5 * exact, "grid {grid} exact {exact}");
    }
}
