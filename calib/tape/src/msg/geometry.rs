//! Conversions between the geometry messages and nalgebra.

use super::{Point, Pose, Quaternion, Transform, Vector3};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

impl Quaternion {
    /// From a unit quaternion.
    pub fn from_unit(q: &UnitQuaternion<f64>) -> Self {
        let q = q.quaternion();
        Self {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }

    /// To a unit quaternion (normalized).
    pub fn to_unit(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(self.w, self.x, self.y, self.z))
    }
}

impl Pose {
    /// From an SE(3) transform.
    pub fn from_iso(p: &Isometry3<f64>) -> Self {
        let t = p.translation.vector;
        Self {
            position: Point {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            orientation: Quaternion::from_unit(&p.rotation),
        }
    }

    /// To an SE(3) transform.
    pub fn to_iso(&self) -> Isometry3<f64> {
        let p = self.position;
        Isometry3::from_parts(Translation3::new(p.x, p.y, p.z), self.orientation.to_unit())
    }
}

impl Transform {
    /// From an SE(3) transform.
    pub fn from_iso(p: &Isometry3<f64>) -> Self {
        let t = p.translation.vector;
        Self {
            translation: Vector3 {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            rotation: Quaternion::from_unit(&p.rotation),
        }
    }

    /// To an SE(3) transform.
    pub fn to_iso(&self) -> Isometry3<f64> {
        let t = self.translation;
        Isometry3::from_parts(Translation3::new(t.x, t.y, t.z), self.rotation.to_unit())
    }
}
