//! Kinect v2: the model from a device calibration folder (`calib_color.yaml`, `calib_ir.yaml`,
//! `calib_pose.yaml`, optional `calib_depth.yaml`), and from libfreenect2's IR parameters.

use std::path::Path;

use calib_geom::Pose3;
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion};

use crate::error::{RegisterError, Result};
use crate::intrinsics::{validate, Distortion, Intrinsics};
use crate::model::DepthColorModel;
use crate::yaml::Doc;

/// Kinect v2 depth (IR) image size.
pub const DEPTH_SIZE: (u32, u32) = (512, 424);
/// Kinect v2 color image size.
pub const COLOR_SIZE: (u32, u32) = (1920, 1080);

/// Whether `dir` looks like a Kinect v2 calibration folder.
pub fn is_kinect2_dir(dir: &Path) -> bool {
    dir.join("calib_ir.yaml").is_file() && dir.join("calib_color.yaml").is_file()
}

/// Loads the model of one device from its calibration folder. `calib_pose.yaml` holds the
/// IR-to-color `rotation` and `translation` (metres, `p_color = R·p_ir + t`); a missing
/// `calib_depth.yaml` means a depth shift of 0 mm.
pub fn load_kinect2(dir: &Path) -> Result<DepthColorModel> {
    let depth = camera(&Doc::load(&dir.join("calib_ir.yaml"))?, DEPTH_SIZE)?;
    let color = camera(&Doc::load(&dir.join("calib_color.yaml"))?, COLOR_SIZE)?;
    let pose = Doc::load(&dir.join("calib_pose.yaml"))?;
    let depth_to_color = rigid(&pose)?;
    let shift_file = dir.join("calib_depth.yaml");
    let shift = if shift_file.is_file() {
        Doc::load(&shift_file)?.f64("depthShift")?
    } else {
        0.0
    };
    let model = DepthColorModel::new(depth, color, depth_to_color).map_err(|e| in_dir(dir, e))?;
    model.with_depth_shift(shift)
}

/// The intrinsics in `cameraMatrix` and `distortionCoefficients` of one camera file.
fn camera(doc: &Doc, (width, height): (u32, u32)) -> Result<Intrinsics> {
    let k = doc.matrix("cameraMatrix", Some(3), Some(3))?;
    let d = doc.matrix("distortionCoefficients", Some(1), None)?;
    let dist = Distortion::from_opencv(&d).ok_or_else(|| {
        RegisterError::field(
            doc.file(),
            "distortionCoefficients",
            "expected k1 k2 p1 p2 [k3] (plumb_bob)",
        )
    })?;
    if k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
        return Err(RegisterError::field(
            doc.file(),
            "cameraMatrix",
            "not of the form [fx 0 cx; 0 fy cy; 0 0 1]",
        ));
    }
    let cam = Intrinsics {
        width,
        height,
        fx: k[0],
        fy: k[4],
        cx: k[2],
        cy: k[5],
        dist,
    };
    let which = if width == DEPTH_SIZE.0 {
        "depth"
    } else {
        "color"
    };
    validate(&cam, which)
        .map_err(|e| RegisterError::field(doc.file(), "cameraMatrix", e.to_string()))?;
    Ok(cam)
}

/// `rotation` (3×3, orthonormal) and `translation` (3×1) of `calib_pose.yaml`.
fn rigid(doc: &Doc) -> Result<Pose3> {
    let r = Matrix3::from_row_slice(&doc.matrix("rotation", Some(3), Some(3))?);
    let t = doc.matrix("translation", Some(3), Some(1))?;
    let off = (r.transpose() * r - Matrix3::identity()).abs().max();
    if off > 1e-6 || r.determinant() < 0.0 {
        let msg = format!(
            "not a rotation (|RᵀR − I| = {off:.1e}, det = {:.6})",
            r.determinant()
        );
        return Err(RegisterError::field(doc.file(), "rotation", msg));
    }
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Pose3::from_parts(Translation3::new(t[0], t[1], t[2]), q))
}

fn in_dir(dir: &Path, e: RegisterError) -> RegisterError {
    RegisterError::field(dir.display().to_string(), "model", e.to_string())
}

/// libfreenect2's per-device IR camera parameters (`Freenect2Device::IrCameraParams`), read
/// from the device's firmware tables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Freenect2IrParams {
    /// Focal length x, pixels.
    pub fx: f64,
    /// Focal length y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Radial coefficients.
    pub k1: f64,
    /// Radial coefficient r⁴.
    pub k2: f64,
    /// Radial coefficient r⁶.
    pub k3: f64,
    /// Tangential coefficient (same role as OpenCV's p1).
    pub p1: f64,
    /// Tangential coefficient (same role as OpenCV's p2).
    pub p2: f64,
}

impl Freenect2IrParams {
    /// The depth camera these parameters describe. libfreenect2 applies them with the same
    /// Brown–Conrady formula as OpenCV (p1 on the `2xy` term of x), so they map one to one.
    pub fn depth_intrinsics(&self) -> Intrinsics {
        let dist = Distortion {
            k1: self.k1,
            k2: self.k2,
            p1: self.p1,
            p2: self.p2,
            k3: self.k3,
        };
        Intrinsics {
            dist,
            ..Intrinsics::pinhole(
                DEPTH_SIZE.0,
                DEPTH_SIZE.1,
                self.fx,
                self.fy,
                self.cx,
                self.cy,
            )
        }
    }
}

/// A Kinect v2 model from libfreenect2's IR parameters, a color calibration and the IR-to-color
/// transform (libfreenect2's own color parameters are a polynomial mapping, not a camera model;
/// see docs/register.md).
pub fn from_freenect2(
    ir: &Freenect2IrParams,
    color: Intrinsics,
    ir_to_color: Pose3,
) -> Result<DepthColorModel> {
    DepthColorModel::new(ir.depth_intrinsics(), color, ir_to_color)
}
