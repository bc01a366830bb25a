//! `envquad bench`: rule-construction speed, memory and quality, printed as tables.
//!
//! Timing runs report the median, the fastest and the slowest of `--repeat` builds (at most
//! three of the 8192×4096 one).
//! Figures are reported, never asserted.

use crate::common::{check_map_holds, check_outputs, load_embedded, loglog_slope, show_progress, time_build, time_builds, upsampled_with_sun, write_text, MapOptions};
use clap::Args;
use envquad::construct::{BuildParams, Method, Schedule, Steering};
use envquad::envmap::EnvMap;
use envquad::envmap::Projection;
use envquad::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args)]
pub struct BenchArgs {
    /// Maps to time, each with at least 3000 lit pixels; the first, lat-long, is also upsampled
    /// for the 8192×4096 run (1024×512 maps give the figures in docs/PERFORMANCE.md)
    /// [default: the embedded map].
    pub maps: Vec<PathBuf>,
    /// Builds per timing (median, fastest and slowest are reported; at most 3 of the 8192×4096 map).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Skip the 8192×4096 run.
    #[arg(long)]
    pub no_large: bool,
    /// Also run the quality sweep (paper's Figure 3): max weight against N = 16 … 1024 for
    /// lloyd and incremental on every map, with fitted log–log slopes; CSV written here.
    #[arg(long)]
    pub figure3: Option<PathBuf>,
    /// Largest N of the quality sweep.
    #[arg(long, default_value_t = 1024)]
    pub figure3_max_n: usize,
    /// Instead of the construction timings, the shadowed-render quality benchmark
    /// (docs/RESULTS.md, "Shadowed renders"): every construction method, quad-stratified and
    /// rqmc with env sampling against K lights, on every map and mesh; needs --out.
    #[arg(long)]
    pub quality: bool,
    /// With --quality: the real-time measure instead (docs/results/budget.md): budgeted rules
    /// at F = 1, 2, 4, 8, median cut plus SH, EEVEE's sun extraction and Filament's dominant
    /// light, each rendered as an engine does (K lights shadowed, the SH2 residual unshadowed)
    /// against the converged shadowed reference; default grid 64×48, 4 eye rays, K = 1, 2,
    /// 4, 8, 16, 2 × 256 reference rays (--full: 160×120, 16, 2 × 2048); writes realtime.csv,
    /// realtime.md and plots/realtime_* into --out.
    #[arg(long, requires = "quality")]
    pub realtime: bool,
    /// With --quality: the full grid (192×144, 16 eye rays, K = 1 … 256, 2 × 2048 reference
    /// rays) instead of the cheap default (96×72, 4 eye rays, K = 1, 4, 16, 64, 2 × 512).
    #[arg(long, requires = "quality")]
    pub full: bool,
    /// With --quality: the folder for quality.csv, summary.md and plots/.
    #[arg(long, requires = "quality")]
    pub out: Option<PathBuf>,
    /// With --quality: a mesh to stand on the ground plane (repeatable) [default: the embedded Spot].
    #[arg(long = "mesh", requires = "quality")]
    pub meshes: Vec<PathBuf>,
    /// With --quality: the light counts K, comma-separated (overrides the grid's).
    #[arg(long, value_delimiter = ',', requires = "quality")]
    pub lights: Vec<usize>,
    /// With --quality: image size WxH (overrides the grid's).
    #[arg(long, requires = "quality")]
    pub size: Option<String>,
    /// With --quality: eye rays per pixel (overrides the grid's).
    #[arg(long, requires = "quality")]
    pub spp: Option<usize>,
    /// With --quality: shadow rays per eye ray of each of the two reference renders.
    #[arg(long, requires = "quality")]
    pub reference_rays: Option<usize>,
    /// Only the balanced table: `--method balanced` against median cut at N = 16, 32, 64, 256
    /// on every map (build seconds, their ratio, weight ratios, emitters); without this flag
    /// it is printed after the main table.
    #[arg(long)]
    pub balanced_only: bool,
    /// Worker threads [default: all cores]; docs/PERFORMANCE.md's instruction counts are for 1.
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub map_opts: MapOptions,
    /// No progress bar (it is drawn on stderr only when that is a terminal; the tables go to stdout).
    #[arg(short, long)]
    pub quiet: bool,
    /// Print one JSON object instead of the tables (not with --quality, whose results are the
    /// files in --out): `maps` (`file`, `width`, `height`, `decode_seconds`), `threads`,
    /// `repeat`, `cases` (one per row of the timing table: `map`, `case`, `median_seconds`,
    /// `min_seconds`, `max_seconds`, `max_weight_ratio`, `max_decentration_deg`,
    /// `threshold_deg`, `cell_evaluations`, `ownership_moves`), `large` (the 8192×4096 row,
    /// with `prepare_seconds` and `peak_memory_mib`, `peak_memory_image_multiple`; null with
    /// --no-large), `balanced` (one per row of the balanced table) and `figure3` (one per row
    /// of the quality sweep's table, with --figure3).
    #[arg(long)]
    pub json: bool,
}

/// The progress bar over the timing cases, on a terminal only ([`show_progress`]).
fn case_progress(cases: usize, quiet: bool) -> Option<indicatif::ProgressBar> {
    show_progress(quiet).then(|| {
        let b = indicatif::ProgressBar::new(cases as u64);
        b.set_style(indicatif::ProgressStyle::with_template("{spinner} bench [{bar:30}] {pos}/{len} cases ({elapsed}): {msg}").expect("valid template").progress_chars("=> "));
        b.enable_steady_tick(std::time::Duration::from_millis(200));
        b
    })
}

/// Prints a table line to stdout, the progress bar (if any) lifted off stderr meanwhile;
/// nothing under `--json` (`json`).
fn line(bar: &Option<indicatif::ProgressBar>, json: bool, text: &str) {
    if json {
        return;
    }
    match bar {
        Some(b) => b.suspend(|| println!("{text}")),
        None => println!("{text}"),
    }
}

/// `println!`, but not under `--json`.
fn text(json: bool, text: &str) {
    if !json {
        println!("{text}");
    }
}

/// An integer statistic of a build as JSON, null where the method does not report it.
fn count_json(out: &envquad::construct::BuildOutput, key: &str) -> serde_json::Value {
    out.rules.stats.get(key).cloned().unwrap_or(serde_json::Value::Null)
}

fn stat(out: &envquad::construct::BuildOutput, k: &str) -> f64 {
    out.rules.stats.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN)
}

/// Peak resident set size of this process in bytes (Linux `VmHWM`), if known.
fn peak_rss_bytes() -> Option<u64> {
    proc_status_bytes("VmHWM:")
}

/// Resident set size of this process in bytes (Linux `VmRSS`), if known.
fn rss_bytes() -> Option<u64> {
    proc_status_bytes("VmRSS:")
}

/// The value in bytes of the `/proc/self/status` line starting with `key` (given in kB there).
fn proc_status_bytes(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Resets the peak RSS counter (Linux ≥ 4.0); false where unsupported.
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// The largest N of the timing cases: every map needs at least this many lit pixels.
const LARGEST_N: usize = 3000;

/// Refuses, before the first line of the table, what would stop the benchmark half-way: a
/// map with fewer than [`LARGEST_N`] lit pixels (or black), and — for the 8192×4096 run,
/// which upsamples the first map as lat-long — a first map in another projection.
fn check_maps(maps: &[EnvMap], large: bool) -> Result<()> {
    for map in maps {
        let total = envquad::construct::PixelField::new(map, Default::default()).total;
        check_map_holds(map, &total, LARGEST_N, "bench")?;
    }
    if let Some(first) = maps.first().filter(|m| large && m.projection != Projection::LatLong) {
        return Err(Error::invalid_input(
            first.source.file.clone(),
            format!("the 8192x4096 run upsamples the first map as lat-long, but it is {}: convert it first or pass --no-large", first.projection.name()),
        ));
    }
    Ok(())
}

pub fn run(a: BenchArgs) -> Result<()> {
    crate::common::in_pool(a.threads, || run_in_pool(a))
}

fn run_in_pool(a: BenchArgs) -> Result<()> {
    if a.quality {
        if a.json {
            return Err(Error::invalid_argument("--json: bench --quality writes its results to the files in --out (quality.csv, summary.md); --json is for the timing tables"));
        }
        return quality(a);
    }
    let json = a.json;
    crate::stdio::check_stdin_once(&a.maps.iter().map(|m| ("a map", m.as_path())).collect::<Vec<_>>())?;
    let mut map_rows = Vec::new();
    if let Some(csv) = &a.figure3 {
        let inputs: Vec<(&str, &Path)> = a.maps.iter().map(|m| ("a map", m.as_path())).collect();
        check_outputs(&inputs, &[("--figure3", csv)])?;
    }
    let mut maps = Vec::new();
    let mut decoded = Vec::new();
    if a.maps.is_empty() {
        maps.push(load_embedded(&a.map_opts)?);
    }
    for p in &a.maps {
        let t = Instant::now();
        let m = crate::common::load_map(Some(p), &a.map_opts)?;
        let seconds = t.elapsed().as_secs_f64();
        decoded.push(format!("decoded {} ({}x{}) in {seconds:.3} s", crate::stdio::shown(p), m.width(), m.height()));
        map_rows.push(serde_json::json!({ "file": m.source.file, "width": m.width(), "height": m.height(), "decode_seconds": seconds }));
        maps.push(m);
    }
    check_maps(&maps, !a.no_large)?;
    for line in &decoded {
        text(json, line);
    }
    let how = if a.threads.is_some() { "--threads" } else { "default: all cores" };
    text(json, &format!("threads: {} ({how})", rayon::current_num_threads()));
    text(json, "");
    let mut doc = serde_json::json!({ "maps": map_rows, "threads": rayon::current_num_threads(), "repeat": a.repeat, "cases": [], "large": null, "balanced": [], "figure3": [] });
    if a.balanced_only {
        doc["balanced"] = balanced_table(&maps, a.repeat, json)?.into();
        return print_json(json, &doc);
    }
    // The spread of the repeats shows how steady the machine was: on a shared host the same
    // build took up to twice as long from one run to the next (2026-12-15).
    text(json, &format!("| map | case | seconds: median of {} (min–max) | max weight ratio | max decentration ° | θ_T ° | cell evaluations | ownership moves |", a.repeat));
    text(json, "|---|---|---|---|---|---|---|---|");
    let mut case_rows = Vec::new();
    let coarse = Steering::Coarse;
    let exact = Steering::Exact;
    let scaled = Schedule::Scaled;
    let cases: [(&str, BuildParams); 10] = [
        ("incremental N=256", BuildParams { n: 256, ..Default::default() }),
        ("incremental N=256, --steering exact", BuildParams { n: 256, steering: exact, ..Default::default() }),
        ("incremental N=256, --steering coarse", BuildParams { n: 256, steering: coarse, ..Default::default() }),
        ("incremental N=256, --schedule scaled", BuildParams { n: 256, schedule: scaled, ..Default::default() }),
        ("incremental N=3000", BuildParams { n: 3000, ..Default::default() }),
        ("incremental N=3000, --steering exact", BuildParams { n: 3000, steering: exact, ..Default::default() }),
        ("incremental N=3000, --steering coarse", BuildParams { n: 3000, steering: coarse, ..Default::default() }),
        ("incremental N=3000, --schedule scaled", BuildParams { n: 3000, schedule: scaled, ..Default::default() }),
        ("interleaved M=16 N=32", BuildParams { method: Method::Interleaved, n: 32, m: 16, ..Default::default() }),
        ("interleaved M=16 N=32, --steering coarse", BuildParams { method: Method::Interleaved, n: 32, m: 16, steering: coarse, ..Default::default() }),
    ];
    let bar = case_progress(maps.len() * cases.len() + usize::from(!a.no_large), a.quiet);
    for map in &maps {
        for (name, p) in &cases {
            if let Some(b) = &bar {
                b.set_message(format!("{} {name}", map.source.file));
            }
            let (t, out) = time_builds(map, p, a.repeat)?;
            if let Some(b) = &bar {
                b.inc(1);
            }
            case_rows.push(serde_json::json!({
                "map": map.source.file, "case": name, "median_seconds": t.median, "min_seconds": t.min, "max_seconds": t.max,
                "max_weight_ratio": stat(&out, "max_weight_ratio"), "max_decentration_deg": stat(&out, "max_decentration_deg"),
                "threshold_deg": p.threshold_rad().to_degrees(), "cell_evaluations": count_json(&out, "cell_evaluations"), "ownership_moves": count_json(&out, "ownership_moves"),
            }));
            line(&bar, json, &format!(
                "| {} | {} | {:.3} ({:.3}–{:.3}) | {:.3} | {:.3} | {:.3} | {} | {} |",
                map.source.file,
                name,
                t.median,
                t.min,
                t.max,
                stat(&out, "max_weight_ratio"),
                stat(&out, "max_decentration_deg"),
                p.threshold_rad().to_degrees(),
                count(&out, "cell_evaluations"),
                count(&out, "ownership_moves"),
            ));
        }
    }
    if !a.no_large {
        if let Some(b) = &bar {
            b.set_message("the 8192x4096 map, incremental N=256");
        }
        let big = upsampled_with_sun(&maps[0]);
        let image_bytes = big.image.size_bytes() as f64;
        let reset = reset_peak_rss();
        // What the process holds besides the large map and its build (the loaded maps, a
        // 50 MP first map among them, the program): left out of the figure, which is the
        // large map plus the build's working memory.
        let before = rss_bytes().map(|b| b as f64);
        let p = BuildParams { n: 256, ..Default::default() };
        let (t, out) = time_builds(&big, &p, a.repeat.min(3))?;
        let peak = peak_rss_bytes().map(|b| b as f64);
        if let Some(b) = &bar {
            b.inc(1);
        }
        let mut large = serde_json::json!({
            "map": format!("{} (8192x4096)", big.source.file), "case": "incremental N=256", "median_seconds": t.median, "min_seconds": t.min, "max_seconds": t.max,
            "prepare_seconds": stat(&out, "prepare_seconds"), "max_weight_ratio": stat(&out, "max_weight_ratio"), "max_decentration_deg": stat(&out, "max_decentration_deg"),
            "threshold_deg": p.threshold_rad().to_degrees(), "cell_evaluations": count_json(&out, "cell_evaluations"), "ownership_moves": count_json(&out, "ownership_moves"),
            "peak_memory_mib": null, "peak_memory_image_multiple": null,
        });
        line(&bar, json, &format!(
            "| {} (8192x4096) | incremental N=256 | {:.3} ({:.3}–{:.3}; prepare {:.3}) | {:.3} | {:.3} | {:.3} | {} | {} |",
            big.source.file,
            t.median,
            t.min,
            t.max,
            stat(&out, "prepare_seconds"),
            stat(&out, "max_weight_ratio"),
            stat(&out, "max_decentration_deg"),
            p.threshold_rad().to_degrees(),
            count(&out, "cell_evaluations"),
            count(&out, "ownership_moves"),
        ));
        match (peak, before, reset) {
            (Some(pk), Some(before), true) => {
                let build = image_bytes + (pk - before).max(0.0);
                large["peak_memory_mib"] = (build / 1048576.0).into();
                large["peak_memory_image_multiple"] = (build / image_bytes).into();
                line(&bar, json, &format!(
                    "\npeak memory during the 8192x4096 build: {:.0} MiB = {:.2}× the float RGB image ({:.0} MiB, which it includes; the {:.0} MiB the process held besides that map are not counted)",
                    build / 1048576.0,
                    build / image_bytes,
                    image_bytes / 1048576.0,
                    (before - image_bytes).max(0.0) / 1048576.0
                ))
            }
            _ => line(&bar, json, "\npeak memory: not measurable on this system"),
        }
        doc["large"] = large;
        drop(big);
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    doc["cases"] = case_rows.into();
    text(json, "");
    doc["balanced"] = balanced_table(&maps, a.repeat, json)?.into();
    if let Some(csv) = &a.figure3 {
        doc["figure3"] = figure3(&maps, a.figure3_max_n, csv, json)?.into();
    }
    print_json(json, &doc)
}

/// Prints `doc` under `--json` (`json`).
fn print_json(json: bool, doc: &serde_json::Value) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(doc).expect("JSON serializes"));
    }
    Ok(())
}

/// `--method balanced` against median cut, timed in the same run on the same map: the
/// seconds of each (median of `repeat`), their ratio, balanced's max weight ratio over all
/// lights and over its power cells alone, its emitters and their share of the energy, and
/// its Lloyd rounds and power-diagram evaluations.
/// Printed unless `json`; returned as JSON rows either way.
fn balanced_table(maps: &[EnvMap], repeat: usize, json: bool) -> Result<Vec<serde_json::Value>> {
    text(json, "| map | N | median cut s | balanced s | ratio | max weight ratio (median cut) | max weight ratio (balanced) | power cells' ratio | emitters (energy share) | Lloyd rounds | power diagrams |");
    text(json, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for map in maps {
        for n in [16, 32, 64, 256] {
            let (tm, mc) = time_builds(map, &BuildParams { method: Method::MedianCut, n, ..Default::default() }, repeat)?;
            let (tb, b) = time_builds(map, &BuildParams { method: Method::Balanced, n, ..Default::default() }, repeat)?;
            rows.push(serde_json::json!({
                "map": map.source.file, "n": n, "median_cut_seconds": tm.median, "balanced_seconds": tb.median, "ratio": tb.median / tm.median,
                "max_weight_ratio_median_cut": stat(&mc, "max_weight_ratio"), "max_weight_ratio_balanced": stat(&b, "max_weight_ratio"),
                "power_max_weight_ratio": stat(&b, "power_max_weight_ratio"), "emitters": count_json(&b, "emitters"),
                "emitter_energy_fraction": stat(&b, "emitter_energy_fraction"), "lloyd_rounds": count_json(&b, "lloyd_rounds"), "power_evaluations": count_json(&b, "power_evaluations"),
            }));
            text(json, &format!(
                "| {} | {n} | {:.4} | {:.4} | {:.2} | {:.3} | {:.3} | {:.3} | {} ({:.3}) | {} | {} |",
                map.source.file,
                tm.median,
                tb.median,
                tb.median / tm.median,
                stat(&mc, "max_weight_ratio"),
                stat(&b, "max_weight_ratio"),
                stat(&b, "power_max_weight_ratio"),
                count(&b, "emitters"),
                stat(&b, "emitter_energy_fraction"),
                count(&b, "lloyd_rounds"),
                count(&b, "power_evaluations"),
            ));
        }
    }
    Ok(rows)
}

/// An integer statistic of a build, or "-" where the method does not report it.
fn count(out: &envquad::construct::BuildOutput, key: &str) -> String {
    out.rules.stats.get(key).map(|v| v.to_string()).unwrap_or_else(|| "-".into())
}

/// The quality sweep: its CSV written to `csv`, its table printed unless `json` and returned
/// as JSON rows.
fn figure3(maps: &[EnvMap], max_n: usize, csv: &std::path::Path, json: bool) -> Result<Vec<serde_json::Value>> {
    let mut ns = Vec::new();
    let mut n = 16;
    while n <= max_n {
        ns.push(n);
        n *= 2;
    }
    let mut csv_text = String::from("map,method,n,max_weight,max_weight_ratio,max_decentration_deg,seconds,converged\n");
    text(json, "\n| map | method | slope of log max‖B‖ vs log N | max ratio max‖B‖ / max(mean, heaviest pixel) | seconds (all N) |");
    text(json, "|---|---|---|---|---|");
    let mut rows = Vec::new();
    for map in maps {
        let lit = envquad::construct::PixelField::new(map, Default::default()).total.lit_pixels as usize;
        for method in [Method::Lloyd, Method::Incremental] {
            let (mut points, mut worst, mut total) = (Vec::new(), 0.0f64, 0.0);
            for &n in ns.iter().filter(|&&n| n <= lit) {
                let p = BuildParams { method, n, max_iterations: 100, ..Default::default() };
                let (secs, out) = time_build(map, &p, 1)?;
                total += secs;
                let (w, r) = (stat(&out, "max_weight"), stat(&out, "max_weight_ratio"));
                points.push((n as f64, w));
                worst = worst.max(r);
                csv_text.push_str(&format!(
                    "{},{},{},{:.9e},{:.6},{:.6},{:.4},{}\n",
                    map.source.file,
                    method.name(),
                    n,
                    w,
                    r,
                    stat(&out, "max_decentration_deg"),
                    secs,
                    out.rules.stats.get("converged").map(|v| v.to_string()).unwrap_or_default()
                ));
            }
            rows.push(serde_json::json!({ "map": map.source.file, "method": method.name(), "slope": loglog_slope(&points), "max_weight_ratio": worst, "seconds": total, "csv": csv.display().to_string() }));
            text(json, &format!("| {} | {} | {:.3} | {:.3} | {:.2} |", map.source.file, method.name(), loglog_slope(&points), worst, total));
        }
    }
    write_text(csv, &csv_text)?;
    if !json {
        println!("\nwrote {}", csv.display());
    }
    Ok(rows)
}

/// `--quality`: checks the arguments and outputs before any work, then runs
/// [`crate::bench_quality::run_quality`].
fn quality(a: BenchArgs) -> Result<()> {
    use crate::bench_quality::{run_quality, QualityConfig};
    let out = a.out.clone().ok_or_else(|| Error::invalid_argument("--quality needs --out DIR for its CSV, summary and plots"))?;
    if a.realtime {
        return realtime(a, out);
    }
    let mut cfg = if a.full { QualityConfig::full() } else { QualityConfig::quick() };
    apply_grid_overrides(&a, &out, &mut cfg.lights, (&mut cfg.width, &mut cfg.height), &mut cfg.spp, &mut cfg.reference_rays, &mut cfg.threads)?;
    let kmax = *cfg.lights.iter().max().unwrap_or(&1);
    let (maps, meshes) = quality_inputs(&a, kmax)?;
    run_quality(&maps, &meshes, &cfg, &out)
}

/// The grid overrides both `--quality` runs take (`--lights`, `--size`, `--spp`,
/// `--reference-rays`, `--threads`), written into the grid's fields, and the checks on them
/// and on `out`.
fn apply_grid_overrides(a: &BenchArgs, out: &std::path::Path, lights: &mut Vec<usize>, (width, height): (&mut usize, &mut usize), spp: &mut usize, reference_rays: &mut usize, threads: &mut Option<usize>) -> Result<()> {
    if !a.lights.is_empty() {
        *lights = a.lights.clone();
    }
    if let Some(s) = &a.size {
        let wh = s.split_once('x').and_then(|(w, h)| Some((w.parse::<usize>().ok()?, h.parse::<usize>().ok()?))).filter(|&(w, h)| w > 0 && h > 0);
        (*width, *height) = wh.ok_or_else(|| Error::invalid_argument(format!("--size: expected WxH with positive integers, got '{s}'")))?;
    }
    if let Some(s) = a.spp {
        *spp = s;
    }
    if let Some(r) = a.reference_rays {
        *reference_rays = r;
    }
    if *spp == 0 || *reference_rays == 0 || lights.contains(&0) {
        return Err(Error::invalid_argument("--spp, --reference-rays and every --lights K must be at least 1"));
    }
    *threads = a.threads;
    if out.exists() && !out.is_dir() {
        return Err(Error::io(out, std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a folder")));
    }
    Ok(())
}

/// Meshes with their names.
type NamedMeshes = Vec<(String, envquad::scene::TriangleMesh)>;

/// The maps (the embedded one without any) and meshes (the embedded Spot without any) of a
/// `--quality` run, each map checked to hold `kmax` lights.
fn quality_inputs(a: &BenchArgs, kmax: usize) -> Result<(Vec<EnvMap>, NamedMeshes)> {
    let mut maps = Vec::new();
    if a.maps.is_empty() {
        maps.push(load_embedded(&a.map_opts)?);
    }
    for p in &a.maps {
        maps.push(crate::common::load_map_quietly(Some(p), &a.map_opts)?);
    }
    for map in &maps {
        let total = envquad::construct::PixelField::new(map, Default::default()).total;
        check_map_holds(map, &total, kmax, "bench --quality")?;
    }
    let mut meshes = Vec::new();
    if a.meshes.is_empty() {
        meshes.push((crate::cmd_demo::EMBEDDED_MESH_NAME.to_string(), crate::cmd_demo::embedded_mesh()?));
    }
    for p in &a.meshes {
        let name = p.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string());
        meshes.push((name, envquad::scene::load_mesh(p)?));
    }
    Ok((maps, meshes))
}

/// `--quality --realtime`: [`crate::bench_realtime::run_realtime`] with the grid's overrides.
fn realtime(a: BenchArgs, out: PathBuf) -> Result<()> {
    use crate::bench_realtime::{run_realtime, RealtimeConfig};
    let mut cfg = if a.full { RealtimeConfig::full() } else { RealtimeConfig::quick() };
    apply_grid_overrides(&a, &out, &mut cfg.lights, (&mut cfg.width, &mut cfg.height), &mut cfg.spp, &mut cfg.reference_rays, &mut cfg.threads)?;
    let (maps, meshes) = quality_inputs(&a, 1)?;
    run_realtime(&maps, &meshes, &cfg, &out)
}
