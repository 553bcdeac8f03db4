//! Images of a tape turned into what the SLAM takes: color decoded (rgb8, bgr8, JPEG or PNG),
//! scaled and undistorted into a pinhole camera; depth in that camera, in metres.
//!
//! The SLAM's camera is the color imager scaled by `color_scale`, with the distortion removed
//! and the focal length chosen (OpenCV's optimal new camera matrix, alpha 0) so that every
//! pixel sees the scene: no black border whose edge would give features fixed in the image.
//! Raw depth is registered straight into that camera with calib-register (z-buffer, occluded
//! background cleared, one-pixel holes filled); depth already registered to the color imager
//! is resampled into it (nearest neighbour).

use crate::{Result, VslamError};
use calib_geom::Pose3;
use calib_register::{DepthColorModel, DepthImage, Intrinsics, Registration};
use calib_tape::msg::{CompressedImage, Image};
use opencv::core::{Mat, Scalar, Size, BORDER_CONSTANT, CV_16SC2, CV_32FC1};
use opencv::prelude::*;
use opencv::{calib3d, imgcodecs, imgproc};

fn topic_err(topic: &str, msg: impl Into<String>) -> VslamError {
    VslamError::Topic {
        topic: topic.into(),
        msg: msg.into(),
    }
}

fn camera_matrix(k: &Intrinsics) -> Result<Mat> {
    Ok(Mat::from_slice_2d(&[
        [k.fx, 0.0, k.cx],
        [0.0, k.fy, k.cy],
        [0.0, 0.0, 1.0],
    ])?)
}

fn dist_coeffs(k: &Intrinsics) -> Result<Mat> {
    Ok(Mat::from_slice(&k.dist.to_opencv())?.try_clone()?)
}

/// Undistortion maps from `target` (pinhole) pixels to `source` pixels.
fn undistort_maps(source: &Intrinsics, target: &Intrinsics, m1type: i32) -> Result<(Mat, Mat)> {
    let (mut m1, mut m2) = (Mat::default(), Mat::default());
    calib3d::init_undistort_rectify_map(
        &camera_matrix(source)?,
        &dist_coeffs(source)?,
        &Mat::default(),
        &camera_matrix(target)?,
        Size::new(target.width as i32, target.height as i32),
        m1type,
        &mut m1,
        &mut m2,
    )?;
    Ok((m1, m2))
}

/// The pinhole camera the SLAM sees: `color` scaled by `scale`, undistorted, every pixel valid.
pub fn slam_camera(color: &Intrinsics, scale: f64) -> Result<Intrinsics> {
    if !(scale > 0.0 && scale <= 1.0) {
        return Err(VslamError::Config(format!(
            "color_scale {scale} must be in (0, 1]"
        )));
    }
    let (w, h) = (
        (color.width as f64 * scale).round().max(1.0) as u32,
        (color.height as f64 * scale).round().max(1.0) as u32,
    );
    let scaled = color.scaled(w, h);
    if scaled.dist.is_zero() {
        return Ok(scaled);
    }
    let size = Size::new(w as i32, h as i32);
    let k = calib3d::get_optimal_new_camera_matrix(
        &camera_matrix(&scaled)?,
        &dist_coeffs(&scaled)?,
        size,
        0.0,
        size,
        None,
        false,
    )?;
    let at = |r, c| k.at_2d::<f64>(r, c).copied();
    Ok(Intrinsics::pinhole(
        w,
        h,
        at(0, 0)?,
        at(1, 1)?,
        at(0, 2)?,
        at(1, 2)?,
    ))
}

/// Color messages → RGB8 in the SLAM camera.
#[derive(Debug)]
pub struct ColorPath {
    topic: String,
    source: Intrinsics,
    target: Intrinsics,
    maps: Option<(Mat, Mat)>,
}

impl ColorPath {
    /// The path from the color imager `source` (its CameraInfo) into `target`.
    pub fn new(topic: &str, source: Intrinsics, target: Intrinsics) -> Result<ColorPath> {
        let at_target = source.scaled(target.width, target.height);
        let maps = if source.dist.is_zero() && at_target == target {
            None
        } else {
            Some(undistort_maps(&at_target, &target, CV_16SC2)?)
        };
        Ok(ColorPath {
            topic: topic.into(),
            source,
            target,
            maps,
        })
    }

    /// A JPEG or PNG `CompressedImage` (decoded at 1/2, 1/4 or 1/8 size when that is enough).
    pub fn compressed(&self, msg: &CompressedImage) -> Result<Vec<u8>> {
        let f = msg.format.to_ascii_lowercase();
        if !(f.contains("jpeg") || f.contains("jpg") || f.contains("png")) {
            return Err(topic_err(
                &self.topic,
                format!(
                    "format {:?} is not supported (need jpeg or png)",
                    msg.format
                ),
            ));
        }
        let reduce =
            (self.source.width / self.target.width).min(self.source.height / self.target.height);
        let flag = match reduce {
            8.. => imgcodecs::IMREAD_REDUCED_COLOR_8,
            4..=7 => imgcodecs::IMREAD_REDUCED_COLOR_4,
            2 | 3 => imgcodecs::IMREAD_REDUCED_COLOR_2,
            _ => imgcodecs::IMREAD_COLOR,
        };
        let img = imgcodecs::imdecode(&Mat::from_slice(&msg.data)?, flag)?;
        if img.empty() {
            return Err(topic_err(&self.topic, "data: the image does not decode"));
        }
        self.finish(&img, true)
    }

    /// An `rgb8` or `bgr8` `Image`.
    pub fn raw(&self, msg: &Image) -> Result<Vec<u8>> {
        let bgr = match msg.encoding.as_str() {
            "rgb8" => false,
            "bgr8" => true,
            other => {
                return Err(topic_err(
                    &self.topic,
                    format!("encoding {other:?} is not supported (need rgb8 or bgr8)"),
                ))
            }
        };
        let (w, h) = (msg.width as usize, msg.height as usize);
        let step = msg.step as usize;
        if w == 0 || h == 0 || step < 3 * w || msg.data.len() < step * (h - 1) + 3 * w {
            return Err(topic_err(
                &self.topic,
                format!(
                    "data: {} bytes with step {step} do not hold {w}x{h} {}",
                    msg.data.len(),
                    msg.encoding
                ),
            ));
        }
        let packed: Vec<u8> = if step == 3 * w {
            msg.data[..3 * w * h].to_vec()
        } else {
            msg.data
                .chunks(step)
                .take(h)
                .flat_map(|r| &r[..3 * w])
                .copied()
                .collect()
        };
        let flat = Mat::new_rows_cols_with_data(h as i32, 3 * w as i32, &packed)?;
        self.finish(&flat.reshape(3, h as i32)?, bgr)
    }

    /// Resizes to the SLAM camera's size, undistorts, and returns RGB8 bytes.
    fn finish(
        &self,
        img: &(impl MatTraitConst + opencv::core::ToInputArray),
        bgr: bool,
    ) -> Result<Vec<u8>> {
        let (w, h) = (img.cols() as u32, img.rows() as u32);
        let ratio = |a: u32, b: u32| a as f64 / b as f64;
        if (ratio(self.source.width, w) - ratio(self.source.height, h)).abs() > 0.02 {
            return Err(topic_err(
                &self.topic,
                format!(
                    "image is {w}x{h}, the camera_info says {}x{}",
                    self.source.width, self.source.height
                ),
            ));
        }
        let size = Size::new(self.target.width as i32, self.target.height as i32);
        let mut sized = Mat::default();
        if (w, h) != (self.target.width, self.target.height) {
            imgproc::resize(img, &mut sized, size, 0.0, 0.0, imgproc::INTER_AREA)?;
        } else {
            sized = img.try_clone()?;
        }
        let mut out = Mat::default();
        if let Some((m1, m2)) = &self.maps {
            imgproc::remap(
                &sized,
                &mut out,
                m1,
                m2,
                imgproc::INTER_LINEAR,
                BORDER_CONSTANT,
                Scalar::default(),
            )?;
        } else {
            out = sized;
        }
        if bgr {
            let mut rgb = Mat::default();
            imgproc::cvt_color_def(&out, &mut rgb, imgproc::COLOR_BGR2RGB)?;
            out = rgb;
        }
        Ok(out.data_bytes()?.to_vec())
    }
}

/// Depth messages → metres per pixel of the SLAM camera.
#[derive(Debug)]
pub enum DepthPath {
    /// Raw depth registered into the SLAM camera.
    Raw {
        /// The topic.
        topic: String,
        /// The registration into the SLAM camera.
        reg: Box<Registration>,
    },
    /// Depth registered to the color imager, resampled into the SLAM camera.
    Registered {
        /// The topic.
        topic: String,
        /// The color imager (the geometry of the messages).
        source: Intrinsics,
        /// Nearest-neighbour maps from SLAM pixels into the messages.
        maps: (Mat, Mat),
    },
}

impl DepthPath {
    /// Raw depth of the imager `depth`, `p_color = depth_to_color · p_depth`, into `target`.
    pub fn raw(
        topic: &str,
        depth: Intrinsics,
        depth_to_color: Pose3,
        target: Intrinsics,
    ) -> Result<DepthPath> {
        let model = DepthColorModel::new(depth, target, depth_to_color)?;
        Ok(DepthPath::Raw {
            topic: topic.into(),
            reg: Box::new(Registration::new(model)?),
        })
    }

    /// Depth registered to the color imager `source`, into `target`.
    pub fn registered(topic: &str, source: Intrinsics, target: Intrinsics) -> Result<DepthPath> {
        Ok(DepthPath::Registered {
            topic: topic.into(),
            source,
            maps: undistort_maps(&source, &target, CV_32FC1)?,
        })
    }

    /// Depth in metres (0 = invalid) per SLAM-camera pixel of the SLAM camera `k`, moved by
    /// `motion` (the camera's predicted motion from the depth's stamp to the color's) if given.
    pub fn metres(&self, msg: &Image, k: &Intrinsics, motion: Option<&Pose3>) -> Result<Vec<f32>> {
        let (topic, expect) = match self {
            DepthPath::Raw { topic, reg } => (topic, reg.model().depth),
            DepthPath::Registered { topic, source, .. } => (topic, *source),
        };
        let img = DepthImage::from_ros(
            msg.width,
            msg.height,
            &msg.encoding,
            msg.is_bigendian != 0,
            msg.step,
            &msg.data,
        )
        .map_err(|e| topic_err(topic, format!("encoding/data: {e}")))?;
        if (img.width, img.height) != (expect.width, expect.height) {
            return Err(topic_err(
                topic,
                format!(
                    "width/height: {}x{}, the camera_info says {}x{}",
                    img.width, img.height, expect.width, expect.height
                ),
            ));
        }
        let mut out = match self {
            DepthPath::Raw { reg, .. } => {
                let mut out = reg.blank_output();
                reg.register_into(&img, &mut out)?;
                reg.filter_occluded(&mut out, OCCLUSION_TOLERANCE);
                out
            }
            DepthPath::Registered { maps, .. } => resample(&img, maps)?,
        };
        if let Some(m) = motion {
            out = crate::depth_motion::moved(&out, k, m);
        }
        crate::depth_fill::fill_holes(&mut out, FILL_TOLERANCE);
        Ok(out.data.iter().map(|&mm| mm as f32 * 1e-3).collect())
    }
}

/// A registered sample hides another within one depth pixel's footprint when nearer by this fraction.
const OCCLUSION_TOLERANCE: f64 = 0.03;
/// Hole filling averages the neighbours within this fraction of the nearest one.
const FILL_TOLERANCE: f64 = 0.03;

fn resample(img: &DepthImage, maps: &(Mat, Mat)) -> Result<DepthImage> {
    let src = Mat::new_rows_cols_with_data(img.height as i32, img.width as i32, &img.data)?;
    let mut out = Mat::default();
    imgproc::remap(
        &src,
        &mut out,
        &maps.0,
        &maps.1,
        imgproc::INTER_NEAREST,
        BORDER_CONSTANT,
        Scalar::default(),
    )?;
    let data = out.data_typed::<u16>()?.to_vec();
    Ok(DepthImage::from_mm(
        out.cols() as u32,
        out.rows() as u32,
        data,
        "resampled depth",
    )?)
}
