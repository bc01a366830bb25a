//! The TOML scene file (format in `docs/RENDER.md`).
//!
//! Relative paths in the file are relative to the file's own folder. Unknown keys are
//! errors (a misspelt key never silently does nothing). Every error is one line that names
//! the scene file and, for syntax and type errors, the line and column.

use super::{load_mesh, Camera, GroundPlane, MeshInstance, Scene, Transform};
use crate::envmap::Projection;
use crate::error::{Error, Result};
use crate::sphere::{UpAxis, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A mesh entry (`[[mesh]]`) of a scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshDesc {
    /// The mesh file, resolved against the scene file's folder.
    pub path: PathBuf,
    /// Object → world.
    pub transform: Transform,
    /// Lambertian albedo per channel.
    pub albedo: [f64; 3],
    /// Interpolated vertex normals.
    pub smooth_normals: bool,
}

/// The `[environment]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentDesc {
    /// The map file, resolved against the scene file's folder.
    pub path: PathBuf,
    /// Rotation about +Y, degrees.
    pub rotate_deg: f64,
    /// Up axis of the map's frame.
    pub up: UpAxis,
    /// Forced projection (detected when `None`).
    pub projection: Option<Projection>,
}

/// The optional `[render]` table: defaults for `envquad render`'s flags. Values are kept as
/// written; the command checks them against its own choices.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderDefaults {
    /// `--method`.
    pub method: Option<String>,
    /// `--spp`.
    pub spp: Option<usize>,
    /// `--shadow-rays`.
    pub shadow_rays: Option<usize>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--background`.
    pub background: Option<String>,
    /// `--sampling`.
    pub sampling: Option<String>,
}

/// A parsed and checked scene file; [`SceneDescription::build_scene`] loads the meshes.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDescription {
    /// The scene file itself.
    pub file: PathBuf,
    /// `resolution = [w, h]`.
    pub resolution: Option<(usize, usize)>,
    /// The camera.
    pub camera: Camera,
    /// The meshes, in file order.
    pub meshes: Vec<MeshDesc>,
    /// The ground plane.
    pub ground: Option<GroundPlane>,
    /// The environment map.
    pub environment: Option<EnvironmentDesc>,
    /// The rule file, resolved against the scene file's folder.
    pub rule: Option<PathBuf>,
    /// Defaults for the render command's flags.
    pub render: RenderDefaults,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    resolution: Option<[i64; 2]>,
    camera: RawCamera,
    #[serde(default, rename = "mesh")]
    meshes: Vec<RawMesh>,
    ground: Option<RawGround>,
    environment: Option<RawEnvironment>,
    rule: Option<RawRule>,
    render: Option<RenderDefaults>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    position: [f64; 3],
    look_at: [f64; 3],
    up: Option<[f64; 3]>,
    fov_deg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMesh {
    path: String,
    translate: Option<[f64; 3]>,
    rotate_deg: Option<[f64; 3]>,
    scale: Option<toml::Value>,
    albedo: Option<toml::Value>,
    smooth: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGround {
    height: f64,
    albedo: Option<toml::Value>,
    size: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnvironment {
    path: String,
    rotate_deg: Option<f64>,
    up: Option<String>,
    projection: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRule {
    path: String,
}

/// Line and column (1-based) of byte offset `at` in `text`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// A number, or an array of three numbers, as RGB or XYZ.
fn one_or_three(v: &toml::Value, what: &str) -> std::result::Result<[f64; 3], String> {
    let num = |v: &toml::Value| match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    if let Some(x) = num(v) {
        return Ok([x; 3]);
    }
    if let toml::Value::Array(a) = v {
        if a.len() == 3 {
            if let (Some(x), Some(y), Some(z)) = (num(&a[0]), num(&a[1]), num(&a[2])) {
                return Ok([x, y, z]);
            }
        }
    }
    Err(format!("{what} must be a number or an array of 3 numbers, got {}", describe(v)))
}

/// A short description of a TOML value for messages.
fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("the string \"{s}\""),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => f.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::Array(a) => format!("an array of {} values", a.len()),
        toml::Value::Table(_) => "a table".to_string(),
        toml::Value::Datetime(_) => "a date".to_string(),
    }
}

fn check_albedo(a: [f64; 3], what: &str) -> std::result::Result<[f64; 3], String> {
    if a.iter().all(|x| (0.0..=1.0).contains(x)) {
        Ok(a)
    } else {
        Err(format!("{what} must be in [0, 1] per channel, got [{}, {}, {}]", a[0], a[1], a[2]))
    }
}

impl SceneDescription {
    /// Reads and checks a scene file. Errors: [`Error::Io`] when it cannot be read;
    /// [`Error::Format`] for TOML syntax errors, unknown keys, missing fields and values of
    /// the wrong type (with line and column); [`Error::InvalidInput`] naming the file for
    /// values out of range.
    pub fn load(path: &Path) -> Result<SceneDescription> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        SceneDescription::parse(&text, path)
    }

    /// Parses scene-file text; `path` names the file in errors and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<SceneDescription> {
        let raw: RawScene = toml::from_str(text).map_err(|e| {
            let msg = e.message().trim().replace('\n', " ");
            match e.span() {
                Some(span) if !(span.start == 0 && (span.end >= text.len() || msg.starts_with("missing field"))) => {
                    let (l, c) = line_col(text, span.start);
                    Error::format(path, format!("line {l}, column {c}: {msg}"))
                }
                _ => Error::format(path, msg),
            }
        })?;
        let bad = |m: String| Error::invalid_input(path.display().to_string(), m);
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let resolve = |p: &str| -> PathBuf {
            let p = PathBuf::from(p);
            if p.is_absolute() {
                p
            } else {
                base.join(p)
            }
        };
        let resolution = match raw.resolution {
            None => None,
            Some([w, h]) => {
                if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
                    return Err(bad(format!("resolution must be two integers in 1..=16384, got [{w}, {h}]")));
                }
                Some((w as usize, h as usize))
            }
        };
        let camera = Camera {
            position: Vec3::from_array(raw.camera.position),
            look_at: Vec3::from_array(raw.camera.look_at),
            up: Vec3::from_array(raw.camera.up.unwrap_or([0.0, 1.0, 0.0])),
            fov_deg: raw.camera.fov_deg.unwrap_or(40.0),
        };
        if let Some(m) = camera.problem() {
            return Err(bad(m));
        }
        let mut meshes = Vec::new();
        for (i, m) in raw.meshes.iter().enumerate() {
            let what = |k: &str| format!("mesh {} ({}): {k}", i + 1, m.path);
            let translate = m.translate.unwrap_or([0.0; 3]);
            let rotate = m.rotate_deg.unwrap_or([0.0; 3]);
            let scale = match &m.scale {
                None => [1.0; 3],
                Some(v) => one_or_three(v, &what("scale")).map_err(bad)?,
            };
            if !translate.iter().chain(&rotate).all(|x| x.is_finite()) {
                return Err(bad(what("translate and rotate_deg must be finite")));
            }
            if !scale.iter().all(|s| s.is_finite() && *s != 0.0) {
                return Err(bad(format!("{} must be finite and non-zero, got {scale:?}", what("scale"))));
            }
            let albedo = match &m.albedo {
                None => [0.8; 3],
                Some(v) => check_albedo(one_or_three(v, &what("albedo")).map_err(bad)?, &what("albedo")).map_err(bad)?,
            };
            meshes.push(MeshDesc {
                path: resolve(&m.path),
                transform: Transform::from_trs(Vec3::from_array(translate), rotate, scale),
                albedo,
                smooth_normals: m.smooth.unwrap_or(true),
            });
        }
        let ground = match raw.ground {
            None => None,
            Some(g) => {
                let albedo = match &g.albedo {
                    None => [0.5; 3],
                    Some(v) => check_albedo(one_or_three(v, "ground albedo").map_err(bad)?, "ground albedo").map_err(bad)?,
                };
                if !g.height.is_finite() {
                    return Err(bad(format!("ground height must be finite, got {}", g.height)));
                }
                if let Some(s) = g.size {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(bad(format!("ground size must be positive, got {s}")));
                    }
                }
                Some(GroundPlane { height: g.height, albedo, size: g.size })
            }
        };
        let environment = match raw.environment {
            None => None,
            Some(e) => {
                let up = match e.up.as_deref() {
                    None | Some("y") | Some("Y") => UpAxis::Y,
                    Some("z") | Some("Z") => UpAxis::Z,
                    Some(o) => return Err(bad(format!("environment up must be \"y\" or \"z\", got \"{o}\""))),
                };
                let projection = match e.projection.as_deref() {
                    None => None,
                    Some(p) => Some(Projection::parse(p).map_err(|err| bad(format!("environment projection: {}", err.to_string().trim_start_matches("invalid argument: "))))?),
                };
                let rotate_deg = e.rotate_deg.unwrap_or(0.0);
                if !rotate_deg.is_finite() {
                    return Err(bad("environment rotate_deg must be finite".into()));
                }
                Some(EnvironmentDesc { path: resolve(&e.path), rotate_deg, up, projection })
            }
        };
        let render = raw.render.unwrap_or_default();
        if render.spp == Some(0) {
            return Err(bad("render spp must be at least 1".into()));
        }
        if render.shadow_rays == Some(0) {
            return Err(bad("render shadow_rays must be at least 1".into()));
        }
        Ok(SceneDescription {
            file: path.to_path_buf(),
            resolution,
            camera,
            meshes,
            ground,
            environment,
            rule: raw.rule.map(|r| resolve(&r.path)),
            render,
        })
    }

    /// Loads the meshes and assembles the [`Scene`] at `width × height`. A mesh that cannot
    /// be read is an error naming the mesh file and, after it, the scene file and entry.
    pub fn build_scene(&self, width: usize, height: usize) -> Result<Scene> {
        let mut meshes = Vec::with_capacity(self.meshes.len());
        for (i, m) in self.meshes.iter().enumerate() {
            let where_ = format!("(mesh {} of scene {})", i + 1, self.file.display());
            let mesh = load_mesh(&m.path).map_err(|e| match e {
                Error::Io { path, source } => Error::io(path, std::io::Error::new(source.kind(), format!("{source} {where_}"))),
                Error::Format { path, message } => Error::format(path, format!("{message} {where_}")),
                Error::Unsupported { path, message } => Error::unsupported(path, format!("{message} {where_}")),
                other => other,
            })?;
            let name = m.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            meshes.push(MeshInstance { name, mesh: mesh.transformed(&m.transform), albedo: m.albedo, smooth_normals: m.smooth_normals });
        }
        Ok(Scene { meshes, ground: self.ground, camera: self.camera, width, height })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column() {
        assert_eq!(line_col("ab\ncd\nef", 4), (2, 2));
        assert_eq!(line_col("x", 0), (1, 1));
    }
}
