//! `envquad compare MAP… --methods … -n 16,32,…,1024 --out DIR`: envquad's rules against the
//! peers on the same maps, in one run — the numbers and plots of the paper's Figures 3, 5
//! and 6 (`docs/RESULTS.md` is made by `scripts/results.sh`, which calls this).
//!
//! Writes into DIR: `quality.csv` (one row per map, method and N: build seconds and the
//! metrics of `envquad eval`), `slopes.csv`, `figure5.csv`, `large.csv`, `render.csv`,
//! `summary.md` (every table), `plots/*.{png,svg}` and `renders/<scene>/*` (with `--render`:
//! Spot under each map and every `--render-scene`, each with its renders and a side-by-side
//! `figure6.png` drawn by the demo's [`crate::cmd_demo::write_figure`]).

use crate::common::{check_map_holds, check_outputs, csv_field, folder_display, load_embedded, loglog_slope, time_build, upsampled_with_sun, write_text, MapOptions, MeshOptions};
use crate::figure6::{render_jobs, tabulate, Job};
use clap::Args;
use envquad::construct::{BuildParams, HistoryRow, Method};
use envquad::envmap::EnvMap;
use envquad::eval::{evaluate, EvalOptions, RuleMetrics};
use envquad::plot::{Plot, Scale, Series, Style};
use envquad::render::{auto_exposure_stops, Background, RenderMethod, RenderSettings, RqmcSampling, SceneAccel};
use envquad::rule::RuleSet;
use envquad::scene::{load_mesh, FramingOptions, Scene};
use envquad::viz::{rule_overlay, OverlayOptions};
use envquad::{Error, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args)]
pub struct CompareArgs {
    /// Maps to compare on [default: the embedded map].
    pub maps: Vec<PathBuf>,
    /// Methods, comma-separated: incremental, lloyd, median-cut, variance-min.
    #[arg(long, value_delimiter = ',', default_value = "incremental,lloyd,median-cut,variance-min")]
    pub methods: Vec<String>,
    /// Numbers of lights N, comma-separated.
    #[arg(short = 'n', long = "lights", value_delimiter = ',', default_value = "16,32,64,128,256,512,1024", value_parser = crate::common::positive_count)]
    pub ns: Vec<usize>,
    /// Spherical Fibonacci normals of the irradiance error.
    #[arg(long, default_value_t = 4096)]
    pub normals: usize,
    /// The paper's Figure 5 on every map: an interleaved rule of M×N (the paper's is 4x32),
    /// its separate and composite max weight and decentration over the rounds; "none" skips it.
    #[arg(long, default_value = "4x32")]
    pub figure5: String,
    /// Rounds k of the Figure 5 interleaved rule.
    #[arg(long, default_value_t = 8)]
    pub rounds: usize,
    /// Also time every method at N = 256 on an 8192×4096 map: the first map upsampled ×8
    /// plus a 0.5° sun (the map of `envquad bench`).
    #[arg(long)]
    pub large: bool,
    /// Render the Figure 6 table and figure of Spot (the embedded mesh, as in `envquad demo`)
    /// under each of the maps.
    #[arg(long)]
    pub render: bool,
    /// More Figure 6 scenes: MESH,MAP (the mesh framed on a plane as `envquad render --mesh`
    /// frames it, with its default --mesh-rotate); append ,z for a Z-up mesh. Repeatable;
    /// implies --render.
    #[arg(long = "render-scene")]
    pub render_scenes: Vec<String>,
    /// Resolution of the Figure 6 renders.
    #[arg(long, default_value = "320x240")]
    pub resolution: String,
    /// Eye rays per pixel of the Figure 6 renders.
    #[arg(long, default_value_t = 16)]
    pub spp: usize,
    /// Shadow rays per eye ray of the Figure 6 references (rqmc, env sampling).
    #[arg(long, default_value_t = 256)]
    pub reference_rays: usize,
    /// Seed of rules and renders.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder (created if missing).
    #[arg(long = "out")]
    pub out: PathBuf,
    /// No progress lines.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print one JSON object instead of the summary: `out` (the folder), `files` (the files
    /// written in it, relative to it) and `summary_md` (summary.md's text).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub map_opts: MapOptions,
}

/// One (map, method, N) measurement.
struct QualityRow {
    map: String,
    method: Method,
    n: usize,
    build_s: f64,
    m: RuleMetrics,
}

/// A file-name-safe stem of a map or mesh name (`embedded:` dropped, other characters `_`).
fn stem_of(name: &str) -> String {
    let base = Path::new(name.trim_start_matches("embedded:")).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| name.to_string());
    base.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '-' { c } else { '_' }).collect()
}

fn stem(map: &EnvMap) -> String {
    stem_of(&map.source.file)
}

fn parse_methods(names: &[String]) -> Result<Vec<Method>> {
    names
        .iter()
        .map(|s| match Method::parse(s.trim()) {
            Some(Method::Interleaved) => Err(Error::invalid_argument("--methods: interleaved rules are compared in --figure5 and --render, not per N")),
            Some(m) => Ok(m),
            None => Err(Error::invalid_argument(format!("--methods: unknown method '{s}' (incremental, lloyd, median-cut, variance-min)"))),
        })
        .collect()
}

fn parse_mxn(s: &str) -> Result<Option<(usize, usize)>> {
    if s == "none" {
        return Ok(None);
    }
    let bad = || Error::invalid_argument(format!("--figure5: expected MxN such as 16x32, or none; got '{s}'"));
    let (m, n) = s.split_once('x').ok_or_else(bad)?;
    let (m, n) = (m.parse::<usize>().map_err(|_| bad())?, n.parse::<usize>().map_err(|_| bad())?);
    if m == 0 || n == 0 {
        return Err(bad());
    }
    Ok(Some((m, n)))
}

fn say(quiet: bool, s: &str) {
    if !quiet {
        eprintln!("{s}");
    }
}

/// One build, timed: the rules, the history and the wall-clock seconds.
fn build_timed(map: &EnvMap, p: &BuildParams) -> Result<(RuleSet, Vec<HistoryRow>, f64)> {
    let (secs, out) = time_build(map, p, 1)?;
    Ok((out.rules, out.history, secs))
}

fn write_plot(dir: &Path, name: &str, plot: &Plot, written: &mut Vec<String>) -> Result<()> {
    plot.write_png(&dir.join(format!("{name}.png")))?;
    plot.write_svg(&dir.join(format!("{name}.svg")))?;
    written.push(format!("plots/{name}.png"));
    Ok(())
}

/// Guide lines `c/N` and `c/√N` through the first point of `anchor`.
fn guides(anchor: &[(f64, f64)], ns: &[usize]) -> Vec<Series> {
    let Some(&(n0, y0)) = anchor.first() else { return Vec::new() };
    let (lo, hi) = (ns.iter().copied().min().unwrap_or(1) as f64, ns.iter().copied().max().unwrap_or(1) as f64);
    vec![
        Series::new("O(1/N)", vec![(lo, y0 * n0 / lo), (hi, y0 * n0 / hi)], Style::Guide),
        Series::new("O(1/√N)", vec![(lo, y0 * (n0 / lo).sqrt()), (hi, y0 * (n0 / hi).sqrt())], Style::Guide),
    ]
}

pub fn run(a: CompareArgs) -> Result<()> {
    let t_start = Instant::now();
    let methods = parse_methods(&a.methods)?;
    let figure5 = parse_mxn(&a.figure5)?;
    let render = a.render || !a.render_scenes.is_empty();
    let specs = render_specs(&a)?;
    let resolution = crate::cmd_render::parse_resolution(&a.resolution)?;
    if a.ns.is_empty() || a.ns.contains(&0) {
        return Err(Error::invalid_argument("-n: give positive numbers of lights, e.g. 16,32,64"));
    }
    let mut ns = a.ns.clone();
    ns.sort_unstable();
    ns.dedup();
    check_numbers(&a, render)?;
    // Everything that can be refused is refused before the output folder is touched: the
    // maps and meshes are read, and each map checked against the smallest N, Figure 5's N
    // and the Figure 6 rules, so that a bad argument cannot leave half a folder behind.
    let mut maps = Vec::new();
    if a.maps.is_empty() {
        maps.push(load_embedded(&a.map_opts)?);
    }
    crate::stdio::check_stdin_once(&a.maps.iter().map(|m| ("a map", m.as_path())).collect::<Vec<_>>())?;
    for p in &a.maps {
        maps.push(crate::common::load_map(Some(p), &a.map_opts)?);
    }
    let mut lit_pixels = Vec::new();
    for map in &maps {
        let total = envquad::construct::PixelField::new(map, Default::default()).total;
        // The smallest N: a black map, or one where no N fits, would give empty tables.
        check_map_holds(map, &total, ns[0], "-n (its smallest N)")?;
        if let Some((_, n)) = figure5 {
            check_map_holds(map, &total, n, "--figure5")?;
        }
        lit_pixels.push(total.lit_pixels);
    }
    let extra_maps = if render { load_scene_maps(&specs)? } else { Vec::new() };
    let scenes = if render { prepare_scenes(&specs, &maps, &extra_maps, resolution)? } else { Vec::new() };
    check_out_folder(&a, &specs)?;
    let plots = a.out.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| Error::io(&plots, e))?;
    let eval_opts = EvalOptions { normals: a.normals, voronoi: true, threads: a.threads };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "envquad {} compare, {}, methods {}, N = {:?}, {} irradiance normals, seed {}.\n",
        env!("CARGO_PKG_VERSION"),
        crate::common::count(a.threads.unwrap_or_else(rayon::current_num_threads), "thread"),
        methods.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
        ns,
        a.normals,
        a.seed
    );
    let mut written = Vec::new();

    // Quality and build time against N.
    let mut rows: Vec<QualityRow> = Vec::new();
    for (map, &lit) in maps.iter().zip(&lit_pixels) {
        for &method in &methods {
            for &n in &ns {
                if n as u64 > lit {
                    say(a.quiet, &format!("{}: {} N = {n} skipped (only {lit} lit pixels)", map.source.file, method.name()));
                    continue;
                }
                let p = BuildParams { method, n, seed: a.seed, threads: a.threads, ..Default::default() };
                let (set, _, build_s) = build_timed(map, &p)?;
                let e = evaluate(map, &set, &eval_opts)?;
                let m = e.rules.into_iter().next().expect("one rule");
                say(a.quiet, &format!("{}: {} N = {n}: build {build_s:.3} s, max weight ratio {:.3}, irradiance RMS {:.3}%", map.source.file, method.name(), m.max_weight_ratio, 100.0 * m.irradiance_rms_rel_error));
                rows.push(QualityRow { map: map.source.file.clone(), method, n, build_s, m });
            }
        }
    }
    let mut csv = String::from("map,method,n,build_seconds,max_weight,mean_weight,max_weight_ratio,max_decentration_deg,voronoi_weight_deviation,sum_rel_error,irradiance_rms_rel_error,irradiance_max_rel_error\n");
    for r in &rows {
        let o = |v: Option<f64>| v.map(|x| format!("{x:.6e}")).unwrap_or_default();
        let _ = writeln!(
            csv,
            "{},{},{},{:.6},{:.9e},{:.9e},{:.6},{},{},{:.3e},{:.6e},{:.6e}",
            csv_field(&r.map),
            r.method.name(),
            r.n,
            r.build_s,
            r.m.max_weight,
            r.m.mean_weight,
            r.m.max_weight_ratio,
            o(r.m.max_decentration_deg),
            o(r.m.voronoi_weight_deviation),
            r.m.sum_rel_error,
            r.m.irradiance_rms_rel_error,
            r.m.irradiance_max_rel_error
        );
    }
    write_text(&a.out.join("quality.csv"), &csv)?;

    // Slopes and the per-map tables and plots.
    let mut slopes = String::from("map,method,slope_max_weight,worst_max_weight_ratio,slope_irradiance_rms\n");
    md.push_str("## Figure 3: max ‖B_i‖ against N\n\nSlope of log max‖B_i‖ against log N (least squares over the N measured; paper: about −1 for the incremental scheme, −1/2 for plain Lloyd), the worst ratio max‖B_i‖ / max(Σ‖B_i‖/N, heaviest pixel), and the slope of the RMS irradiance error.\n\n");
    md.push_str("| map | method | slope max‖B‖ | worst ratio | slope irradiance RMS |\n|---|---|---:|---:|---:|\n");
    for map in &maps {
        let st = stem(map);
        let of = |m: Method| rows.iter().filter(|r| r.map == map.source.file && r.method == m).collect::<Vec<_>>();
        let series = |f: &dyn Fn(&QualityRow) -> Option<f64>| -> Vec<Series> {
            methods.iter().map(|&m| Series::new(m.name(), of(m).iter().filter_map(|r| f(r).map(|y| (r.n as f64, y))).collect(), Style::LineMarkers)).collect()
        };
        for &m in &methods {
            let pts: Vec<(f64, f64)> = of(m).iter().map(|r| (r.n as f64, r.m.max_weight)).collect();
            let irr: Vec<(f64, f64)> = of(m).iter().map(|r| (r.n as f64, r.m.irradiance_rms_rel_error)).collect();
            let worst = of(m).iter().map(|r| r.m.max_weight_ratio).fold(0.0, f64::max);
            let (s1, s2) = (loglog_slope(&pts), loglog_slope(&irr));
            let _ = writeln!(slopes, "{},{},{:.4},{:.4},{:.4}", csv_field(&map.source.file), m.name(), s1, worst, s2);
            let _ = writeln!(md, "| {} | {} | {:.3} | {:.3} | {:.3} |", map.source.file, m.name(), s1, worst, s2);
        }
        let anchor: Vec<(f64, f64)> = of(methods[0]).iter().map(|r| (r.n as f64, r.m.max_weight)).collect();
        let mut p = Plot::new(format!("{st}: largest weight"), "N (lights)", "max |B_i| (luminance × sr)", Scale::Log10, Scale::Log10);
        p.series = series(&|r| Some(r.m.max_weight));
        p.series.extend(guides(&anchor, &ns));
        write_plot(&plots, &format!("{st}_max_weight"), &p, &mut written)?;
        let mut p = Plot::new(format!("{st}: decentration of the Voronoi cells"), "N (lights)", "max decentration (degrees)", Scale::Log10, Scale::Log10);
        p.series = series(&|r| r.m.max_decentration_deg);
        write_plot(&plots, &format!("{st}_decentration"), &p, &mut written)?;
        let mut p = Plot::new(format!("{st}: unshadowed irradiance error"), "N (lights)", "RMS relative error of E(n)", Scale::Log10, Scale::Log10);
        p.series = series(&|r| Some(r.m.irradiance_rms_rel_error));
        let anchor: Vec<(f64, f64)> = of(methods[0]).iter().map(|r| (r.n as f64, r.m.irradiance_rms_rel_error)).collect();
        p.series.extend(guides(&anchor, &ns));
        write_plot(&plots, &format!("{st}_irradiance"), &p, &mut written)?;
        let mut p = Plot::new(format!("{st}: build time"), "N (lights)", "seconds", Scale::Log10, Scale::Log10);
        p.series = series(&|r| Some(r.build_s));
        write_plot(&plots, &format!("{st}_build_time"), &p, &mut written)?;
    }
    write_text(&a.out.join("slopes.csv"), &slopes)?;

    // Per-N tables.
    md.push_str("\n## Metrics at each N\n\nBuild seconds (wall clock), max‖B‖ ratio to the lower bound, max decentration of the Voronoi cells of the directions (°), RMS / max relative error of the unshadowed irradiance.\n");
    for map in &maps {
        let _ = writeln!(md, "\n### {}\n\n| N | method | build s | ratio | decentration ° | irradiance RMS | irradiance max |\n|---:|---|---:|---:|---:|---:|---:|", map.source.file);
        for &n in &ns {
            for r in rows.iter().filter(|r| r.map == map.source.file && r.n == n) {
                let _ = writeln!(
                    md,
                    "| {n} | {} | {:.3} | {:.3} | {} | {:.3}% | {:.2}% |",
                    r.method.name(),
                    r.build_s,
                    r.m.max_weight_ratio,
                    r.m.max_decentration_deg.map(|d| format!("{d:.3}")).unwrap_or_default(),
                    100.0 * r.m.irradiance_rms_rel_error,
                    100.0 * r.m.irradiance_max_rel_error
                );
            }
        }
    }

    // Build time against median cut at N = 256.
    if let Some(mc) = methods.iter().position(|&m| m == Method::MedianCut) {
        md.push_str("\n## Build time against median cut at N = 256\n\n| map | method | seconds | × median cut |\n|---|---|---:|---:|\n");
        for map in &maps {
            let t = |m: Method| rows.iter().find(|r| r.map == map.source.file && r.method == m && r.n == 256).map(|r| r.build_s);
            if let Some(tmc) = t(methods[mc]) {
                for &m in &methods {
                    if let Some(tm) = t(m) {
                        let _ = writeln!(md, "| {} | {} | {:.4} | {:.1} |", map.source.file, m.name(), tm, tm / tmc);
                    }
                }
            }
        }
    }
    if a.large {
        let big = upsampled_with_sun(&maps[0]);
        let mut csv = String::from("map,method,n,build_seconds,prepare_seconds,max_weight_ratio\n");
        let _ = writeln!(md, "\n### {} (8192×4096), N = 256\n\n| method | seconds | of which preparation | × median cut | ratio |\n|---|---:|---:|---:|---:|", big.source.file);
        let mut results = Vec::new();
        for &m in &methods {
            let p = BuildParams { method: m, n: 256, seed: a.seed, threads: a.threads, ..Default::default() };
            let (set, _, s) = build_timed(&big, &p)?;
            let prep = set.stats.get("prepare_seconds").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            let ratio = set.stats.get("max_weight_ratio").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            say(a.quiet, &format!("8192x4096: {} N = 256: {s:.3} s", m.name()));
            let _ = writeln!(csv, "{},{},256,{s:.6},{prep:.6},{ratio:.6}", csv_field(&big.source.file), m.name());
            results.push((m, s, prep, ratio));
        }
        let tmc = results.iter().find(|r| r.0 == Method::MedianCut).map(|r| r.1);
        for (m, s, prep, ratio) in &results {
            let x = tmc.map(|t| format!("{:.1}", s / t)).unwrap_or_default();
            let _ = writeln!(md, "| {} | {s:.3} | {prep:.3} | {x} | {ratio:.3} |", m.name());
        }
        write_text(&a.out.join("large.csv"), &csv)?;
    }

    // Figure 5: interleaved rules over the rounds.
    if let Some((m, n)) = figure5 {
        let mut csv = String::from("map,m,n,round,separate_max_weight,composite_max_weight,separate_max_decentration_deg,composite_max_decentration_deg\n");
        let _ = writeln!(md, "\n## Figure 5: interleaved rules, M = {m}, N = {n}, k = {} rounds\n\nSeparate rules' and composite rule's max‖B‖ and max decentration (°) after each round (round 0: the perturbed copies of the initial rule).\n\n| map | round | separate max‖B‖ | composite max‖B‖ | separate decentration ° | composite decentration ° |\n|---|---:|---:|---:|---:|---:|", a.rounds);
        for map in &maps {
            let p = BuildParams { method: Method::Interleaved, n, m, interleave_rounds: a.rounds, seed: a.seed, threads: a.threads, ..Default::default() };
            let (_, hist, s) = build_timed(map, &p)?;
            say(a.quiet, &format!("{}: interleaved {m}x{n}, {} rounds: {s:.2} s", map.source.file, a.rounds));
            let st = stem(map);
            for h in &hist {
                let c = |v: Option<f64>| v.unwrap_or(f64::NAN);
                let _ = writeln!(csv, "{},{m},{n},{},{:.9e},{:.9e},{:.6},{:.6}", csv_field(&map.source.file), h.iteration, h.max_weight, c(h.composite_max_weight), h.max_decentration_deg, c(h.composite_max_decentration_deg));
                let _ = writeln!(md, "| {} | {} | {:.4e} | {:.4e} | {:.3} | {:.3} |", map.source.file, h.iteration, h.max_weight, c(h.composite_max_weight), h.max_decentration_deg, c(h.composite_max_decentration_deg));
            }
            let pts = |f: &dyn Fn(&HistoryRow) -> Option<f64>| hist.iter().filter_map(|h| f(h).map(|y| (h.iteration as f64, y))).collect::<Vec<_>>();
            let mut p = Plot::new(format!("{st}: interleaved {m}x{n}, max weight"), "round k", "max |B_i|", Scale::Linear, Scale::Log10);
            p.series = vec![Series::new("separate rules", pts(&|h| Some(h.max_weight)), Style::LineMarkers), Series::new("composite rule", pts(&|h| h.composite_max_weight), Style::LineMarkers)];
            write_plot(&plots, &format!("{st}_figure5_weight"), &p, &mut written)?;
            let mut p = Plot::new(format!("{st}: interleaved {m}x{n}, decentration"), "round k", "max decentration (degrees)", Scale::Linear, Scale::Log10);
            p.series = vec![Series::new("separate rules", pts(&|h| Some(h.max_decentration_deg)), Style::LineMarkers), Series::new("composite rule", pts(&|h| h.composite_max_decentration_deg), Style::LineMarkers)];
            write_plot(&plots, &format!("{st}_figure5_decentration"), &p, &mut written)?;
        }
        write_text(&a.out.join("figure5.csv"), &csv)?;
    }

    // Figure 6 renders.
    if render {
        let table = figure6_tables(&a, scenes, resolution)?;
        md.push_str(&table);
    }
    let _ = writeln!(md, "\nTotal {:.1} s.", t_start.elapsed().as_secs_f64());
    write_text(&a.out.join("summary.md"), &md)?;
    if a.json {
        let mut files: Vec<String> = ["quality.csv", "slopes.csv"].map(String::from).to_vec();
        for (on, f) in [(figure5.is_some(), "figure5.csv"), (a.large, "large.csv"), (a.render || !a.render_scenes.is_empty(), "render.csv")] {
            if on {
                files.push(f.into());
            }
        }
        files.push("summary.md".into());
        files.extend(written.iter().cloned());
        println!("{}", serde_json::to_string_pretty(&serde_json::json!({ "out": a.out.display().to_string(), "files": files, "summary_md": md })).expect("JSON serializes"));
        return Ok(());
    }
    if !a.quiet {
        println!("{}", md.trim_end());
    }
    println!("wrote to {}: quality.csv, slopes.csv{}{}{}, summary.md, {} plots in plots/ (PNG and SVG)", folder_display(&a.out), if figure5.is_some() { ", figure5.csv" } else { "" }, if a.large { ", large.csv" } else { "" }, if render { ", render.csv, renders/<scene>/ (renders, figure6.png)" } else { "" }, written.len());
    Ok(())
}

/// Where a Figure 6 scene's map comes from.
enum SceneMap {
    /// The `i`-th map of the comparison (read with its map options).
    Given(usize),
    /// The map of a `--render-scene`.
    File(PathBuf),
}

/// A Figure 6 scene: a mesh (`None`: the embedded Spot), its map, and whether the mesh is Z-up.
struct SceneSpec {
    mesh: Option<PathBuf>,
    map: SceneMap,
    z_up: bool,
}

/// Spot under each of the comparison's `maps` maps, and every `--render-scene MESH,MAP[,z]`,
/// checked before any work starts.
fn render_specs(a: &CompareArgs) -> Result<Vec<SceneSpec>> {
    let given = a.maps.len().max(1);
    let mut specs: Vec<SceneSpec> = (0..given).map(|i| SceneSpec { mesh: None, map: SceneMap::Given(i), z_up: false }).collect();
    for s in &a.render_scenes {
        let parts: Vec<&str> = s.split(',').collect();
        let (mesh, map, z_up) = match parts[..] {
            [mesh, map] => (mesh, map, false),
            [mesh, map, "z"] => (mesh, map, true),
            _ => return Err(Error::invalid_argument(format!("--render-scene: expected MESH,MAP or MESH,MAP,z; got '{s}'"))),
        };
        specs.push(SceneSpec { mesh: Some(mesh.into()), map: SceneMap::File(map.into()), z_up });
    }
    Ok(specs)
}

/// Lights per rule and separate rules of the interleaved rule of the Figure 6 renders.
const FIGURE6_N: usize = 32;
const FIGURE6_M: usize = 16;

/// Refuses, before any work, counts that would fail later: no normals for the irradiance
/// error, and for the renders no eye rays or no reference shadow rays.
fn check_numbers(a: &CompareArgs, render: bool) -> Result<()> {
    crate::cmd_eval::check_normals(a.normals)?;
    if a.threads == Some(0) {
        return Err(Error::invalid_argument("--threads must be at least 1"));
    }
    if render {
        if a.spp == 0 {
            return Err(Error::invalid_argument("--spp must be at least 1"));
        }
        if a.reference_rays == 0 || a.reference_rays as u64 >= 1 << 32 {
            return Err(Error::invalid_argument(format!("--reference-rays must be in 1..2^32, got {}", a.reference_rays)));
        }
    }
    Ok(())
}

/// Refuses an output folder that is a file, and (when it exists) fixed output files that
/// would replace an input or cannot be written.
fn check_out_folder(a: &CompareArgs, specs: &[SceneSpec]) -> Result<()> {
    if a.out.exists() && !a.out.is_dir() {
        return Err(Error::io(&a.out, std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a folder")));
    }
    if !a.out.is_dir() {
        return Ok(());
    }
    let mut inputs: Vec<(&str, &Path)> = a.maps.iter().map(|m| ("a map", m.as_path())).collect();
    for spec in specs {
        inputs.extend(spec.mesh.iter().map(|p| ("a --render-scene mesh", p.as_path())));
        if let SceneMap::File(p) = &spec.map {
            inputs.push(("a --render-scene map", p.as_path()));
        }
    }
    let files: Vec<PathBuf> = ["quality.csv", "slopes.csv", "figure5.csv", "large.csv", "render.csv", "summary.md"].iter().map(|f| a.out.join(f)).collect();
    let outputs: Vec<(&str, &Path)> = files.iter().map(|f| ("--out", f.as_path())).collect();
    check_outputs(&inputs, &outputs)
}

/// A Figure 6 scene read and framed before any output is written.
struct PreparedScene<'a> {
    map: &'a EnvMap,
    scene: Scene,
    mesh_name: String,
}

/// The maps of the `--render-scene`s, in the order of `specs` (read with the default options).
fn load_scene_maps(specs: &[SceneSpec]) -> Result<Vec<EnvMap>> {
    specs.iter().filter_map(|s| if let SceneMap::File(p) = &s.map { Some(envquad::envmap::load(p, &Default::default())) } else { None }).collect()
}

/// Reads every scene's mesh and frames it, and checks each map can hold the rules of the
/// renders — so a missing mesh fails before the first table is written. `maps` are the
/// comparison's maps, `extra_maps` [`load_scene_maps`]'s.
fn prepare_scenes<'a>(specs: &[SceneSpec], maps: &'a [EnvMap], extra_maps: &'a [EnvMap], (width, height): (usize, usize)) -> Result<Vec<PreparedScene<'a>>> {
    let mut scenes = Vec::new();
    let mut extra = extra_maps.iter();
    for spec in specs {
        let map = match &spec.map {
            SceneMap::Given(i) => &maps[*i],
            SceneMap::File(_) => extra.next().expect("one map per --render-scene"),
        };
        check_map_holds(map, &envquad::construct::PixelField::new(map, Default::default()).total, FIGURE6_N, "--render")?;
        let (mesh, mesh_name) = match &spec.mesh {
            Some(p) => {
                let opts = MeshOptions { mesh_up: if spec.z_up { "z" } else { "y" }.to_string(), mesh_rotate: None };
                (opts.apply(load_mesh(p)?)?, p.display().to_string())
            }
            None => (crate::cmd_demo::embedded_mesh()?, crate::cmd_demo::EMBEDDED_MESH_NAME.to_string()),
        };
        let scene = Scene::framed(mesh, &mesh_name, &FramingOptions { width, height, ..Default::default() })?;
        scenes.push(PreparedScene { map, scene, mesh_name });
    }
    Ok(scenes)
}

fn figure6_tables(a: &CompareArgs, scenes: Vec<PreparedScene>, (width, height): (usize, usize)) -> Result<String> {
    let (n, m, s_rqmc) = (FIGURE6_N, FIGURE6_M, 32);
    let mut md = format!(
        "\n## Figure 6: shadowed renders at equal shadow rays\n\n{width}×{height}, {} eye rays per pixel, 32 shadow rays per eye ray (rules of N = 32 lights; interleaved M = 16), seed {}; RMSE against rqmc with env sampling at {} shadow rays per eye ray, on the same eye rays. rqmc is shown with both distributions: env sampling (importance by the map, as pbrt-v4 and Mitsuba 3 do) and cosine-weighted hemisphere sampling (the paper's baseline shot its shadow rays \"into the hemisphere\"). Median cut and variance minimization are rendered as directional lights (`quad` with their rule).\n",
        a.spp, a.seed, a.reference_rays
    );
    let mut csv = String::from("scene,method,preprocessing_s,render_s,shadow_rays_per_eye_ray,shadow_rays_per_pixel,culled_fraction,rmse,relative_mse\n");
    for PreparedScene { map, scene, mesh_name } in scenes {
        let accel = SceneAccel::build(&scene)?;
        let name = format!("{}_{}", stem_of(&mesh_name), stem(map));
        let dir = a.out.join("renders").join(&name);
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        say(a.quiet, &format!("Figure 6: {name}: building rules ..."));
        let rule = |method: Method, mm: usize| build_timed(map, &BuildParams { method, n, m: mm, seed: a.seed, threads: a.threads, ..Default::default() });
        let (single, _, single_s) = rule(Method::Incremental, 1)?;
        let (mc, _, mc_s) = rule(Method::MedianCut, 1)?;
        let (vm, _, vm_s) = rule(Method::VarianceMin, 1)?;
        let (inter, _, inter_s) = rule(Method::Interleaved, m)?;
        let job = |method: RenderMethod, name: &str, file: &str, rules, pre, s| Job::new(method, name, name, file, rules, pre, s);
        let jobs = vec![
            job(RenderMethod::Rqmc, "rqmc (env sampling)", "rqmc", None, 0.0, s_rqmc),
            Job { sampling: RqmcSampling::Cosine, ..job(RenderMethod::Rqmc, "rqmc (cosine: the paper's)", "rqmc_cosine", None, 0.0, s_rqmc) },
            job(RenderMethod::Quad, "median cut lights", "median_cut", Some(&mc), mc_s, n),
            job(RenderMethod::Quad, "variance-min lights", "variance_min", Some(&vm), vm_s, n),
            job(RenderMethod::Quad, "single rule (quad)", "quad", Some(&single), single_s, n),
            job(RenderMethod::QuadPerturbed, "perturbed rule", "quad_perturbed", Some(&single), single_s, n),
            job(RenderMethod::QuadInterleaved, "interleaved rule", "quad_interleaved", Some(&inter), inter_s, n),
            job(RenderMethod::Reference, "reference", "reference", None, 0.0, a.reference_rays),
        ];
        let settings = RenderSettings { spp: a.spp, seed: a.seed, background: Background::Env, cull_below_horizon: true, threads: a.threads, cancel: None };
        let rows = render_jobs(&scene, &accel, map, &settings, jobs, a.seed, a.quiet)?;
        let reference = rows.last().expect("reference").out.image.clone();
        let exposure = auto_exposure_stops(&reference);
        let extra = serde_json::json!({ "scene": name, "mesh": mesh_name, "map": map.source.file, "resolution": [width, height], "spp": a.spp });
        let (table, scene_csv, errors) = tabulate(&rows, &reference, &dir, exposure, &extra, None)?;
        // The demo's figure: every render side by side, then the single and interleaved rules.
        let overlay = |set: &RuleSet, cells: bool| rule_overlay(map, set, &OverlayOptions { width: 1024, cells, ..Default::default() });
        let ((sw, sh, single_px), (iw, ih, inter_px)) = (overlay(&single, true), overlay(&inter, false));
        // The maps of the rule pictures, without their legend strips.
        let (sh, ih) = (sh.min(sw / 2), ih.min(iw / 2));
        let pictures = [(sw, sh, &single_px[..sw * sh]), (iw, ih, &inter_px[..iw * ih])];
        crate::cmd_demo::write_figure(&dir.join("figure6.png"), &rows, &errors, exposure, &pictures, &format!("rules: single N = {n} (top),\ninterleaved {m} x {n} (bottom)"))?;
        let _ = writeln!(md, "\n### {} under {} ({} triangles)\n\n{}", mesh_name, map.source.file, scene.triangle_count(), table);
        for line in scene_csv.lines().skip(1) {
            let _ = writeln!(csv, "{},{line}", csv_field(&name));
        }
    }
    write_text(&a.out.join("render.csv"), &csv)?;
    Ok(md)
}
