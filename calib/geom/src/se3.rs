use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector6};

/// The SE(3) exponential: a twist `[ρ; φ]` (translation part first) to a rigid transform.
pub fn se3_exp(xi: &Vector6<f64>) -> Isometry3<f64> {
    let rho = Vector3::new(xi[0], xi[1], xi[2]);
    let phi = Vector3::new(xi[3], xi[4], xi[5]);
    let rot = UnitQuaternion::from_scaled_axis(phi);
    let t = left_jacobian(&phi) * rho;
    Isometry3::from_parts(Translation3::from(t), rot)
}

/// The SE(3) logarithm: a rigid transform to its twist `[ρ; φ]` (translation part first).
pub fn se3_log(t: &Isometry3<f64>) -> Vector6<f64> {
    let phi = t.rotation.scaled_axis();
    let rho = left_jacobian_inverse(&phi) * t.translation.vector;
    Vector6::new(rho.x, rho.y, rho.z, phi.x, phi.y, phi.z)
}

/// Geodesic interpolation on SE(3): `a · exp(s · log(a⁻¹ b))`, `s` in [0, 1].
pub fn interpolate(a: &Isometry3<f64>, b: &Isometry3<f64>, s: f64) -> Isometry3<f64> {
    a * se3_exp(&(se3_log(&(a.inverse() * b)) * s))
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Left Jacobian of SO(3), J(φ) = I + (1−cos θ)/θ² [φ]× + (θ−sin θ)/θ³ [φ]×².
fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let th2 = phi.norm_squared();
    let k = skew(phi);
    let (a, b) = if th2 < 1e-10 {
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        let th = th2.sqrt();
        ((1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    };
    Matrix3::identity() + k * a + k * k * b
}

/// Inverse of the left Jacobian of SO(3).
fn left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let th2 = phi.norm_squared();
    let k = skew(phi);
    let c = if th2 < 1e-10 {
        1.0 / 12.0 + th2 / 720.0
    } else {
        let th = th2.sqrt();
        (1.0 - th * th.sin() / (2.0 * (1.0 - th.cos()))) / th2
    };
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// Yaw (rotation about z, ZYX convention) of a pose.
pub fn yaw_of(p: &Isometry3<f64>) -> f64 {
    p.rotation.euler_angles().2
}

/// Roll, pitch, yaw (ZYX convention, as ROS's RPY) of a pose, in radians.
pub fn rpy_of(p: &Isometry3<f64>) -> [f64; 3] {
    let (r, pi, y) = p.rotation.euler_angles();
    [r, pi, y]
}

/// A pose from x, y, z (metres) and roll, pitch, yaw (radians, ROS's fixed-axis XYZ convention).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
        (a.translation.vector - b.translation.vector).norm() < 1e-9
            && a.rotation.angle_to(&b.rotation) < 1e-9
    }

    #[test]
    fn exp_log_round_trip() {
        for xi in [
            Vector6::new(0.1, -0.2, 0.3, 0.4, -0.5, 0.6),
            Vector6::new(1.0, 2.0, 3.0, 0.0, 0.0, 1e-9),
            Vector6::new(0.0, 0.0, 0.0, 3.0, 0.1, 0.0),
        ] {
            let t = se3_exp(&xi);
            assert!((se3_log(&t) - xi).norm() < 1e-9, "{xi:?}");
        }
    }

    #[test]
    fn interpolation_ends_and_screw_midpoint() {
        let a = pose_from_xyz_rpy([1.0, 0.0, 0.0], [0.1, 0.2, 0.3]);
        let b = pose_from_xyz_rpy([2.0, 1.0, -1.0], [-0.3, 0.1, 1.3]);
        assert!(close(&interpolate(&a, &b, 0.0), &a));
        assert!(close(&interpolate(&a, &b, 1.0), &b));
        let m = interpolate(&a, &b, 0.5);
        // Two half steps make the whole motion.
        let half = m.inverse() * b;
        assert!(close(&(a * (a.inverse() * m) * (a.inverse() * m)), &b) || close(&(m * half), &b));
        assert!(close(&(a * (a.inverse() * m) * (a.inverse() * m)), &b));
    }

    #[test]
    fn rpy_round_trip() {
        let p = pose_from_xyz_rpy([0.0; 3], [0.1, -0.96, 2.0]);
        let r = rpy_of(&p);
        assert!(
            (r[0] - 0.1).abs() < 1e-12 && (r[1] + 0.96).abs() < 1e-12 && (r[2] - 2.0).abs() < 1e-12
        );
    }
}
