//! The filter on a ray-cast ring corridor with drifting odometry: it recovers the true path.

mod common;

use calib_geom::Pose2;
use calib_slam2d::{Drift, Slam, SlamConfig};

#[test]
fn recovers_the_true_path_around_a_loop() {
    let truth = common::path(1.25, 0.05);
    let drift = Drift {
        scale: 0.03,
        heading_per_metre: 0.015,
        ..Drift::default()
    };
    let input = common::drive(&truth, &drift, 0.1);
    let (_, odo_max) = common::position_errors(
        &input.scans.iter().map(|s| s.odom).collect::<Vec<_>>(),
        &truth,
    );
    let res = Slam::run(SlamConfig::default(), input).unwrap();
    let est: Vec<Pose2> = res
        .trajectory
        .at_scans()
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    assert_eq!(est.len(), truth.len());
    let (mean, max) = common::position_errors(&est, &truth);
    eprintln!("odometry max error {odo_max:.3} m; SLAM mean {mean:.4} m, max {max:.4} m, {} updates, {} resamplings",
        res.diagnostics.updates.len(), res.diagnostics.resamplings());
    assert!(odo_max > 2.0, "the drift must be substantial ({odo_max})");
    assert!(mean < 0.07 && max < 0.20, "mean {mean}, max {max}");
    // Copy-on-write tiles: even in a room every scan sees whole, 30 particles share ≥ 40 % of their tiles.
    let one_map = res.grid.tile_count() * calib_slam2d::grid::Grid::TILE_BYTES;
    let all = res.diagnostics.map_bytes;
    eprintln!("maps: {all} bytes for 30 particles, one map {one_map} bytes");
    assert!(
        (all as f64) < 0.6 * 30.0 * one_map as f64,
        "{all} vs {one_map}"
    );
}
