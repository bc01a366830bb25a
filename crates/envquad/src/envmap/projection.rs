//! Projections: how the pixels of an environment image cover the sphere.
//!
//! [`Projection::pixel_solid_angle`] is the single function that owns the exact solid angle
//! of a pixel for every projection; [`Projection::pixel_direction`] and
//! [`Projection::direction_to_pixel`] map between continuous pixel coordinates and unit
//! directions in the map's own frame (before `world_from_env`). Continuous coordinates put
//! pixel `(x, y)` on `[x, x+1] × [y, y+1]`, its centre at `(x + ½, y + ½)`.

use super::{angular, mirror_ball};
use crate::error::{Error, Result};
use crate::sphere::{direction_from_uv, uv_from_direction, Vec3};
use std::f64::consts::PI;

/// A layout of the sphere on a rectangular image.
///
/// Serialized (`envquad info --json`, rule files) as its [`Projection::name`], the name
/// `--projection` takes: `latlong`, `cube`, `hcross`, `vcross`, `angular`, `mirrorball`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Projection {
    /// Equirectangular 2:1 map in the canonical parametrisation (README "Conventions"):
    /// `θ = π v`, `φ = 2π u`, direction `(sin φ sin θ, cos θ, −cos φ sin θ)`.
    LatLong,
    /// OpenEXR's cube map: six square faces stacked vertically (+X, −X, +Y, −Y, +Z, −Z), 1:6,
    /// each face oriented as in OpenEXR's `ImfEnvmap.cpp` (see [`CubeFace::direction`]),
    /// with the face square `[0, sof]²` covering `[−1, 1]²` (pixel centres at
    /// `(i + ½)/sof · 2 − 1`, not OpenEXR's edge-centred `i/(sof − 1)`).
    ///
    /// [`CubeFace::direction`]: super::CubeFace::direction
    CubeStrip,
    /// Horizontal cross, 4:3: `+Y` above, `−X −Z +X +Z` across, `−Y` below the second
    /// column; faces oriented as in the strip.
    HorizontalCross,
    /// Vertical cross, 3:4: `+Y` above, `−X −Z +X` across, `−Y` below, then `+Z` rotated by
    /// 180° at the bottom (HDR Shop / Debevec light-probe crosses, −Z forward).
    VerticalCross,
    /// Debevec's angular map (light probe), 1:1: centre −Z (forward), right +X, up +Y,
    /// angle from −Z = `π r` for `r ∈ [0, 1]` of the inscribed disc; the rim is +Z.
    Angular,
    /// A mirror ball photographed from far away along −Z (camera on +Z), 1:1: centre +Z
    /// (toward the camera), rim −Z, right +X, up +Y; angle from +Z = `2 asin r`.
    MirrorBall,
}

impl Projection {
    /// Every projection, for `--help` texts and tests.
    pub const ALL: [Projection; 6] = [
        Projection::LatLong,
        Projection::CubeStrip,
        Projection::HorizontalCross,
        Projection::VerticalCross,
        Projection::Angular,
        Projection::MirrorBall,
    ];

    /// The name used on the command line and in rule files.
    pub fn name(self) -> &'static str {
        match self {
            Projection::LatLong => "latlong",
            Projection::CubeStrip => "cube",
            Projection::HorizontalCross => "hcross",
            Projection::VerticalCross => "vcross",
            Projection::Angular => "angular",
            Projection::MirrorBall => "mirrorball",
        }
    }

    /// Every [`Projection::name`], comma-separated, for messages.
    pub fn names() -> String {
        Projection::ALL.map(Projection::name).join(", ")
    }

    /// Parses a name as written by [`Projection::name`].
    pub fn parse(s: &str) -> Result<Projection> {
        Projection::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| Error::invalid_argument(format!("unknown projection '{s}' (expected one of {})", Projection::names())))
    }

    /// Checks that a `width × height` image can carry this projection (2:1 for lat-long,
    /// 1:6 for the cube strip, ...; never a zero-sized one): an [`Error::InvalidInput`] about
    /// `context` (the image's name) saying which shape it needs.
    pub fn check_size(self, width: usize, height: usize, context: &str) -> Result<()> {
        match self.size_problem(width, height) {
            None => Ok(()),
            Some(m) => Err(Error::invalid_input(context, m)),
        }
    }

    /// Why a `width × height` image cannot carry this projection, or `None` when it can
    /// ([`Projection::check_size`]'s message, for callers that say more around it).
    pub(crate) fn size_problem(self, width: usize, height: usize) -> Option<String> {
        if width == 0 || height == 0 {
            return Some(format!("zero-sized image ({width}x{height})"));
        }
        // Divisions rather than products, so that no size overflows.
        let ok = match self {
            Projection::LatLong => width % 2 == 0 && height == width / 2,
            Projection::CubeStrip => height % 6 == 0 && width == height / 6,
            Projection::HorizontalCross => width % 4 == 0 && height == width / 4 * 3,
            Projection::VerticalCross => height % 4 == 0 && width == height / 4 * 3,
            Projection::Angular | Projection::MirrorBall => width == height,
        };
        if ok {
            return None;
        }
        let want = match self {
            Projection::LatLong => "2:1",
            Projection::CubeStrip => "1:6",
            Projection::HorizontalCross => "4:3 with square faces",
            Projection::VerticalCross => "3:4 with square faces",
            Projection::Angular | Projection::MirrorBall => "1:1",
        };
        Some(format!("a {} map must be {want}, this image is {width}x{height}", self.name()))
    }

    /// The unit direction (map frame) through continuous pixel coordinates `(px, py)`,
    /// or `None` where the image carries no part of the sphere (outside the disc of an
    /// angular or mirror-ball map, the empty squares of a cross).
    pub fn pixel_direction(self, width: usize, height: usize, px: f64, py: f64) -> Option<Vec3> {
        match self {
            Projection::LatLong => Some(direction_from_uv(px / width as f64, py / height as f64)),
            Projection::CubeStrip | Projection::HorizontalCross | Projection::VerticalCross => cube_layout(self).pixel_direction(width, px, py),
            Projection::Angular => angular::pixel_direction(width, height, px, py),
            Projection::MirrorBall => mirror_ball::pixel_direction(width, height, px, py),
        }
    }

    /// Continuous pixel coordinates of a unit direction (map frame).
    pub fn direction_to_pixel(self, width: usize, height: usize, d: Vec3) -> (f64, f64) {
        match self {
            Projection::LatLong => {
                let (u, v) = uv_from_direction(d);
                (u * width as f64, v * height as f64)
            }
            Projection::CubeStrip | Projection::HorizontalCross | Projection::VerticalCross => cube_layout(self).direction_to_pixel(width, d),
            Projection::Angular => angular::direction_to_pixel(width, height, d),
            Projection::MirrorBall => mirror_ball::direction_to_pixel(width, height, d),
        }
    }

    /// The exact solid angle in steradians covered by pixel `(x, y)`: the integral of the
    /// projection's Jacobian over the pixel square. This is the only place that knows it.
    ///
    /// Lat-long: the pixel spans `Δφ = 2π/W` and `θ ∈ [πy/H, π(y+1)/H]`, so its solid angle
    /// is `Δφ (cos θ₀ − cos θ₁)` — the sin θ Jacobian integrated exactly, not sampled at the
    /// centre. Summed over a row it is the area of a latitude band, summed over all rows 4π.
    ///
    /// Cube strip and crosses: the corner sum of `atan2(αβ, √(α²+β²+1))` over the pixel's
    /// face rectangle (`cube.rs`); 0 in the empty cells of a cross. Angular map and mirror
    /// ball: the radial density integrated exactly over the pixel square clipped to the unit
    /// disc, by Green's theorem (`disc.rs`, `angular.rs`, `mirror_ball.rs`); 0 for pixels
    /// entirely outside the disc.
    pub fn pixel_solid_angle(self, width: usize, height: usize, x: usize, y: usize) -> f64 {
        match self {
            Projection::LatLong => latlong_row_solid_angle(width, height, y),
            Projection::CubeStrip | Projection::HorizontalCross | Projection::VerticalCross => cube_layout(self).pixel_solid_angle(width, x, y),
            Projection::Angular => angular::pixel_solid_angle(width, height, x, y),
            Projection::MirrorBall => mirror_ball::pixel_solid_angle(width, height, x, y),
        }
    }

    /// The solid-angle density (the Jacobian of the projection) at continuous pixel
    /// coordinates `(px, py)`, in sr per pixel²: the integrand whose integral over a pixel
    /// square is [`Projection::pixel_solid_angle`]. 0 where the image carries no sphere.
    /// Used to weight sub-pixel samples (see `envmap::convert`).
    pub fn solid_angle_density(self, width: usize, height: usize, px: f64, py: f64) -> f64 {
        match self {
            Projection::LatLong => {
                // dω = sin θ dθ dφ with dθ = π/H per pixel row, dφ = 2π/W per pixel column.
                let theta = PI * (py / height as f64).clamp(0.0, 1.0);
                2.0 * PI * PI * theta.sin() / (width as f64 * height as f64)
            }
            Projection::CubeStrip | Projection::HorizontalCross | Projection::VerticalCross => cube_layout(self).solid_angle_density(width, px, py),
            Projection::Angular => angular::solid_angle_density(width, height, px, py),
            Projection::MirrorBall => mirror_ball::solid_angle_density(width, height, px, py),
        }
    }

    /// [`Projection::pixel_direction`] and [`Projection::solid_angle_density`] at once (one
    /// face lookup, one square root): `None` off the sphere.
    #[inline]
    pub(crate) fn direction_and_density(self, width: usize, height: usize, px: f64, py: f64) -> Option<(Vec3, f64)> {
        match self {
            Projection::LatLong => {
                let theta = PI * (py / height as f64);
                let phi = 2.0 * PI * (px / width as f64);
                let (sin_t, cos_t) = theta.sin_cos();
                let (sin_p, cos_p) = phi.sin_cos();
                Some((Vec3::new(sin_p * sin_t, cos_t, -cos_p * sin_t), 2.0 * PI * PI * sin_t.max(0.0) / (width as f64 * height as f64)))
            }
            Projection::CubeStrip | Projection::HorizontalCross | Projection::VerticalCross => cube_layout(self).direction_and_density(width, px, py),
            Projection::Angular => {
                let d = angular::pixel_direction(width, height, px, py)?;
                Some((d, angular::solid_angle_density(width, height, px, py)))
            }
            Projection::MirrorBall => {
                let d = mirror_ball::pixel_direction(width, height, px, py)?;
                Some((d, mirror_ball::solid_angle_density(width, height, px, py)))
            }
        }
    }

    /// The direction (map frame) that stands for pixel `(x, y)`: the direction through its
    /// centre; for a pixel whose centre lies just outside the disc of an angular or
    /// mirror-ball map but which still covers part of the sphere, the direction of the
    /// point of the disc nearest to that centre. `None` exactly when
    /// [`Projection::pixel_solid_angle`] is 0 (empty cross cells, pixels outside the disc).
    pub fn pixel_centre_direction(self, width: usize, height: usize, x: usize, y: usize) -> Option<Vec3> {
        let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
        match self {
            Projection::Angular | Projection::MirrorBall => {
                if let Some(d) = self.pixel_direction(width, height, px, py) {
                    return Some(d);
                }
                if !angular::pixel_on_sphere(width, height, x, y) || self.pixel_solid_angle(width, height, x, y) <= 0.0 {
                    return None;
                }
                // Pull the centre radially onto the disc: (u, v)/r · (1 − 1e-12).
                let (u, v) = angular::uv(width, height, px, py);
                let s = (1.0 - 1e-12) / (u * u + v * v).sqrt();
                let (u, v) = (u * s, v * s);
                let (qx, qy) = ((u + 1.0) * 0.5 * width as f64, (1.0 - v) * 0.5 * height as f64);
                self.pixel_direction(width, height, qx, qy)
            }
            _ => self.pixel_direction(width, height, px, py),
        }
    }

    /// The height an image of this projection must have for `width` (lat-long `W/2`, cube
    /// strip `6W`, horizontal cross `3W/4`, vertical cross `4W/3`, disc maps `W`), or an
    /// error naming the projection when no such height exists (odd lat-long width, a cross
    /// width that does not divide into whole faces, zero).
    pub fn height_for_width(self, width: usize) -> Result<usize> {
        let h = match self {
            Projection::LatLong => width / 2,
            Projection::CubeStrip => 6 * width,
            Projection::HorizontalCross => 3 * width / 4,
            Projection::VerticalCross => 4 * width / 3,
            Projection::Angular | Projection::MirrorBall => width,
        };
        if let Some(m) = self.size_problem(width, h) {
            return Err(Error::invalid_argument(format!("width {width} does not fit the {} projection: {m}", self.name())));
        }
        Ok(h)
    }
}

impl serde::Serialize for Projection {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Projection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        Projection::parse(&s).map_err(|e| serde::de::Error::custom(e.to_string().trim_start_matches("invalid argument: ").to_string()))
    }
}

/// The face layout of a cube-like projection.
#[inline]
fn cube_layout(p: Projection) -> &'static super::cube::CubeLayout {
    super::cube::layout(p).expect("cube-like projection")
}

/// Solid angle of one pixel of row `y` of a `width × height` lat-long map (see
/// [`Projection::pixel_solid_angle`]). Computed as `2 sin(θ_mid) sin(Δθ/2) Δφ`, which equals
/// `Δφ (cos θ₀ − cos θ₁)` without the cancellation near the poles.
#[inline]
pub fn latlong_row_solid_angle(width: usize, height: usize, y: usize) -> f64 {
    let d_theta = PI / height as f64;
    let theta_mid = (y as f64 + 0.5) * d_theta;
    let d_phi = 2.0 * PI / width as f64;
    2.0 * theta_mid.sin() * (0.5 * d_theta).sin() * d_phi
}
