//! The SLAM over the real 7-Scenes RedKitchen frames against their reference poses:
//! `cargo run --example seven_scenes -- [FRAMES] [EVERY]` (default 1000, 1).

use calib_geom::{StampedPose, Trajectory};
use calib_metrics::{ate, rpe, AteConfig, RpeConfig};
use calib_vslam::dataset::SevenScenes;
use calib_vslam::output::{frame_trajectory, keyframe_trajectory};
use calib_vslam::{Slam, SlamConfig, TrackState};

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (n, every) = (
        a.first().copied().unwrap_or(1000),
        a.get(1).copied().unwrap_or(1),
    );
    let Some(dir) = calib_testdata::shared("rgbd/7scenes-redkitchen", "example_seven_scenes")
    else {
        return;
    };
    let seq = SevenScenes::open(&dir).unwrap();
    let mut slam = Slam::new(SlamConfig::default());
    let mut reference = Vec::new();
    for i in (0..n.min(seq.len)).step_by(every) {
        let f = seq.frame(i).unwrap();
        slam.track(&f).unwrap();
        reference.push(StampedPose {
            t: f.stamp,
            pose: seq.pose(i).unwrap(),
        });
    }
    let reference = Trajectory::new(reference).unwrap();
    let count = |s: TrackState| slam.records().iter().filter(|r| r.state == s).count();
    println!(
        "{} frames: {} lost, {} relocalized, {} keyframes",
        slam.records().len(),
        count(TrackState::Lost),
        count(TrackState::Relocalized),
        slam.map().good_keyframes().count()
    );
    for (name, est) in [
        ("keyframes", keyframe_trajectory(&slam)),
        ("frames", frame_trajectory(&slam)),
    ] {
        let e = ate(&reference, &est, &AteConfig::default()).unwrap();
        let r = rpe(&reference, &est, &RpeConfig::default()).unwrap();
        println!(
            "{name}: n {} ATE rmse {:.1} mm; RPE rmse {:.1} mm / {:.2}°",
            e.translation.count,
            e.translation.rmse * 1e3,
            r.translation.rmse * 1e3,
            r.rotation_deg.rmse
        );
    }
}
