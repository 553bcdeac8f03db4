//! The SLAM over the real 7-Scenes RedKitchen frames against their reference poses:
//! `cargo run --example seven_scenes -- [FRAMES] [EVERY]` (default 1000, 1).

#[path = "../tests/common/mod.rs"]
mod common;

use calib_metrics::{ate, rpe, AteConfig, RpeConfig};
use calib_vslam::output::{frame_trajectory, keyframe_trajectory};
use calib_vslam::{SlamConfig, TrackState};

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (n, every) = (
        a.first().copied().unwrap_or(1000),
        a.get(1).copied().unwrap_or(1),
    );
    let Some((slam, reference)) = common::seven_scenes(n, every, SlamConfig::default()) else {
        return;
    };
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
