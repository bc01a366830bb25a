//! `envquad view MAP [RULE] -o DIR/`: a static page that shows a rule in three.js
//! (`envquad::export::page`): the map with its lights, and a mesh on a ground plane lit by
//! the first k lights (shadow maps) plus the rest as a light probe. Without RULE, a budgeted
//! rule (`--lights K`, residual sh2) is built from MAP in-process.

use crate::common::{check_exposure, check_rule_for_map, load_map, MapOptions};
use clap::Args;
use envquad::construct::budget::{build_budget, BudgetParams};
use envquad::export::page::{write_view, ViewOptions, PAGE_FILES};
use envquad::export::{select_lights, RuleChoice};
use envquad::sphere::WorldFromEnv;
use envquad::{Error, Result};
use std::path::PathBuf;

#[derive(Args)]
pub struct ViewArgs {
    /// The map. With RULE it is loaded with the rule's recorded --rotate, --up and --rgbe
    /// unless other values are given; a map of another size, projection, orientation or
    /// total than the rule's is an error.
    pub map: PathBuf,
    /// The rule file (or a map written by `envquad embed`) [default: a budgeted rule of
    /// --lights K lights with an sh2 residual, built from MAP].
    pub rule: Option<PathBuf>,
    /// The page's folder: written whole or not at all (an existing folder is replaced only
    /// when it is empty or holds an earlier page).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Without RULE: the budget K of the rule built from MAP.
    #[arg(long = "lights", default_value_t = 4, value_parser = crate::common::positive_count)]
    pub lights: usize,
    /// Width of the tone-mapped map on the page, 16 to 16384 (height is half).
    #[arg(long, default_value_t = 1024)]
    pub width: usize,
    /// The map picture's exposure in stops [default: median luminance → 0.18].
    #[arg(long, allow_negative_numbers = true)]
    pub exposure: Option<f32>,
    /// Worker threads (results do not depend on it) [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub map_opts: MapOptions,
    /// No summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn run(a: ViewArgs) -> Result<()> {
    crate::common::in_pool(a.threads, || run_in_pool(a))
}

fn run_in_pool(a: ViewArgs) -> Result<()> {
    check_exposure(a.exposure)?;
    if !(16..=16384).contains(&a.width) {
        return Err(Error::invalid_argument(format!("--width must be between 16 and 16384 pixels, got {}", a.width)));
    }
    if crate::stdio::is_dash(&a.map) || a.rule.as_deref().is_some_and(crate::stdio::is_dash) || crate::stdio::is_dash(&a.output) {
        return Err(Error::invalid_argument("envquad view reads MAP and RULE from files and writes a folder: `-` is not taken"));
    }
    envquad::export::page::check_view_target(&a.output)?;
    let (map, set, label) = match &a.rule {
        Some(rule) => {
            let set = crate::common::read_rule(rule)?;
            let map = load_map(Some(&a.map), &a.map_opts.or_rule_source(&set.source))?;
            check_rule_for_map(&map, &set, rule)?;
            (map, set, rule.display().to_string())
        }
        None => {
            let map = load_map(Some(&a.map), &a.map_opts)?;
            let p = BudgetParams { k: a.lights, threads: a.threads, ..Default::default() };
            let out = build_budget(&map, &p)?;
            (map, out.rules, format!("budget K = {} (residual sh2), built in-process", a.lights))
        }
    };
    let sel = select_lights(&set, RuleChoice::Default, &WorldFromEnv::default())?;
    let opts = ViewOptions { map_width: a.width, map_exposure_stops: a.exposure, rule_label: label, ..Default::default() };
    write_view(&a.output, &map, &sel, &opts)?;
    if !a.quiet {
        let n = sel.lights.len();
        println!(
            "wrote {} ({} files: open {}/index.html in a browser, no server needed): {n} light{}, {}",
            a.output.display(),
            PAGE_FILES.len(),
            a.output.display().to_string().trim_end_matches('/'),
            if n == 1 { "" } else { "s" },
            match &sel.residual { Some(r) => format!("residual {}", r.kind.name()), None => "no residual".into() },
        );
    }
    Ok(())
}
