//! Rules as light sets for other tools: Mitsuba 3, pbrt-v4, Blender, OpenUSD, glTF 2.0,
//! three.js, Babylon.js and CSV, plus a map with its rule embedded (`embed.rs`).
//!
//! A rule's directions are in envquad's canonical frame; each tool maps a lat-long image to
//! directions its own way. [`frame`] writes every tool's mapping down with the place in that
//! tool's source where it is defined, as a constant matrix, so that an exported light points
//! at the same pixel of the same map that the tool shows as its environment. One file per
//! target writes a [`Selection`] as the file's text to a [`Sink`], line by line (plain data in,
//! text out, never the whole file in memory):
//! [`mitsuba`], [`pbrt`], [`blender`], [`usd`], [`gltf`], [`threejs`], [`threejs_scene`], [`babylon`], [`csv`].
//! `docs/EXPORTS.md` documents every format, its units and how to load it next to the map.
//! [`page`] writes a static page that shows a rule in three.js (`envquad view`).
//!
//! ```
//! use envquad::export::{export, select_lights, ExportOptions, RuleChoice, Target};
//! use envquad::rule::{Light, Rule, RuleSet, RuleSource};
//! use envquad::sphere::{Vec3, WorldFromEnv};
//!
//! let sun = Light { direction: Vec3::new(0.6, 0.8, 0.0), weight_rgb: [3.0, 2.5, 2.0], solid_angle_sr: 0.1, cone_angle_deg: 8.0, power_offset: 0.0, power_site: None, emitter_px: None };
//! let set = RuleSet {
//!     source: RuleSource::default(),
//!     method: Default::default(),
//!     total_rgb: [3.0, 2.5, 2.0],
//!     rules: vec![Rule { lights: vec![sun] }],
//!     composite: None,
//!     residual: None,
//!     stats: Default::default(),
//! };
//! let sel = select_lights(&set, RuleChoice::Default, &WorldFromEnv::default())?;
//! let csv = export(&sel, Target::Csv, &ExportOptions::default())?;
//! assert_eq!(csv.lines().count(), 2); // header + one light
//! # Ok::<(), envquad::Error>(())
//! ```

pub mod babylon;
pub mod blender;
pub mod csv;
pub mod cube;
pub mod embed;
pub mod frame;
pub mod gltf;
pub mod gltf_ibl;
pub mod mitsuba;
pub mod page;
pub mod pbrt;
pub mod prefilter;
pub mod readers;
pub mod rgbd;
pub mod threejs;
pub mod threejs_scene;
pub mod usd;

mod text;

pub use text::Sink;

pub use embed::{embed_rule, embedded_rule_exr_bytes, read_embedded_rule, read_embedded_rule_bytes, read_rule_or_embedded, read_rule_or_embedded_bytes, read_rule_or_embedded_from, EMBED_ATTRIBUTE};

use crate::error::{Error, Result};
use crate::image::luminance_f64;
use crate::rule::RuleSet;
use crate::sphere::{Vec3, WorldFromEnv};
use std::path::Path;

/// The file formats `envquad export --to` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// Mitsuba 3 XML scene fragment of `directional` emitters (`<include>` it).
    Mitsuba,
    /// Mitsuba 3 Python module: a dict of `directional` emitter dicts for `mi.load_dict`.
    MitsubaPy,
    /// pbrt-v4 `LightSource "distant"` lines (`Include` them).
    Pbrt,
    /// Blender Python script creating one Sun light per direction in a collection.
    Blender,
    /// OpenUSD `.usda` layer of UsdLux `DistantLight` prims.
    Usd,
    /// glTF 2.0 JSON with `KHR_lights_punctual` directional lights on nodes.
    Gltf,
    /// three.js ES module that adds `DirectionalLight`s (its light data inline as JSON).
    Threejs,
    /// three.js light data as plain JSON.
    ThreejsJson,
    /// three.js scene for `THREE.ObjectLoader`: shadow-casting `DirectionalLight`s, their
    /// targets, and a budgeted rule's residual as a `LightProbe`.
    ThreejsScene,
    /// Babylon.js `.babylon` scene for `SceneLoader`: `DirectionalLight`s with shadow
    /// generators, and a budgeted rule's residual as a `HemisphericLight` plus its SH in `metadata`.
    Babylon,
    /// One CSV row per light, canonical frame.
    Csv,
}

impl Target {
    /// Every target, in the order `--help` lists them.
    pub const ALL: [Target; 11] =
        [Target::Mitsuba, Target::MitsubaPy, Target::Pbrt, Target::Blender, Target::Usd, Target::Gltf, Target::Threejs, Target::ThreejsJson, Target::ThreejsScene, Target::Babylon, Target::Csv];

    /// The name `--to` takes.
    pub fn name(self) -> &'static str {
        match self {
            Target::Mitsuba => "mitsuba",
            Target::MitsubaPy => "mitsuba-py",
            Target::Pbrt => "pbrt",
            Target::Blender => "blender",
            Target::Usd => "usd",
            Target::Gltf => "gltf",
            Target::Threejs => "threejs",
            Target::ThreejsJson => "threejs-json",
            Target::ThreejsScene => "threejs-scene",
            Target::Babylon => "babylon",
            Target::Csv => "csv",
        }
    }
    /// The usual file extension (without the dot).
    pub fn extension(self) -> &'static str {
        match self {
            Target::Mitsuba => "xml",
            Target::MitsubaPy | Target::Blender => "py",
            Target::Pbrt => "pbrt",
            Target::Usd => "usda",
            Target::Gltf => "gltf",
            Target::Threejs => "mjs",
            Target::ThreejsJson | Target::ThreejsScene => "json",
            Target::Babylon => "babylon",
            Target::Csv => "csv",
        }
    }
    /// The target named `s` (case-insensitive; `xml`, `python`, `three`, `usda`, `json`
    /// are accepted as aliases); the error lists the known names.
    pub fn parse(s: &str) -> Result<Target> {
        let lower = s.to_ascii_lowercase();
        let t = match lower.as_str() {
            "mitsuba" | "mitsuba-xml" | "xml" => Target::Mitsuba,
            "mitsuba-py" | "mitsuba-python" | "python" => Target::MitsubaPy,
            "pbrt" | "pbrt-v4" | "pbrt4" => Target::Pbrt,
            "blender" | "bpy" => Target::Blender,
            "usd" | "usda" | "openusd" => Target::Usd,
            "gltf" | "gltf2" => Target::Gltf,
            "threejs" | "three" | "three.js" => Target::Threejs,
            "threejs-json" | "three-json" => Target::ThreejsJson,
            "threejs-scene" | "three-scene" | "threejs-object" => Target::ThreejsScene,
            "babylon" | "babylonjs" | "babylon.js" => Target::Babylon,
            "csv" => Target::Csv,
            _ => {
                let names: Vec<&str> = Target::ALL.iter().map(|t| t.name()).collect();
                return Err(Error::invalid_argument(format!("unknown export target '{s}': expected one of {}", names.join(", "))));
            }
        };
        Ok(t)
    }
    /// The frame the target's directions are written in.
    pub fn frame(self) -> frame::ToolFrame {
        match self {
            Target::Mitsuba | Target::MitsubaPy => frame::MITSUBA,
            Target::Pbrt => frame::PBRT,
            Target::Blender => frame::BLENDER,
            Target::Usd => frame::USD,
            Target::Gltf => frame::GLTF,
            Target::Threejs | Target::ThreejsJson | Target::ThreejsScene | Target::Babylon => frame::THREEJS,
            Target::Csv => frame::CANONICAL,
        }
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which lights of a rule file to export.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RuleChoice {
    /// The composite rule of an interleaved rule (all `M·N` directions with their composite
    /// weights, §4.2), or the only rule of a single rule. Either way the weights sum to the
    /// map's `∫ L dω`: the lights stand in for the whole map.
    #[default]
    Default,
    /// Separate rule `j` (0-based) of an interleaved rule (`--rule J`), with its own weights.
    Separate(usize),
}

/// One light ready for export: canonical frame, after the export's extra rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportLight {
    /// The separate rule it belongs to (0 for a single rule; `k / N` for composite light `k`).
    pub rule: usize,
    /// Its index within that rule.
    pub index: usize,
    /// Unit direction from the scene toward the light, canonical frame.
    pub direction: Vec3,
    /// `B_i`: RGB irradiance on a surface facing the light, map units × sr.
    pub weight_rgb: [f64; 3],
    /// Solid angle of its Voronoi cell, sr.
    pub solid_angle_sr: f64,
    /// Half-angle of the largest cap around it inside its cell, degrees.
    pub cone_angle_deg: f64,
}

impl ExportLight {
    /// Rec. 709 luminance of the weight.
    pub fn luminance(&self) -> f64 {
        luminance_f64(self.weight_rgb)
    }
    /// The colour × strength split used by every target with separate colour and intensity:
    /// `strength = max(r, g, b)`, `colour = B / strength` (each component in [0, 1], the largest
    /// 1; black for a zero weight), so `colour × strength = B` exactly.
    pub fn colour_strength(&self) -> ([f64; 3], f64) {
        let s = self.weight_rgb.iter().cloned().fold(0.0, f64::max);
        if s > 0.0 {
            ([self.weight_rgb[0] / s, self.weight_rgb[1] / s, self.weight_rgb[2] / s], s)
        } else {
            ([0.0; 3], 0.0)
        }
    }
}

/// The lights chosen from a rule file, with a line saying what they are.
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// The lights, in rule order.
    pub lights: Vec<ExportLight>,
    /// Separate rules in the file (`M`; 1 for a single rule).
    pub rules_in_file: usize,
    /// Lights per separate rule (`N`).
    pub lights_per_rule: usize,
    /// What was chosen: `"composite"`, `"rule 0"` (single rule), `"rule J of M"`.
    pub choice: String,
    /// The map the rule was built for (`source.file`), for comments in the output.
    pub map: String,
    /// `∫ L dω` of that map (the rule's `total`), RGB.
    pub total_rgb: [f64; 3],
    /// The extra rotation applied, in words (empty when none).
    pub rotation: String,
    /// Lights of weight 0 in every channel left out: they light nothing (an interleaved
    /// composite's lights that coincide with one of lower index on a sun pixel, or an empty
    /// cell), and a tool would still make a lamp of each.
    pub left_out_zero: usize,
    /// A budgeted rule's residual (`RuleSet::residual`), its SH turned by the export's
    /// rotation like the lights; `None` for every other rule.
    pub residual: Option<crate::rule::Residual>,
}

impl Selection {
    /// `Σ B_i` of the chosen lights.
    pub fn total_weight_rgb(&self) -> [f64; 3] {
        let mut t = [0.0; 3];
        for l in &self.lights {
            for (tc, wc) in t.iter_mut().zip(l.weight_rgb) {
                *tc += wc;
            }
        }
        t
    }
    /// One line for the files' header comments.
    pub fn describe(&self) -> String {
        let mut s = format!("{} light{} ({}) of a rule for map '{}'", self.lights.len(), if self.lights.len() == 1 { "" } else { "s" }, self.choice, self.map);
        if !self.rotation.is_empty() {
            s.push_str(&format!(", lights rotated by {}", self.rotation));
        }
        if self.left_out_zero > 0 {
            let k = self.left_out_zero;
            s.push_str(&format!("; {k} light{} of weight 0 left out", if k == 1 { "" } else { "s" }));
        }
        s
    }
}

/// Picks the lights to export and applies `world_from_rule` to their directions.
///
/// `world_from_rule` is the same transformation `build --up U --rotate D` applies to a map
/// (an up-axis change, then a rotation about +Y), applied to the lights instead: exporting
/// with `--rotate D` a rule built without rotation gives the lights of the map rotated by D.
///
/// Lights whose weight is 0 in every channel are left out ([`Selection::left_out_zero`]
/// counts them); the others keep their rule and index.
///
/// Errors: [`Error::InvalidArgument`] for a separate rule index out of range, a rule set
/// with no lights, or a non-finite rotation; [`Error::InvalidInput`] about "rule" for a
/// chosen light that a rule file could not hold (a direction that is zero or not finite, a
/// weight, solid angle or cone angle that is negative or not finite — possible in a
/// [`RuleSet`] made in memory), naming it by its JSON path (`rules[j].lights[i]`).
pub fn select_lights(set: &RuleSet, choice: RuleChoice, world_from_rule: &WorldFromEnv) -> Result<Selection> {
    let m = set.rules.len();
    if m == 0 || set.rules[0].lights.is_empty() {
        return Err(Error::invalid_argument("the rule set has no lights"));
    }
    if !world_from_rule.rotate_deg.is_finite() {
        return Err(Error::invalid_argument(format!("the lights' rotation must be a finite number of degrees, got {}", world_from_rule.rotate_deg)));
    }
    let n = set.rules[0].lights.len();
    let (lights, choice_text): (Vec<(usize, usize, &crate::rule::Light)>, String) = match choice {
        RuleChoice::Separate(j) => {
            if j >= m {
                let range = if m == 1 { "only rule 0".to_string() } else { format!("rules 0..{}", m - 1) };
                return Err(Error::invalid_argument(format!("--rule {j}: the rule file has {m} rule{} ({range})", if m == 1 { "" } else { "s" })));
            }
            (set.rules[j].lights.iter().enumerate().map(|(i, l)| (j, i, l)).collect(), if m == 1 { "rule 0".into() } else { format!("rule {j} of {m}") })
        }
        RuleChoice::Default => match &set.composite {
            Some(c) if m > 1 => (c.lights.iter().enumerate().map(|(k, l)| (k / n, k % n, l)).collect(), format!("composite of {m} rules x {n} lights")),
            _ => (set.rules[0].lights.iter().enumerate().map(|(i, l)| (0, i, l)).collect(), "rule 0".into()),
        },
    };
    let composite = matches!(choice, RuleChoice::Default) && set.composite.is_some() && m > 1;
    for &(rule, index, l) in &lights {
        if let Some(why) = light_problem(l.direction, l.weight_rgb, l.solid_angle_sr, l.cone_angle_deg) {
            let at = if composite { format!("composite.lights[{}]", rule * n + index) } else { format!("rules[{rule}].lights[{index}]") };
            return Err(Error::invalid_input("rule", format!("{at}: {why}, which no export can write")));
        }
    }
    let chosen = lights.len();
    let lights: Vec<_> = lights.into_iter().filter(|(_, _, l)| !l.weighs_nothing()).collect();
    let left_out_zero = chosen - lights.len();
    let rotation = if world_from_rule.is_identity() {
        String::new()
    } else {
        let up = match world_from_rule.up {
            crate::sphere::UpAxis::Y => "",
            crate::sphere::UpAxis::Z => "--up z ((x, y, z) -> (x, z, -y)), then ",
        };
        format!("{up}{} deg about +Y", text::num(world_from_rule.rotate_deg))
    };
    Ok(Selection {
        lights: lights
            .into_iter()
            .map(|(rule, index, l)| ExportLight {
                rule,
                index,
                direction: world_from_rule.apply(l.direction).normalized(),
                weight_rgb: l.weight_rgb,
                solid_angle_sr: l.solid_angle_sr,
                cone_angle_deg: l.cone_angle_deg,
            })
            .collect(),
        rules_in_file: m,
        lights_per_rule: n,
        choice: choice_text,
        map: set.source.file.clone(),
        total_rgb: set.total_rgb,
        rotation,
        left_out_zero,
        residual: set.residual.as_ref().map(|r| {
            let m = rotation_matrix(world_from_rule);
            crate::rule::Residual { sh2_rgb: crate::sphere::sh2::rotated(&r.sh2_rgb, &m), ..r.clone() }
        }),
    })
}

/// `w` as a row-major matrix (its columns are the images of the axes).
pub(crate) fn rotation_matrix(w: &WorldFromEnv) -> [[f64; 3]; 3] {
    let cols = [Vec3::X, Vec3::Y, Vec3::Z].map(|e| w.apply(e));
    [[cols[0].x, cols[1].x, cols[2].x], [cols[0].y, cols[1].y, cols[2].y], [cols[0].z, cols[1].z, cols[2].z]]
}

/// Why a light with these values cannot be written (every number goes into the output, which
/// must stay valid JSON, XML, Python, pbrt and USD), or `None`.
fn light_problem(direction: Vec3, weight_rgb: [f64; 3], solid_angle_sr: f64, cone_angle_deg: f64) -> Option<String> {
    let [x, y, z] = direction.to_array();
    let [r, g, b] = weight_rgb;
    if direction.try_normalized().is_none() {
        Some(format!("direction [{x}, {y}, {z}] is not a non-zero finite vector"))
    } else if !weight_rgb.iter().all(|w| w.is_finite() && *w >= 0.0) {
        Some(format!("weight [{r}, {g}, {b}] is not finite and non-negative"))
    } else if !(solid_angle_sr.is_finite() && solid_angle_sr >= 0.0) {
        Some(format!("solid angle {solid_angle_sr} is not a non-negative number"))
    } else if !(cone_angle_deg.is_finite() && cone_angle_deg >= 0.0) {
        Some(format!("cone angle {cone_angle_deg} is not a non-negative number"))
    } else {
        None
    }
}

/// Settings that some targets use.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// Angular diameter in degrees of every Blender sun / USD distant light. `None`: each
    /// light's own cell size, `2 · cone_angle_deg` (the cap of §4.1's perturbed rules).
    pub sun_angle_deg: Option<f64>,
    /// glTF only: lux per map unit × sr. 1 when map values are luminance in cd/m² (the
    /// convention of pbrt-v4 and UsdLux, and what three.js needs to match the same map as
    /// environment); 683 for a radiometric map in W/(m²·sr) (683 lm/W, luminance-weighted).
    pub lux_per_unit: f64,
    /// three.js and Babylon.js: distance of each light's `position` from its target at the origin.
    pub threejs_distance: f64,
    /// The generator line written into every file (e.g. `"envquad 0.1.0"`).
    pub generator: String,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions { sun_angle_deg: None, lux_per_unit: 1.0, threejs_distance: 100.0, generator: format!("envquad {}", env!("CARGO_PKG_VERSION")) }
    }
}

impl ExportOptions {
    /// Refuses out-of-range settings with an [`Error::InvalidArgument`] naming the flag.
    pub fn validate(&self) -> Result<()> {
        if let Some(a) = self.sun_angle_deg {
            if !(a.is_finite() && (0.0..=180.0).contains(&a)) {
                return Err(Error::invalid_argument(format!("--sun-angle must be between 0 and 180 degrees, got {a}")));
            }
        }
        if !(self.lux_per_unit.is_finite() && self.lux_per_unit > 0.0) {
            return Err(Error::invalid_argument(format!("--lux-per-unit must be a positive number, got {}", self.lux_per_unit)));
        }
        if !(self.threejs_distance.is_finite() && self.threejs_distance > 0.0) {
            return Err(Error::invalid_argument(format!("--distance must be a positive number, got {}", self.threejs_distance)));
        }
        Ok(())
    }
    /// The angular diameter in degrees for `light`: the fixed `sun_angle_deg`, else
    /// `2 · cone_angle_deg` capped at 180°.
    pub fn angle_deg(&self, light: &ExportLight) -> f64 {
        self.sun_angle_deg.unwrap_or((2.0 * light.cone_angle_deg).min(180.0))
    }
}

/// The text of `selection` as a `target` file ([`export_to`] into a string).
///
/// Errors: [`Error::InvalidArgument`] for bad options or no lights; [`Error::InvalidInput`]
/// about "selection" when a light or the total holds a number the output cannot (NaN,
/// infinite, a zero direction, a negative weight: possible in a [`Selection`] made in memory,
/// never in one from [`select_lights`]).
pub fn export(selection: &Selection, target: Target, opts: &ExportOptions) -> Result<String> {
    check_exportable(selection, opts)?;
    let mut bytes = Vec::new();
    write_target(selection, target, opts, &mut bytes).expect("writing to memory cannot fail");
    Ok(String::from_utf8(bytes).expect("exports are UTF-8"))
}

/// Writes `selection` as a `target` file to `w` as it is made, line by line: memory stays at
/// the selection's, whatever the number of lights. Errors as [`export`]'s, and [`Error::Io`]
/// about "export" when `w` fails.
pub fn export_to(selection: &Selection, target: Target, opts: &ExportOptions, w: &mut dyn std::io::Write) -> Result<()> {
    check_exportable(selection, opts)?;
    write_target(selection, target, opts, w).map_err(|e| Error::io(Path::new("export"), e))
}

/// [`export_to`] a file at `path`, atomically (a temporary file, then a rename): a failed
/// write leaves no partial file.
pub fn export_to_file(path: &Path, selection: &Selection, target: Target, opts: &ExportOptions) -> Result<()> {
    check_exportable(selection, opts)?;
    crate::io::write_atomically(path, |w| write_target(selection, target, opts, w))
}

/// The `gltf` export with a budgeted rule's image-based light ([`gltf_ibl::build`]) to `w`;
/// errors as [`export_to`]'s.
pub fn export_gltf_ibl_to(selection: &Selection, opts: &ExportOptions, ibl: &gltf_ibl::GltfIbl, w: &mut dyn std::io::Write) -> Result<()> {
    check_exportable(selection, opts)?;
    write_gltf_ibl(selection, opts, ibl, w).map_err(|e| Error::io(Path::new("export"), e))
}

/// [`export_gltf_ibl_to`] a file at `path`, atomically: the one `.gltf` holds the images too,
/// so a failed write leaves nothing.
pub fn export_gltf_ibl_to_file(path: &Path, selection: &Selection, opts: &ExportOptions, ibl: &gltf_ibl::GltfIbl) -> Result<()> {
    check_exportable(selection, opts)?;
    crate::io::write_atomically(path, |w| write_gltf_ibl(selection, opts, ibl, w))
}

fn write_gltf_ibl(selection: &Selection, opts: &ExportOptions, ibl: &gltf_ibl::GltfIbl, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let mut buffered = std::io::BufWriter::with_capacity(1 << 16, w);
    let mut s = Sink::new(&mut buffered);
    gltf::document_with(selection, opts, Some(ibl), &mut s);
    s.finish()?;
    std::io::Write::flush(&mut buffered)
}

fn check_exportable(selection: &Selection, opts: &ExportOptions) -> Result<()> {
    opts.validate()?;
    if selection.lights.is_empty() {
        return Err(Error::invalid_argument("nothing to export: no lights selected"));
    }
    for (k, l) in selection.lights.iter().enumerate() {
        if let Some(why) = light_problem(l.direction, l.weight_rgb, l.solid_angle_sr, l.cone_angle_deg) {
            return Err(Error::invalid_input("selection", format!("light {k} (rule {}, light {}): {why}", l.rule, l.index)));
        }
    }
    for (what, t) in [("total", selection.total_rgb), ("the lights' total weight", selection.total_weight_rgb())] {
        if !t.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid_input("selection", format!("{what} [{}, {}, {}] is not finite", t[0], t[1], t[2])));
        }
    }
    Ok(())
}

fn write_target(selection: &Selection, target: Target, opts: &ExportOptions, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let mut buffered = std::io::BufWriter::with_capacity(1 << 16, w);
    let mut s = Sink::new(&mut buffered);
    match target {
        Target::Mitsuba => mitsuba::xml(selection, opts, &mut s),
        Target::MitsubaPy => mitsuba::python(selection, opts, &mut s),
        Target::Pbrt => pbrt::distant_lights(selection, opts, &mut s),
        Target::Blender => blender::script(selection, opts, &mut s),
        Target::Usd => usd::layer(selection, opts, &mut s),
        Target::Gltf => gltf::document(selection, opts, &mut s),
        Target::Threejs => threejs::module(selection, opts, &mut s),
        Target::ThreejsJson => threejs::json(selection, opts, &mut s),
        Target::ThreejsScene => threejs_scene::scene(selection, opts, &mut s),
        Target::Babylon => babylon::scene(selection, opts, &mut s),
        Target::Csv => csv::table(selection, &mut s),
    }
    s.finish()?;
    std::io::Write::flush(&mut buffered)
}

/// Writes `text` to `path` atomically (a temporary file, then a rename): a failed write
/// leaves no partial file.
pub fn write_export(path: &Path, text: &str) -> Result<()> {
    crate::io::write_atomically(path, |w| w.write_all(text.as_bytes()))
}
