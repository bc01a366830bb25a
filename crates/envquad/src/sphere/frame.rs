//! Orthonormal frames, angles and geodesic moves on the unit sphere.

use super::Vec3;

/// The angle between two unit vectors in radians, accurate for tiny and near-π angles
/// (`atan2(|a×b|, a·b)` rather than `acos(a·b)`).
#[inline]
pub fn angle_between(a: Vec3, b: Vec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// An orthonormal frame `(s, t, n)` around a unit normal `n` (Duff et al. 2017, "Building an
/// Orthonormal Basis, Revisited").
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// First tangent.
    pub s: Vec3,
    /// Second tangent, `n × s`.
    pub t: Vec3,
    /// The normal.
    pub n: Vec3,
}

impl Frame {
    /// A frame whose third axis is the unit vector `n`.
    pub fn from_normal(n: Vec3) -> Frame {
        let sign = 1.0f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { s, t, n }
    }
    /// Local coordinates → world.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
    /// World → local coordinates.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }
}

/// The exponential map of the sphere at `p`: walk from the unit vector `p` along the
/// tangent vector `v` (perpendicular to `p`) for the angle `|v|` radians.
#[inline]
pub fn exp_map(p: Vec3, v: Vec3) -> Vec3 {
    let a = v.length();
    if a < 1e-300 {
        return p;
    }
    (p * a.cos() + v * (a.sin() / a)).normalized()
}

/// The logarithmic map at `p`: the tangent vector at `p` pointing to `q`, of length
/// equal to the angle between them. Zero for `q = p`; undefined for `q = −p`.
#[inline]
pub fn log_map(p: Vec3, q: Vec3) -> Vec3 {
    let t = q - p * p.dot(q);
    let l = t.length();
    if l < 1e-300 {
        return Vec3::ZERO;
    }
    t * (angle_between(p, q) / l)
}

/// A direction drawn uniformly (by solid angle) in the cone of half-angle `alpha_rad`
/// around the unit vector `axis`, from two uniform numbers in `[0, 1)`.
/// Used for the randomly perturbed rules of Kollig & Keller §4.1.
#[inline]
pub fn sample_cone_uniform(axis: Vec3, alpha_rad: f64, u1: f64, u2: f64) -> Vec3 {
    let cos_a = alpha_rad.cos();
    let cos_t = 1.0 - u1 * (1.0 - cos_a);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * std::f64::consts::PI * u2;
    let f = Frame::from_normal(axis);
    f.to_world(Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)).normalized()
}

/// A direction uniformly distributed on the sphere, from two draws of `rng` (z first, then φ).
pub fn uniform_sphere(rng: &mut crate::random::Pcg32) -> Vec3 {
    let z = 1.0 - 2.0 * rng.next_f64();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * std::f64::consts::PI * rng.next_f64();
    Vec3::new(r * phi.cos(), z, r * phi.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal() {
        for n in [Vec3::X, -Vec3::Y, Vec3::new(0.3, -0.2, -0.9).normalized(), -Vec3::Z] {
            let f = Frame::from_normal(n);
            assert!((f.s.length() - 1.0).abs() < 1e-12);
            assert!((f.t.length() - 1.0).abs() < 1e-12);
            assert!(f.s.dot(f.t).abs() < 1e-12 && f.s.dot(n).abs() < 1e-12 && f.t.dot(n).abs() < 1e-12);
            assert!((f.s.cross(f.t) - n).length() < 1e-12, "right-handed for {n:?}");
        }
    }

    #[test]
    fn exp_log_round_trip_and_angles() {
        let p = Vec3::new(0.2, 0.9, -0.3).normalized();
        let q = Vec3::new(-0.5, 0.1, 0.8).normalized();
        let v = log_map(p, q);
        assert!((v.length() - angle_between(p, q)).abs() < 1e-12);
        assert!((exp_map(p, v) - q).length() < 1e-12);
        assert!((angle_between(Vec3::X, Vec3::Y) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let tiny = Vec3::new(1.0, 1e-9, 0.0).normalized();
        assert!((angle_between(Vec3::X, tiny) - 1e-9).abs() < 1e-20);
    }

    #[test]
    fn cone_samples_stay_in_cone() {
        let axis = Vec3::new(0.0, 0.6, 0.8);
        let alpha = 0.1;
        for i in 0..200 {
            let u1 = (i as f64 + 0.5) / 200.0;
            let u2 = (i as f64 * 0.618034) % 1.0;
            let d = sample_cone_uniform(axis, alpha, u1, u2);
            assert!(angle_between(d, axis) <= alpha + 1e-12);
        }
    }
}
