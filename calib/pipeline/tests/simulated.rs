//! The pipeline end to end on simulated drives through the real passes: the mounts against the
//! simulator's truth, and degenerate drives refused with the reason.

mod common;

use calib_align::Verdict;
use calib_pipeline::{calibrate, CalibrateConfig, Silent};

/// One lap of the thesis figure eight (≈ 50 s, both turn directions) with the thesis rig, the
/// Kinect's color at quarter scale (480 × 270) for speed, the Xtion's at its own 640 × 480.
const ONE_LAP: &str = r#"
extends = "thesis"
name = "one_lap"
[route]
laps = 1
[[cameras]]
name = "kinect2"
model = "kinect2"
mount = { xyz = [0.03, -0.10, 1.225], rpy_deg = [0.0, 0.0, 0.0] }
color_scale = 0.25
clock = { offset = 0.035, latency = 0.05, jitter = 0.006, drop_rate = 0.01 }
[[cameras]]
name = "xtion"
model = "xtion"
mount = { xyz = [0.08, 0.05, 1.15], rpy_deg = [0.0, 55.0, 0.0] }
clock = { offset = -0.021, latency = 0.03, jitter = 0.004, drop_rate = 0.01 }
"#;

#[test]
fn one_lap_of_the_thesis_drive_against_the_truth() {
    let tape = common::drive("pipeline_one_lap", ONE_LAP, 2, None);
    let cal = calibrate(&tape, &CalibrateConfig::default(), &Silent).expect("calibrate");
    let out = calib_testdata::scratch("pipeline_one_lap").join("out");
    cal.write(&out).expect("write");
    for f in [
        "extrinsics.json",
        "extrinsics.yaml",
        "extrinsics.urdf.xacro",
        "report.json",
        "slam2d/trajectory.tum",
        "vslam/xtion/frames.tum",
        "vslam/kinect2/frames.tum",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let errors = cal
        .extrinsics
        .ground_truth_error
        .as_ref()
        .expect("truth on a simulated tape");
    eprintln!("{}", cal.extrinsics.to_json());
    for (name, c) in &cal.extrinsics.cameras {
        let e = &errors[name];
        eprintln!("{name}: {:?} error {e:?}", c.verdict);
        assert_ne!(c.verdict, Verdict::Refused, "{name}: {}", c.reason);
        let xy = e.xyz_m[0].unwrap().hypot(e.xyz_m[1].unwrap());
        let yaw = e.rpy_deg[2].unwrap().abs();
        let dt = e.time_offset_s.unwrap().abs();
        assert!(xy < XY_BOUND_M, "{name}: x/y error {xy} m");
        assert!(yaw < YAW_BOUND_DEG, "{name}: yaw error {yaw}°");
        assert!(dt < DT_BOUND_S, "{name}: time offset error {dt} s");
    }
    // The Xtion looks at the floor: its height comes from there, not from /tf_static.
    let xtion = &cal.extrinsics.cameras["xtion"];
    assert_eq!(xtion.height_source, calib_align::HeightSource::Floor);
    let e = &errors["xtion"];
    assert!(
        e.xyz_m[2].unwrap().abs() < Z_BOUND_M,
        "xtion height error {:?}",
        e.xyz_m[2]
    );
    assert!(
        e.rpy_deg[0].unwrap().abs() < RP_BOUND_DEG && e.rpy_deg[1].unwrap().abs() < RP_BOUND_DEG,
        "xtion roll/pitch {:?}",
        e.rpy_deg
    );
}

/// Bounds from the measured errors on this drive (seed 2, 2026-12-13, docs/benchmarks.md) with
/// about 1.5× margin. Measured: x/y 1.8 cm (Kinect) and 1.2 cm (Xtion), yaw 0.23° and 0.03°,
/// time offset 21 ms and 7 ms, Xtion height 0.03 mm and roll/pitch 0.005° from the floor. The
/// x/y and time-offset errors come from the visual SLAM (pass 2 on the reference camera
/// trajectories is within 0.5 cm and 2 ms); tighten these as it improves.
const XY_BOUND_M: f64 = 0.03;
const YAW_BOUND_DEG: f64 = 0.4;
const DT_BOUND_S: f64 = 0.035;
const Z_BOUND_M: f64 = 0.005;
const RP_BOUND_DEG: f64 = 0.05;

#[test]
fn straight_and_spin_drives_are_refused_with_the_reason() {
    let cfg = CalibrateConfig {
        cameras: vec!["kinect2".into()],
        ..CalibrateConfig::default()
    };
    for (scenario, why) in [("straight", "straight"), ("spin", "spot")] {
        let text = format!("extends = \"{scenario}\"\nname = \"{scenario}_test\"\n");
        let tape = common::drive(&format!("pipeline_{scenario}"), &text, 1, Some(0.25));
        let cal = calibrate(&tape, &cfg, &Silent).expect("calibrate");
        let c = &cal.extrinsics.cameras["kinect2"];
        eprintln!("{scenario}: {:?} {}", c.verdict, c.reason);
        assert_eq!(c.verdict, Verdict::Refused, "{scenario}");
        assert!(c.reason.contains(why), "{scenario}: {}", c.reason);
        assert!(c.xyz_m[0].is_none() && c.rpy_deg[2].is_none() && c.quaternion_xyzw.is_none());
    }
}
