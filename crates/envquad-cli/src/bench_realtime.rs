//! `envquad bench --quality --realtime`: the real-time quality measure of budgeted rules
//! (issue 23, docs/results/budget.md).
//!
//! Every light set is rendered as an engine draws it ([`RenderMethod::Engine`]: its `K`
//! lights shadowed, its residual's windowed SH2 irradiance unshadowed) and compared with the
//! converged shadowed render of the full map ([`reference_image`], as `bench --quality`
//! does: the mean of two independent `reference` renders, its own RMSE half theirs), on every
//! map and mesh (framed on a ground plane), with the same eye rays for every render. The
//! light sets, all with the same `Σ B + residual = ∫ L dω`:
//!
//! - `budget (default F)`: [`build_budget`] with its defaults (`F` = [`cells_per_light_for`]`(K)`);
//! - `budget F=f` and `budget-mc F=f`: [`build_budget`] at `K` with `f` cells per light, for
//!   every `f` of the grid, with incremental and with median-cut cells;
//! - `median-cut+SH`: [`median_cut_ambient`], the `K` heaviest of `F·K` median-cut regions
//!   (`F` = [`cells_per_light_for`]`(K)`, the budget's default), the rest as SH2;
//! - `eevee-sun` (K = 1): [`eevee_sun`] at Blender's default threshold;
//! - `filament-sh` (K = 1): [`filament_sh`].
//!
//! Reported per row: relative RMSE (RMSE / mean of the reference), the relative mean bias,
//! the reference's own relative RMSE, the build seconds and the lights' luminance share.
//! Figures are reported, never asserted.

use crate::bench_quality::{errors, file_stem, mean_of, reference_image};
use crate::common::write_text;
use envquad::construct::budget::baselines::eevee_sun::{eevee_sun, BLENDER_DEFAULT_THRESHOLD};
use envquad::construct::budget::baselines::filament::filament_sh;
use envquad::construct::budget::baselines::median_cut::median_cut_ambient;
use envquad::construct::budget::{build_budget, cells_per_light_for, BudgetParams, CellMethod};
use envquad::construct::Norm;
use envquad::envmap::EnvMap;
use envquad::plot::{Plot, Scale, Series, Style};
use envquad::render::{make_lighting, render, Background, RenderMethod, RenderSettings, RqmcSampling, SceneAccel};
use envquad::rule::RuleSet;
use envquad::scene::{FramingOptions, Scene, TriangleMesh};
use envquad::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// The series of envquad's default budget ([`cells_per_light_for`]).
const DEFAULT_NAME: &str = "budget (default F)";

/// What one real-time run renders.
pub struct RealtimeConfig {
    pub width: usize,
    pub height: usize,
    pub spp: usize,
    pub lights: Vec<usize>,
    pub cells_per_light: Vec<usize>,
    pub reference_rays: usize,
    pub seed: u64,
    pub threads: Option<usize>,
}

impl RealtimeConfig {
    /// The cheap default: 64×48, 4 eye rays, 2 × 256 reference rays.
    pub fn quick() -> Self {
        RealtimeConfig { width: 64, height: 48, spp: 4, lights: vec![1, 2, 4, 8, 16], cells_per_light: vec![1, 2, 4, 8], reference_rays: 256, seed: 1, threads: None }
    }
    /// `--full`: 160×120, 16 eye rays, 2 × 2048 reference rays.
    pub fn full() -> Self {
        RealtimeConfig { width: 160, height: 120, spp: 16, reference_rays: 2048, ..Self::quick() }
    }
}

/// The CSV header of `realtime.csv`.
pub const CSV_HEADER: &str = "map,mesh,k,method,lights,lights_luminance_fraction,build_s,rmse,relative_rmse,mean_bias_rel,mean_bias_se_rel,reference_relative_rmse";

struct Row {
    map: String,
    mesh: String,
    k: usize,
    method: String,
    lights: usize,
    lum_fraction: f64,
    build_s: f64,
    rmse: f64,
    rel_rmse: f64,
    bias: f64,
    bias_se: f64,
    ref_rel: f64,
}

fn lights_fraction(set: &RuleSet) -> f64 {
    let t = Norm::Luminance.of(set.total_rgb);
    if t > 0.0 {
        Norm::Luminance.of(set.rules[0].total_rgb()) / t
    } else {
        0.0
    }
}

/// The light sets of one map at every K: `(k, method, set, build seconds)`.
fn light_sets(map: &EnvMap, cfg: &RealtimeConfig) -> Result<Vec<(usize, String, RuleSet, f64)>> {
    let mut sets = Vec::new();
    for &k in &cfg.lights {
        for &f in &cfg.cells_per_light {
            let t = Instant::now();
            let set = build_budget(map, &BudgetParams { k, cells_per_light: Some(f), threads: cfg.threads, ..Default::default() })?.rules;
            sets.push((k, format!("budget F={f}"), set, t.elapsed().as_secs_f64()));
            let t = Instant::now();
            let set = build_budget(map, &BudgetParams { k, cells_per_light: Some(f), cells: CellMethod::MedianCut, threads: cfg.threads, ..Default::default() })?.rules;
            sets.push((k, format!("budget-mc F={f}"), set, t.elapsed().as_secs_f64()));
        }
        let t = Instant::now();
        let set = build_budget(map, &BudgetParams { k, threads: cfg.threads, ..Default::default() })?.rules;
        sets.push((k, DEFAULT_NAME.into(), set, t.elapsed().as_secs_f64()));
        let t = Instant::now();
        let set = median_cut_ambient(map, k, cells_per_light_for(k))?;
        sets.push((k, "median-cut+SH".into(), set, t.elapsed().as_secs_f64()));
        if k == 1 {
            let t = Instant::now();
            let set = eevee_sun(map, BLENDER_DEFAULT_THRESHOLD);
            sets.push((1, "eevee-sun".into(), set, t.elapsed().as_secs_f64()));
            let t = Instant::now();
            let set = filament_sh(map);
            sets.push((1, "filament-sh".into(), set, t.elapsed().as_secs_f64()));
        }
    }
    Ok(sets)
}

/// Runs the measure over `maps` × `meshes`; writes `realtime.csv`, `realtime.md` and
/// `plots/realtime_*.{png,svg}` into `out` and prints the summary.
pub fn run_realtime(maps: &[EnvMap], meshes: &[(String, TriangleMesh)], cfg: &RealtimeConfig, out: &Path) -> Result<()> {
    if cfg.lights.is_empty() || cfg.lights.contains(&0) || cfg.cells_per_light.contains(&0) {
        return Err(Error::invalid_argument("--lights: every K must be at least 1"));
    }
    std::fs::create_dir_all(out.join("plots")).map_err(|e| Error::io(out, e))?;
    let settings = RenderSettings { spp: cfg.spp, seed: cfg.seed, background: Background::None, cull_below_horizon: true, threads: cfg.threads, cancel: None };
    let t_all = Instant::now();
    let mut rows = Vec::new();
    for map in maps {
        let map_name = map.source.file.rsplit('/').next().unwrap_or(&map.source.file).to_string();
        let sets = light_sets(map, cfg)?;
        eprintln!("{map_name}: built {} light sets ({:.0} s so far)", sets.len(), t_all.elapsed().as_secs_f64());
        for (mesh_name, mesh) in meshes {
            let scene = Scene::framed(mesh.clone(), mesh_name, &FramingOptions { width: cfg.width, height: cfg.height, ..Default::default() })?;
            let accel = SceneAccel::build(&scene)?;
            let (reference, ref_rmse) = reference_image(&scene, &accel, map, &settings, cfg.reference_rays, cfg.seed)?;
            let ref_mean = mean_of(&reference).max(f64::MIN_POSITIVE);
            for (k, method, set, build_s) in &sets {
                let l = make_lighting(RenderMethod::Engine, Some(set), map, RqmcSampling::Env, *k, cfg.seed)?;
                let o = render(&scene, &accel, l.as_ref(), map, &settings, None)?;
                let (rmse, bias, bias_se) = errors(&o.image, &reference);
                rows.push(Row {
                    map: map_name.clone(),
                    mesh: mesh_name.clone(),
                    k: *k,
                    method: method.clone(),
                    lights: set.rules[0].lights.len(),
                    lum_fraction: lights_fraction(set),
                    build_s: *build_s,
                    rmse,
                    rel_rmse: rmse / ref_mean,
                    bias,
                    bias_se,
                    ref_rel: ref_rmse / ref_mean,
                });
            }
            eprintln!("{map_name} / {mesh_name}: reference RMSE {:.2}% of its mean ({:.0} s so far)", 100.0 * ref_rmse / ref_mean, t_all.elapsed().as_secs_f64());
        }
    }
    let mut csv = format!("{CSV_HEADER}\n");
    for r in &rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{:.6},{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}\n",
            crate::common::csv_field(&r.map),
            crate::common::csv_field(&r.mesh),
            r.k,
            r.method,
            r.lights,
            r.lum_fraction,
            r.build_s,
            r.rmse,
            r.rel_rmse,
            r.bias,
            r.bias_se,
            r.ref_rel
        ));
    }
    write_text(&out.join("realtime.csv"), &csv)?;
    let md = summary(&rows, cfg);
    write_text(&out.join("realtime.md"), &md)?;
    plots(&rows, out)?;
    crate::cmd_render::say(md.trim_end());
    crate::cmd_render::say(&format!("\nwrote {}/realtime.csv, realtime.md, plots/realtime_*.{{png,svg}} ({:.0} s)", out.display(), t_all.elapsed().as_secs_f64()));
    Ok(())
}

/// Mean over meshes of `f` of the rows of `map`, `k`, `method`; None when there are none.
fn mean_by(rows: &[Row], map: Option<&str>, k: usize, method: &str, f: impl Fn(&Row) -> f64) -> Option<f64> {
    let v: Vec<f64> = rows.iter().filter(|r| r.k == k && r.method == method && map.is_none_or(|m| r.map == m)).map(f).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn methods(rows: &[Row]) -> Vec<String> {
    let mut m: Vec<String> = Vec::new();
    for r in rows {
        if !m.contains(&r.method) {
            m.push(r.method.clone());
        }
    }
    m
}

/// The printed tables: per map and K each method's relative RMSE (mean over meshes) and the
/// winner; then per K and method the median over maps, the wins, the mean bias and build
/// seconds.
fn summary(rows: &[Row], cfg: &RealtimeConfig) -> String {
    let ms = methods(rows);
    let mut maps: Vec<String> = rows.iter().map(|r| r.map.clone()).collect();
    maps.dedup();
    let mut s = format!(
        "Engine-style renders (K shadowed lights + the residual's windowed SH2 unshadowed) against the converged shadowed reference: {}×{}, {} eye rays per pixel, reference 2 × {} shadow rays per eye ray. \
         Relative RMSE = RMSE / mean of the reference, mean over meshes; `ref` = the reference's own relative RMSE; **bold** = lowest.\n\n",
        cfg.width, cfg.height, cfg.spp, cfg.reference_rays
    );
    s.push_str("| map | K |");
    for m in &ms {
        s.push_str(&format!(" {m} |"));
    }
    s.push_str(" ref | best |\n|---|---:|");
    s.push_str(&"---:|".repeat(ms.len() + 2));
    s.push('\n');
    let mut wins: BTreeMap<(usize, String), usize> = BTreeMap::new();
    for map in &maps {
        for &k in &cfg.lights {
            let vals: Vec<Option<f64>> = ms.iter().map(|m| mean_by(rows, Some(map), k, m, |r| r.rel_rmse)).collect();
            let best = vals.iter().enumerate().filter_map(|(i, v)| v.map(|v| (i, v))).min_by(|a, b| a.1.total_cmp(&b.1));
            s.push_str(&format!("| {map} | {k} |"));
            for (i, v) in vals.iter().enumerate() {
                match v {
                    Some(v) if best.is_some_and(|b| b.0 == i) => s.push_str(&format!(" **{v:.4}** |")),
                    Some(v) => s.push_str(&format!(" {v:.4} |")),
                    None => s.push_str(" |"),
                }
            }
            let rr = rows.iter().filter(|r| &r.map == map).map(|r| r.ref_rel).fold(0.0, f64::max);
            let name = best.map(|b| ms[b.0].clone()).unwrap_or_default();
            *wins.entry((k, name.clone())).or_default() += 1;
            s.push_str(&format!(" {rr:.4} | {name} |\n"));
        }
    }
    s.push_str(&format!("\nMaps where `{DEFAULT_NAME}` has a lower relative RMSE than every baseline (median-cut+SH; at K = 1 also eevee-sun and filament-sh):"));
    for &k in &cfg.lights {
        let beats = maps
            .iter()
            .filter(|map| {
                let own = mean_by(rows, Some(map), k, DEFAULT_NAME, |r| r.rel_rmse);
                let best_base = ms.iter().filter(|m| !m.starts_with("budget")).filter_map(|m| mean_by(rows, Some(map), k, m, |r| r.rel_rmse)).fold(f64::INFINITY, f64::min);
                own.is_some_and(|o| o < best_base)
            })
            .count();
        s.push_str(&format!(" K = {k}: {beats}/{};", maps.len()));
    }
    s.push('\n');
    s.push_str("\nOver the maps: median relative RMSE, maps won, mean bias (relative), mean build seconds, lights' luminance share.\n\n| K | method | median rel. RMSE | wins | mean bias | build s | light share |\n|---:|---|---:|---:|---:|---:|---:|\n");
    for &k in &cfg.lights {
        for m in &ms {
            let mut v: Vec<f64> = maps.iter().filter_map(|map| mean_by(rows, Some(map), k, m, |r| r.rel_rmse)).collect();
            if v.is_empty() {
                continue;
            }
            v.sort_by(f64::total_cmp);
            let med = if v.len() % 2 == 1 { v[v.len() / 2] } else { 0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2]) };
            let bias = mean_by(rows, None, k, m, |r| r.bias).unwrap_or(0.0);
            let build = mean_by(rows, None, k, m, |r| r.build_s).unwrap_or(0.0);
            let share = mean_by(rows, None, k, m, |r| r.lum_fraction).unwrap_or(0.0);
            let w = wins.get(&(k, m.clone())).copied().unwrap_or(0);
            s.push_str(&format!("| {k} | {m} | {med:.4} | {w} | {:+.2}% | {build:.3} | {share:.2} |\n", 100.0 * bias));
        }
    }
    s
}

/// One log–log plot of relative RMSE against K per map and mesh.
fn plots(rows: &[Row], out: &Path) -> Result<()> {
    type Curves = BTreeMap<String, Vec<(f64, f64)>>;
    let mut by_scene: BTreeMap<(String, String), Curves> = BTreeMap::new();
    for r in rows {
        by_scene.entry((r.map.clone(), r.mesh.clone())).or_default().entry(r.method.clone()).or_default().push((r.k as f64, r.rel_rmse));
    }
    for ((map, mesh), series) in by_scene {
        let mut p = Plot::new(format!("{map}, {mesh}: engine-style render error"), "K (shadowed lights)", "RMSE / mean of reference", Scale::Log10, Scale::Log10);
        for (name, pts) in series {
            p.series.push(Series::new(name, pts, Style::LineMarkers));
        }
        let stem = format!("realtime_{}_{}", file_stem(&map), file_stem(&mesh));
        p.write_png(&out.join("plots").join(format!("{stem}.png")))?;
        p.write_svg(&out.join("plots").join(format!("{stem}.svg")))?;
    }
    Ok(())
}
