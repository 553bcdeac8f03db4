//! Side by side with OpenCV's `rgbd::registerDepth` on the six real Kinect v2 calibrations.
//!
//! OpenCV ignores the depth camera's distortion and knows no depth shift, so both are zeroed
//! in the model given to each implementation (like with like); the input is a real depth
//! frame. Only pixels both define are compared (no dilation on either side).

mod common;

use calib_register::{load_kinect2, DepthImage, Distortion, Registration};
use common::kinect2_dirs;
use common::ocv::CvModel;

/// The NYU frame (640×480, mm) cropped to the Kinect v2 depth size around its centre.
fn real_depth_512x424(test: &str) -> Option<DepthImage> {
    let path = calib_testdata::shared("rgbd/nyu-dining-5/depth_1.pgm", test)?;
    let full = DepthImage::load_png(&path).unwrap();
    assert_eq!((full.width, full.height), (640, 480));
    let data = (28..28 + 424)
        .flat_map(|v| (64..64 + 512).map(move |u| (u, v)))
        .map(|(u, v)| full.at(u, v))
        .collect();
    Some(DepthImage::from_mm(512, 424, data, "crop").unwrap())
}

#[test]
fn matches_opencv_register_depth_on_real_calibrations() {
    let test = "matches_opencv_register_depth_on_real_calibrations";
    let Some(depth) = real_depth_512x424(test) else {
        return;
    };
    let valid_in = depth.data.iter().filter(|&&d| d > 0).count();
    assert!(valid_in > 150_000, "{valid_in} valid input pixels");
    let Some(dirs) = kinect2_dirs(test) else {
        return;
    };
    for (serial, dir) in dirs {
        let mut model = load_kinect2(&dir).unwrap();
        model.depth.dist = Distortion::default();
        model.depth_shift_mm = 0.0;
        let ours = Registration::new(model.clone())
            .unwrap()
            .register(&depth)
            .unwrap();
        let cv = CvModel::new(&model).register_image(&depth);
        let (mut both, mut within, mut only_ours, mut only_cv, mut worst) = (0, 0, 0, 0, 0i32);
        for (&a, &b) in ours.data.iter().zip(&cv.data) {
            match (a > 0, b > 0) {
                (true, true) => {
                    both += 1;
                    let d = (a as i32 - b as i32).abs();
                    within += (d <= 1) as usize;
                    worst = worst.max(d);
                }
                (true, false) => only_ours += 1,
                (false, true) => only_cv += 1,
                _ => {}
            }
        }
        eprintln!("{serial}: both {both}, within 1 mm {within}, worst {worst} mm, only ours {only_ours}, only OpenCV {only_cv}");
        assert!(both > 100_000, "{serial}: {both}");
        // The rare exceptions are ties at depth edges: one side rounds the nearer sample to a
        // neighbouring pixel (we project in f32, OpenCV's projectPoints in f64).
        assert!(
            both - within <= both / 10_000,
            "{serial}: {} of {both} pixels differ by more than 1 mm",
            both - within
        );
        // Pixels only one side defines: a sample rounding to a neighbouring pixel (f32 vs f64).
        assert!(
            ((only_ours + only_cv) as f64) < 0.001 * both as f64,
            "{serial}: {only_ours} + {only_cv}"
        );
    }
}
