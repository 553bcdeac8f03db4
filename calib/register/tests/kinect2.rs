//! Loading the six real Kinect v2 calibrations and rejecting broken ones with clear errors.

mod common;

use calib_register::{load_calibration, load_kinect2, Freenect2IrParams};
use common::kinect2_dirs;

#[test]
fn all_six_devices_load_with_their_values() {
    let Some(dirs) = kinect2_dirs("all_six_devices_load_with_their_values") else {
        return;
    };
    for (serial, dir) in dirs {
        let m = load_calibration(&dir).unwrap();
        assert_eq!(
            (m.depth.width, m.depth.height, m.color.width, m.color.height),
            (512, 424, 1920, 1080)
        );
        assert!(
            (300.0..400.0).contains(&m.depth.fx) && (1000.0..1120.0).contains(&m.color.fx),
            "{serial}: {m:?}"
        );
        // The color camera is 4–7.5 cm along the IR camera's +x on these six devices.
        let x = m.depth_to_color.translation.vector.x;
        assert!((-0.075..-0.04).contains(&x), "{serial}: t.x {x}");
        assert!(
            m.depth_shift_mm.abs() < 100.0 && m.depth_shift_mm != 0.0,
            "{serial}"
        );
    }
    // Spot check against the file text of one device: the exact values of its decimal strings.
    let Some(dir) = calib_testdata::shared(
        "kinect2/001530565347",
        "all_six_devices_load_with_their_values",
    ) else {
        return;
    };
    let m = load_kinect2(&dir).unwrap();
    let f = |s: &str| s.parse::<f64>().unwrap();
    assert_eq!(m.color.fx, f("1.0664507059299046e+03"));
    assert_eq!(m.depth.cy, f("2.1076633827605099e+02"));
    assert_eq!(m.depth.dist.k3, f("7.4514913877718258e-01"));
    assert_eq!(
        m.depth_to_color.translation.vector.x,
        f("-5.0322817050817453e-02")
    );
    assert_eq!(m.depth_shift_mm, f("-2.3750166734104035e+01"));
}

/// Copies the yaml files of one device into a scratch folder, applying `edit` to one of them.
fn scratch_copy(
    test: &str,
    file: &str,
    edit: impl Fn(String) -> Option<String>,
) -> Option<std::path::PathBuf> {
    let src = calib_testdata::shared("kinect2/001530565347", test)?;
    let dst = calib_testdata::scratch(test);
    for f in [
        "calib_color.yaml",
        "calib_ir.yaml",
        "calib_pose.yaml",
        "calib_depth.yaml",
    ] {
        let text = std::fs::read_to_string(src.join(f)).unwrap();
        let text = if f == file { edit(text) } else { Some(text) };
        if let Some(t) = text {
            std::fs::write(dst.join(f), t).unwrap();
        }
    }
    Some(dst)
}

#[test]
fn missing_depth_shift_file_means_zero_shift() {
    let Some(dir) = scratch_copy(
        "missing_depth_shift_file_means_zero_shift",
        "calib_depth.yaml",
        |_| None,
    ) else {
        return;
    };
    let m = load_kinect2(&dir).unwrap();
    assert_eq!(m.depth_shift_mm, 0.0);
}

#[test]
fn broken_files_are_named_with_the_field() {
    let cases: [(&str, &str, &str, &str); 5] = [
        (
            "calib_ir.yaml",
            "cols: 3\n   dt: d\n   data: [ 3.6",
            "cols: 2\n   dt: d\n   data: [ 3.6",
            "calib_ir.yaml: field `cameraMatrix`: 3x2 matrix has 9 values",
        ),
        (
            "calib_color.yaml",
            "1.0664507059299046e+03",
            "nan",
            "calib_color.yaml: field `cameraMatrix.data`: `nan` is not a finite number",
        ),
        (
            "calib_pose.yaml",
            "9.9997005839575603e-01",
            "1.5",
            "calib_pose.yaml: field `rotation`: not a rotation",
        ),
        (
            "calib_depth.yaml",
            "depthShift",
            "depthShiftX",
            "calib_depth.yaml: field `depthShift`: missing",
        ),
        (
            "calib_ir.yaml",
            "3.6496731702267442e+02",
            "0.",
            "calib_ir.yaml: field `cameraMatrix`: depth camera: fx = 0 is invalid",
        ),
    ];
    for (k, (file, from, to, want)) in cases.into_iter().enumerate() {
        let test = format!("broken_files_are_named_with_the_field_{k}");
        let Some(dir) = scratch_copy(&test, file, |t| {
            assert!(t.contains(from), "{file} lacks {from}");
            Some(t.replacen(from, to, 1))
        }) else {
            return;
        };
        let e = load_kinect2(&dir).unwrap_err().to_string();
        assert!(e.contains(want), "{file}: got `{e}`, want `{want}`");
    }
    let Some(dir) = scratch_copy("broken_files_missing_pose", "calib_pose.yaml", |_| None) else {
        return;
    };
    let e = load_kinect2(&dir).unwrap_err().to_string();
    assert!(
        e.contains("calib_pose.yaml") && e.contains("No such file"),
        "{e}"
    );
}

#[test]
fn freenect2_ir_parameters_map_to_the_same_distortion_formula() {
    // libfreenect2's distort(): x' = fx·(x·kr + p2·(r²+2x²) + 2·p1·x·y) + cx, which is
    // OpenCV's plumb_bob with the same p1, p2 roles.
    let ir = Freenect2IrParams {
        fx: 365.4,
        fy: 365.4,
        cx: 254.9,
        cy: 205.4,
        k1: 0.0905,
        k2: -0.268,
        k3: 0.0951,
        p1: 0.001,
        p2: -0.002,
    };
    let cam = ir.depth_intrinsics();
    let (x, y) = (0.31, -0.22);
    let r2: f64 = x * x + y * y;
    let kr = 1.0 + ((ir.k3 * r2 + ir.k2) * r2 + ir.k1) * r2;
    let want_x = ir.fx * (x * kr + ir.p2 * (r2 + 2.0 * x * x) + ir.p1 * 2.0 * x * y) + ir.cx;
    let want_y = ir.fy * (y * kr + ir.p1 * (r2 + 2.0 * y * y) + ir.p2 * 2.0 * x * y) + ir.cy;
    let (u, v) = cam.project(&nalgebra::Vector3::new(x, y, 1.0)).unwrap();
    assert!((u - want_x).abs() < 1e-9 && (v - want_y).abs() < 1e-9);
}
