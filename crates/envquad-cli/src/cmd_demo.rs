//! `envquad demo`: the paper's Figure 6 on the embedded map and mesh.
//!
//! Builds a single rule (N = 32) and an interleaved rule (M = 16, N = 32) for the embedded
//! map, renders Spot on a plane at 640×480 with 16 eye rays per pixel by randomized
//! quasi-Monte Carlo (32 shadow rays), the single rule, the randomly perturbed rule and the
//! interleaved rule, plus a reference, and writes the images, a labelled side-by-side
//! figure, the rule pictures and a table of times, shadow rays and errors.

use crate::cmd_render::say;
use crate::figure6::{render_jobs, tabulate, Job};
use crate::common::{load_embedded, write_text, MapOptions};
use clap::Args;
use envquad::build::{build, BuildParams, Method};
use envquad::envmap::EnvMap;
use envquad::render::figure::{compose, resize, Panel};
use envquad::render::{auto_exposure_stops, Background, RenderMethod, RenderSettings, SceneAccel};
use envquad::rule::RuleSet;
use envquad::scene::{parse_mesh_bytes, FramingOptions, Scene, Transform};
use envquad::sphere::Vec3;
use envquad::viz::{rule_overlay, OverlayOptions};
use envquad::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The mesh embedded in the binary (CC0, see assets/README.md).
pub const EMBEDDED_MESH_NAME: &str = "embedded:spot.obj";
const EMBEDDED_MESH: &[u8] = include_bytes!("../../../assets/spot.obj");

#[derive(Args)]
pub struct DemoArgs {
    /// Output folder (created if missing).
    #[arg(long = "out", default_value = "envquad-demo")]
    pub out: PathBuf,
    /// A small, fast version for tests: 160×120, 4 eye rays per pixel.
    #[arg(long)]
    pub quick: bool,
    /// Shadow rays per eye ray of the reference (rqmc with env sampling)
    /// [default: 64, to keep the demo near a minute on two cores].
    #[arg(long)]
    pub reference_rays: Option<usize>,
    /// Seed of rules and renders.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bars.
    #[arg(short, long)]
    pub quiet: bool,
}

/// The embedded Spot, turned to face the framing camera's 3/4 view (it faces −Z in its file).
pub fn embedded_mesh() -> Result<envquad::scene::TriangleMesh> {
    Ok(parse_mesh_bytes(EMBEDDED_MESH, Path::new(EMBEDDED_MESH_NAME))?.transformed(&Transform::from_trs(Vec3::ZERO, [0.0, 180.0, 0.0], [1.0; 3])))
}

fn build_rule(map: &EnvMap, method: Method, n: usize, m: usize, seed: u64, threads: Option<usize>) -> Result<(RuleSet, f64)> {
    let t = Instant::now();
    let p = BuildParams { method, n, m, seed, threads, ..BuildParams::default() };
    let set = build(map, &p, None)?.rules;
    Ok((set, t.elapsed().as_secs_f64()))
}

/// The files the demo writes into its folder.
const OUTPUT_FILES: [&str; 7] = ["rule_single.json", "rule_interleaved.json", "rule_single.png", "rule_interleaved.png", "figure6.png", "results.md", "results.csv"];

/// Refuses, before the folder is created or any rule built, what would fail half-way: no
/// reference shadow rays (or more than the sampler takes), no threads, an output folder that
/// is a file, or an output file in it that cannot be replaced (a directory, a FIFO).
fn check_args(a: &DemoArgs, reference_rays: usize) -> Result<()> {
    if reference_rays == 0 || reference_rays as u64 >= 1 << 32 {
        return Err(Error::invalid_argument(format!("--reference-rays must be in 1..2^32, got {reference_rays}")));
    }
    if a.threads == Some(0) {
        return Err(Error::invalid_argument("--threads must be at least 1"));
    }
    if a.out.exists() && !a.out.is_dir() {
        return Err(Error::io(&a.out, std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a folder")));
    }
    if a.out.is_dir() {
        let renders = [RenderMethod::Rqmc, RenderMethod::Quad, RenderMethod::QuadPerturbed, RenderMethod::QuadInterleaved, RenderMethod::Reference];
        let mut files: Vec<PathBuf> = OUTPUT_FILES.iter().map(|f| a.out.join(f)).collect();
        for method in renders {
            files.extend(crate::cmd_render::output_paths(&a.out.join(format!("{}.exr", method.name()))));
        }
        let outputs: Vec<(&str, &Path)> = files.iter().map(|f| ("--out", f.as_path())).collect();
        crate::common::check_outputs(&[], &outputs)?;
    }
    Ok(())
}

pub fn run(a: DemoArgs) -> Result<()> {
    let t_start = Instant::now();
    let (width, height, spp) = if a.quick { (160, 120, 4) } else { (640, 480, 16) };
    let reference_rays = a.reference_rays.unwrap_or(64);
    let (n, m, s_rqmc) = (32, 16, 32);
    check_args(&a, reference_rays)?;
    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(&a.out, e))?;
    let path = |f: &str| a.out.join(f);

    let map = load_embedded(&MapOptions::default())?;
    let mesh = embedded_mesh()?;
    let scene = Scene::framed(mesh, EMBEDDED_MESH_NAME, &FramingOptions { width, height, ..Default::default() })?;
    let accel = SceneAccel::build(&scene)?;

    if !a.quiet {
        eprintln!("building rules: single N = {n}, interleaved M = {m} × N = {n} ...");
    }
    let (single, single_s) = build_rule(&map, Method::Incremental, n, 1, a.seed, a.threads)?;
    let (inter, inter_s) = build_rule(&map, Method::Interleaved, n, m, a.seed, a.threads)?;
    envquad::rule::write_rule_file(&path("rule_single.json"), &single)?;
    envquad::rule::write_rule_file(&path("rule_interleaved.json"), &inter)?;
    let overlay = |set: &RuleSet, cells: bool| rule_overlay(&map, set, &OverlayOptions { width: 1024, cells, ..Default::default() });
    let (ow, oh, single_px) = overlay(&single, true);
    envquad::io::write_png_rgb8(&path("rule_single.png"), ow, oh, &single_px)?;
    let (_, _, inter_px) = overlay(&inter, false);
    envquad::io::write_png_rgb8(&path("rule_interleaved.png"), ow, oh, &inter_px)?;

    let settings = RenderSettings { spp, seed: a.seed, background: Background::Env, cull_below_horizon: true, threads: a.threads };
    let job = |method: RenderMethod, label: &str, rules, preprocess_s, shadow_rays| Job::new(method, method.name(), label, method.name(), rules, preprocess_s, shadow_rays);
    let jobs = vec![
        job(RenderMethod::Rqmc, "randomized QMC", None, 0.0, s_rqmc),
        job(RenderMethod::Quad, "single rule", Some(&single), single_s, n),
        job(RenderMethod::QuadPerturbed, "perturbed rule", Some(&single), single_s, n),
        job(RenderMethod::QuadInterleaved, "interleaved rule", Some(&inter), inter_s, n),
        job(RenderMethod::Reference, "reference", None, 0.0, reference_rays),
    ];
    let rows = render_jobs(&scene, &accel, &map, &settings, jobs, a.seed, a.quiet)?;
    let reference = rows.last().expect("five renders").out.image.clone();
    let exposure = auto_exposure_stops(&reference);

    // Images, errors, panels.
    let mut md = format!(
        "# envquad demo: Kollig & Keller Figure 6\n\nSpot on a plane under the embedded map (rooitou_park_1k.hdr), {width}×{height}, {spp} eye rays per pixel, seed {}, {}.\n\n",
        a.seed, crate::common::count(rows[0].out.stats.threads, "thread")
    );
    let extra = serde_json::json!({ "resolution": [width, height], "spp": spp });
    let (table, csv, errors) = tabulate(&rows, &reference, &a.out, exposure, &extra)?;
    md.push_str(&table);
    let mut panels = Vec::new();
    for (r, err) in rows.iter().zip(&errors) {
        let s = &r.out.stats;
        let label = match err {
            None => format!("reference: rqmc env, S = {}\n{:.1} s, {:.0} rays/px", r.shadow_rays_per_eye_ray, s.seconds, s.shadow_rays_per_pixel()),
            Some(e) => format!("{} ({})\n{:.1} s, {:.0} rays/px, RMSE {:.3e}", r.job.label, r.job.name, r.job.preprocess_s + s.seconds, s.shadow_rays_per_pixel(), e),
        };
        panels.push(Panel { width, height, pixels: envquad::io::tonemap_to_srgb8(&r.out.image, exposure), label });
    }
    // The sixth panel: both rule pictures (their maps, without the legend strips), stacked,
    // each 2:1 and centred.
    let map_h = ow / 2;
    let (ph, pw) = (height / 2, (2 * (height / 2)).min(width));
    let mut rules_px = vec![[40u8, 40, 40]; width * height];
    for (row, px) in [&single_px, &inter_px].into_iter().enumerate() {
        let small = resize(&px[..ow * map_h], ow, map_h, pw, ph)?;
        let x0 = (width - pw) / 2;
        for y in 0..ph {
            let dst = (row * ph + y) * width + x0;
            rules_px[dst..dst + pw].copy_from_slice(&small[y * pw..(y + 1) * pw]);
        }
    }
    panels.push(Panel { width, height, pixels: rules_px, label: format!("rules: single N = {n} (top),\ninterleaved {m} × {n} (bottom)") });
    let fig = compose(&panels, 3)?;
    envquad::io::write_png_rgb8(&path("figure6.png"), fig.width, fig.height, &fig.pixels)?;

    md.push_str(&format!(
        "\nPreprocessing is the rule construction (single rule: incremental scheme; interleaved: §4.2, k = 4 rounds). \
         Render seconds are the image loop alone. Every render uses the same eye rays (same seed and spp), so RMSE measures the \
         shadow-ray estimator, not anti-aliasing noise. The reference is rqmc with env sampling at {reference_rays} shadow rays per \
         eye ray ({}× the comparison's 32), lowered from `envquad render --method reference`'s default 256 to keep the demo near a \
         minute on two cores; its own noise adds to every RMSE above. Total demo time {:.1} s.\n",
        reference_rays / s_rqmc,
        t_start.elapsed().as_secs_f64()
    ));
    write_text(&path("results.md"), &md)?;
    write_text(&path("results.csv"), &csv)?;
    if !a.quiet {
        say(md.trim_end());
    }
    say(&format!("wrote to {}/:", a.out.display()));
    say("  figure6.png                      the comparison (rqmc, single, perturbed, interleaved, reference, rules)");
    say("  {rqmc,quad,quad-perturbed,quad-interleaved,reference}.{exr,png,json}   the renders");
    say("  rule_single.{json,png}, rule_interleaved.{json,png}   the rules and their pictures");
    say("  results.md, results.csv          times, shadow rays per pixel, RMSE against the reference");
    Ok(())
}
