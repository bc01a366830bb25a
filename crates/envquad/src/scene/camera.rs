//! A pinhole camera.

use crate::error::{Error, Result};
use crate::sphere::Vec3;

/// A pinhole camera looking from `position` at `look_at`, with a vertical field of view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position, world units.
    pub position: Vec3,
    /// The point the camera looks at (the image centre).
    pub look_at: Vec3,
    /// Approximate up direction; made orthogonal to the view direction.
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_deg: f64,
}

/// A camera prepared for ray generation at one resolution.
#[derive(Clone, Copy, Debug)]
pub struct CameraRays {
    origin: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    width: f64,
    height: f64,
}

impl Camera {
    /// Checks the camera: finite values, `position ≠ look_at`, `up` not parallel to the view
    /// direction, `0 < fov_deg < 180`. An [`Error::InvalidInput`] about "camera" saying which
    /// value is wrong.
    pub fn validate(&self) -> Result<()> {
        match self.problem() {
            None => Ok(()),
            Some(m) => Err(Error::invalid_input("camera", m)),
        }
    }

    /// What [`Camera::validate`] finds wrong, as a bare message (the scene file's reader names
    /// the file instead), or `None`.
    pub(crate) fn problem(&self) -> Option<String> {
        if !(self.position.is_finite() && self.look_at.is_finite() && self.up.is_finite()) {
            return Some("camera position, look_at and up must be finite".into());
        }
        if !(self.fov_deg > 0.0 && self.fov_deg < 180.0) {
            return Some(format!("camera fov_deg must be in (0, 180), got {}", self.fov_deg));
        }
        let Some(f) = (self.look_at - self.position).try_normalized() else {
            return Some("camera position and look_at are the same point".into());
        };
        let Some(u) = self.up.try_normalized() else {
            return Some("camera up must not be the zero vector".into());
        };
        if f.cross(u).length() < 1e-6 {
            return Some("camera up is parallel to the view direction (position → look_at)".into());
        }
        None
    }

    /// Prepares ray generation for a `width × height` image; errors as [`Camera::validate`].
    pub fn rays(&self, width: usize, height: usize) -> Result<CameraRays> {
        self.validate()?;
        let forward = (self.look_at - self.position).normalized();
        let right = forward.cross(self.up).normalized();
        let up = right.cross(forward);
        let t = (0.5 * self.fov_deg.to_radians()).tan();
        let aspect = width as f64 / height as f64;
        Ok(CameraRays { origin: self.position, forward, right: right * (t * aspect), up: up * t, width: width as f64, height: height as f64 })
    }
}

impl CameraRays {
    /// The eye position.
    #[inline]
    pub fn origin(&self) -> Vec3 {
        self.origin
    }
    /// The unit direction through continuous image coordinates `(px, py)`: pixel `(x, y)`
    /// covers `[x, x+1] × [y, y+1]`, row 0 at the top, `+x` to the right.
    #[inline]
    pub fn direction(&self, px: f64, py: f64) -> Vec3 {
        let sx = 2.0 * px / self.width - 1.0;
        let sy = 1.0 - 2.0 * py / self.height;
        (self.forward + self.right * sx + self.up * sy).normalized()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_and_corners() {
        let cam = Camera { position: Vec3::new(0.0, 0.0, 5.0), look_at: Vec3::ZERO, up: Vec3::Y, fov_deg: 90.0 };
        let r = cam.rays(200, 100).unwrap();
        assert!((r.direction(100.0, 50.0) - (-Vec3::Z)).length() < 1e-12);
        // Top edge at 45° up; right edge at atan(2) (aspect 2).
        let top = r.direction(100.0, 0.0);
        assert!((top.y - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "{top:?}");
        let right = r.direction(200.0, 50.0);
        assert!(right.x > 0.0 && (right.x / -right.z - 2.0).abs() < 1e-12, "{right:?}");
        let bad = Camera { fov_deg: 180.0, ..cam };
        assert_eq!(bad.validate().unwrap_err().to_string(), "camera: camera fov_deg must be in (0, 180), got 180");
        let bad = Camera { up: Vec3::Z, ..cam };
        assert!(matches!(bad.validate(), Err(Error::InvalidInput { ref message, .. }) if message.contains("parallel")));
        assert!(bad.rays(4, 4).unwrap_err().to_string().contains("parallel"));
    }
}
