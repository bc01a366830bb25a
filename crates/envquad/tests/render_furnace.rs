//! White furnace: a constant map L over an open plane of albedo ρ gives ρ L everywhere.

#[path = "render_helpers.rs"]
mod helpers;

use envquad::construct::{build, BuildParams, Method};
use envquad::render::{Background, QuadratureLighting, RenderSettings, RqmcLighting, RqmcSampling};
use helpers::*;

const RHO: f64 = 0.5;
const L: f32 = 2.0;

fn settings(spp: usize) -> RenderSettings {
    RenderSettings { spp, seed: 3, background: Background::None, ..Default::default() }
}

#[test]
fn rqmc_cosine_is_exact_and_env_sampling_converges() {
    let map = constant_map(64, L);
    let scene = top_down_scene(vec![], RHO, 2.0, 60.0, 16, 16);
    let want = RHO * L as f64;
    // Cosine sampling of a constant map: every sample is ρ L exactly.
    let cos = RqmcLighting::new(&map, RqmcSampling::Cosine, 16, 1).unwrap();
    let out = render_with(&scene, &cos, &map, &settings(2));
    for p in &out.image.data {
        assert!((p[0] as f64 - want).abs() < 1e-5, "cosine: {p:?} vs {want}");
    }
    assert_eq!(out.stats.shadow_rays_culled, 0, "cosine samples never lie below the horizon");
    // Env sampling is uniform over the sphere here: half the samples are culled, the mean
    // converges to ρ L.
    let env = RqmcLighting::new(&map, RqmcSampling::Env, 32, 1).unwrap();
    let out = render_with(&scene, &env, &map, &settings(4));
    let mean = mean_red(&out.image);
    assert!((mean - want).abs() < 0.005 * want, "env: mean {mean} vs {want}");
    for p in &out.image.data {
        assert!((p[0] as f64 - want).abs() < 0.08 * want, "env pixel {p:?} vs {want}");
    }
    let f = out.stats.culled_fraction();
    assert!((f - 0.5).abs() < 0.03, "culled fraction {f}");
}

#[test]
fn quadrature_error_shrinks_as_n_grows() {
    let map = constant_map(64, L);
    let scene = top_down_scene(vec![], RHO, 2.0, 60.0, 8, 8);
    let want = RHO * L as f64;
    let mut errs = Vec::new();
    for n in [4usize, 16, 64, 256] {
        let rules = build(&map, &BuildParams { method: Method::Incremental, n, ..Default::default() }, None).unwrap().rules;
        let q = QuadratureLighting::single(&rules.rules[0]);
        let out = render_with(&scene, &q, &map, &settings(1));
        // Every pixel sees the same normal and no occluder: one value.
        let v = out.image.data[0][0] as f64;
        assert!(out.image.data.iter().all(|p| (p[0] as f64 - v).abs() < 1e-5 * v.max(1.0)));
        errs.push(((v - want) / want).abs());
    }
    eprintln!("relative furnace error for N = 4, 16, 64, 256: {errs:?}");
    assert!(errs[3] < errs[0], "{errs:?}");
    assert!(errs[2] < errs[0] && errs[3] <= errs[1] + 1e-3, "{errs:?}");
    assert!(errs[3] < 0.02, "N = 256 should be within 2%: {errs:?}");
}
