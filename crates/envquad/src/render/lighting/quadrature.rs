//! Direct illumination by quadrature rules (Kollig & Keller §3, §4.1, §4.2).

use super::{DirectLighting, LightSample, ShadingPoint};
use crate::error::{Error, Result};
use crate::random::Pcg32;
use crate::rule::{Rule, RuleSet};
use crate::sphere::{Frame, Vec3};
use std::f64::consts::PI;

/// How the lights of a rule set are used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadratureMode {
    /// One rule `(ω_i, B_i)` for every evaluation: Eq. (2).
    Single,
    /// §4.1: at every evaluation, light `i`'s direction is drawn uniformly in the cone of
    /// half-angle `α_i` ([`crate::rule::Light::cone_angle_deg`]) around `ω_i`; its weight
    /// stays `B_i`. The `N` draws of one evaluation are one randomly shifted lattice (see
    /// [`QuadratureLighting::perturbed`]).
    Perturbed,
    /// §4.2: eye ray `j` of a pixel uses separate rule `j mod M` of an interleaved rule,
    /// with that rule's own weights `B_{j,i}`.
    Interleaved,
}

/// A light prepared for fast evaluation.
#[derive(Clone, Copy, Debug)]
struct Prepared {
    direction: Vec3,
    weight_rgb: [f64; 3],
    /// Frame around `direction`, for cone sampling, turned about `direction` by the light's
    /// lattice azimuth `2π Δφ_i` (see [`QuadratureLighting::perturbed`]).
    frame: Frame,
    /// `1 − cos α_i`.
    one_minus_cos_alpha: f64,
    /// The light's lattice offset `Δu_i ∈ [0, 1)` of the radial coordinate.
    radial_shift: f64,
}

/// Golden-ratio conjugate: the azimuth offsets `Δφ_i = frac(i g)` of the lattice.
const GOLDEN: f64 = 0.618_033_988_749_894_8;

/// Quadrature-rule lighting: see [`QuadratureMode`].
#[derive(Clone, Debug)]
pub struct QuadratureLighting {
    mode: QuadratureMode,
    rules: Vec<Vec<Prepared>>,
    /// The same lights as plain candidates, handed out unchanged by the single and
    /// interleaved modes.
    fixed: Vec<Vec<LightSample>>,
}

/// A uniform number in `[0, 1)` from 32 random bits.
#[inline]
fn unit_u32(x: u32) -> f64 {
    x as f64 * (1.0 / 4_294_967_296.0)
}

fn fixed(rules: &[Vec<Prepared>]) -> Vec<Vec<LightSample>> {
    rules.iter().map(|r| r.iter().map(|l| LightSample { direction: l.direction, weight_rgb: l.weight_rgb }).collect()).collect()
}

fn with_mode(mode: QuadratureMode, rules: Vec<Vec<Prepared>>) -> QuadratureLighting {
    QuadratureLighting { mode, fixed: fixed(&rules), rules }
}

fn prepare(rule: &Rule) -> Vec<Prepared> {
    let n = rule.lights.len().max(1) as f64;
    rule.lights
        .iter()
        .enumerate()
        .map(|(i, l)| {
            // Lattice point i of N: (Δu_i, Δφ_i) = ((i + ½)/N, frac(i g)), a Fibonacci-type
            // lattice of the unit square; the azimuth offset is folded into the frame.
            let f = Frame::from_normal(l.direction);
            let (sin_d, cos_d) = (2.0 * PI * (i as f64 * GOLDEN).fract()).sin_cos();
            let frame = Frame { s: f.s * cos_d + f.t * sin_d, t: f.t * cos_d - f.s * sin_d, n: f.n };
            Prepared {
                direction: l.direction,
                weight_rgb: l.weight_rgb,
                frame,
                one_minus_cos_alpha: 1.0 - l.cone_angle_deg.to_radians().clamp(0.0, PI).cos(),
                radial_shift: (i as f64 + 0.5) / n,
            }
        })
        .collect()
}

impl QuadratureLighting {
    /// A single rule, used unchanged everywhere (Eq. 2).
    pub fn single(rule: &Rule) -> Self {
        with_mode(QuadratureMode::Single, vec![prepare(rule)])
    }
    /// A randomly perturbed rule (§4.1). Every evaluation draws one uniform point `(u, v)`
    /// of the unit square and gives light `i` the point `(u + Δu_i, v + Δφ_i) mod 1` of a
    /// fixed lattice shifted by it (a Cranley–Patterson rotation): radial coordinate
    /// `1 − cos θ = frac(u + Δu_i)·(1 − cos α_i)`, azimuth `2π frac(v + Δφ_i)`. A shifted
    /// uniform variable is uniform, so each light's direction is exactly uniform in its cone
    /// at every evaluation, as §4.1 asks; the draws of different lights are coupled through
    /// the shared shift instead of independent (randomized quasi-Monte Carlo across the
    /// lights), which costs two random numbers and one sine–cosine per evaluation rather
    /// than about five random numbers and a rejection test per light (the bunny benchmark
    /// of docs/RENDER.md: 6.3 s instead of 7.1 s, at the same error).
    pub fn perturbed(rule: &Rule) -> Self {
        with_mode(QuadratureMode::Perturbed, vec![prepare(rule)])
    }
    /// The `M` separate rules of an interleaved rule (§4.2), used in turn by the eye rays of
    /// a pixel. [`Error::InvalidInput`] without any rule.
    pub fn interleaved(rules: &[Rule]) -> Result<Self> {
        if rules.is_empty() {
            return Err(Error::invalid_input("rule", "an interleaved rule needs at least one separate rule"));
        }
        Ok(with_mode(QuadratureMode::Interleaved, rules.iter().map(prepare).collect()))
    }
    /// The lighting for `mode` from a rule file's contents. [`QuadratureMode::Single`] and
    /// [`QuadratureMode::Perturbed`] use the first rule of the set (the only one of a single
    /// rule); [`QuadratureMode::Interleaved`] needs an interleaved set (`M > 1`), else an
    /// [`Error::InvalidInput`] that says so.
    pub fn from_rule_set(set: &RuleSet, mode: QuadratureMode) -> Result<Self> {
        let first = set.rules.first().ok_or_else(|| Error::invalid_input("rule", "the rule file holds no rule"))?;
        match mode {
            QuadratureMode::Single => Ok(Self::single(first)),
            QuadratureMode::Perturbed => Ok(Self::perturbed(first)),
            QuadratureMode::Interleaved => {
                if !set.is_interleaved() {
                    return Err(Error::invalid_input(
                        "rule",
                        "quad-interleaved needs an interleaved rule (M > 1 separate rules); this rule file holds a single rule (build one with `envquad build --method interleaved`)",
                    ));
                }
                Self::interleaved(&set.rules)
            }
        }
    }
    /// The mode.
    pub fn mode(&self) -> QuadratureMode {
        self.mode
    }
    /// Number of separate rules (1 unless interleaved).
    pub fn rule_count(&self) -> usize {
        self.rules.len()
    }
}

impl DirectLighting for QuadratureLighting {
    #[inline]
    fn samples<'s>(&'s self, point: &ShadingPoint, rng: &mut Pcg32, out: &'s mut Vec<LightSample>) -> &'s [LightSample] {
        match self.mode {
            QuadratureMode::Single => &self.fixed[0],
            QuadratureMode::Interleaved => &self.fixed[point.eye_index % self.fixed.len()],
            QuadratureMode::Perturbed => {
                // One shift (u, v) per evaluation; see `QuadratureLighting::perturbed`. The
                // azimuth 2π(v + Δφ_i) is the shared (cos 2πv, sin 2πv) in light i's frame,
                // which is turned by 2πΔφ_i.
                let u = unit_u32(rng.next_u32());
                let (sin_v, cos_v) = (2.0 * PI * unit_u32(rng.next_u32())).sin_cos();
                out.extend(self.rules[0].iter().map(|l| {
                    let shifted = u + l.radial_shift;
                    let ui = if shifted >= 1.0 { shifted - 1.0 } else { shifted };
                    // Uniform by solid angle in the cap: 1 − cos θ = ui (1 − cos α_i).
                    let one_minus_cos = ui * l.one_minus_cos_alpha;
                    let sin_theta = (one_minus_cos * (2.0 - one_minus_cos)).max(0.0).sqrt();
                    let local = Vec3::new(sin_theta * cos_v, sin_theta * sin_v, 1.0 - one_minus_cos);
                    LightSample { direction: l.frame.to_world(local), weight_rgb: l.weight_rgb }
                }));
                out
            }
        }
    }
    fn samples_per_evaluation(&self) -> usize {
        self.rules.iter().map(Vec::len).max().unwrap_or(0)
    }
    fn describe(&self) -> String {
        let n = self.samples_per_evaluation();
        match self.mode {
            QuadratureMode::Single => format!("quadrature rule, N = {n}"),
            QuadratureMode::Perturbed => format!("randomly perturbed quadrature rule, N = {n}"),
            QuadratureMode::Interleaved => format!("interleaved quadrature rule, M = {}, N = {n}", self.rules.len()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rule::Light;
    use crate::sphere::angle_between;

    fn rule() -> Rule {
        Rule {
            lights: vec![
                Light { direction: Vec3::new(0.0, 0.6, 0.8), weight_rgb: [1.0, 2.0, 3.0], solid_angle_sr: 1.0, cone_angle_deg: 10.0, power_offset: 0.0, power_site: None, emitter_px: None },
                Light { direction: -Vec3::Y, weight_rgb: [0.5; 3], solid_angle_sr: 1.0, cone_angle_deg: 30.0, power_offset: 0.0, power_site: None, emitter_px: None },
            ],
        }
    }

    #[test]
    fn perturbed_stays_in_cones_keeps_weights_and_follows_the_rng() {
        let q = QuadratureLighting::perturbed(&rule());
        let p = ShadingPoint { position: Vec3::ZERO, normal: Vec3::Y, pixel_index: 0, eye_index: 0, seed: 0 };
        let mut rng = Pcg32::new(3, 4);
        let mut again = Pcg32::new(3, 4);
        let (mut out, mut out2) = (Vec::new(), Vec::new());
        let mut mean_cos = [0.0; 2];
        let n = 4000;
        for _ in 0..n {
            out.clear();
            out2.clear();
            let got = q.samples(&p, &mut rng, &mut out).to_vec();
            assert_eq!(got, q.samples(&p, &mut again, &mut out2), "same stream, same directions");
            for (i, (s, l)) in got.iter().zip(&rule().lights).enumerate() {
                let a = angle_between(s.direction, l.direction);
                assert!(a <= l.cone_angle_deg.to_radians() + 1e-12, "{a}");
                assert!((s.direction.length() - 1.0).abs() < 1e-12);
                assert_eq!(s.weight_rgb, l.weight_rgb);
                mean_cos[i] += a.cos() / n as f64;
            }
        }
        // Uniform in the cap: E[cos θ] = (1 + cos α) / 2.
        for (m, l) in mean_cos.iter().zip(&rule().lights) {
            let want = 0.5 * (1.0 + l.cone_angle_deg.to_radians().cos());
            assert!((m - want).abs() < 0.01 * (1.0 - want) + 1e-9, "{m} vs {want}");
        }
    }

    /// Each light's direction is uniform in its cone (mean direction on the axis, E[cos θ]
    /// of the cap), and the lights of one evaluation are stratified: with N equal lights,
    /// 1 − cos θ falls exactly once into each of the N equal strata of [0, 1 − cos α).
    #[test]
    fn perturbed_draws_are_uniform_per_light_and_stratified_across_lights() {
        let n = 8;
        let axis = Vec3::new(0.6, 0.0, 0.8);
        let alpha = 12f64.to_radians();
        let light = Light { direction: axis, weight_rgb: [1.0; 3], solid_angle_sr: 0.1, cone_angle_deg: alpha.to_degrees(), power_offset: 0.0, power_site: None, emitter_px: None };
        let q = QuadratureLighting::perturbed(&Rule { lights: vec![light; n] });
        let p = ShadingPoint { position: Vec3::ZERO, normal: Vec3::Y, pixel_index: 0, eye_index: 0, seed: 0 };
        let mut rng = Pcg32::new(11, 5);
        let mut out = Vec::new();
        let h = 1.0 - alpha.cos();
        let evaluations = 20_000;
        let mut mean = vec![Vec3::ZERO; n];
        let mut mean_cos = vec![0.0; n];
        for _ in 0..evaluations {
            out.clear();
            let got = q.samples(&p, &mut rng, &mut out);
            let mut strata = vec![0; n];
            for (i, s) in got.iter().enumerate() {
                let c = s.direction.dot(axis);
                let k = (((1.0 - c) / h) * n as f64).floor() as usize;
                strata[k.min(n - 1)] += 1;
                mean[i] += s.direction / evaluations as f64;
                mean_cos[i] += c / evaluations as f64;
            }
            assert!(strata.iter().all(|&k| k == 1), "not one light per stratum: {strata:?}");
        }
        let want_cos = 0.5 * (1.0 + alpha.cos());
        for i in 0..n {
            // The mean of a uniform cap sample is E[cos θ] · axis.
            assert!((mean[i] - axis * want_cos).length() < 0.015 * alpha, "light {i}: mean {:?}", mean[i]);
            assert!((mean_cos[i] - want_cos).abs() < 0.01 * (1.0 - want_cos), "light {i}: {}", mean_cos[i]);
        }
    }

    #[test]
    fn interleaved_uses_rule_j_mod_m() {
        let mut r2 = rule();
        r2.lights[0].weight_rgb = [9.0; 3];
        let q = QuadratureLighting::interleaved(&[rule(), r2]).unwrap();
        let mut rng = Pcg32::new(0, 0);
        let mut out = Vec::new();
        for j in 0..5 {
            out.clear();
            let p = ShadingPoint { position: Vec3::ZERO, normal: Vec3::Y, pixel_index: 7, eye_index: j, seed: 0 };
            let got = q.samples(&p, &mut rng, &mut out);
            assert_eq!(got[0].weight_rgb[0], if j % 2 == 0 { 1.0 } else { 9.0 });
        }
    }
}
