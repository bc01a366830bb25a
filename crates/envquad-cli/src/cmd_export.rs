//! `envquad export RULE --to TARGET -o FILE`: a rule as lights for another tool.

use clap::Args;
use envquad::export::{export_to_file, select_lights, ExportOptions, RuleChoice, Target};
use envquad::sphere::{UpAxis, WorldFromEnv};
use envquad::{Error, Result};
use std::path::PathBuf;

#[derive(Args)]
pub struct ExportArgs {
    /// The rule file, or a map written by `envquad embed` (its embedded rule is used); `-`
    /// reads it from standard input.
    pub rule: PathBuf,
    /// Target format: mitsuba (XML fragment), mitsuba-py (Python dict), pbrt (pbrt-v4 distant
    /// lights), blender (Python script of Sun lights), usd (.usda DistantLights), gltf
    /// (KHR_lights_punctual), threejs (ES module), threejs-json, threejs-scene (THREE.ObjectLoader
    /// JSON: shadow-casting lights and a budgeted rule's residual as a LightProbe), babylon (.babylon
    /// scene: DirectionalLights with ShadowGenerators, the residual as a HemisphericLight and SH), csv. Frames, units and how to
    /// load each next to the map: docs/EXPORTS.md.
    #[arg(long = "to", value_parser = parse_target)]
    pub target: Target,
    /// Output file; `-` writes the export to standard output (the summary goes to stderr).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// For an interleaved rule, export separate rule J (0-based) with its own weights
    /// [default: the composite rule of all M·N directions; a single rule's only rule].
    #[arg(long = "rule")]
    pub rule_index: Option<usize>,
    /// Up axis to take the lights from, as `build --up` takes a map's (z: (x, y, z) → (x, z, −y)).
    #[arg(long, default_value = "y", value_parser = ["y", "z"])]
    pub up: String,
    /// Rotate the lights about +Y by this many degrees (after --up), as `build --rotate` rotates a map.
    #[arg(long = "rotate", default_value_t = 0.0, allow_negative_numbers = true)]
    pub rotate_deg: f64,
    /// Blender / USD: angular diameter of every sun in degrees [default: each light's cell,
    /// 2 × its cone angle]; 0 gives exact directional lights.
    #[arg(long = "sun-angle")]
    pub sun_angle_deg: Option<f64>,
    /// glTF: lux per map unit × sr: 1 for maps in cd/m² (pbrt-v4 / UsdLux convention, matches
    /// three.js), 683 for radiometric maps in W/(m²·sr).
    #[arg(long, default_value_t = 1.0)]
    pub lux_per_unit: f64,
    /// three.js, Babylon.js: distance of each light from its target at the origin (Babylon: of its shadow camera).
    #[arg(long, default_value_t = 100.0)]
    pub distance: f64,
    /// No summary line.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print one JSON object instead of the summary line: `output`, `target`, `lights`
    /// (written), `left_out_zero`, `choice`, `map` (the rule's `source.file`), `rotation`.
    #[arg(long)]
    pub json: bool,
}

fn parse_target(s: &str) -> std::result::Result<Target, String> {
    Target::parse(s).map_err(|e| match e {
        Error::InvalidArgument(m) => m,
        other => other.to_string(),
    })
}

pub fn run(a: ExportArgs) -> Result<()> {
    if !a.rotate_deg.is_finite() {
        return Err(Error::invalid_argument(format!("--rotate must be a finite number of degrees, got {}", a.rotate_deg)));
    }
    let opts = ExportOptions { sun_angle_deg: a.sun_angle_deg, lux_per_unit: a.lux_per_unit, threejs_distance: a.distance, ..ExportOptions::default() };
    opts.validate()?;
    let to_stdout = crate::stdio::is_dash(&a.output);
    if to_stdout && a.json {
        return Err(Error::invalid_argument("-o - and --json both write to standard output: give -o a file name, or leave out --json"));
    }
    crate::common::check_outputs(&[("the rule", &a.rule)], &[("-o", &a.output)])?;
    let set = crate::common::read_rule(&a.rule)?;
    let rule_name = crate::stdio::shown(&a.rule);
    let up = UpAxis::parse(&a.up).unwrap_or_default();
    let choice = match a.rule_index {
        Some(j) => RuleChoice::Separate(j),
        None => RuleChoice::Default,
    };
    let selection = select_lights(&set, choice, &WorldFromEnv::new(up, a.rotate_deg))
        .map_err(|e| match e {
            Error::InvalidArgument(m) => Error::invalid_argument(format!("{m} in {rule_name}")),
            other => other,
        })?;
    // What the target reads differently from how the rule was built: one line each, on
    // stderr (docs/EXPORTS.md, "Colours and RGBE decoding").
    if let Some(note) = envquad::export::readers::color_note(&set.source, a.target) {
        eprintln!("envquad: warning: {rule_name}: {note}");
    }
    if let Some(note) = envquad::export::readers::rgbe_note(&set.source, a.target) {
        eprintln!("envquad: note: {rule_name}: {note}");
    }
    // glTF carries a budgeted rule's residual as an EXT_lights_image_based light, its specular
    // cube from the residual map (read here) or, for sh2, from the SH.
    let world_from_rule = WorldFromEnv::new(up, a.rotate_deg);
    let ibl = match (&selection.residual, a.target) {
        (Some(r), Target::Gltf) => {
            let map = match (r.kind, &r.map_file) {
                (envquad::rule::ResidualKind::Map, Some(name)) => Some(read_residual_map(&a.rule, name, &set.source)?),
                _ => None,
            };
            envquad::export::gltf_ibl::build(r, map.as_ref(), &world_from_rule, &opts)
        }
        _ => None,
    };
    // Blender puts a residual map on the World: the script names it relative to itself.
    let mut selection = selection;
    let blender_world = a.target == Target::Blender && !to_stdout && set.residual.as_ref().is_some_and(|r| r.kind == envquad::rule::ResidualKind::Map);
    if blender_world {
        if let Some(r) = selection.residual.as_mut() {
            if let Some(name) = &r.map_file {
                r.map_file = Some(residual_map_from(&a.rule, name, &a.output));
            }
        }
    }
    // A budgeted rule's lights are only part of the map: say so where the target leaves the rest out.
    if let (Some(r), false) = (&set.residual, matches!(a.target, Target::ThreejsScene | Target::Babylon) || ibl.is_some() || blender_world) {
        let lum = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let share = if lum(set.total_rgb) > 0.0 { 100.0 * lum(r.total_rgb) / lum(set.total_rgb) } else { 0.0 };
        let carriers = if r.kind == envquad::rule::ResidualKind::None { "--residual none keeps only its total, so no export carries it" } else { "--to threejs-scene, --to babylon and --to gltf carry it" };
        eprintln!("envquad: warning: {rule_name}: a budgeted rule: its residual ({share:.1}% of the luminance) is not in a {} export, only the lights; {carriers} (docs/EXPORTS.md)", a.target.name());
    }
    if let Some(ibl) = &ibl {
        if to_stdout {
            envquad::export::export_gltf_ibl_to(&selection, &opts, ibl, &mut std::io::stdout().lock())?;
        } else {
            envquad::export::export_gltf_ibl_to_file(&a.output, &selection, &opts, ibl)?;
        }
    } else if to_stdout {
        // Streamed (the export of a large rule is never held whole), after every check.
        envquad::export::export_to(&selection, a.target, &opts, &mut std::io::stdout().lock())?;
    } else {
        export_to_file(&a.output, &selection, a.target, &opts)?;
    }
    if a.json {
        let j = serde_json::json!({
            "output": crate::stdio::shown_output(&a.output),
            "target": a.target.name(),
            "lights": selection.lights.len(),
            "left_out_zero": selection.left_out_zero,
            "choice": selection.choice,
            "map": selection.map,
            "rotation": selection.rotation,
            "image_based_light": ibl.as_ref().map(|i| serde_json::json!({ "specular_image_size": i.size, "mips": i.mips.len(), "intensity": i.intensity, "specular": i.source })),
        });
        println!("{j}");
    } else if !a.quiet {
        // The map's name comes from the rule file: its control characters are shown escaped,
        // never sent to the terminal.
        let described: String = selection.describe().chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect();
        crate::stdio::say(to_stdout, &format!("wrote {} ({}): {described}", crate::stdio::shown_output(&a.output), a.target));
    }
    Ok(())
}

/// The residual map `name` of the rule at `rule` (the rule file records it relative to its
/// own folder; from standard input, relative to the working folder), placed in the frame
/// the rule was built in (`source.up`, `source.rotate_deg`). A missing or unreadable file is
/// an error naming it and the rule.
fn read_residual_map(rule: &std::path::Path, name: &str, source: &envquad::rule::RuleSource) -> Result<envquad::envmap::EnvMap> {
    let base = if crate::stdio::is_dash(rule) { std::path::Path::new(".") } else { rule.parent().unwrap_or(std::path::Path::new(".")) };
    let path = base.join(name);
    let opts = envquad::envmap::LoadOptions { up: UpAxis::parse(&source.up).unwrap_or_default(), rotate_deg: source.rotate_deg, ..Default::default() };
    if !path.is_file() {
        return Err(Error::invalid_input(path.display().to_string(), format!("the residual map of {} (residual.map \"{name}\") is missing: rebuild the rule with --residual map, or export it with --to babylon / threejs-scene (SH only)", crate::stdio::shown(rule))));
    }
    envquad::envmap::load(&path, &opts)
}

/// The residual map `name` (relative to the rule's folder) as the script at `output` names
/// it: its file name when both lie in one folder, else its absolute path.
fn residual_map_from(rule: &std::path::Path, name: &str, output: &std::path::Path) -> String {
    let dir = |p: &std::path::Path| p.parent().map(|d| if d.as_os_str().is_empty() { std::path::Path::new(".") } else { d }).unwrap_or(std::path::Path::new(".")).to_path_buf();
    let map = dir(rule).join(name);
    let (Ok(m), Ok(o)) = (std::fs::canonicalize(&map), std::fs::canonicalize(dir(output))) else { return map.display().to_string() };
    if m.parent() == Some(o.as_path()) {
        m.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| m.display().to_string())
    } else {
        m.display().to_string()
    }
}
