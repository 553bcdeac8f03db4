use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2};
use serde::{Deserialize, Serialize};

/// A planar pose (x, y in metres, theta in radians), as used by wheel odometry and laser SLAM.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Heading in radians, kept in (-π, π].
    pub theta: f64,
}

/// Wraps an angle into (-π, π].
pub fn normalize_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    } else if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    }
    a
}

impl Pose2 {
    /// A pose from its parts; the angle is normalized.
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Self {
            x,
            y,
            theta: normalize_angle(theta),
        }
    }

    /// `self ⊕ other`: `other` expressed in `self`'s frame, composed.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            self.theta + other.theta,
        )
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            -c * self.x - s * self.y,
            s * self.x - c * self.y,
            -self.theta,
        )
    }

    /// `self⁻¹ ⊕ other`: the motion from `self` to `other`, in `self`'s frame.
    pub fn between(&self, other: &Pose2) -> Pose2 {
        self.inverse().compose(other)
    }

    /// Transforms a point from this pose's frame into the parent frame.
    pub fn transform_point(&self, p: Vector2<f64>) -> Vector2<f64> {
        let (s, c) = self.theta.sin_cos();
        Vector2::new(self.x + c * p.x - s * p.y, self.y + s * p.x + c * p.y)
    }

    /// Linear interpolation of position and shortest-arc interpolation of heading, `t` in [0, 1].
    pub fn interpolate(&self, other: &Pose2, t: f64) -> Pose2 {
        let dth = normalize_angle(other.theta - self.theta);
        Pose2::new(
            self.x + t * (other.x - self.x),
            self.y + t * (other.y - self.y),
            self.theta + t * dth,
        )
    }

    /// The same pose as an SE(3) transform in the z = 0 plane.
    pub fn to_iso3(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x, self.y, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, self.theta),
        )
    }

    /// The planar part of an SE(3) pose: its x, y and yaw.
    pub fn from_iso3(p: &Isometry3<f64>) -> Pose2 {
        Pose2::new(p.translation.x, p.translation.y, crate::yaw_of(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_inverse_is_identity() {
        let a = Pose2::new(1.0, -2.0, 0.7);
        let b = Pose2::new(0.3, 0.4, -2.9);
        let e = a.compose(&a.between(&b));
        assert!((e.x - b.x).abs() < 1e-12 && (e.y - b.y).abs() < 1e-12);
        assert!(normalize_angle(e.theta - b.theta).abs() < 1e-12);
        let i = a.compose(&a.inverse());
        assert!(i.x.abs() < 1e-12 && i.y.abs() < 1e-12 && i.theta.abs() < 1e-12);
    }

    #[test]
    fn matches_se3() {
        let a = Pose2::new(1.0, -2.0, 3.0);
        let b = Pose2::new(0.3, 0.4, 2.9);
        let ab = Pose2::from_iso3(&(a.to_iso3() * b.to_iso3()));
        let c = a.compose(&b);
        assert!((ab.x - c.x).abs() < 1e-12 && (ab.y - c.y).abs() < 1e-12);
        assert!(normalize_angle(ab.theta - c.theta).abs() < 1e-12);
    }

    #[test]
    fn angles_wrap() {
        assert!((normalize_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        let a = Pose2::new(0.0, 0.0, 3.1).interpolate(&Pose2::new(0.0, 0.0, -3.1), 0.5);
        assert!((a.theta.abs() - std::f64::consts::PI).abs() < 1e-9);
    }
}
