//! `envquad bench --quality`: shadowed-render error of every construction method against the
//! number of lights K, at equal shadow rays.
//!
//! For every map and mesh (framed on a ground plane as `envquad render --mesh` does), every K
//! and every method of [`Method::ALL`] (interleaved with `M = min(16, spp)` rules, every
//! rule of which the eye rays of a pixel use; the others single rules rendered by `quad`),
//! plus `quad-stratified` on the cells of each of those rules and `rqmc` with environment
//! importance sampling at S = K, the render is compared with a converged reference: the
//! mean of two `reference` renders (rqmc, env sampling) with independent scrambles, whose
//! own RMSE is half the RMSE between them. Every render uses the same eye rays (same seed and
//! spp), so the errors are those of the shadow-ray estimators. Reported per row: RMSE and
//! RMSE relative to the reference's mean, the relative mean bias Σ(render − reference) /
//! Σ reference with its standard error, whether the RMSE stands clear of the reference's
//! own noise (above twice it), build and render seconds, the equal-time efficiency
//! 1 / (MSE · render seconds), and for rules the unshadowed irradiance RMS error
//! (`envquad::eval`). Figures are reported, never asserted.

use crate::common::write_text;
use envquad::construct::{build, BuildParams, Method};
use envquad::envmap::EnvMap;
use envquad::eval::{evaluate, EvalOptions};
use envquad::image::RgbImage;
use envquad::plot::{Plot, Scale, Series, Style};
use envquad::render::{make_lighting, render, Background, RenderMethod, RenderSettings, RqmcSampling, SceneAccel};
use envquad::rule::RuleSet;
use envquad::scene::{FramingOptions, Scene, TriangleMesh};
use envquad::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// What one quality run renders.
pub struct QualityConfig {
    pub width: usize,
    pub height: usize,
    pub spp: usize,
    pub lights: Vec<usize>,
    pub reference_rays: usize,
    pub seed: u64,
    pub threads: Option<usize>,
}

impl QualityConfig {
    /// The default, cheap grid (a few minutes on two cores for four maps and two meshes).
    pub fn quick() -> Self {
        QualityConfig { width: 96, height: 72, spp: 4, lights: vec![1, 4, 16, 64], reference_rays: 512, seed: 1, threads: None }
    }
    /// `--full`: the whole grid.
    pub fn full() -> Self {
        QualityConfig { width: 192, height: 144, spp: 16, lights: vec![1, 2, 4, 8, 16, 32, 64, 256], reference_rays: 2048, seed: 1, threads: None }
    }
}

/// The CSV header of `quality.csv`.
pub const CSV_HEADER: &str = "map,mesh,k,method,estimator,rules_m,shadow_rays_per_eye_ray,shadow_rays_per_pixel,build_s,render_s,rmse,relative_rmse,mean_bias_rel,mean_bias_se_rel,reference_rmse,clear_of_reference,efficiency,irradiance_rms_rel";

/// One measured render.
struct Row {
    map: String,
    mesh: String,
    k: usize,
    /// The construction method, or `rqmc`.
    method: String,
    /// `quad`, `quad-interleaved`, `quad-stratified` or `rqmc-env`.
    estimator: String,
    m: usize,
    rays_per_eye: usize,
    rays_per_pixel: f64,
    build_s: f64,
    render_s: f64,
    rmse: f64,
    rel_rmse: f64,
    bias: f64,
    bias_se: f64,
    ref_rmse: f64,
    irradiance: Option<f64>,
}

impl Row {
    fn clear(&self) -> bool {
        self.rmse > 2.0 * self.ref_rmse
    }
    fn efficiency(&self) -> f64 {
        1.0 / (self.rmse * self.rmse * self.render_s.max(1e-9))
    }
    /// The series name in tables and plots.
    fn variant(&self) -> String {
        match self.estimator.as_str() {
            "quad-stratified" => format!("stratified/{}", self.method),
            "rqmc-env" => "rqmc (env IS)".into(),
            _ => self.method.clone(),
        }
    }
}

/// Error of `img` against `reference`: RMSE, relative mean bias and its standard error.
pub(crate) fn errors(img: &RgbImage, reference: &RgbImage) -> (f64, f64, f64) {
    let n = (img.data.len() * 3) as f64;
    let (mut sq, mut diff, mut diff2, mut sum_ref) = (0.0, 0.0, 0.0, 0.0);
    for (a, b) in img.data.iter().zip(&reference.data) {
        for c in 0..3 {
            let d = a[c] as f64 - b[c] as f64;
            sq += d * d;
            diff += d;
            diff2 += d * d;
            sum_ref += b[c] as f64;
        }
    }
    let mean_d = diff / n;
    let se = ((diff2 / n - mean_d * mean_d).max(0.0) / n).sqrt() * n;
    let s = sum_ref.max(f64::MIN_POSITIVE);
    ((sq / n).sqrt(), diff / s, se / s)
}

pub(crate) fn mean_of(img: &RgbImage) -> f64 {
    img.data.iter().map(|p| p.iter().map(|&v| v as f64).sum::<f64>()).sum::<f64>() / (3 * img.data.len()).max(1) as f64
}

/// The converged shadowed reference of `scene` under `map`: the mean of two `reference`
/// renders (rqmc, env sampling, `rays` shadow rays per eye ray) with independent scrambles,
/// and its own RMSE, half the RMSE between the two.
pub(crate) fn reference_image(scene: &Scene, accel: &SceneAccel, map: &EnvMap, settings: &RenderSettings, rays: usize, seed: u64) -> Result<(RgbImage, f64)> {
    let one = |seed: u64| -> Result<RgbImage> {
        let l = make_lighting(RenderMethod::Reference, None, map, RqmcSampling::Env, rays, seed)?;
        Ok(render(scene, accel, l.as_ref(), map, settings, None)?.image)
    };
    let (r1, r2) = (one(seed)?, one(seed ^ 0x0005_eed2)?);
    let reference = RgbImage::from_data(r1.width, r1.height, r1.data.iter().zip(&r2.data).map(|(a, b)| [0, 1, 2].map(|c| 0.5 * (a[c] + b[c]))).collect());
    Ok((reference, 0.5 * errors(&r1, &r2).0))
}

/// Runs the sweep over `maps` × `meshes`, writes `quality.csv`, `summary.md` and the plots
/// into `out`, prints the summary table.
pub fn run_quality(maps: &[EnvMap], meshes: &[(String, TriangleMesh)], cfg: &QualityConfig, out: &Path) -> Result<()> {
    if cfg.lights.is_empty() || cfg.lights.contains(&0) {
        return Err(Error::invalid_argument("--lights: every K must be at least 1"));
    }
    std::fs::create_dir_all(out.join("plots")).map_err(|e| Error::io(out, e))?;
    let m_inter = envquad::render::DEFAULT_INTERLEAVED_RULES.min(cfg.spp).max(2);
    let settings = RenderSettings { spp: cfg.spp, seed: cfg.seed, background: Background::None, cull_below_horizon: true, threads: cfg.threads, cancel: None };
    let t_all = Instant::now();
    let mut rows: Vec<Row> = Vec::new();
    for map in maps {
        let map_name = map.source.file.rsplit('/').next().unwrap_or(&map.source.file).to_string();
        // Every rule of this map, built once, shared by the meshes.
        let mut rules: Vec<(usize, Method, RuleSet, f64, Option<f64>)> = Vec::new();
        for &k in &cfg.lights {
            for method in Method::ALL {
                let m = if matches!(method, Method::Interleaved | Method::BalancedInterleaved) { m_inter } else { 1 };
                let t = Instant::now();
                let set = build(map, &BuildParams { method, n: k, m, seed: cfg.seed, threads: cfg.threads, ..Default::default() }, None)?.rules;
                let build_s = t.elapsed().as_secs_f64();
                let eval = evaluate(map, &set, &EvalOptions { normals: 1024, voronoi: false, threads: cfg.threads })?;
                let sep: Vec<f64> = eval.rules.iter().filter(|r| r.label != "composite").map(|r| r.irradiance_rms_rel_error).collect();
                let irr = (!sep.is_empty()).then(|| sep.iter().sum::<f64>() / sep.len() as f64);
                eprintln!("{map_name}: built {} K = {k} in {build_s:.2} s", method.name());
                rules.push((k, method, set, build_s, irr));
            }
        }
        for (mesh_name, mesh) in meshes {
            let scene = Scene::framed(mesh.clone(), mesh_name, &FramingOptions { width: cfg.width, height: cfg.height, ..Default::default() })?;
            let accel = SceneAccel::build(&scene)?;
            let draw = |method: RenderMethod, set: Option<&RuleSet>, rays: usize, seed: u64| -> Result<(envquad::render::RenderOutput, usize, f64)> {
                let t = Instant::now();
                let l = make_lighting(method, set, map, RqmcSampling::Env, rays, seed)?;
                let prep = t.elapsed().as_secs_f64();
                let o = render(&scene, &accel, l.as_ref(), map, &settings, None)?;
                Ok((o, l.samples_per_evaluation(), prep))
            };
            let (reference, ref_rmse) = reference_image(&scene, &accel, map, &settings, cfg.reference_rays, cfg.seed)?;
            let ref_mean = mean_of(&reference);
            eprintln!("{map_name} / {mesh_name}: reference {} shadow rays per eye ray, RMSE {ref_rmse:.3e} ({:.2}% of its mean)", cfg.reference_rays, 100.0 * ref_rmse / ref_mean);
            let mut push = |k: usize, method: &str, estimator: &str, m: usize, o: &envquad::render::RenderOutput, rays: usize, build_s: f64, irr: Option<f64>| {
                let (rmse, bias, bias_se) = errors(&o.image, &reference);
                rows.push(Row {
                    map: map_name.clone(),
                    mesh: mesh_name.clone(),
                    k,
                    method: method.into(),
                    estimator: estimator.into(),
                    m,
                    rays_per_eye: rays,
                    rays_per_pixel: o.stats.shadow_rays_per_pixel(),
                    build_s,
                    render_s: o.stats.seconds,
                    rmse,
                    rel_rmse: rmse / ref_mean,
                    bias,
                    bias_se,
                    ref_rmse,
                    irradiance: irr,
                });
            };
            for &k in &cfg.lights {
                let (o, rays, prep) = draw(RenderMethod::Rqmc, None, k, cfg.seed)?;
                push(k, "rqmc", "rqmc-env", 1, &o, rays, prep, None);
                for (_, method, set, build_s, irr) in rules.iter().filter(|r| r.0 == k) {
                    let quad = if set.is_interleaved() { RenderMethod::QuadInterleaved } else { RenderMethod::Quad };
                    let (o, rays, prep) = draw(quad, Some(set), k, cfg.seed)?;
                    push(k, method.name(), quad.name(), set.rules.len(), &o, rays, build_s + prep, *irr);
                    let (o, rays, prep) = draw(RenderMethod::QuadStratified, Some(set), k, cfg.seed)?;
                    push(k, method.name(), "quad-stratified", set.rules.len(), &o, rays, build_s + prep, None);
                }
            }
            eprintln!("{map_name} / {mesh_name}: rendered ({:.0} s so far)", t_all.elapsed().as_secs_f64());
        }
    }
    let mut csv = format!("{CSV_HEADER}\n");
    for r in &rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{:.3},{:.6},{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{},{:.6e},{}\n",
            crate::common::csv_field(&r.map),
            crate::common::csv_field(&r.mesh),
            r.k,
            r.method,
            r.estimator,
            r.m,
            r.rays_per_eye,
            r.rays_per_pixel,
            r.build_s,
            r.render_s,
            r.rmse,
            r.rel_rmse,
            r.bias,
            r.bias_se,
            r.ref_rmse,
            r.clear(),
            r.efficiency(),
            r.irradiance.map(|v| format!("{v:.6e}")).unwrap_or_default()
        ));
    }
    write_text(&out.join("quality.csv"), &csv)?;
    let md = summary(&rows, cfg, m_inter);
    write_text(&out.join("summary.md"), &md)?;
    plots(&rows, out)?;
    crate::cmd_render::say(md.trim_end());
    crate::cmd_render::say(&format!("\nwrote {}/quality.csv, summary.md, plots/rmse_*.{{png,svg}} ({:.0} s)", out.display(), t_all.elapsed().as_secs_f64()));
    Ok(())
}

/// The printed table: per map and variant, the relative RMSE at every K (mean over meshes;
/// `*` where some mesh's RMSE is not clear of the reference's noise), and at the largest K
/// the mean bias, seconds and efficiency.
fn summary(rows: &[Row], cfg: &QualityConfig, m_inter: usize) -> String {
    let kmax = *cfg.lights.iter().max().unwrap_or(&1);
    let mut s = format!(
        "Shadowed renders: {}×{}, {} eye rays per pixel, interleaved M = {m_inter}, reference 2 × {} shadow rays per eye ray. \
         Relative RMSE = RMSE / mean of the reference, mean over meshes; * = not clear of the reference's noise (RMSE ≤ 2 × its own) for some mesh.\n\n",
        cfg.width, cfg.height, cfg.spp, cfg.reference_rays
    );
    s.push_str("| map | method |");
    for k in &cfg.lights {
        s.push_str(&format!(" K={k} |"));
    }
    s.push_str(&format!(" mean bias at K={kmax} | build s | render s | efficiency 1/(MSE·s) at K={kmax} |\n|---|---|"));
    s.push_str(&"---:|".repeat(cfg.lights.len() + 4));
    s.push('\n');
    let mut groups: BTreeMap<(String, usize, String), Vec<&Row>> = BTreeMap::new();
    let order = |r: &Row| match r.estimator.as_str() {
        "rqmc-env" => 0,
        "quad-stratified" => 2,
        _ => 1,
    };
    for r in rows {
        groups.entry((r.map.clone(), order(r), r.variant())).or_default().push(r);
    }
    for ((map, _, variant), g) in &groups {
        s.push_str(&format!("| {map} | {variant} |"));
        for &k in &cfg.lights {
            let at: Vec<&&Row> = g.iter().filter(|r| r.k == k).collect();
            let mean = at.iter().map(|r| r.rel_rmse).sum::<f64>() / at.len().max(1) as f64;
            let flag = if at.iter().all(|r| r.clear()) { "" } else { "*" };
            s.push_str(&format!(" {mean:.4}{flag} |"));
        }
        let last: Vec<&&Row> = g.iter().filter(|r| r.k == kmax).collect();
        let n = last.len().max(1) as f64;
        let bias = last.iter().map(|r| r.bias).sum::<f64>() / n;
        let build = last.iter().map(|r| r.build_s).sum::<f64>() / n;
        let secs = last.iter().map(|r| r.render_s).sum::<f64>() / n;
        let eff = last.iter().map(|r| r.efficiency()).sum::<f64>() / n;
        s.push_str(&format!(" {:+.2}% | {build:.3} | {secs:.3} | {eff:.3e} |\n", 100.0 * bias));
    }
    s
}

/// One log–log plot of relative RMSE against K per map and mesh.
fn plots(rows: &[Row], out: &Path) -> Result<()> {
    type Curves = BTreeMap<String, Vec<(f64, f64)>>;
    let mut by_scene: BTreeMap<(String, String), Curves> = BTreeMap::new();
    for r in rows {
        by_scene.entry((r.map.clone(), r.mesh.clone())).or_default().entry(r.variant()).or_default().push((r.k as f64, r.rel_rmse));
    }
    for ((map, mesh), series) in by_scene {
        let mut p = Plot::new(format!("{map}, {mesh}: shadowed render error"), "K (lights = shadow rays per eye ray)", "RMSE / mean of reference", Scale::Log10, Scale::Log10);
        for (name, pts) in series {
            p.series.push(Series::new(name, pts, Style::LineMarkers));
        }
        let stem = format!("rmse_{}_{}", file_stem(&map), file_stem(&mesh));
        p.write_png(&out.join("plots").join(format!("{stem}.png")))?;
        p.write_svg(&out.join("plots").join(format!("{stem}.svg")))?;
    }
    Ok(())
}

pub(crate) fn file_stem(name: &str) -> String {
    let base = name.rsplit(['/', ':']).next().unwrap_or(name);
    let base = base.split('.').next().unwrap_or(base);
    base.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}
