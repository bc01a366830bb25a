//! `envquad render (--scene FILE | --mesh FILE) [--env MAP] [--rule RULE] --method M -o OUT.exr`.
//!
//! Scene-file values are defaults that flags override. Writes OUT.exr (linear), OUT.png
//! (tone-mapped) and OUT.json (settings and statistics), each atomically, and prints one
//! line of statistics. Formats and methods: docs/RENDER.md.

use crate::common::{check_exposure, check_outputs, check_rule_for_map, count, has_extension, load_map, recorded_rgbe, show_progress, write_text, MapOptions, MeshOptions};
use clap::Args;
use envquad::image::RgbImage;
use envquad::render::{
    auto_exposure_stops, build_rule_for, compare, make_lighting, render, Background, ImageError, RenderMethod, RenderOutput, RenderSettings,
    RqmcSampling, SceneAccel, DEFAULT_INTERLEAVED_RULES, REFERENCE_SHADOW_RAYS,
};
use envquad::scene::{load_mesh, FramingOptions, Scene, SceneDescription, DEFAULT_RESOLUTION};
use envquad::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

// `--scene` or `--mesh`, exactly one: clap requires it (the usage line shows
// `<--scene <FILE>|--mesh <FILE>>`) and refuses neither or both before any work.
#[derive(Args)]
#[command(group(clap::ArgGroup::new("scene_or_mesh").required(true).args(["scene", "mesh"])))]
pub struct RenderArgs {
    /// Scene file (TOML; format in docs/RENDER.md). Its values are defaults the flags override.
    /// One of --scene and --mesh is required.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// A mesh (.obj or .ply) to frame automatically: on a ground plane, seen from a 3/4 view.
    /// One of --scene and --mesh is required.
    #[arg(long, value_name = "FILE")]
    pub mesh: Option<PathBuf>,
    /// How to turn the --mesh file before framing it (--mesh-up, --mesh-rotate).
    #[command(flatten)]
    pub mesh_opts: MeshOptions,
    /// The environment map (`-`: standard input) [default: the --scene file's, else the embedded map]. --rotate,
    /// --up and --projection default to the scene file's [environment] values.
    #[arg(long)]
    pub env: Option<PathBuf>,
    /// How to read the map (as for `envquad build`).
    #[command(flatten)]
    pub map_opts: MapOptions,
    /// Rule file for the quad methods (`-`: standard input) [default: the scene file's, else one is built on the
    /// fly: N = --shadow-rays lights, M = --rules separate rules for quad-interleaved].
    #[arg(long)]
    pub rule: Option<PathBuf>,
    /// quad (one rule, Eq. 2), quad-perturbed (§4.1), quad-interleaved (§4.2),
    /// quad-stratified (one ray per cell of the rule, drawn in the cell: unbiased), rqmc (the
    /// paper's baseline), reference (rqmc, env sampling, 256 shadow rays per eye ray unless
    /// --shadow-rays is given), engine (a budgeted rule as a real-time engine draws it: its K
    /// lights shadowed, its SH residual unshadowed; `quad` does the same for a budgeted rule)
    /// [default: the scene file's, else engine for a budgeted --rule, else quad-interleaved].
    #[arg(long, value_parser = ["quad", "quad-perturbed", "quad-interleaved", "quad-stratified", "rqmc", "reference", "engine"])]
    pub method: Option<String>,
    /// Eye rays per pixel, stratified jittered [default: the scene file's, else 16].
    #[arg(long)]
    pub spp: Option<usize>,
    /// Shadow rays per eye ray: S for rqmc/reference, N for a rule built on the fly
    /// [default: the scene file's [render] shadow_rays, else 32; for reference always 256
    /// (the scene file's value does not apply to it)].
    #[arg(long)]
    pub shadow_rays: Option<usize>,
    /// Separate rules M of an interleaved rule built on the fly.
    #[arg(long = "rules", default_value_t = DEFAULT_INTERLEAVED_RULES)]
    pub m: usize,
    /// rqmc directions: env (proportional to the map) or cosine (cosine-weighted hemisphere)
    /// [default: the scene file's, else env].
    #[arg(long, value_parser = ["env", "cosine"])]
    pub sampling: Option<String>,
    /// Image size WxH [default: the scene file's, else 640x480].
    #[arg(long)]
    pub resolution: Option<String>,
    /// Seed: the same seed gives the same image bit for bit, on any number of threads.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// What camera rays that miss show: env or none (black) [default: the scene file's, else env].
    #[arg(long, value_parser = ["env", "none"])]
    pub background: Option<String>,
    /// Exposure of the PNG in stops [default: median luminance → 0.18].
    #[arg(long, allow_negative_numbers = true)]
    pub exposure: Option<f32>,
    /// Print RMSE and relative MSE against this image (e.g. a reference render).
    #[arg(long)]
    pub compare: Option<PathBuf>,
    /// Output image (.exr); OUT.png and OUT.json are written next to it.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Print the sidecar JSON to stdout instead of the summary line.
    #[arg(long)]
    pub json: bool,
    /// No progress bar, no summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Parses `WxH`.
pub fn parse_resolution(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::invalid_argument(format!("--resolution must be WxH with both in 1..=16384, e.g. 640x480; got '{s}'"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (usize, usize) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// Checks that an output path names an .exr file, before any work (its folder and the
/// sidecars' locations are checked by [`check_render_outputs`]).
pub fn check_output(path: &Path) -> Result<()> {
    if crate::stdio::is_dash(path) {
        return Err(Error::invalid_argument("-o -: a render is three files (an .exr image, a .png preview and a .json sidecar beside it) and cannot go to standard output; give -o a name ending in .exr"));
    }
    if !has_extension(path, "exr") {
        return Err(Error::invalid_argument(format!("-o {}: the output must be an .exr file (a .png and a .json are written next to it)", path.display())));
    }
    Ok(())
}

/// The three files a render writes: OUT.exr and its sidecars OUT.png and OUT.json.
pub fn output_paths(exr: &Path) -> [PathBuf; 3] {
    [exr.to_path_buf(), exr.with_extension("png"), exr.with_extension("json")]
}

/// Refuses, before any work, a render whose image or sidecars would replace one of its
/// inputs (`inputs`, as [`check_outputs`] takes them) or cannot be written where asked.
pub fn check_render_outputs(exr: &Path, inputs: &[(&str, &Path)]) -> Result<()> {
    let [exr, png, json] = output_paths(exr);
    check_outputs(inputs, &[("-o", &exr), ("the PNG sidecar", &png), ("the JSON sidecar", &json)])
}

/// Shadow rays per eye ray: `--shadow-rays`, else the scene's `[render] shadow_rays`, else
/// 32 — except that `reference` takes only `--shadow-rays` and is otherwise 256
/// ([`REFERENCE_SHADOW_RAYS`]): a scene's value is tuned for the methods it compares, and
/// a reference that took it would silently be as noisy as they are.
pub fn shadow_rays_for(method: RenderMethod, flag: Option<usize>, scene: Option<usize>) -> usize {
    match (method, flag) {
        (_, Some(r)) => r,
        (RenderMethod::Reference, None) => REFERENCE_SHADOW_RAYS,
        (_, None) => scene.unwrap_or(32),
    }
}

/// The map options of a render: the flags, else the scene file's `[environment]` values.
fn map_options(flags: &MapOptions, env: Option<&envquad::scene::EnvironmentDesc>) -> MapOptions {
    let mut o = flags.clone();
    if let Some(e) = env {
        o.up = o.up.or(Some(e.up));
        o.rotate_deg = o.rotate_deg.or(Some(e.rotate_deg));
        o.projection = o.projection.or(e.projection);
    }
    o
}

/// Writes OUT.exr, OUT.png (at `exposure` stops) and OUT.json, all or nothing (an
/// [`envquad::io::OutputBatch`]: a sidecar that cannot be written leaves no image behind);
/// returns the PNG and JSON paths.
pub fn write_outputs(exr: &Path, image: &RgbImage, exposure: f32, sidecar: &serde_json::Value) -> Result<(PathBuf, PathBuf)> {
    let [exr, png, json] = output_paths(exr);
    let mut batch = envquad::io::OutputBatch::new();
    batch.stage(&exr, |p| envquad::io::write_exr(p, image))?;
    batch.stage(&png, |p| envquad::io::write_png_tonemapped(p, image, exposure))?;
    batch.stage(&json, |p| write_text(p, &(serde_json::to_string_pretty(sidecar).expect("JSON values serialise") + "\n")))?;
    batch.commit()?;
    Ok((png, json))
}

/// The statistics part of a sidecar.
pub fn stats_json(out: &RenderOutput) -> serde_json::Value {
    let s = &out.stats;
    serde_json::json!({
        "eye_rays": s.eye_rays,
        "eye_rays_missed": s.eye_rays_missed,
        "shadow_rays": s.shadow_rays,
        "shadow_rays_culled": s.shadow_rays_culled,
        "culled_fraction": s.culled_fraction(),
        "shadow_rays_per_pixel": s.shadow_rays_per_pixel(),
        "render_seconds": s.seconds,
        "mrays_per_s": s.mrays_per_s(),
        "threads": s.threads,
    })
}

/// Prints a line to stdout; a closed pipe (`envquad render … | head -1`) is not an error,
/// everything has been written by then.
pub fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{line}");
}

/// The one-line summary of a render.
pub fn summary_line(label: &str, out: &RenderOutput) -> String {
    let s = &out.stats;
    format!(
        "{label}: {} eye rays, {:.2} M shadow rays traced, {:.2} M culled ({:.1}%), {:.0} shadow rays/pixel, {:.3} s, {:.1} Mrays/s ({})",
        s.eye_rays,
        s.shadow_rays as f64 / 1e6,
        s.shadow_rays_culled as f64 / 1e6,
        100.0 * s.culled_fraction(),
        s.shadow_rays_per_pixel(),
        s.seconds,
        s.mrays_per_s(),
        crate::common::count(s.threads, "thread")
    )
}

/// A progress bar over image rows, drawn only on a terminal.
pub fn row_progress(rows: usize, quiet: bool, what: &str) -> Option<indicatif::ProgressBar> {
    show_progress(quiet).then(|| {
        let b = indicatif::ProgressBar::new(rows as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(&format!("{{spinner}} {what} [{{bar:30}}] {{pos}}/{{len}} rows ({{elapsed}}, eta {{eta}})"))
                .expect("valid template")
                .progress_chars("=> "),
        );
        b
    })
}

/// Every file a render reads: the flags' and the scene file's (its meshes, map and rule).
fn render_inputs<'a>(a: &'a RenderArgs, desc: Option<&'a SceneDescription>) -> Vec<(&'static str, &'a Path)> {
    let mut inputs: Vec<(&'static str, &'a Path)> = Vec::new();
    let flags = [("--scene", &a.scene), ("--mesh", &a.mesh), ("--env", &a.env), ("--rule", &a.rule), ("--compare", &a.compare)];
    inputs.extend(flags.into_iter().filter_map(|(what, p)| p.as_deref().map(|p| (what, p))));
    if let Some(d) = desc {
        inputs.extend(d.meshes.iter().map(|m| ("a mesh of the scene file", m.path.as_path())));
        inputs.extend(d.environment.iter().map(|e| ("the scene file's map", e.path.as_path())));
        inputs.extend(d.rule.iter().map(|r| ("the scene file's rule", r.as_path())));
    }
    inputs
}

pub fn run(a: RenderArgs) -> Result<()> {
    let t_start = Instant::now();
    check_output(&a.output)?;
    check_exposure(a.exposure)?;
    if a.scene.is_some() && (a.mesh_opts.mesh_rotate.is_some() || a.mesh_opts.mesh_up != "y") {
        return Err(Error::invalid_argument("--mesh-up and --mesh-rotate turn a --mesh file; a scene file's meshes are turned by their own rotate_deg (docs/RENDER.md)"));
    }
    a.mesh_opts.rotate_deg()?;
    let desc = match &a.scene {
        Some(p) => Some(SceneDescription::load(p)?),
        None => None,
    };
    check_render_outputs(&a.output, &render_inputs(&a, desc.as_ref()))?;
    let defaults = desc.as_ref().map(|d| d.render.clone()).unwrap_or_default();
    let scene_ctx = |m: String| match &a.scene {
        Some(p) => Error::invalid_input(p.display().to_string(), m),
        None => Error::invalid_argument(m),
    };
    let rule_path = a.rule.clone().or(desc.as_ref().and_then(|d| d.rule.clone()));
    // Without a method, a rule is read first: a budgeted rule (one with a residual) renders
    // as an engine does, any other with quad-interleaved.
    let mut early_rule = None;
    if let (None, None, Some(p)) = (&a.method, &defaults.method, &rule_path) {
        early_rule = Some(crate::common::read_rule(p)?);
    }
    let default_method = if early_rule.as_ref().is_some_and(|s: &envquad::rule::RuleSet| s.residual.is_some()) { "engine" } else { "quad-interleaved" };
    let method_name = a.method.clone().or(defaults.method.clone()).unwrap_or_else(|| default_method.into());
    let method = RenderMethod::parse(&method_name).map_err(|e| scene_ctx(format!("[render] method: {}", e.to_string().trim_start_matches("invalid argument: "))))?;
    let sampling_name = a.sampling.clone().or(defaults.sampling.clone()).unwrap_or_else(|| "env".into());
    let sampling = RqmcSampling::parse(&sampling_name).map_err(|e| scene_ctx(format!("[render] sampling: {}", e.to_string().trim_start_matches("invalid argument: "))))?;
    let background_name = a.background.clone().or(defaults.background.clone()).unwrap_or_else(|| "env".into());
    let background = Background::parse(&background_name).map_err(|e| scene_ctx(format!("[render] background: {}", e.to_string().trim_start_matches("invalid argument: "))))?;
    let spp = a.spp.or(defaults.spp).unwrap_or(16);
    if spp == 0 {
        return Err(Error::invalid_argument("--spp must be at least 1"));
    }
    let shadow_rays = shadow_rays_for(method, a.shadow_rays, defaults.shadow_rays);
    if shadow_rays == 0 {
        return Err(Error::invalid_argument("--shadow-rays must be at least 1"));
    }
    let seed = a.seed.or(defaults.seed).unwrap_or(1);
    let (width, height) = match &a.resolution {
        Some(r) => parse_resolution(r)?,
        None => desc.as_ref().and_then(|d| d.resolution).unwrap_or(DEFAULT_RESOLUTION),
    };

    // Scene.
    let t0 = Instant::now();
    let (scene, scene_name) = match (&desc, &a.mesh) {
        (Some(d), _) => (d.build_scene(width, height)?, d.file.display().to_string()),
        (None, Some(m)) => {
            let mesh = a.mesh_opts.apply(load_mesh(m)?)?;
            let name = m.display().to_string();
            (Scene::framed(mesh, &name, &FramingOptions { width, height, ..Default::default() })?, name)
        }
        // Refused by clap already (the group of the two is required).
        (None, None) => return Err(Error::invalid_argument("nothing to render: give --scene FILE (a scene file) or --mesh FILE (a mesh to frame)")),
    };
    let scene_seconds = t0.elapsed().as_secs_f64();

    // Map.
    let env_desc = desc.as_ref().and_then(|d| d.environment.clone());
    let mut map_opts = map_options(&a.map_opts, env_desc.as_ref());
    let map_path = a.env.clone().or(env_desc.map(|e| e.path));
    // A rule read before the map, so that the map is decoded as the rule's was (--rgbe,
    // --color-space).
    let rule_file = match (&rule_path, method.uses_rule(), early_rule) {
        (Some(_), true, Some(set)) => Some(set),
        (Some(p), true, None) => Some(crate::common::read_rule(p)?),
        _ => None,
    };
    if let Some(set) = &rule_file {
        map_opts.rgbe = map_opts.rgbe.or(recorded_rgbe(&set.source));
        map_opts.color_space = map_opts.color_space.or(set.source.color.as_ref().map(|c| c.working_space.clone()));
    }
    let t0 = Instant::now();
    let map = load_map(map_path.as_deref(), &map_opts)?;
    let map_seconds = t0.elapsed().as_secs_f64();

    // Rule.
    let t0 = Instant::now();
    let (rules, rule_source) = if method.uses_rule() {
        match (rule_file, &rule_path) {
            (Some(set), Some(p)) => {
                check_rule_for_map(&map, &set, p)?;
                (Some(set), crate::stdio::shown(p))
            }
            _ => {
                let bar = show_progress(a.quiet).then(|| {
                    let b = indicatif::ProgressBar::new_spinner();
                    b.set_message(format!("building a rule for {}", method.name()));
                    b.enable_steady_tick(std::time::Duration::from_millis(120));
                    b
                });
                let set = build_rule_for(method, &map, shadow_rays, a.m, seed)?;
                if let Some(b) = bar {
                    b.finish_and_clear();
                }
                (Some(set), "built on the fly".to_string())
            }
        }
    } else {
        (None, String::new())
    };
    let rule_seconds = t0.elapsed().as_secs_f64();
    // The library names a rule it was handed "rule"; name the file.
    let lighting = make_lighting(method, rules.as_ref(), &map, sampling, shadow_rays, seed).map_err(|e| match (e, &rule_path) {
        (Error::InvalidInput { context, message }, Some(p)) if context == "rule" => Error::invalid_input(p.display().to_string(), message),
        (e, _) => e,
    })?;

    // Geometry.
    let accel = SceneAccel::build(&scene)?;
    let ast = accel.stats();
    if !a.quiet && !a.json && (ast.skipped_degenerate > 0 || ast.skipped_nonfinite > 0) {
        eprintln!(
            "note: skipped {} degenerate and {} non-finite triangle(s) of {}",
            ast.skipped_degenerate, ast.skipped_nonfinite, ast.triangles
        );
    }

    let settings = RenderSettings { spp, seed, background, cull_below_horizon: true, threads: a.threads, cancel: None };
    let bar = row_progress(height, a.quiet || a.json, method.name());
    let cb = |rows: usize| {
        if let Some(b) = &bar {
            b.set_position(rows as u64);
        }
    };
    // The image to compare with is read before the render, so that a bad one fails at once.
    let reference = a.compare.as_deref().map(|p| read_reference(p, width, height)).transpose()?;
    let out = render(&scene, &accel, lighting.as_ref(), &map, &settings, Some(&cb))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }

    // Its size was checked against the render's by `read_reference`.
    let comparison: Option<ImageError> = reference.as_ref().map(|r| compare(&out.image, r)).transpose()?;
    let exposure = a.exposure.unwrap_or_else(|| auto_exposure_stops(&out.image));
    let mut sidecar = serde_json::json!({
        "output": a.output.display().to_string(),
        "method": method.name(),
        "estimator": lighting.describe(),
        "scene": scene_name,
        "mesh_rotate_deg": if a.mesh.is_some() { serde_json::json!(a.mesh_opts.rotate_deg()?) } else { serde_json::Value::Null },
        "triangles": ast,
        "map": map.source.file,
        "map_rotate_deg": map.world_from_env.rotate_deg,
        "rule": rule_source,
        "resolution": [width, height],
        "spp": spp,
        "shadow_rays_per_eye_ray": lighting.samples_per_evaluation(),
        "sampling": if method == RenderMethod::Rqmc { sampling.name() } else if method == RenderMethod::Reference { "env" } else { "" },
        "seed": seed,
        "background": background.name(),
        "exposure_stops": exposure,
        "stats": stats_json(&out),
        "seconds": {
            "scene": scene_seconds,
            "map": map_seconds,
            "rule": rule_seconds,
            "bvh": ast.build_seconds,
            "render": out.stats.seconds,
            "total": t_start.elapsed().as_secs_f64(),
        },
    });
    if let (Some(c), Some(p)) = (&comparison, &a.compare) {
        sidecar["compare"] = serde_json::json!({ "against": p.display().to_string(), "rmse": c.rmse, "relative_mse": c.relative_mse });
    }
    let (png, json) = write_outputs(&a.output, &out.image, exposure, &sidecar)?;
    if a.json {
        say(&serde_json::to_string_pretty(&sidecar).expect("serialises"));
    } else if !a.quiet {
        say(&summary_line(&format!("rendered {} ({width}x{height}, {}, {spp} spp)", a.output.display(), lighting.describe()), &out));
        if let (Some(c), Some(p)) = (&comparison, &a.compare) {
            say(&format!("compared with {}: RMSE {:.6e}, relative MSE {:.6e}", p.display(), c.rmse, c.relative_mse));
        }
        say(&format!("wrote {}, {}, {}", a.output.display(), png.display(), json.display()));
    }
    Ok(())
}

/// The image `--compare` names, checked against the render's size. NaN or infinite pixels
/// are an error of their own: a reference must be finite, and the map's `--zero-nonfinite`
/// does not apply to it.
fn read_reference(path: &Path, width: usize, height: usize) -> Result<RgbImage> {
    let opts = envquad::io::ReadOptions { nonfinite: envquad::io::NonFinitePolicy::Zero, ..Default::default() };
    let loaded = envquad::io::read_image(path, &opts)?;
    let bad = loaded.meta.zeroed_nonfinite_pixels;
    if bad > 0 {
        let verb = if bad == 1 { "is" } else { "are" };
        return Err(Error::invalid_input(path.display().to_string(), format!("{} of the image to compare with {verb} NaN or infinite; a reference must be finite", count(bad as usize, "pixel"))));
    }
    if (loaded.image.width, loaded.image.height) != (width, height) {
        let (w, h) = (loaded.image.width, loaded.image.height);
        return Err(Error::invalid_input(path.display().to_string(), format!("the image to compare with is {w}x{h}, the render {width}x{height}")));
    }
    Ok(loaded.image)
}
