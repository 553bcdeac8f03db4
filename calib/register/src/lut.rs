//! Tables computed once per camera pair so that each frame is a tight loop.
//!
//! [`RayTable`]: the undistorted ray (at `z = 1`) of every depth pixel — the iterative
//! undistortion runs here, never per frame. [`ProjectionLut`]: those rays already rotated
//! into the color frame, plus the color camera's projection in `f32`, so a frame costs per
//! pixel one scale, one add, one divide and the color distortion polynomial.

use crate::intrinsics::Intrinsics;
use crate::model::DepthColorModel;

/// The undistorted `(x/z, y/z)` ray of every pixel of a camera, row-major; NaN where the
/// distortion cannot be inverted.
#[derive(Clone, Debug)]
pub struct RayTable {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` normalized coordinates.
    pub xy: Vec<[f32; 2]>,
}

impl RayTable {
    /// Undistorts every pixel centre of `cam`.
    pub fn new(cam: &Intrinsics) -> Self {
        let xy = (0..cam.height)
            .flat_map(|v| (0..cam.width).map(move |u| (u, v)))
            .map(|(u, v)| match cam.pixel_ray(u as f64, v as f64) {
                Some(r) => [r.x as f32, r.y as f32],
                None => [f32::NAN; 2],
            })
            .collect();
        RayTable {
            width: cam.width,
            height: cam.height,
            xy,
        }
    }
}

/// Per-depth-pixel directions in the color frame and the color projection, in `f32`.
#[derive(Clone, Debug)]
pub(crate) struct ProjectionLut {
    /// `R · ray` per depth pixel (NaN for invalid rays).
    dirs: Vec<[f32; 3]>,
    /// Depth-to-color translation, metres.
    t: [f32; 3],
    /// Depth shift, mm.
    shift_mm: f32,
    /// Color `fx, fy, cx + 0.5, cy + 0.5` (the 0.5 turns truncation into rounding).
    k: [f32; 4],
    /// Color `k1, k2, p1, p2, k3`.
    dist: [f32; 5],
    /// Points farther than this squared normalized radius are outside the color image; the
    /// bound keeps the distortion polynomial from folding far-away points back into it.
    r2_max: f32,
    /// Color width and height as floats and the row stride.
    size: [f32; 2],
    stride: u32,
}

impl ProjectionLut {
    /// Builds the table for `model` from the depth camera's rays.
    pub(crate) fn new(model: &DepthColorModel, rays: &RayTable) -> Self {
        let r = model.depth_to_color.rotation.to_rotation_matrix();
        let m = r.matrix().map(|v| v as f32);
        let dirs = rays
            .xy
            .iter()
            .map(|&[x, y]| {
                let d = m * nalgebra::Vector3::new(x, y, 1.0);
                [d.x, d.y, d.z]
            })
            .collect();
        let t = model.depth_to_color.translation.vector.map(|v| v as f32);
        let c = &model.color;
        ProjectionLut {
            dirs,
            t: [t.x, t.y, t.z],
            shift_mm: model.depth_shift_mm as f32,
            k: [
                c.fx as f32,
                c.fy as f32,
                (c.cx + 0.5) as f32,
                (c.cy + 0.5) as f32,
            ],
            dist: c.dist.to_opencv().map(|v| v as f32),
            r2_max: border_radius2(c),
            size: [c.width as f32, c.height as f32],
            stride: c.width,
        }
    }

    /// Where depth pixel `i` with `depth_mm` lands in the color image: the color pixel index
    /// and the depth along the color camera's axis in mm; `None` for holes, points behind the
    /// camera or outside the image (never wrapped to the opposite border).
    #[inline(always)]
    pub(crate) fn map(&self, i: usize, depth_mm: u16) -> Option<(u32, u16)> {
        if depth_mm == 0 {
            return None;
        }
        let z = (depth_mm as f32 + self.shift_mm) * 0.001;
        let [ax, ay, az] = self.dirs[i];
        let (qx, qy, qz) = (ax * z + self.t[0], ay * z + self.t[1], az * z + self.t[2]);
        if !(z > 0.0 && qz > 0.0) {
            return None;
        }
        let inv = 1.0 / qz;
        let (x, y) = (qx * inv, qy * inv);
        let r2 = x * x + y * y;
        if r2 >= self.r2_max {
            return None;
        }
        let [k1, k2, p1, p2, k3] = self.dist;
        let kr = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        let xy2 = 2.0 * x * y;
        let xd = x * kr + p1 * xy2 + p2 * (r2 + 2.0 * x * x);
        let yd = y * kr + p1 * (r2 + 2.0 * y * y) + p2 * xy2;
        let u = self.k[0] * xd + self.k[2];
        let v = self.k[1] * yd + self.k[3];
        let zmm = qz * 1000.0 + 0.5;
        let inside = u >= 0.0 && v >= 0.0 && u < self.size[0] && v < self.size[1];
        if !(inside && (1.0..65535.5).contains(&zmm)) {
            return None;
        }
        Some((v as u32 * self.stride + u as u32, zmm as u16))
    }
}

/// A squared normalized radius just beyond the farthest undistorted point of the image border.
fn border_radius2(cam: &Intrinsics) -> f32 {
    let (w, h) = (cam.width as f64, cam.height as f64);
    let steps = 64;
    let border = (0..=steps).flat_map(|s| {
        let f = s as f64 / steps as f64;
        [
            (f * w - 0.5, -0.5),
            (f * w - 0.5, h - 0.5),
            (-0.5, f * h - 0.5),
            (w - 0.5, f * h - 0.5),
        ]
    });
    let r2 = border
        .filter_map(|(u, v)| cam.pixel_ray(u, v))
        .map(|r| r.x * r.x + r.y * r.y)
        .fold(0.0, f64::max);
    (r2 * 1.1 * 1.1) as f32
}
