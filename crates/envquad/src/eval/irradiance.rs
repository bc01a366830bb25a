//! Unshadowed irradiance `E(n) = ∫ L max(0, n·ω) dω`, exactly as the sum over every pixel
//! (centre direction, exact solid angle) — in O(horizon pixels) per normal, not O(pixels).
//!
//! The moment pyramid ([`PixelField`]) carries each node's `Σ w` and `Σ w d` (`w` the
//! pixel's `‖L‖ dω`) and a cap bounding its pixel directions. A node whose cap lies wholly
//! above the horizon of `n` contributes `n · Σ w d`; wholly below, nothing; only nodes the
//! horizon great circle crosses are opened, down to single pixels. The result is the
//! per-pixel sum up to rounding (tested against the brute-force sum).

use crate::construct::PixelField;
use crate::sphere::Vec3;

/// `Σ_p w_p max(0, n·d_p)` over every pixel of `field` (in `field`'s norm).
pub fn exact_irradiance(field: &PixelField, n: Vec3) -> f64 {
    let mut sum = 0.0;
    let mut stack: Vec<u32> = vec![0];
    while let Some(k) = stack.pop() {
        let node = &field.nodes[k as usize];
        if !node.valid {
            continue;
        }
        let c = n.dot(node.center);
        // The cap's angular radius r: wholly above the horizon when angle(n, centre) + r ≤ π/2.
        if node.cos_r >= 0.0 && c >= node.sin_r {
            sum += n.dot(field.moments[k as usize].mass_dir);
            continue;
        }
        if node.cos_r >= 0.0 && c <= -node.sin_r {
            continue;
        }
        if node.child_count == 0 {
            let norm = field.norm();
            field.for_each_pixel(node, |d, sr, rgb| {
                let cos = n.dot(d);
                if cos > 0.0 {
                    sum += norm.of_pixel(rgb, sr) * cos;
                }
            });
        } else {
            stack.extend(node.first_child..node.first_child + node.child_count as u32);
        }
    }
    sum
}

/// `Σ_i ‖B_i‖ max(0, n·ω_i)`: the irradiance a rule's lights give an unshadowed surface
/// (Eq. 2 with V = 1), from `(direction, ‖B_i‖)` pairs.
pub fn rule_irradiance(lights: &[(Vec3, f64)], n: Vec3) -> f64 {
    lights.iter().map(|&(d, b)| b * n.dot(d).max(0.0)).sum()
}
