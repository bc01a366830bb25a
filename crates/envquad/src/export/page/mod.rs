//! A static page that shows a rule (`envquad view MAP [RULE] -o DIR/`): the map with its
//! lights drawn on it, and a live three.js scene — a mesh on a ground plane lit by the first
//! `k` lights as shadow-mapped `DirectionalLight`s plus a `LightProbe` with the rest, `k` on
//! a slider. docs/EXPORTS.md ("view") describes what it shows.
//!
//! **Files** ([`PAGE_FILES`]): `index.html`, `view.js` (the page's code), `data.js` (the
//! lights, the residual, the display settings: [`data::view_data`]), `map.png` (the map,
//! tone-mapped), and three.js r187 (npm `three@0.187.0`, `build/three.core.js` and
//! `build/three.module.js`, vendored verbatim under `vendor/three-0.187.0/` with its LICENSE
//! and embedded in the binary).
//!
//! **Opening from `file://`** — Chromium refuses module scripts from `file://` ("Access to
//! script … from origin 'null' has been blocked by CORS policy"), and `fetch` of local files
//! too; classic `<script src>` loads work. So every script is a classic one: three.js's two
//! modules are written as `three-0.187.0/*.classic.js`, each assigning the module's verbatim
//! text to `globalThis.envquadModules[name]`; an inline `<script type="module">` in
//! `index.html` turns them into `blob:` URLs (`three.core.js` first, then `three.module.js`
//! with its `'./three.core.js'` specifiers replaced by that URL), `import()`s the result and
//! hands it to `view.js`'s `envquadViewStart(THREE, data)`. No server, no network.
//!
//! **K and the probe** — the lights are taken heaviest first ([`data::page_order`]). With `k`
//! shadowed lights, light `i ≥ k` (direction `ω_i` in three.js's frame, weight `B_i`) is folded
//! into the probe as the SH projection of a delta, windowed like the residual:
//! `c_j += w_l(j) B_i Y_j(ω_i)` ([`crate::sphere::sh2`]: three.js's basis and order). Band 0
//! carries `√(4π) c₀ = Σ B`, so the page's total `Σ_{i<k} B_i + √(4π) c₀` is the map's
//! `∫ L dω` for every `k`.
//!
//! **Display** — `LinearToneMapping` at a fixed exposure ([`data::DISPLAY_GROUND`]), the
//! same for every `k`, so brightness compares across `k`; output sRGB.

pub mod data;

use crate::envmap::EnvMap;
use crate::error::{Error, Result};
use crate::export::Selection;
use std::path::{Path, PathBuf};

/// The three.js release the page ships (npm `three`, the consumer tier's pin).
pub const THREE_VERSION: &str = "0.187.0";

const THREE_CORE: &str = include_str!("../../../../../vendor/three-0.187.0/build/three.core.js");
const THREE_MODULE: &str = include_str!("../../../../../vendor/three-0.187.0/build/three.module.js");
const THREE_LICENSE: &str = include_str!("../../../../../vendor/three-0.187.0/LICENSE");
const INDEX_HTML: &str = include_str!("index.html");
const VIEW_JS: &str = include_str!("view.js");

/// Every file of a page, relative to its folder.
pub const PAGE_FILES: [&str; 7] = [
    "index.html",
    "view.js",
    "data.js",
    "map.png",
    "three-0.187.0/three.core.classic.js",
    "three-0.187.0/three.module.classic.js",
    "three-0.187.0/LICENSE",
];

/// The statement `data.js` holds: `globalThis.envquadViewData = {…};`.
pub const DATA_PREFIX: &str = "globalThis.envquadViewData = ";

/// What the page is made of.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewOptions {
    /// Width of the tone-mapped map in pixels (height is half).
    pub map_width: usize,
    /// Its exposure in stops; `None`: the median luminance maps to 0.18.
    pub map_exposure_stops: Option<f32>,
    /// How the rule is named on the page (e.g. the rule file, or "budget K = 4, built in-process").
    pub rule_label: String,
    /// The generator line (e.g. `"envquad 0.1.0"`).
    pub generator: String,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions { map_width: 1024, map_exposure_stops: None, rule_label: "rule".into(), generator: format!("envquad {}", env!("CARGO_PKG_VERSION")) }
    }
}

/// A classic script that records `source` as `globalThis.envquadModules[name]` (module doc).
fn classic_wrapper(name: &str, source: &str) -> String {
    let key = serde_json::to_string(name).expect("a string serializes");
    let text = serde_json::to_string(source).expect("a string serializes");
    format!("// {name} of three.js r187 (npm three@{THREE_VERSION}, MIT, see LICENSE), verbatim as a string: index.html imports it from a blob: URL.\n(globalThis.envquadModules ??= {{}})[{key}] = {text};\n")
}

/// The tone-mapped map: `(width, height, sRGB pixels, exposure in stops)`.
fn map_picture(map: &EnvMap, width: usize, exposure: Option<f32>) -> (usize, usize, Vec<[u8; 3]>, f32) {
    let preview = crate::viz::latlong_preview(map, width.max(16));
    let exposure = exposure.unwrap_or_else(|| {
        let mut l: Vec<f64> = preview.data.iter().map(|&p| crate::image::luminance(p)).filter(|&x| x > 0.0).collect();
        if l.is_empty() {
            return 0.0;
        }
        let mid = l.len() / 2;
        let median = *l.select_nth_unstable_by(mid, f64::total_cmp).1;
        (0.18 / median).log2() as f32
    });
    let px = crate::io::tonemap_to_srgb8(&preview, exposure);
    (preview.width, preview.height, px, exposure)
}

/// Writes the page for `sel` (lights from `map`'s rule, canonical frame) into the folder
/// `dir`, all or nothing: the files go to a temporary folder beside `dir`, which then takes
/// `dir`'s place. An existing `dir` is replaced only when it is empty or holds an earlier
/// page (its `index.html` and `data.js`); anything else is refused before any work.
///
/// Errors: [`Error::InvalidArgument`] for no lights or a bad width or exposure; [`Error::Io`]
/// naming `dir` (or the file) when it cannot be written or replaced.
pub fn write_view(dir: &Path, map: &EnvMap, sel: &Selection, opts: &ViewOptions) -> Result<()> {
    check_view_target(dir)?;
    if sel.lights.is_empty() {
        return Err(Error::invalid_argument("nothing to show: the rule has no lights"));
    }
    if !(16..=16384).contains(&opts.map_width) {
        return Err(Error::invalid_argument(format!("--width must be between 16 and 16384 pixels, got {}", opts.map_width)));
    }
    if opts.map_exposure_stops.is_some_and(|e| !e.is_finite()) {
        return Err(Error::invalid_argument("--exposure must be a finite number of stops"));
    }
    let (w, h, px, exposure) = map_picture(map, opts.map_width, opts.map_exposure_stops);
    let data = data::view_data(map, sel, &opts.rule_label, ("map.png", w, h, exposure), &opts.generator);
    let data_js = format!("// The data of an envquad view page ({}): see docs/EXPORTS.md, \"view\".\n{DATA_PREFIX}{};\n", opts.generator, serde_json::to_string(&data).expect("JSON serializes"));
    let temp = temp_beside(dir, "new")?;
    let guard = RemoveDirOnDrop(Some(temp.clone()));
    let write = |name: &str, bytes: &[u8]| -> Result<()> {
        let path = temp.join(name);
        std::fs::write(&path, bytes).map_err(|e| Error::io(dir.join(name), e))
    };
    std::fs::create_dir_all(temp.join("three-0.187.0")).map_err(|e| Error::io(dir, e))?;
    write("index.html", INDEX_HTML.replace("{{GENERATOR}}", &opts.generator).as_bytes())?;
    write("view.js", VIEW_JS.as_bytes())?;
    write("data.js", data_js.as_bytes())?;
    crate::io::write_png_rgb8(&temp.join("map.png"), w, h, &px).map_err(|e| match e {
        Error::Io { source, .. } => Error::io(dir.join("map.png"), source),
        other => other,
    })?;
    write("three-0.187.0/three.core.classic.js", classic_wrapper("three.core.js", THREE_CORE).as_bytes())?;
    write("three-0.187.0/three.module.classic.js", classic_wrapper("three.module.js", THREE_MODULE).as_bytes())?;
    write("three-0.187.0/LICENSE", THREE_LICENSE.as_bytes())?;
    // Into place: an earlier page steps aside first, and is removed once the new one is in.
    let old = if dir.exists() {
        let old = temp_beside(dir, "old")?;
        std::fs::remove_dir(&old).map_err(|e| Error::io(dir, e))?;
        std::fs::rename(dir, &old).map_err(|e| Error::io(dir, e))?;
        Some(old)
    } else {
        None
    };
    if let Err(e) = std::fs::rename(&temp, dir) {
        if let Some(old) = &old {
            let _ = std::fs::rename(old, dir);
        }
        return Err(Error::io(dir, e));
    }
    guard.disarm();
    if let Some(old) = old {
        let _ = std::fs::remove_dir_all(old);
    }
    Ok(())
}

/// Refuses a `dir` that [`write_view`] must not replace: a path that is not a folder, or a
/// folder with other things in it than a page; and a parent folder that does not exist.
pub fn check_view_target(dir: &Path) -> Result<()> {
    let refuse = |why: &str| Err(Error::io(dir, std::io::Error::other(why.to_string())));
    let parent = parent_of(dir);
    if !parent.is_dir() {
        return refuse("its parent folder does not exist");
    }
    match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::io(dir, e)),
        Ok(m) if !m.is_dir() => refuse("exists and is not a folder: give -o a folder for the page"),
        Ok(_) => {
            let entries: Vec<_> = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?.flatten().collect();
            let is_page = dir.join("index.html").is_file() && dir.join("data.js").is_file();
            if entries.is_empty() || is_page {
                Ok(())
            } else {
                refuse("is a folder that holds no envquad page (no index.html and data.js): refusing to replace it")
            }
        }
    }
}

fn parent_of(dir: &Path) -> PathBuf {
    match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A new empty folder `.tmp-{pid}-{n}-{what}.{name}` beside `dir`.
fn temp_beside(dir: &Path, what: &str) -> Result<PathBuf> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = dir.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "view".into());
    let temp = parent_of(dir).join(format!(".tmp-{}-{n}-{what}.{name}", std::process::id()));
    std::fs::create_dir(&temp).map_err(|e| Error::io(dir, e))?;
    Ok(temp)
}

/// Removes the temporary folder when dropped, unless disarmed after the rename.
struct RemoveDirOnDrop(Option<PathBuf>);

impl RemoveDirOnDrop {
    fn disarm(mut self) {
        self.0 = None;
    }
}

impl Drop for RemoveDirOnDrop {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_dir_all(p);
        }
    }
}
