//! OpenCV's `rgbd::registerDepth` on our types, for the side-by-side test and the benchmark.

use calib_register::{DepthColorModel, DepthImage};
use opencv::core::{Mat, Size};
use opencv::prelude::*;

/// The matrices OpenCV wants for `model`: depth K, color K, color distortion, 4×4 Rt (f64).
pub struct CvModel {
    k_depth: Mat,
    k_color: Mat,
    dist: Mat,
    rt: Mat,
    size: Size,
}

impl CvModel {
    /// OpenCV's view of `model`: it has no depth distortion and no depth shift.
    pub fn new(model: &DepthColorModel) -> Self {
        let k = |c: &calib_register::Intrinsics| {
            Mat::from_slice_2d(&[[c.fx, 0.0, c.cx], [0.0, c.fy, c.cy], [0.0, 0.0, 1.0]]).unwrap()
        };
        let m = model.depth_to_color.to_homogeneous();
        let rows: Vec<[f64; 4]> = (0..4)
            .map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)], m[(r, 3)]])
            .collect();
        CvModel {
            k_depth: k(&model.depth),
            k_color: k(&model.color),
            dist: Mat::from_slice(&model.color.dist.to_opencv())
                .unwrap()
                .try_clone()
                .unwrap(),
            rt: Mat::from_slice_2d(&rows).unwrap(),
            size: Size::new(model.color.width as i32, model.color.height as i32),
        }
    }

    /// The depth image as a 16UC1 Mat for [`CvModel::register`], zero-padded at the right and
    /// bottom to at least the output size: OpenCV 4.6's `registerDepth` walks a point grid of
    /// the *output* size over the input rows (its cost scales with the output size), so an
    /// input smaller than the output would be read out of bounds. Padding with "no depth"
    /// leaves its result unchanged.
    pub fn depth_mat(&self, depth: &DepthImage) -> Mat {
        let w = depth.width.max(self.size.width as u32);
        let h = depth.height.max(self.size.height as u32);
        let mut padded = vec![0u16; (w * h) as usize];
        for (row, src) in padded
            .chunks_mut(w as usize)
            .zip(depth.data.chunks(depth.width as usize))
        {
            row[..src.len()].copy_from_slice(src);
        }
        Mat::new_rows_cols_with_data(h as i32, w as i32, &padded)
            .unwrap()
            .try_clone()
            .unwrap()
    }

    /// Runs `registerDepth` (no dilation) into `out`.
    pub fn register(&self, depth: &Mat, out: &mut Mat) {
        opencv::rgbd::register_depth(
            &self.k_depth,
            &self.k_color,
            &self.dist,
            &self.rt,
            depth,
            self.size,
            out,
            false,
        )
        .unwrap();
    }

    /// Runs `registerDepth` and converts the result.
    pub fn register_image(&self, depth: &DepthImage) -> DepthImage {
        let mut out = Mat::default();
        self.register(&self.depth_mat(depth), &mut out);
        let data: Vec<u16> = out.data_typed::<u16>().unwrap().to_vec();
        DepthImage::from_mm(
            self.size.width as u32,
            self.size.height as u32,
            data,
            "opencv",
        )
        .unwrap()
    }
}
