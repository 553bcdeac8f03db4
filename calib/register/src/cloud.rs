//! Back-projection of a depth image to a point cloud in any frame.

use calib_geom::Pose3;

use crate::depth::DepthImage;
use crate::error::Result;
use crate::register::Registration;

/// Points from a depth image with the depth pixel each came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    /// Points in the requested frame, metres.
    pub points: Vec<[f32; 3]>,
    /// Row-major depth pixel index of each point.
    pub pixels: Vec<u32>,
}

impl Registration {
    /// The points of `depth` (with the model's depth shift applied) in the frame `target`,
    /// where `target_from_depth` maps depth-camera points into it: the identity gives the
    /// depth frame, `model().depth_to_color` the color frame, a mount pose the robot frame.
    pub fn cloud(&self, depth: &DepthImage, target_from_depth: &Pose3) -> Result<PointCloud> {
        let cam = &self.model().depth;
        depth.check_size(cam.width, cam.height, "depth image vs depth camera model")?;
        let m = target_from_depth.to_homogeneous();
        let shift = self.model().depth_shift_mm;
        let mut cloud = PointCloud::default();
        for (i, (&mm, &[x, y])) in depth.data.iter().zip(&self.rays().xy).enumerate() {
            let z = (mm as f64 + shift) * 0.001;
            if mm == 0 || z <= 0.0 || x.is_nan() {
                continue;
            }
            let p = m * nalgebra::Vector4::new(x as f64 * z, y as f64 * z, z, 1.0);
            cloud.points.push([p.x as f32, p.y as f32, p.z as f32]);
            cloud.pixels.push(i as u32);
        }
        Ok(cloud)
    }
}
