//! Tape writer throughput for the nominal sensor mix of a drive:
//! Xtion 640×480 depth + 640×480 color at 30 Hz, Kinect v2 512×424 depth + 1920×1080 JPEG color
//! at 30 Hz, laser (1081 beams) at 40 Hz, odometry at 100 Hz; with lz4 and with zstd.
//! Prints MB/s, messages/s and CPU-seconds per second of recording.
//!
//! `cargo bench -p calib-tape --bench writer [-- SECONDS]`

use calib_geom::Pose2;
use calib_tape::msg::{CompressedImage, Header, Image, LaserScan, Odometry};
use calib_tape::{topics, Compression, TapeOptions, TapeWriter};
use std::time::Instant;

/// A smooth room-like depth image (mm) with sensor-like noise, 0 where invalid.
fn depth(w: u32, h: u32, k: u32) -> Vec<u8> {
    let mut seed = 0x9e37_79b9u32.wrapping_mul(k + 1);
    (0..w * h)
        .map(|i| {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            let (x, y) = (i % w, i / w);
            let base = 1500 + (y * 3000 / h) + (x * 400 / w);
            if seed.is_multiple_of(50) {
                0u16
            } else {
                (base + seed % 8) as u16
            }
        })
        .flat_map(u16::to_le_bytes)
        .collect()
}

/// A textured color image: smooth gradients with fine detail, like a room.
fn color(w: u32, h: u32, k: u32) -> Vec<u8> {
    (0..w * h)
        .flat_map(|i| {
            let (x, y) = (i % w + k, i / w);
            [
                ((x * 7) ^ (y * 3)) as u8,
                ((x + y) / 3) as u8,
                ((x * y) >> 6) as u8,
            ]
        })
        .collect()
}

/// Real Kinect frames when the shared 7-Scenes sequence is there (depth in mm, color), else the
/// synthetic ones above; says which.
fn frames_of(k: u32) -> (Vec<u8>, Vec<u8>) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/rgbd/7scenes-redkitchen");
    let d = image::open(dir.join(format!("frame-{:06}.depth.png", k * 30)));
    let c = image::open(dir.join(format!("frame-{:06}.color.jpg", k * 30)));
    match (d, c) {
        (Ok(d), Ok(c)) => {
            let d: Vec<u8> = d
                .to_luma16()
                .into_raw()
                .into_iter()
                .map(|v| if v == u16::MAX { 0 } else { v })
                .flat_map(u16::to_le_bytes)
                .collect();
            (d, c.to_rgb8().into_raw())
        }
        _ => {
            if k == 0 {
                println!("NOTE: ../shared/data/rgbd/7scenes-redkitchen is absent: synthetic frames (compress differently)");
            }
            (depth(640, 480, k), color(640, 480, k))
        }
    }
}

/// The 512×424 top-left crop of a 640×480 depth image.
fn crop_kinect(d: &[u8]) -> Vec<u8> {
    (0..424)
        .flat_map(|y| d[y * 1280..y * 1280 + 1024].to_vec())
        .collect()
}

fn jpeg_1080p(rgb640: &[u8]) -> Vec<u8> {
    let small = image::RgbImage::from_raw(640, 480, rgb640.to_vec()).expect("size");
    let img = image::imageops::resize(&small, 1920, 1080, image::imageops::FilterType::Triangle);
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90)
        .encode_image(&img)
        .expect("jpeg");
    out
}

fn image(t: f64, frame: &str, w: u32, h: u32, enc: &str, data: Vec<u8>) -> Image {
    let bpp = data.len() as u32 / (w * h);
    Image {
        header: Header::new(t, frame),
        height: h,
        width: w,
        encoding: enc.into(),
        is_bigendian: 0,
        step: w * bpp,
        data,
    }
}

fn run(seconds: u32, compression: Compression) {
    let path = std::env::temp_dir().join(format!("calibd-bench-{compression:?}.mcap"));
    // Sensor data is made up front, so only the writer is timed.
    let frames = 10;
    let (xd, xc): (Vec<Vec<u8>>, Vec<Vec<u8>>) = (0..frames).map(frames_of).unzip();
    let kd: Vec<Vec<u8>> = xd.iter().map(|d| crop_kinect(d)).collect();
    let jpeg = jpeg_1080p(&xc[0]);
    let scan = |t: f64| LaserScan {
        header: Header::new(t, "laser"),
        angle_min: -2.356,
        angle_max: 2.356,
        angle_increment: 0.004_363,
        scan_time: 0.025,
        range_max: 30.0,
        ranges: (0..1081).map(|i| 2.0 + (i as f32 * 0.01).sin()).collect(),
        ..Default::default()
    };
    let (mut bytes, mut msgs) = (0usize, 0usize);
    let (cpu0, wall0) = (calib_testdata::cpu_seconds(), Instant::now());
    let mut w = TapeWriter::create(
        &path,
        TapeOptions {
            compression,
            ..TapeOptions::default()
        },
    )
    .expect("create");
    for tick in 0..seconds * 600 {
        // 600 ticks a second: 100 Hz = every 6th, 40 Hz = every 15th, 30 Hz = every 20th.
        let t = tick as f64 / 600.0;
        let ns = (t * 1e9) as u64;
        let k = (tick / 20) as usize % frames as usize;
        let mut put = |topic: &str, n: usize, r: Result<(), calib_tape::TapeError>| {
            r.expect(topic);
            bytes += n;
            msgs += 1;
        };
        if tick % 6 == 0 {
            put(
                topics::ODOM,
                700,
                w.write(
                    topics::ODOM,
                    ns,
                    &Odometry::planar(t, &Pose2::new(t, 0.0, 0.1), 0.2, 0.0),
                ),
            );
        }
        if tick % 15 == 0 {
            put(topics::SCAN, 4400, w.write(topics::SCAN, ns, &scan(t)));
        }
        if tick % 20 == 0 {
            let m = image(
                t,
                "xtion_depth_optical_frame",
                640,
                480,
                "16UC1",
                xd[k].clone(),
            );
            put(
                "xtion depth",
                m.data.len(),
                w.write(&topics::depth_image("xtion"), ns, &m),
            );
            let m = image(
                t,
                "xtion_color_optical_frame",
                640,
                480,
                "rgb8",
                xc[k].clone(),
            );
            put(
                "xtion color",
                m.data.len(),
                w.write(&topics::color_image("xtion"), ns, &m),
            );
            let m = image(
                t,
                "kinect2_depth_optical_frame",
                512,
                424,
                "16UC1",
                kd[k].clone(),
            );
            put(
                "kinect2 depth",
                m.data.len(),
                w.write(&topics::depth_image("kinect2"), ns, &m),
            );
            let m = CompressedImage {
                header: Header::new(t, "kinect2_color_optical_frame"),
                format: "jpeg".into(),
                data: jpeg.clone(),
            };
            put(
                "kinect2 color",
                m.data.len(),
                w.write(&topics::color_compressed("kinect2"), ns, &m),
            );
        }
    }
    w.finish().expect("finish");
    let (cpu, wall) = (
        calib_testdata::cpu_seconds() - cpu0,
        wall0.elapsed().as_secs_f64(),
    );
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_file(&path);
    println!(
        "{compression:?}: {seconds} s of drive, {msgs} messages, {:.0} MB in, {:.0} MB on disk ({:.0}%); \
         wall {wall:.2} s: {:.0} MB/s, {:.0} msg/s; CPU {cpu:.2} s = {:.3} CPU-s per s of recording",
        bytes as f64 / 1e6,
        size as f64 / 1e6,
        100.0 * size as f64 / bytes as f64,
        bytes as f64 / 1e6 / wall,
        msgs as f64 / wall,
        cpu / seconds as f64
    );
}

fn main() {
    let seconds = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(20);
    for c in [Compression::Lz4, Compression::Zstd, Compression::None] {
        run(seconds, c);
    }
}
