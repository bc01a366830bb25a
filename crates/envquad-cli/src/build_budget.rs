//! `envquad build MAP --lights K --residual sh2|map|none -o RULE.json [--residual-out FILE]`:
//! a budgeted rule (`envquad::construct::budget`) and, for `map`, its residual map.

use crate::cmd_build::BuildArgs;
use crate::common::{check_outputs, load_map};
use envquad::construct::budget::{build_budget, BudgetParams};
use envquad::construct::{BuildParams, Norm};
use envquad::rule::ResidualKind;
use envquad::{Error, Result};
use std::path::{Path, PathBuf};

/// The residual map's default path: beside `rule`, its stem + `.residual.exr`.
pub fn default_residual_path(rule: &Path) -> PathBuf {
    let stem = rule.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "rule".into());
    rule.with_file_name(format!("{stem}.residual.exr"))
}

/// How the rule file names the residual map: its file name when it lies in the rule's
/// folder, else its absolute path (readers resolve it against the rule's folder).
fn recorded_name(rule: &Path, map: &Path) -> String {
    let folder = |p: &Path| std::path::absolute(p).ok().and_then(|p| p.parent().map(Path::to_path_buf));
    match (folder(rule), folder(map), map.file_name()) {
        (Some(a), Some(b), Some(name)) if a == b => name.to_string_lossy().into_owned(),
        _ => std::path::absolute(map).unwrap_or_else(|_| map.to_path_buf()).display().to_string(),
    }
}

/// Refuses, before any work, what a budgeted build cannot take: several maps, a folder as
/// -o, --method and the options of the other methods.
fn check_options(a: &BuildArgs, kind: ResidualKind) -> Result<()> {
    if a.maps.len() > 1 {
        return Err(Error::invalid_argument("--residual builds one map's budgeted rule at a time; give one MAP"));
    }
    let d = BuildParams::default();
    let given = [
        (a.method != "incremental", format!("--method {}", a.method)),
        (a.m != 16, format!("-m {}", a.m)),
        (a.rounds != d.interleave_rounds, format!("--rounds {}", a.rounds)),
        (a.alpha != d.interleave_alpha_rad, format!("--alpha {}", a.alpha)),
        (a.steering != "auto", format!("--steering {}", a.steering)),
        (a.schedule != "fixed", format!("--schedule {}", a.schedule)),
        (a.threshold_deg.is_some(), "--threshold-deg".to_string()),
        (a.seed != d.seed, format!("--seed {}", a.seed)),
        (a.max_iterations != d.max_iterations, format!("--max-iterations {}", a.max_iterations)),
        (a.history.is_some(), "--history".to_string()),
        (a.jobs != 1, format!("-j {}", a.jobs)),
        (a.skip_existing, "--skip-existing".to_string()),
    ];
    if let Some((_, flag)) = given.iter().find(|(g, _)| *g) {
        return Err(Error::invalid_argument(format!("{flag}: a budgeted rule (--residual) does not use it")));
    }
    if kind != ResidualKind::Map && a.residual_out.is_some() {
        return Err(Error::invalid_argument(format!("--residual-out: only --residual map writes a residual map (got --residual {})", kind.name())));
    }
    if a.output.is_dir() || a.output.as_os_str().to_string_lossy().ends_with('/') {
        return Err(Error::invalid_argument(format!("-o {}: a budgeted rule is one file, not a folder", a.output.display())));
    }
    Ok(())
}

pub fn run(a: &BuildArgs) -> Result<()> {
    let Some(kind) = a.residual.as_deref() else {
        let flag = if a.residual_out.is_some() {
            "--residual-out"
        } else if a.cells_per_light.is_some() {
            "--cells-per-light"
        } else {
            "--cells"
        };
        return Err(Error::invalid_argument(format!("{flag} is for a budgeted rule: add --residual sh2, map or none")));
    };
    let kind = ResidualKind::parse(kind).expect("clap checked the kind");
    check_options(a, kind)?;
    let map_path = a.maps.first().map(PathBuf::as_path);
    let residual_out = (kind == ResidualKind::Map).then(|| a.residual_out.clone().unwrap_or_else(|| default_residual_path(&a.output)));
    let mut outputs: Vec<(&str, &Path)> = vec![("-o", &a.output)];
    if let Some(r) = &residual_out {
        let ext = r.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("exr" | "hdr" | "pfm")) {
            return Err(Error::invalid_argument(format!("--residual-out {}: the residual map is written as .exr, .hdr or .pfm", r.display())));
        }
        outputs.push(("--residual-out", r));
    }
    let inputs: Vec<(&str, &Path)> = map_path.iter().map(|&m| ("the map", m)).collect();
    check_outputs(&inputs, &outputs)?;
    let env = load_map(map_path, &a.map_opts)?;
    let params = BudgetParams { k: a.n, residual: kind, cells_per_light: a.cells_per_light, cells: envquad::construct::budget::CellMethod::parse(&a.cells)?, norm: Norm::parse(&a.norm).unwrap_or_default(), threads: a.threads };
    let mut out = build_budget(&env, &params)?;
    if let (Some(r), Some(res)) = (&residual_out, out.rules.residual.as_mut()) {
        res.map_file = Some(recorded_name(&a.output, r));
    }
    // The rule and its residual map appear together or not at all.
    let mut batch = envquad::io::OutputBatch::new();
    batch.stage(&a.output, |p| envquad::rule::write_rule_file(p, &out.rules))?;
    if let Some(r) = &residual_out {
        batch.stage(r, |p| envquad::envmap::write_map(p, &out.residual_map))?;
    }
    batch.commit()?;
    let set = &out.rules;
    let n = set.rules[0].lights.len();
    let res = set.residual.as_ref().expect("a budget has a residual");
    let stat = |k: &str| set.stats.get(k).cloned().unwrap_or_default();
    if a.json {
        let json = serde_json::json!({
            "output": a.output.display().to_string(),
            "skipped": false,
            "method": envquad::construct::budget::METHOD_NAME,
            "rules": 1,
            "lights_per_rule": n,
            "total": set.total_rgb,
            "residual": { "kind": kind.name(), "total": res.total_rgb, "map": residual_out.as_ref().map(|r| r.display().to_string()) },
            "stats": set.stats,
        });
        println!("{}", serde_json::to_string_pretty(&json).expect("JSON serializes"));
    } else if !a.quiet {
        let frac = stat("lights_luminance_fraction").as_f64().unwrap_or(f64::NAN);
        // The residual's share from its own (non-negative) total, not 1 − the lights' share,
        // which rounding can take a hair below 0 ("-0.0%") when the lights take everything.
        let lum = |c: [f64; 3]| Norm::Luminance.of(c);
        let res_frac = if lum(set.total_rgb) > 0.0 { lum(res.total_rgb) / lum(set.total_rgb) } else { 0.0 };
        let map_note = residual_out.as_ref().map_or(String::new(), |r| format!(", residual map {}", r.display()));
        println!(
            "wrote {}: {n} light{} (budget K = {}: {} emitter{}, {} compact region{}) carrying {:.1}% of the luminance; residual {} ({:.1}%){map_note}; {:.3} s",
            a.output.display(),
            if n == 1 { "" } else { "s" },
            a.n,
            stat("emitters"),
            if stat("emitters") == 1 { "" } else { "s" },
            stat("regions"),
            if stat("regions") == 1 { "" } else { "s" },
            100.0 * frac,
            kind.name(),
            100.0 * res_frac,
            stat("build_seconds").as_f64().unwrap_or(f64::NAN),
        );
        if n < a.n {
            eprintln!("envquad: note: the map has only {n} lit region{} to give lights (K = {})", if n == 1 { "" } else { "s" }, a.n);
        }
    }
    Ok(())
}
