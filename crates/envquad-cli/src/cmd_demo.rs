//! `envquad demo`: the paper's Figure 6 on the embedded map and mesh, or on the user's own
//! (`--env MAP`, `--mesh FILE`).
//!
//! Builds a single rule (N = 32) and an interleaved rule (M = 16, N = 32) for the map,
//! renders the mesh on a plane at 640×480 with 16 eye rays per pixel by Monte Carlo with
//! environment importance sampling (randomized QMC, 32 shadow rays), the single rule, the
//! randomly perturbed rule, the interleaved rule and sampling stratified in the single rule's
//! cells (`quad-stratified`), plus a reference, and writes the images, a labelled
//! side-by-side figure with 4× zoomed insets of a shadow edge ([`write_figure`], also used by
//! `envquad compare --render`), the rule pictures and a table of rule-building and render
//! times, shadow rays, errors and equal-time efficiency.

use crate::cmd_render::say;
use crate::common::{check_map_holds, folder_display, load_map, write_text, MapOptions, MeshOptions};
use crate::figure6::{render_jobs, tabulate, Job, Row};
use clap::Args;
use envquad::construct::{build, BuildParams, Method};
use envquad::envmap::EnvMap;
use envquad::render::figure::{compose, resize, Panel};
use envquad::render::{auto_exposure_stops, compare, Background, RenderMethod, RenderSettings, SceneAccel};
use envquad::rule::RuleSet;
use envquad::scene::{load_mesh, parse_mesh_bytes, FramingOptions, Scene, TriangleMesh};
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
    /// The environment map to light the scene with (`-`: standard input) [default: the embedded map].
    #[arg(long, value_name = "MAP")]
    pub env: Option<PathBuf>,
    /// How to read --env (as for `envquad build`).
    #[command(flatten)]
    pub map_opts: MapOptions,
    /// A mesh (.obj or .ply) to render instead of the embedded Spot, framed on a ground plane
    /// as by `envquad render --mesh`.
    #[arg(long, value_name = "FILE")]
    pub mesh: Option<PathBuf>,
    /// How to turn the mesh before framing it (--mesh-up, --mesh-rotate).
    #[command(flatten)]
    pub mesh_opts: MeshOptions,
    /// Print one JSON object instead of the table and the list of files: `out` (the folder),
    /// `map`, `mesh`, `resolution`, `spp`, `seed`, `reference_rays`, `total_seconds`, `files`
    /// (the files written, relative to `out`) and `renders` (one object per render, as a row
    /// of results.csv: `method`, `name`, `preprocessing_seconds`, `render_seconds`,
    /// `shadow_rays_per_eye_ray`, `shadow_rays_per_pixel`, `culled_fraction`, `rmse` and
    /// `efficiency`, null for the reference).
    #[arg(long)]
    pub json: bool,
}

/// The embedded Spot (`assets/spot.obj`: +Y up, facing +Z, the framing camera's side).
pub fn embedded_mesh() -> Result<TriangleMesh> {
    parse_mesh_bytes(EMBEDDED_MESH, Path::new(EMBEDDED_MESH_NAME))
}

/// The demo's side-by-side figure, written as a PNG at `path`: one panel per render of
/// `rows` (tone-mapped at `exposure` stops; captioned with its label and method, seconds with
/// preprocessing, shadow rays per pixel and, where `errors` has one, its RMSE; a row without
/// is captioned as the reference), then one panel of the `rule_pictures` (width, height,
/// pixels) stacked, captioned `rules_label`; three panels a row.
pub fn write_figure(path: &Path, rows: &[Row], errors: &[Option<f64>], exposure: f32, rule_pictures: &[(usize, usize, &[[u8; 3]])], rules_label: &str) -> Result<()> {
    let (width, height) = rows.first().map(|r| (r.out.image.width, r.out.image.height)).ok_or_else(|| Error::invalid_argument("a figure needs at least one render"))?;
    // The inset: the window where the single rule's banding is worst (eye rays are shared,
    // so silhouettes agree and the difference lies in the shadows), 4× zoomed in every panel.
    let (cw, ch) = ((width / 16).max(1), (height / 16).max(1));
    let reference = rows.iter().zip(errors).find(|(_, e)| e.is_none()).map(|(r, _)| &r.out.image);
    let single = rows.iter().find(|r| r.job.method == RenderMethod::Quad).map(|r| &r.out.image);
    let window = match (single, reference) {
        (Some(s), Some(r)) => Some(crate::figure6::worst_window(s, r, cw, ch)),
        _ => None,
    };
    let mut panels = Vec::new();
    for (r, err) in rows.iter().zip(errors) {
        let s = &r.out.stats;
        let label = match err {
            None => format!("reference: MC env IS, S = {}\nrender {:.1} s, {:.0} rays/px", r.shadow_rays_per_eye_ray, s.seconds, s.shadow_rays_per_pixel()),
            Some(e) => format!(
                "{} ({})\nbuild {:.2} s, render {:.1} s, {:.0} rays/px\nRMSE {:.3e}, 1/(MSE s) {:.2e}",
                r.job.label,
                r.job.name,
                r.job.preprocess_s,
                s.seconds,
                s.shadow_rays_per_pixel(),
                e,
                1.0 / (e * e * s.seconds.max(1e-9))
            ),
        };
        let mut pixels = envquad::io::tonemap_to_srgb8(&r.out.image, exposure);
        if let Some(w) = window {
            crate::figure6::draw_inset(&mut pixels, width, height, w, cw, ch, 4);
        }
        panels.push(Panel { width, height, pixels, label });
    }
    if !rule_pictures.is_empty() {
        // The pictures stacked, each 2:1 (a lat-long map) and centred, as tall as its share
        // of the panel allows.
        let ph = (width / 2).min(height / rule_pictures.len());
        let pw = (2 * ph).min(width);
        let x0 = (width - pw) / 2;
        let mut px = vec![[40u8, 40, 40]; width * height];
        for (row, &(w, ht, pixels)) in rule_pictures.iter().enumerate() {
            let small = resize(pixels, w, ht, pw, ph)?;
            for y in 0..ph {
                let dst = (row * ph + y) * width + x0;
                px[dst..dst + pw].copy_from_slice(&small[y * pw..(y + 1) * pw]);
            }
        }
        panels.push(Panel { width, height, pixels: px, label: rules_label.to_string() });
    }
    let fig = compose(&panels, 4)?;
    envquad::io::write_png_rgb8(path, fig.width, fig.height, &fig.pixels)
}

fn build_rule(map: &EnvMap, method: Method, n: usize, m: usize, seed: u64, threads: Option<usize>) -> Result<(RuleSet, f64)> {
    let t = Instant::now();
    let p = BuildParams { method, n, m, seed, threads, ..BuildParams::default() };
    let set = build(map, &p, None)?.rules;
    Ok((set, t.elapsed().as_secs_f64()))
}

/// The files the demo writes into its folder.
const OUTPUT_FILES: [&str; 9] = ["rule_single.json", "rule_interleaved.json", "rule_balanced.json", "rule_balanced_interleaved.json", "rule_single.png", "rule_interleaved.png", "figure6.png", "results.md", "results.csv"];

/// XOR-ed into the seed of the reference's second half: its own scrambles.
const SECOND_REFERENCE_SCRAMBLE: u64 = 0x0005_eed2;

/// The renders of the balanced rules (beside the paper's), by file stem.
const BALANCED_FILES: [&str; 2] = ["quad-balanced", "quad-balanced-interleaved"];

/// `demo --json`'s object (see [`DemoArgs::json`]).
#[allow(clippy::too_many_arguments)]
fn demo_json(a: &DemoArgs, map: &EnvMap, mesh_name: &str, rows: &[Row], errors: &[Option<f64>], seconds: f64, resolution: [usize; 2], spp: usize, reference_rays: usize) -> serde_json::Value {
    let renders: Vec<serde_json::Value> = rows
        .iter()
        .zip(errors)
        .map(|(r, err)| {
            let s = &r.out.stats;
            let rmse = err.filter(|_| r.job.method != RenderMethod::Reference);
            serde_json::json!({
                "method": r.job.method.name(),
                "name": r.job.name,
                "preprocessing_seconds": r.job.preprocess_s,
                "render_seconds": s.seconds,
                "shadow_rays_per_eye_ray": r.shadow_rays_per_eye_ray,
                "shadow_rays_per_pixel": s.shadow_rays_per_pixel(),
                "culled_fraction": s.culled_fraction(),
                "rmse": rmse,
                "efficiency": rmse.map(|e| 1.0 / (e * e * s.seconds.max(1e-9))),
            })
        })
        .collect();
    let mut files: Vec<String> = OUTPUT_FILES.iter().map(|f| f.to_string()).collect();
    for r in rows {
        files.extend(["exr", "png", "json"].map(|e| format!("{}.{e}", r.job.file)));
    }
    serde_json::json!({
        "out": a.out.display().to_string(),
        "map": map.source.file,
        "mesh": mesh_name,
        "resolution": resolution,
        "spp": spp,
        "seed": a.seed,
        "reference_rays": reference_rays,
        "total_seconds": seconds,
        "files": files,
        "renders": renders,
    })
}

/// Refuses, before the folder is created or any rule built, what would fail half-way: no
/// reference shadow rays (or more than the sampler takes), no threads, an output folder that
/// is a file, or an output file in it that cannot be replaced (a directory, a FIFO).
fn check_args(a: &DemoArgs, reference_rays: usize) -> Result<()> {
    a.mesh_opts.rotate_deg()?;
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
        let renders = [RenderMethod::Rqmc, RenderMethod::Quad, RenderMethod::QuadPerturbed, RenderMethod::QuadInterleaved, RenderMethod::QuadStratified, RenderMethod::Reference];
        let mut files: Vec<PathBuf> = OUTPUT_FILES.iter().map(|f| a.out.join(f)).collect();
        for stem in renders.iter().map(|m| m.name()).chain(BALANCED_FILES) {
            files.extend(crate::cmd_render::output_paths(&a.out.join(format!("{stem}.exr"))));
        }
        let outputs: Vec<(&str, &Path)> = files.iter().map(|f| ("--out", f.as_path())).collect();
        let inputs: Vec<(&str, &Path)> = [("--env", &a.env), ("--mesh", &a.mesh)].into_iter().filter_map(|(what, p)| p.as_deref().map(|p| (what, p))).collect();
        crate::common::check_outputs(&inputs, &outputs)?;
    }
    Ok(())
}

pub fn run(a: DemoArgs) -> Result<()> {
    let t_start = Instant::now();
    let (width, height, spp) = if a.quick { (160, 120, 4) } else { (640, 480, 16) };
    let reference_rays = a.reference_rays.unwrap_or(64);
    let (n, m, s_rqmc) = (32, 16, 32);
    let reference_half = reference_rays.div_ceil(2);
    check_args(&a, reference_rays)?;
    // The map and the mesh are read, and the map checked to hold the rules, before the
    // output folder is made: a bad input leaves nothing behind.
    let map = load_map(a.env.as_deref(), &a.map_opts)?;
    check_map_holds(&map, &envquad::construct::PixelField::new(&map, Default::default()).total, n, "demo")?;
    let (mesh, mesh_name) = match &a.mesh {
        Some(p) => (load_mesh(p)?, p.display().to_string()),
        None => (embedded_mesh()?, EMBEDDED_MESH_NAME.to_string()),
    };
    let mesh = a.mesh_opts.apply(mesh)?;
    let scene = Scene::framed(mesh, &mesh_name, &FramingOptions { width, height, ..Default::default() })?;
    let accel = SceneAccel::build(&scene)?;
    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(&a.out, e))?;
    let path = |f: &str| a.out.join(f);

    if !a.quiet {
        eprintln!("building rules: single N = {n}, interleaved M = {m} × N = {n}, balanced N = {n} and M = {m} × N = {n} ...");
    }
    let (single, single_s) = build_rule(&map, Method::Incremental, n, 1, a.seed, a.threads)?;
    let (inter, inter_s) = build_rule(&map, Method::Interleaved, n, m, a.seed, a.threads)?;
    let (balanced, balanced_s) = build_rule(&map, Method::Balanced, n, 1, a.seed, a.threads)?;
    let (bal_inter, bal_inter_s) = build_rule(&map, Method::BalancedInterleaved, n, m, a.seed, a.threads)?;
    envquad::rule::write_rule_file(&path("rule_single.json"), &single)?;
    envquad::rule::write_rule_file(&path("rule_interleaved.json"), &inter)?;
    envquad::rule::write_rule_file(&path("rule_balanced.json"), &balanced)?;
    envquad::rule::write_rule_file(&path("rule_balanced_interleaved.json"), &bal_inter)?;
    let overlay = |set: &RuleSet, cells: bool| rule_overlay(&map, set, &OverlayOptions { width: 1024, cells, ..Default::default() });
    let (ow, oh, single_px) = overlay(&single, true);
    envquad::io::write_png_rgb8(&path("rule_single.png"), ow, oh, &single_px)?;
    let (_, _, inter_px) = overlay(&inter, false);
    envquad::io::write_png_rgb8(&path("rule_interleaved.png"), ow, oh, &inter_px)?;

    let settings = RenderSettings { spp, seed: a.seed, background: Background::Env, cull_below_horizon: true, threads: a.threads, cancel: None };
    let job = |method: RenderMethod, label: &str, rules, preprocess_s, shadow_rays| Job::new(method, method.name(), label, method.name(), rules, preprocess_s, shadow_rays);
    let jobs = vec![
        job(RenderMethod::Rqmc, "Monte Carlo with environment importance sampling", None, 0.0, s_rqmc),
        job(RenderMethod::Quad, "single rule", Some(&single), single_s, n),
        job(RenderMethod::QuadPerturbed, "perturbed rule", Some(&single), single_s, n),
        job(RenderMethod::QuadInterleaved, "interleaved rule", Some(&inter), inter_s, n),
        job(RenderMethod::QuadStratified, "stratified in the rule's cells", Some(&single), single_s, n),
        Job::new(RenderMethod::Quad, "balanced", "balanced rule", BALANCED_FILES[0], Some(&balanced), balanced_s, n),
        Job::new(RenderMethod::QuadInterleaved, "balanced-interleaved", "balanced interleaved rule", BALANCED_FILES[1], Some(&bal_inter), bal_inter_s, n),
        job(RenderMethod::Reference, "reference", None, 0.0, reference_half),
    ];
    let mut rows = render_jobs(&scene, &accel, &map, &settings, jobs, a.seed, a.quiet)?;
    // The reference: two halves with independent scrambles (same eye rays), averaged; its own
    // RMSE is half the RMSE between them.
    let second = render_jobs(&scene, &accel, &map, &settings, vec![job(RenderMethod::Reference, "reference", None, 0.0, reference_rays - reference_half)], a.seed ^ SECOND_REFERENCE_SCRAMBLE, a.quiet)?;
    let second = &second.first().expect("one render").out;
    let first = rows.last_mut().expect("eight renders");
    let reference_rmse = 0.5 * compare(&first.out.image, &second.image)?.rmse;
    let (w1, w2) = (reference_half as f32 / reference_rays as f32, (reference_rays - reference_half) as f32 / reference_rays as f32);
    for (p, q) in first.out.image.data.iter_mut().zip(&second.image.data) {
        *p = [0, 1, 2].map(|c| w1 * p[c] + w2 * q[c]);
    }
    let s2 = &second.stats;
    let s = &mut first.out.stats;
    (s.shadow_rays, s.shadow_rays_culled, s.seconds) = (s.shadow_rays + s2.shadow_rays, s.shadow_rays_culled + s2.shadow_rays_culled, s.seconds + s2.seconds);
    first.shadow_rays_per_eye_ray = reference_rays;
    let reference = first.out.image.clone();
    let exposure = auto_exposure_stops(&reference);

    // Images, errors, the figure.
    let mut md = format!(
        "# envquad demo: Kollig & Keller Figure 6\n\n{} on a plane under {}, {width}×{height}, {spp} eye rays per pixel, seed {}, {}.\n\n",
        mesh_name.trim_start_matches("embedded:"),
        map.source.file.trim_start_matches("embedded:"),
        a.seed,
        crate::common::count(rows[0].out.stats.threads, "thread")
    );
    let extra = serde_json::json!({ "resolution": [width, height], "spp": spp });
    let (table, csv, errors) = tabulate(&rows, &reference, &a.out, exposure, &extra, (reference_rays >= 2).then_some(reference_rmse))?;
    // The table names methods by their command-line names; rqmc's says what it is.
    md.push_str(&table.replacen("| rqmc |", "| rqmc: Monte Carlo with environment importance sampling |", 1));
    // The rule pictures' maps, without their legend strips.
    let map_h = ow / 2;
    let pictures = [(ow, map_h, &single_px[..ow * map_h]), (ow, map_h, &inter_px[..ow * map_h])];
    write_figure(&path("figure6.png"), &rows, &errors, exposure, &pictures, &format!("rules: single N = {n} (top),\ninterleaved {m} × {n} (bottom)"))?;
    let (cw, ch) = ((width / 16).max(1), (height / 16).max(1)); // write_figure's inset window

    md.push_str(&format!(
        "\nPreprocessing is the rule construction (single rule: incremental scheme; interleaved: §4.2, k = 4 rounds; balanced: compact emitters \
         separated, the rest in equal-energy power cells, and M such rules for balanced-interleaved; docs/FORMAT.md, \"Balanced rules\"). \
         Render seconds are the image loop alone; the efficiency is 1 / (MSE × render seconds), higher is better at equal time. \
         quad-stratified draws one shadow ray per cell of the single rule, proportionally to the luminance inside the cell, each cell's draws stratified over the pixel's eye rays (unbiased). \
         The insets zoom 4× into the {cw}×{ch} window where the single rule's error times the reference's contrast is largest (a shadow edge; outlined in each panel). Every render uses the same eye rays (same seed and spp), so RMSE measures the \
         shadow-ray estimator, not anti-aliasing noise. The reference is rqmc with env sampling at {reference_rays} shadow rays per \
         eye ray ({}× the comparison's 32), lowered from `envquad render --method reference`'s default 256 to keep the demo near a \
         minute on two cores: the mean of two halves with independent scrambles, whose own RMSE, half the RMSE between them \
         ({reference_rmse:.4e}), adds to every RMSE above in squares; the last two columns take it out, √(RMSE² − {reference_rmse:.4e}²). \
         Total demo time {:.1} s.\n",
        reference_rays / s_rqmc,
        t_start.elapsed().as_secs_f64()
    ));
    write_text(&path("results.md"), &md)?;
    write_text(&path("results.csv"), &csv)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&demo_json(&a, &map, &mesh_name, &rows, &errors, t_start.elapsed().as_secs_f64(), [width, height], spp, reference_rays)).expect("JSON serializes"));
        return Ok(());
    }
    if !a.quiet {
        say(md.trim_end());
    }
    say(&format!("wrote to {}:", folder_display(&a.out)));
    say("  figure6.png                      the comparison (rqmc, single, perturbed, interleaved, stratified, balanced, balanced interleaved, reference, rules)");
    say("  {rqmc,quad,quad-perturbed,quad-interleaved,quad-stratified,quad-balanced,quad-balanced-interleaved,reference}.{exr,png,json}   the renders");
    say("  rule_single.{json,png}, rule_interleaved.{json,png}   the rules and their pictures; rule_balanced.json, rule_balanced_interleaved.json");
    say("  results.md, results.csv          build and render times, shadow rays per pixel, RMSE against the reference, efficiency");
    Ok(())
}
