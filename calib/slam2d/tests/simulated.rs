//! The filter on a whole simulated `thesis` drive (laser and odometry only, so it is quick):
//! its trajectory against the simulator's truth, and against the raw odometry's.

mod common;
use calib_geom::Pose2;
use calib_metrics::{ate, AteConfig};
use calib_sim::{simulate, Scenario, SimOptions};
use calib_slam2d::{tape, Slam, SlamConfig};
use common::to_traj;

#[test]
fn simulated_thesis_drive_against_the_truth() {
    // The laser's mount is the robot's reference: its nominal mount is the true one (the
    // simulator's default; the cameras' nominal mounts are zeroed here too, which is harmless).
    let text = "extends = \"thesis\"\nname = \"thesis_laser_only\"\ncameras = []\n\
                [nominal]\ntranslation_std = 0.0\nrotation_std_deg = 0.0\n";
    let scenario = Scenario::from_toml(text, "test").expect("scenario");
    let path = calib_testdata::scratch("slam2d_sim").join("drive.mcap");
    simulate(
        &scenario,
        &SimOptions {
            seed: 5,
            ..SimOptions::default()
        },
        &path,
        &mut |_| {},
    )
    .expect("simulate");

    let cfg = SlamConfig::default();
    let (input, _) = tape::read_tape(&path, &cfg).expect("read tape");
    let odometry: Vec<(f64, Pose2)> = input.scans.iter().map(|s| (s.stamp, s.odom)).collect();
    let res = Slam::run(cfg, input).expect("slam");
    let truth = to_traj(&tape::read_ground_truth(&path).expect("truth"));
    let sync = AteConfig {
        sync: calib_metrics::SyncConfig {
            max_diff: 0.011,
            ..Default::default()
        },
        ..Default::default()
    };
    let slam = ate(&truth, &res.trajectory.to_trajectory(), &sync).expect("ate");
    let odom = ate(&truth, &to_traj(&odometry), &sync).expect("ate");
    eprintln!(
        "simulated thesis drive: laser SLAM ATE {:.4} m (max {:.4}), raw odometry {:.4} m",
        slam.translation.rmse, slam.translation.max, odom.translation.rmse
    );
    assert!(slam.translation.count > 1000);
    assert!(
        slam.translation.rmse < 0.05,
        "ATE {} m",
        slam.translation.rmse
    );
    assert!(
        slam.translation.rmse < 0.5 * odom.translation.rmse,
        "SLAM must beat odometry clearly"
    );
}
