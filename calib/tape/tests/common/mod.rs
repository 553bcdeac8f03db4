//! A small but realistic drive written to a tape: laser, odometry, a depth and a color camera,
//! tf_static, drive events — every message type once at least.

#![allow(dead_code)]

use calib_tape::msg::*;
use calib_tape::{topics, DeviceInfo, TapeInfo, TapeOptions, TapeWriter};
use std::path::Path;

/// One written message: topic, log time and its encoded bytes.
pub type Written = (String, u64, Vec<u8>);

fn header(t: f64, frame: &str) -> Header {
    Header::new(t, frame)
}

pub fn scan(t: f64, i: usize) -> LaserScan {
    let n = 541;
    LaserScan {
        header: header(t, topics::frame::LASER),
        angle_min: -2.356_194_5,
        angle_max: 2.356_194_5,
        angle_increment: 4.712_389 / (n - 1) as f32,
        time_increment: 1.0 / 40.0 / n as f32,
        scan_time: 0.025,
        range_min: 0.02,
        range_max: 30.0,
        ranges: (0..n).map(|k| 1.0 + ((k + i) % 97) as f32 * 0.05).collect(),
        intensities: (0..n).map(|k| (k % 7) as f32).collect(),
    }
}

pub fn odom(t: f64) -> Odometry {
    let mut cov = [0.0; 36];
    cov[0] = 0.01;
    cov[35] = 0.02;
    Odometry {
        header: header(t, topics::frame::ODOM),
        child_frame_id: topics::frame::BASE_LINK.into(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point {
                    x: 0.2 * t,
                    y: 0.01 * t * t,
                    z: 0.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: (0.05 * t).sin(),
                    w: (0.05 * t).cos(),
                },
            },
            covariance: cov,
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3 {
                    x: 0.2,
                    y: 0.0,
                    z: 0.0,
                },
                angular: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.1,
                },
            },
            covariance: cov,
        },
    }
}

pub fn depth(t: f64, i: usize) -> Image {
    let (w, h) = (160u32, 120u32);
    let data: Vec<u8> = (0..w * h)
        .map(|k| ((k as usize * 7 + i) % 4000) as u16)
        .flat_map(u16::to_le_bytes)
        .collect();
    Image {
        header: header(t, &topics::frame::depth_optical("xtion")),
        height: h,
        width: w,
        encoding: "16UC1".into(),
        is_bigendian: 0,
        step: w * 2,
        data,
    }
}

pub fn color(t: f64, i: usize) -> Image {
    let (w, h) = (160u32, 120u32);
    Image {
        header: header(t, &topics::frame::color_optical("xtion")),
        height: h,
        width: w,
        encoding: "rgb8".into(),
        is_bigendian: 0,
        step: w * 3,
        data: (0..w * h * 3)
            .map(|k| ((k as usize + i) % 251) as u8)
            .collect(),
    }
}

pub fn jpeg(t: f64, i: usize) -> CompressedImage {
    CompressedImage {
        header: header(t, &topics::frame::color_optical("kinect2")),
        format: "jpeg".into(),
        data: (0..3000).map(|k| ((k * 31 + i) % 256) as u8).collect(),
    }
}

pub fn info(t: f64) -> CameraInfo {
    CameraInfo {
        header: header(t, &topics::frame::color_optical("xtion")),
        height: 480,
        width: 640,
        distortion_model: "plumb_bob".into(),
        d: vec![0.1, -0.2, 0.001, 0.002, 0.03],
        k: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [
            525.0, 0.0, 319.5, 0.0, 0.0, 525.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0,
        ],
        binning_x: 0,
        binning_y: 0,
        roi: RegionOfInterest {
            x_offset: 1,
            y_offset: 2,
            height: 3,
            width: 4,
            do_rectify: true,
        },
    }
}

pub fn tf_static() -> TFMessage {
    let mount = |child: &str, x: f64| TransformStamped {
        header: header(0.0, topics::frame::BASE_LINK),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 {
                x,
                y: 0.05,
                z: 1.15,
            },
            rotation: Quaternion::default(),
        },
    };
    TFMessage {
        transforms: vec![
            mount(topics::frame::LASER, 0.1),
            mount(&topics::frame::camera_link("xtion"), 0.08),
        ],
    }
}

pub fn gt(t: f64) -> PoseStamped {
    PoseStamped {
        header: header(t, topics::frame::MAP),
        pose: odom(t).pose.pose,
    }
}

pub fn event(t: f64, kind: u8, name: &str) -> DriveEvent {
    DriveEvent {
        header: header(t, topics::frame::MAP),
        kind,
        name: name.into(),
        x: 1.5,
        y: -2.25,
    }
}

/// Writes `seconds` of drive at nominal rates, returning every message as written.
pub fn write_drive(path: &Path, seconds: f64, options: TapeOptions) -> Vec<Written> {
    let mut w = TapeWriter::create(path, options).unwrap();
    w.write_info(&TapeInfo {
        robot: "testbot".into(),
        devices: vec![DeviceInfo {
            name: "xtion".into(),
            model: "Xtion PRO LIVE".into(),
            serial: "1234".into(),
        }],
        software_version: calib_tape::software_version(),
        config_toml: "[robot]\nname = \"testbot\"\n".into(),
    })
    .unwrap();
    let mut out: Vec<Written> = Vec::new();
    macro_rules! put {
        ($topic:expr, $t:expr, $msg:expr) => {{
            let (topic, t, m) = ($topic.to_string(), $t, $msg);
            let log = (t * 1e9) as u64 + 3_000_000;
            w.write(&topic, log, &m).unwrap();
            out.push((topic, log, calib_tape::encode(&m).unwrap()));
        }};
    }
    put!(topics::TF_STATIC, 0.0, tf_static());
    put!(topics::EVENTS, 0.0, event(0.0, DriveEvent::STARTED, ""));
    let steps = (seconds * 200.0) as usize;
    for k in 0..steps {
        let t = k as f64 / 200.0;
        if k % 2 == 0 {
            put!(topics::ODOM, t, odom(t));
            put!(topics::GT_BASE_POSE, t, gt(t));
        }
        if k % 5 == 0 {
            put!(topics::SCAN, t, scan(t, k));
        }
        if k % 7 == 0 {
            put!(topics::depth_image("xtion"), t, depth(t, k));
            put!(topics::color_image("xtion"), t, color(t, k));
            put!(topics::color_info("xtion"), t, info(t));
            put!(topics::color_compressed("kinect2"), t, jpeg(t, k));
        }
        if k == steps / 2 {
            put!(
                topics::EVENTS,
                t,
                event(t, DriveEvent::REFERENCE_POINT, "door")
            );
        }
    }
    put!(
        topics::EVENTS,
        seconds,
        event(seconds, DriveEvent::FINISHED, "")
    );
    w.finish().unwrap();
    out.sort_by_key(|m| m.1);
    out
}
