//! The balanced method on a sun map converges: after the sun and the pixels heavier than
//! the equal share are separated, every power cell's ‖B‖ is within 10% of
//! max(remaining energy / remaining lights, heaviest remaining pixel) at N = 32 (within 40%
//! at N = 256, where the sun holds too many shares to be one light and its pixels heavier
//! than the share become cells of their own: the cells of the heavy halo pixels beside them;
//! issue 24's 1.1 is not met there, docs/results/balanced.md), Σ B = ∫ L dω, and
//! the relaxation stops on its own criterion (sites within θ_T, every cell matched) well
//! before the round cap — asserted from the build's stats, never from time.

mod common;

use envquad::construct::{build, BuildParams, Method};

/// Rounds the relaxation may take on rooitou_park_1k (the cap is `max_iterations` = 200).
const MAX_ROUNDS: u64 = 60;

fn converges_on_rooitou(n: usize, emitters: u64, max_ratio: f64) {
    let Some(map) = common::load_hdri("rooitou_park_1k.hdr") else { return };
    let out = build(&map, &BuildParams { method: Method::Balanced, n, ..Default::default() }, None).unwrap();
    let s = &out.rules.stats;
    let t = map.total_rgb();
    let sum = out.rules.rules[0].total_rgb();
    for c in 0..3 {
        assert!((sum[c] - t[c]).abs() <= 1e-10 * t[c], "N = {n}: Σ B {sum:?} vs ∫ L dω {t:?}");
    }
    assert_eq!(s["emitters"].as_u64(), Some(emitters), "N = {n}: emitters (the sun is one at N = 32)");
    let ratio = s["power_max_weight_ratio"].as_f64().unwrap();
    assert!(ratio <= max_ratio, "N = {n}: power cells' max weight ratio {ratio}");
    assert_eq!(s["power_empty_cells"].as_u64(), Some(0), "N = {n}: empty power cells");
    let rounds = s["lloyd_rounds"].as_u64().unwrap();
    assert!(rounds <= MAX_ROUNDS, "N = {n}: {rounds} Lloyd rounds");
}

#[test]
fn balanced_converges_on_a_sun_map_at_32_lights() {
    converges_on_rooitou(32, 1, 1.1);
}

#[test]
fn balanced_converges_on_a_sun_map_at_256_lights() {
    converges_on_rooitou(256, 0, 1.4);
}
