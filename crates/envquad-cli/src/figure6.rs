//! The Figure 6 comparison shared by `envquad demo` and `envquad compare --render`: render one
//! scene by several methods at equal shadow rays, then tabulate seconds, shadow rays and
//! the error against a reference render, and the equal-time efficiency 1 / (MSE · render s).

use crate::cmd_render::{row_progress, stats_json, summary_line, write_outputs};
use envquad::envmap::EnvMap;
use envquad::render::{compare, make_lighting, render, RenderMethod, RenderOutput, RenderSettings, RqmcSampling, SceneAccel};
use envquad::rule::RuleSet;
use envquad::scene::Scene;
use envquad::Result;
use std::path::Path;

/// One render of the comparison.
pub struct Job<'a> {
    pub method: RenderMethod,
    /// Name in the tables (`quad`, `quad (median-cut rule)`, ...).
    pub name: String,
    /// Caption of the figure panel.
    pub label: String,
    /// File stem of its outputs.
    pub file: String,
    pub rules: Option<&'a RuleSet>,
    /// Seconds to build its rule(s).
    pub preprocess_s: f64,
    /// Shadow rays per eye ray: S of rqmc, or the rule's N.
    pub shadow_rays: usize,
    /// The distribution of rqmc and the reference (ignored by the quadrature methods).
    pub sampling: RqmcSampling,
}

impl<'a> Job<'a> {
    /// A job whose rqmc (if any) samples the map ([`RqmcSampling::Env`]).
    pub fn new(method: RenderMethod, name: &str, label: &str, file: &str, rules: Option<&'a RuleSet>, preprocess_s: f64, shadow_rays: usize) -> Self {
        Job { method, name: name.into(), label: label.into(), file: file.into(), rules, preprocess_s, shadow_rays, sampling: RqmcSampling::Env }
    }
}

/// A finished render.
pub struct Row<'a> {
    pub job: Job<'a>,
    pub out: RenderOutput,
    pub shadow_rays_per_eye_ray: usize,
}

/// Renders every job in order (the last is conventionally the reference).
pub fn render_jobs<'a>(scene: &Scene, accel: &SceneAccel, map: &EnvMap, settings: &RenderSettings, jobs: Vec<Job<'a>>, seed: u64, quiet: bool) -> Result<Vec<Row<'a>>> {
    let mut rows = Vec::new();
    for job in jobs {
        let lighting = make_lighting(job.method, job.rules, map, job.sampling, job.shadow_rays, seed)?;
        let bar = row_progress(scene.height, quiet, &job.file);
        let cb = |r: usize| {
            if let Some(b) = &bar {
                b.set_position(r as u64);
            }
        };
        let out = render(scene, accel, lighting.as_ref(), map, settings, Some(&cb))?;
        if let Some(b) = &bar {
            b.finish_and_clear();
        }
        if !quiet {
            eprintln!("{}", summary_line(&job.file, &out));
        }
        let shadow_rays_per_eye_ray = lighting.samples_per_evaluation();
        rows.push(Row { job, out, shadow_rays_per_eye_ray });
    }
    Ok(rows)
}

/// The Markdown table and CSV of `rows` against `reference` (rows that are the reference
/// get no error), writing each render's EXR, PNG and JSON sidecar into `dir`.
///
/// With `reference_rmse` (the reference's own RMSE, estimated from two independent halves),
/// the table adds each render's RMSE less that noise, `√max(0, RMSE² − RMSE_ref²)` (an
/// estimator's error and the reference's are independent, so their squares add), and the
/// equal-time efficiency of that corrected error.
pub fn tabulate(rows: &[Row], reference: &envquad::image::RgbImage, dir: &Path, exposure: f32, extra: &serde_json::Value, reference_rmse: Option<f64>) -> Result<(String, String, Vec<Option<f64>>)> {
    let corrected = |rmse: f64| reference_rmse.map(|r| (rmse * rmse - r * r).max(0.0).sqrt());
    let mut md = String::from("| method | preprocessing s | render s | shadow rays / eye ray | shadow rays / pixel | culled | RMSE vs reference | relative MSE | efficiency 1/(MSE·s) |");
    let mut csv = String::from("method,preprocessing_s,render_s,shadow_rays_per_eye_ray,shadow_rays_per_pixel,culled_fraction,rmse,relative_mse,efficiency");
    if reference_rmse.is_some() {
        md.push_str(" RMSE less the reference's noise | its efficiency |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        csv.push_str(",rmse_less_reference_noise,efficiency_less_reference_noise\n");
    } else {
        md.push_str("\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        csv.push('\n');
    }
    let mut errors = Vec::new();
    for r in rows {
        let is_ref = r.job.method == RenderMethod::Reference;
        let err = compare(&r.out.image, reference)?;
        let mut sidecar = serde_json::json!({
            "method": r.job.method.name(),
            "name": r.job.name,
            "shadow_rays_per_eye_ray": r.shadow_rays_per_eye_ray,
            "preprocessing_seconds": r.job.preprocess_s,
            "stats": stats_json(&r.out),
            "rmse_vs_reference": err.rmse,
            "relative_mse_vs_reference": err.relative_mse,
            "exposure_stops": exposure,
        });
        if let (Some(o), Some(e)) = (sidecar.as_object_mut(), extra.as_object()) {
            o.extend(e.clone());
        }
        write_outputs(&dir.join(format!("{}.exr", r.job.file)), &r.out.image, exposure, &sidecar)?;
        let s = &r.out.stats;
        // Equal-time efficiency: the inverse of MSE × render seconds (rule building is
        // preprocessing, shown apart).
        let efficiency = 1.0 / (err.rmse * err.rmse * s.seconds.max(1e-9));
        let (rmse, rel, eff) = if is_ref { ("—".to_string(), "—".to_string(), "—".to_string()) } else { (format!("{:.4e}", err.rmse), format!("{:.4e}", err.relative_mse), format!("{efficiency:.3e}")) };
        let corr = corrected(err.rmse).filter(|_| !is_ref);
        let corr_eff = corr.map(|c| 1.0 / (c * c * s.seconds.max(1e-9)));
        let (corr_md, corr_csv) = match (reference_rmse, corr, corr_eff) {
            (None, _, _) => (String::new(), String::new()),
            (Some(_), Some(c), Some(e)) => (format!(" {c:.4e} | {e:.3e} |"), format!(",{c:.9e},{e:.6e}")),
            (Some(r), _, _) => (format!(" (own noise {r:.4e}) | — |"), ",,".to_string()),
        };
        md.push_str(&format!(
            "| {} | {:.2} | {:.2} | {} | {:.0} | {:.1}% | {rmse} | {rel} | {eff} |{corr_md}\n",
            r.job.name,
            r.job.preprocess_s,
            s.seconds,
            r.shadow_rays_per_eye_ray,
            s.shadow_rays_per_pixel(),
            100.0 * s.culled_fraction()
        ));
        csv.push_str(&format!(
            "{},{:.6},{:.6},{},{:.3},{:.6},{},{},{}{corr_csv}\n",
            crate::common::csv_field(&r.job.name),
            r.job.preprocess_s,
            s.seconds,
            r.shadow_rays_per_eye_ray,
            s.shadow_rays_per_pixel(),
            s.culled_fraction(),
            if is_ref { String::new() } else { format!("{:.9e}", err.rmse) },
            if is_ref { String::new() } else { format!("{:.9e}", err.relative_mse) },
            if is_ref { String::new() } else { format!("{efficiency:.6e}") },
        ));
        errors.push((!is_ref).then_some(err.rmse));
    }
    Ok((md, csv, errors))
}

/// The top-left corner of the `cw × ch` window (stepped by a quarter window) that best shows
/// how a render `a` errs along an edge of the reference `b` — a shadow edge, where a rule's
/// banding and Monte Carlo's noise differ most visibly: the window maximizing
/// Σ |a − b| · Σ |∇ Y_b| (the render's error times the reference's luminance contrast), so
/// that neither a flat region with a small bias nor an edge the render gets right is chosen.
/// Windows holding a pixel brighter than 1.5× the reference's median luminance are passed
/// over: they hold the lit object (its silhouette is the strongest edge of the picture, but
/// not a shadow), while the ground, lit or shadowed, stays near or below the median.
pub fn worst_window(a: &envquad::image::RgbImage, b: &envquad::image::RgbImage, cw: usize, ch: usize) -> (usize, usize) {
    let (w, h) = (a.width, a.height);
    let (cw, ch) = (cw.clamp(1, w), ch.clamp(1, h));
    let lum = |p: [f32; 3]| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
    let grad = |x: usize, y: usize| {
        let c = lum(b.get(x, y));
        let dx = if x + 1 < w { (lum(b.get(x + 1, y)) - c).abs() } else { 0.0 };
        let dy = if y + 1 < h { (lum(b.get(x, y + 1)) - c).abs() } else { 0.0 };
        dx + dy
    };
    let mut lums: Vec<f64> = b.data.iter().map(|&p| lum(p)).collect();
    lums.sort_by(f64::total_cmp);
    let bright = 1.5 * lums.get(lums.len() / 2).copied().unwrap_or(0.0);
    let mut best = (-1.0, (0, 0));
    for y0 in (0..=h - ch).step_by((ch / 4).max(1)) {
        'window: for x0 in (0..=w - cw).step_by((cw / 4).max(1)) {
            let (mut err, mut edge) = (0.0, 0.0);
            for y in y0..y0 + ch {
                for x in x0..x0 + cw {
                    if lum(b.get(x, y)) > bright && best.0 >= 0.0 {
                        continue 'window;
                    }
                    let (p, q) = (a.get(x, y), b.get(x, y));
                    err += (0..3).map(|c| (p[c] as f64 - q[c] as f64).abs()).sum::<f64>();
                    edge += grad(x, y);
                }
            }
            if err * edge > best.0 {
                best = (err * edge, (x0, y0));
            }
        }
    }
    best.1
}

/// Draws the `cw × ch` window at `at`, enlarged `zoom` times (nearest pixel), into the
/// bottom-right corner of the `width × height` picture, and outlines both in white.
pub fn draw_inset(px: &mut [[u8; 3]], width: usize, height: usize, at: (usize, usize), cw: usize, ch: usize, zoom: usize) {
    let (iw, ih) = (cw * zoom, ch * zoom);
    if cw == 0 || ch == 0 || iw + 2 > width || ih + 2 > height || at.0 + cw > width || at.1 + ch > height {
        return;
    }
    let src: Vec<[u8; 3]> = (0..ch).flat_map(|y| (0..cw).map(move |x| (x, y))).map(|(x, y)| px[(at.1 + y) * width + at.0 + x]).collect();
    let (ox, oy) = (width - iw - 1, height - ih - 1);
    for y in 0..ih {
        for x in 0..iw {
            px[(oy + y) * width + ox + x] = src[(y / zoom) * cw + x / zoom];
        }
    }
    let mut outline = |x0: usize, y0: usize, x1: usize, y1: usize| {
        for x in x0..=x1.min(width - 1) {
            px[y0 * width + x] = [255; 3];
            px[y1.min(height - 1) * width + x] = [255; 3];
        }
        for y in y0..=y1.min(height - 1) {
            px[y * width + x0] = [255; 3];
            px[y * width + x1.min(width - 1)] = [255; 3];
        }
    };
    outline(ox - 1, oy - 1, ox + iw, oy + ih);
    outline(at.0.saturating_sub(1), at.1.saturating_sub(1), at.0 + cw, at.1 + ch);
}
