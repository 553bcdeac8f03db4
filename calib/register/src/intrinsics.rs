//! The camera model is calib-geom's shared one (pinhole + plumb_bob, OpenCV conventions,
//! `calib_geom::camera`); registration adds only the check that names the camera in its error.

pub use calib_geom::camera::{Distortion, Intrinsics};
use calib_geom::GeomError;

use crate::error::{RegisterError, Result};

/// Checks that `cam`'s size, focal lengths and principal point are finite and positive and its
/// distortion coefficients finite; `camera` (`depth`, `color`, ...) names it in the error.
pub fn validate(cam: &Intrinsics, camera: &'static str) -> Result<()> {
    cam.check().map_err(|e| match e {
        GeomError::BadIntrinsics { param, value, why } => RegisterError::BadIntrinsics {
            camera,
            param,
            value,
            why,
        },
        other => unreachable!("Intrinsics::check returns only BadIntrinsics, got {other}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_camera_and_the_parameter() {
        let mut cam = Intrinsics::pinhole(512, 424, 364.97, 365.52, 257.19, 210.77);
        cam.fy = f64::NAN;
        let e = validate(&cam, "depth").unwrap_err().to_string();
        assert!(e.contains("depth camera: fy = NaN"), "{e}");
        cam.fy = 300.0;
        cam.fx = 0.0;
        assert!(validate(&cam, "color")
            .unwrap_err()
            .to_string()
            .contains("color camera: fx = 0"));
    }
}
