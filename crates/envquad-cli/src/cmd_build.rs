//! `envquad build MAP -n N --method … -o RULE.json`, and `envquad build MAP… -o FOLDER/`
//! for many maps at once (`build_batch.rs`).

use crate::common::{check_outputs, load_map, show_progress, MapOptions};
use clap::Args;
use envquad::construct::{build, BuildOutput, BuildParams, HistoryRow, Method, Norm, Progress, Schedule, Steering};
use envquad::{Error, Result};
use std::path::{Path, PathBuf};

/// `-m`'s default, the paper's M (the library's default is one rule).
const DEFAULT_RULES: usize = 16;

#[derive(Args)]
pub struct BuildArgs {
    /// The map, or several maps (one rule each, written into the folder -o names); the
    /// embedded default map when omitted; `-` reads one map from standard input.
    #[arg(value_name = "MAP")]
    pub maps: Vec<PathBuf>,
    /// Number of lights N (per rule).
    #[arg(short = 'n', long = "lights", default_value_t = 64, value_parser = crate::common::positive_count)]
    pub n: usize,
    /// Construction method: incremental (the paper's improved scheme), lloyd (plain Lloyd from
    /// random directions), interleaved (M jointly relaxed rules, §4.2); peers for comparison:
    /// median-cut (Debevec 2005), variance-min (Viriyothai & Debevec 2009); balanced (compact
    /// emitters separated, the rest in equal-energy power cells), balanced-interleaved (M of them).
    #[arg(long, default_value = "incremental", value_parser = ["incremental", "lloyd", "interleaved", "median-cut", "variance-min", "balanced", "balanced-interleaved"])]
    pub method: String,
    /// Number of separate rules M for --method interleaved and balanced-interleaved.
    #[arg(short = 'm', long = "rules", default_value_t = DEFAULT_RULES, value_parser = crate::common::positive_count)]
    pub m: usize,
    /// Termination threshold θ_T on the largest decentration, in degrees
    /// [default: a tenth of the radius of a cell of area 4π/N].
    #[arg(long)]
    pub threshold_deg: Option<f64>,
    /// Seed for the random initial directions and perturbations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Cap on Lloyd iterations (global for lloyd; per insertion and for the final pass for incremental).
    #[arg(long, default_value_t = 200)]
    pub max_iterations: usize,
    /// Rounds k of alternating separate/composite steps for interleaved rules.
    #[arg(long, default_value_t = 4)]
    pub rounds: usize,
    /// Perturbation cone half-angle α (radians, in (0, π/2]) for the initial copies of interleaved rules.
    #[arg(long, default_value_t = 0.01)]
    pub alpha: f64,
    /// Norm of RGB used for centroids and for picking the heaviest light.
    #[arg(long, default_value = "luminance", value_parser = ["luminance", "average", "max"])]
    pub norm: String,
    /// Worker threads (results do not depend on it) [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Cells of the Lloyd steps between insertions: auto (coarse above 4 Mi pixels; below,
    /// exact, with the first half of the insertions steered on halvings of the map: on 1k maps
    /// about 2× faster than exact, weights as equal to within Lloyd's spread), exact (one
    /// direction at a time on an exact pixel ownership of the map itself throughout; rotating
    /// the map rotates the rule exactly; slower on large maps), coarse (whole cells with small
    /// nodes shared out approximately, in parallel; a rotated map gives the rotated rule to
    /// about 1e-3 rad instead of 1e-6). The final weights are exact either way.
    #[arg(long, default_value = "auto", value_parser = ["auto", "exact", "coarse"])]
    pub steering: String,
    /// Tolerance of the relaxation after inserting the n-th of N directions: fixed (θ_T after
    /// every insertion, the paper read literally) or scaled (θ_T·√(N/n), the final rule's
    /// tolerance relative to the cell size: 1.5–4× faster at N = 3000, weights somewhat
    /// less equal). The final rule meets θ_T either way.
    #[arg(long, default_value = "fixed", value_parser = ["fixed", "scaled"])]
    pub schedule: String,
    /// Write per-n (per-round for interleaved) max weight and max decentration as CSV
    /// (columns in docs/FORMAT.md).
    #[arg(long)]
    pub history: Option<PathBuf>,
    /// Output rule file (JSON); with several maps, or when it is a folder or ends in '/', the
    /// folder (created if missing) that gets one rule per map, named after it (MAP's stem + .json);
    /// `-` writes the rule to standard output (one map; the summary goes to stderr).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// With several maps: build this many at once, each on its share of --threads (the rules
    /// do not depend on it; memory grows with it).
    #[arg(short = 'j', long, default_value_t = 1)]
    pub jobs: usize,
    /// Build a budgeted rule for a real-time engine instead: the --lights K lights that cast
    /// shadows (the map's compact emitters, then its most compact heavy regions) and the exact
    /// rest of ∫ L dω as an unshadowed residual: sh2 (order-2 spherical harmonics in the rule
    /// file), map (the map with the lights' pixels set to 0, written to --residual-out; its SH
    /// are recorded too) or none (only its total recorded). docs/FORMAT.md, "residual".
    #[arg(long, value_name = "KIND", value_parser = ["sh2", "map", "none"])]
    pub residual: Option<String>,
    /// With --residual map: the residual map's file (.exr, .hdr or .pfm) [default: beside -o,
    /// its name with .residual.exr for .json: rule.json → rule.residual.exr].
    #[arg(long, value_name = "FILE")]
    pub residual_out: Option<PathBuf>,
    /// With --residual: the rest of the map is divided into F·(K − E) cells, E the emitters
    /// taken, of which the K − E most compact become lights (docs/RESULTS.md, "Budgeted rules")
    /// [default: round(16/K) within 1…8, measured by `bench --quality --realtime`].
    #[arg(long, value_name = "F", value_parser = crate::common::positive_count)]
    pub cells_per_light: Option<usize>,
    /// With --residual: how those cells are built: incremental (centroidal Voronoi cells) or
    /// median-cut (rectangles: 3–5× faster, slightly larger shadowed-render error; docs/RESULTS.md).
    #[arg(long, value_name = "METHOD", default_value = "incremental", value_parser = ["incremental", "median-cut"])]
    pub cells: String,
    /// Leave out a map whose rule file already exists (whatever options built it).
    #[arg(long)]
    pub skip_existing: bool,
    /// No progress bar, no summary.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print one JSON object instead of the summary line (one map only): `output`, `skipped`,
    /// and for a rule built `method`, `rules` (M), `lights_per_rule` (N), `total` (RGB) and
    /// `stats` (the rule file's `stats`).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub map_opts: MapOptions,
}

/// Refuses, before any work, an option the chosen method would ignore (given with a value
/// other than its default): `-m`, `--rounds` and `--alpha` are interleaved's; `--steering` and
/// `--schedule` steer the insertions of incremental (and of interleaved's initial rule);
/// `--threshold-deg`, `--seed`, `--max-iterations` and `--history` belong to the Voronoi
/// methods (lloyd, incremental, interleaved), not to the peers. Also refuses an `--alpha`
/// outside (0, π/2].
fn check_method_options(a: &BuildArgs, method: Method) -> Result<()> {
    // The defaults of the flags: the library's, but M.
    let d = BuildParams { m: DEFAULT_RULES, ..Default::default() };
    let interleaved = method == Method::Interleaved;
    let inserts = matches!(method, Method::Incremental | Method::Interleaved);
    let voronoi = method.is_voronoi();
    let relaxed = voronoi || method.is_balanced();
    let given: [(bool, String, bool, &str); 9] = [
        (a.m != d.m, format!("-m {}", a.m), method.is_interleaved(), "--method interleaved and balanced-interleaved"),
        (a.rounds != d.interleave_rounds, format!("--rounds {}", a.rounds), interleaved, "--method interleaved"),
        (a.alpha != d.interleave_alpha_rad, format!("--alpha {}", a.alpha), interleaved, "--method interleaved"),
        (a.steering != "auto", format!("--steering {}", a.steering), inserts, "--method incremental and interleaved"),
        (a.schedule != "fixed", format!("--schedule {}", a.schedule), inserts, "--method incremental and interleaved"),
        (a.threshold_deg.is_some(), format!("--threshold-deg {}", a.threshold_deg.unwrap_or_default()), relaxed, "--method lloyd, incremental, interleaved and the balanced methods"),
        (a.seed != d.seed, format!("--seed {}", a.seed), method == Method::BalancedInterleaved || voronoi, "--method lloyd, incremental, interleaved and balanced-interleaved"),
        (a.max_iterations != d.max_iterations, format!("--max-iterations {}", a.max_iterations), relaxed, "--method lloyd, incremental, interleaved and the balanced methods"),
        (a.history.is_some(), "--history".to_string(), voronoi, "--method lloyd, incremental and interleaved"),
    ];
    if let Some((_, flag, _, applies)) = given.iter().find(|(g, _, ok, _)| *g && !ok) {
        let why = if flag == "--history" { format!("{} has no relaxation history", method.name()) } else { format!("{} does not use it", method.name()) };
        return Err(Error::invalid_argument(format!("{flag}: {why} (it is for {applies})")));
    }
    if interleaved && !(a.alpha > 0.0 && a.alpha <= std::f64::consts::FRAC_PI_2) {
        return Err(Error::invalid_argument(format!(
            "--alpha {}: the perturbation cone's half-angle is in radians and must be in (0, π/2] (0 < α ≤ 1.5708)",
            a.alpha
        )));
    }
    Ok(())
}

pub fn run(a: BuildArgs) -> Result<()> {
    if a.residual.is_some() || a.residual_out.is_some() || a.cells_per_light.is_some() || a.cells != "incremental" {
        return crate::build_budget::run(&a);
    }
    let method = Method::parse(&a.method).unwrap_or(Method::Incremental);
    check_method_options(&a, method)?;
    if a.jobs == 0 {
        return Err(Error::invalid_argument("--jobs must be at least 1"));
    }
    let params = params(&a, method);
    let to_stdout = crate::stdio::is_dash(&a.output);
    if to_stdout && a.maps.len() > 1 {
        return Err(Error::invalid_argument(format!("-o -: standard output takes the rule of one map, not of {}", a.maps.len())));
    }
    if to_stdout && a.json {
        return Err(Error::invalid_argument("-o - and --json both write to standard output: give -o a file name, or leave out --json"));
    }
    if a.maps.len() > 1 && a.maps.iter().any(|m| crate::stdio::is_dash(m)) {
        return Err(Error::invalid_argument("the map '-' (standard input) takes one map: build several maps from files"));
    }
    if crate::build_batch::is_batch(&a) {
        if a.json {
            return Err(Error::invalid_argument("--json takes one map (a batch prints one summary line per map)"));
        }
        return crate::build_batch::run(&a, &params);
    }
    let map = a.maps.first().map(PathBuf::as_path);
    if a.skip_existing && !to_stdout && a.output.exists() {
        if a.json {
            println!("{}", serde_json::json!({ "output": a.output.display().to_string(), "skipped": true }));
        } else if !a.quiet {
            println!("skipped {}: the rule file exists (--skip-existing)", a.output.display());
        }
        return Ok(());
    }
    let mut outputs: Vec<(&str, &Path)> = vec![("-o", &a.output)];
    if let Some(h) = &a.history {
        outputs.push(("--history", h));
    }
    let inputs: Vec<(&str, &Path)> = map.iter().map(|&m| ("the map", m)).collect();
    check_outputs(&inputs, &outputs)?;
    let (summary, json) = build_one(&a, &params, map, &a.output, a.history.as_deref(), show_progress(a.quiet || a.json))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&json).expect("JSON serializes"));
    } else if !a.quiet {
        crate::stdio::say(to_stdout, &summary);
    }
    Ok(())
}

/// The library's parameters for the flags.
fn params(a: &BuildArgs, method: Method) -> BuildParams {
    BuildParams {
        method,
        n: a.n,
        m: a.m,
        threshold_deg: a.threshold_deg,
        seed: a.seed,
        max_iterations: a.max_iterations,
        interleave_rounds: a.rounds,
        interleave_alpha_rad: a.alpha,
        norm: Norm::parse(&a.norm).unwrap_or_default(),
        threads: a.threads,
        steering: Steering::parse(&a.steering).unwrap_or_default(),
        schedule: Schedule::parse(&a.schedule).unwrap_or_default(),
        cancel: None,
    }
}

/// Builds the rule of one map (the embedded one for `None`) and writes it to `output` (and
/// its history to `history`), both or neither; a progress bar on stderr when `bar`. The
/// caller has checked the outputs against the inputs ([`check_outputs`], or the batch's
/// plan). Returns the summary to print: what was written, its max weight and decentration,
/// and a note when the iteration cap was reached.
pub(crate) fn build_one(a: &BuildArgs, params: &BuildParams, map: Option<&Path>, output: &Path, history: Option<&Path>, bar: bool) -> Result<(String, serde_json::Value)> {
    let env = load_map(map, &a.map_opts)?;
    let bar = bar.then(|| {
        let b = indicatif::ProgressBar::new(a.n as u64);
        b.set_style(indicatif::ProgressStyle::with_template("{spinner} building {pos}/{len} lights [{bar:30}] {msg} ({elapsed})").unwrap().progress_chars("=> "));
        b
    });
    let cb = |p: Progress| {
        if let Some(b) = &bar {
            b.set_length(p.target as u64);
            b.set_position(p.n as u64);
            b.set_message(format!("max weight {:.4e}", p.max_weight));
        }
    };
    let out = build(&env, params, Some(&cb))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    // The rule and its history appear together or not at all (a rule for standard output is
    // sent once the history is written).
    let to_stdout = crate::stdio::is_dash(output);
    let mut batch = envquad::io::OutputBatch::new();
    if !to_stdout {
        batch.stage(output, |p| envquad::rule::write_rule_file(p, &out.rules))?;
    }
    if let Some(h) = history {
        batch.stage(h, |p| crate::common::write_text(p, &history_csv(&out.history)))?;
    }
    batch.commit()?;
    if to_stdout {
        crate::stdio::write_stdout(envquad::rule::rule_to_json(&out.rules).as_bytes())?;
    }
    let r = &out.rules;
    let json = serde_json::json!({
        "output": crate::stdio::shown_output(output),
        "skipped": false,
        "method": params.method.name(),
        "rules": r.rules.len(),
        "lights_per_rule": r.rules.first().map_or(0, |x| x.lights.len()),
        "total": r.total_rgb,
        "stats": r.stats,
    });
    Ok((summary(a, params, output, &out), json))
}

/// The summary line (two with the iteration cap's note) of a rule written to `output`.
fn summary(a: &BuildArgs, params: &BuildParams, output: &Path, out: &BuildOutput) -> String {
    let method = params.method;
    let s = &out.rules.stats;
    let f = |k: &str| s.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let rules = out.rules.rules.len();
    let theta_deg = params.threshold_rad().to_degrees();
    let lights = format!("{}{} light{} ({})", if rules > 1 { format!("{rules} rules × ") } else { String::new() }, a.n, if a.n == 1 { "" } else { "s" }, method.name());
    let weight = |w: f64, ratio: f64| format!("max weight {w:.4e} ({ratio:.2}× the lower bound)");
    let mut text = if method == Method::Interleaved {
        // §4.2 runs a fixed number of rounds: θ_T bounds only the initial rule, and the
        // separate rules end decentred by the composite steps — say so, with the composite.
        let c = |k: &str| s.get("composite").and_then(|c| c.get(k)).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
        format!(
            "wrote {}: {lights}; separate rules: {}, max decentration {:.3}° after {} rounds (θ_T {theta_deg:.3}° bounds the initial rule); composite of {}: {}, max decentration {:.3}°; {:.3} s",
            crate::stdio::shown_output(output),
            weight(f("max_weight"), f("max_weight_ratio")),
            f("max_decentration_deg"),
            a.rounds,
            rules * a.n,
            weight(c("max_weight"), c("max_weight_ratio")),
            c("max_decentration_deg"),
            f("build_seconds"),
        )
    } else {
        let relaxed = if method.is_voronoi() { format!(", max decentration {:.3}° (θ_T {theta_deg:.3}°)", f("max_decentration_deg")) } else { String::new() };
        format!("wrote {}: {lights}, {}{relaxed}, {:.3} s", crate::stdio::shown_output(output), weight(f("max_weight"), f("max_weight_ratio")), f("build_seconds"))
    };
    let converged = s.get("converged").or_else(|| s.get("initial_rule").and_then(|i| i.get("converged")));
    if converged.and_then(|v| v.as_bool()) == Some(false) {
        let which = if method == Method::Interleaved { " of the initial rule" } else { "" };
        text.push_str(&format!("\nnote: the iteration cap ({}) was reached before every decentration{which} fell below θ_T", a.max_iterations));
    }
    // The balanced methods: equal energies are their point; say when the cells fell short.
    if let Some(ratio) = s.get("power_max_weight_ratio").and_then(|v| v.as_f64()).filter(|&r| r > 1.1) {
        let rounds = s.get("lloyd_rounds").and_then(|v| v.as_u64()).unwrap_or(0);
        text.push_str(&format!(
            "\nnote: the equal-energy cells did not converge: the power cells' largest weight is {ratio:.2}× their share after {rounds} Lloyd rounds (the weights are still the exact integrals of the cells; see docs/RESULTS.md, \"Balanced rules\")"
        ));
    }
    text
}

/// The `--history` CSV: header, then one row per insertion (or round).
fn history_csv(rows: &[HistoryRow]) -> String {
    let mut text = String::from(HistoryRow::CSV_HEADER);
    text.push('\n');
    for row in rows {
        text.push_str(&row.csv());
        text.push('\n');
    }
    text
}
