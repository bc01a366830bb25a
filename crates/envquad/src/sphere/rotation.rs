//! The map from an environment map's own frame to the canonical frame:
//! an optional Z-up → Y-up change followed by a rotation about +Y.

use super::Vec3;
use crate::error::{Error, Result};

/// Which axis is "up" in an input map's own frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// +Y up: the canonical frame (Mitsuba, OpenEXR, most HDRIs).
    #[default]
    Y,
    /// +Z up (Blender, pbrt scenes, many DCC tools). Converted by `(x, y, z) → (x, z, −y)`,
    /// a proper rotation that takes +Z to +Y.
    Z,
}

impl UpAxis {
    /// `"y"` or `"z"`, as on the command line and in rule files.
    pub fn name(self) -> &'static str {
        match self {
            UpAxis::Y => "y",
            UpAxis::Z => "z",
        }
    }
    /// Parses [`UpAxis::name`] (either case).
    pub fn parse(s: &str) -> Option<UpAxis> {
        match s {
            "y" | "Y" => Some(UpAxis::Y),
            "z" | "Z" => Some(UpAxis::Z),
            _ => None,
        }
    }
}

/// `world_from_env`: the rigid rotation taking directions in an environment map's own
/// frame to the canonical frame. First the up-axis change, then a rotation by
/// `rotate_deg` about +Y (counter-clockwise seen from above, i.e. +X turns toward −Z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldFromEnv {
    /// The map's up axis.
    pub up: UpAxis,
    /// Rotation about +Y in degrees, applied after the up-axis change.
    pub rotate_deg: f64,
    cos: f64,
    sin: f64,
}

impl Default for WorldFromEnv {
    fn default() -> Self {
        WorldFromEnv::new(UpAxis::Y, 0.0)
    }
}

impl WorldFromEnv {
    /// A rotation from an up axis and a rotation about +Y in degrees. The angle is reduced
    /// modulo 360° (exactly) before its sine and cosine are taken, so that 370° and 10° (or
    /// −350°) give the same rotation bit for bit, and a huge angle such as 1e308° one of
    /// [0°, 360°) rather than the cosine of an angle whose radians have lost every digit below
    /// a full turn. `rotate_deg` keeps the angle as given.
    ///
    /// Unchecked: a NaN or infinite angle gives a rotation that turns every direction into
    /// NaN. For an angle from outside envquad use [`WorldFromEnv::try_new`]; [`crate::envmap::load`]
    /// and [`crate::export::select_lights`] refuse such a rotation.
    pub fn new(up: UpAxis, rotate_deg: f64) -> Self {
        let r = rotate_deg.rem_euclid(360.0).to_radians();
        WorldFromEnv { up, rotate_deg, cos: r.cos(), sin: r.sin() }
    }
    /// [`WorldFromEnv::new`], refusing a non-finite angle with an [`Error::InvalidArgument`].
    pub fn try_new(up: UpAxis, rotate_deg: f64) -> Result<Self> {
        if !rotate_deg.is_finite() {
            return Err(Error::invalid_argument(format!("the rotation must be a finite number of degrees, got {rotate_deg}")));
        }
        Ok(WorldFromEnv::new(up, rotate_deg))
    }
    /// True for the identity (up y, a rotation by a multiple of 360°).
    pub fn is_identity(&self) -> bool {
        self.up == UpAxis::Y && self.rotate_deg.rem_euclid(360.0) == 0.0
    }
    /// Env frame → canonical frame.
    #[inline]
    pub fn apply(&self, d_env: Vec3) -> Vec3 {
        let d = match self.up {
            UpAxis::Y => d_env,
            UpAxis::Z => Vec3::new(d_env.x, d_env.z, -d_env.y),
        };
        // Right-handed rotation about +Y by the angle r: x' = x cos r + z sin r, z' = −x sin r + z cos r.
        Vec3::new(self.cos * d.x + self.sin * d.z, d.y, -self.sin * d.x + self.cos * d.z)
    }
    /// Canonical frame → env frame (the inverse of [`WorldFromEnv::apply`]).
    #[inline]
    pub fn apply_inverse(&self, d_world: Vec3) -> Vec3 {
        let d = Vec3::new(self.cos * d_world.x - self.sin * d_world.z, d_world.y, self.sin * d_world.x + self.cos * d_world.z);
        match self.up {
            UpAxis::Y => d,
            UpAxis::Z => Vec3::new(d.x, -d.z, d.y),
        }
    }
}

/// True when the angles `a` and `b` (degrees) agree modulo 360° to `tolerance_deg`: 0, 360,
/// 720 and −360 are one angle, as are 359.9999999999 and 0. False when either is not finite.
pub fn same_angle_deg(a: f64, b: f64, tolerance_deg: f64) -> bool {
    let d = (a.rem_euclid(360.0) - b.rem_euclid(360.0)).abs();
    d.min(360.0 - d) <= tolerance_deg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_up_takes_z_to_y_and_inverse_round_trips() {
        let r = WorldFromEnv::new(UpAxis::Z, 0.0);
        assert!((r.apply(Vec3::Z) - Vec3::Y).length() < 1e-15);
        let r = WorldFromEnv::new(UpAxis::Z, 37.0);
        let d = Vec3::new(0.3, -0.4, 0.5).normalized();
        assert!((r.apply_inverse(r.apply(d)) - d).length() < 1e-14);
    }

    #[test]
    fn rotation_about_y_is_right_handed() {
        // +90° about +Y turns +X into −Z and +Z into +X (right-hand rule).
        let r = WorldFromEnv::new(UpAxis::Y, 90.0);
        assert!((r.apply(Vec3::X) - (-Vec3::Z)).length() < 1e-15);
        assert!((r.apply(Vec3::Z) - Vec3::X).length() < 1e-15);
    }

    #[test]
    fn angles_are_compared_and_used_modulo_a_full_turn() {
        for (a, b) in [(0.0, 360.0), (0.0, 720.0), (0.0, -360.0), (10.0, 370.0), (10.0, -350.0), (359.999_999_999_9, 0.0), (-1e-12, 0.0)] {
            assert!(same_angle_deg(a, b, 1e-9) && same_angle_deg(b, a, 1e-9), "{a} {b}");
        }
        for (a, b) in [(0.0, 1.0), (10.0, 190.0), (0.0, 359.9), (f64::NAN, 0.0), (0.0, f64::INFINITY)] {
            assert!(!same_angle_deg(a, b, 1e-9), "{a} {b}");
        }
        let (r10, r370, rm350) = (WorldFromEnv::new(UpAxis::Y, 10.0), WorldFromEnv::new(UpAxis::Y, 370.0), WorldFromEnv::new(UpAxis::Y, -350.0));
        let d = Vec3::new(0.3, -0.4, 0.5).normalized();
        assert_eq!(r10.apply(d), r370.apply(d));
        assert_eq!(r10.apply(d), rm350.apply(d));
        assert!(WorldFromEnv::new(UpAxis::Y, 720.0).is_identity() && !WorldFromEnv::new(UpAxis::Z, 360.0).is_identity());
        // A huge finite angle is reduced exactly: 1e308 = 360·k + (1e308 mod 360).
        let huge = WorldFromEnv::new(UpAxis::Y, 1e308);
        let reduced = WorldFromEnv::new(UpAxis::Y, 1e308f64.rem_euclid(360.0));
        assert_eq!(huge.apply(d), reduced.apply(d));
        assert!((huge.apply(d).length() - 1.0).abs() < 1e-15);
    }
}
