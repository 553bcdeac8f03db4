//! The BreezySLAM "exp" logs: a Hokuyo URG-04LX and raw wheel-encoder ticks, one line per scan.
//!
//! Fields (whitespace separated): 0 the timestamp in µs; 2 and 3 the cumulative left and right
//! encoder ticks; 24.. the 682 ranges in mm (0 = no return). The URG-04LX sweeps 240° at
//! 360/1024° a step, counter-clockwise, centred ahead. Odometry is integrated from the ticks with
//! the robot's geometry ([`BreezyOptions`]): midpoint integration of each step's arc.

use crate::sink::{field, read_text, Sink};
use crate::{ImportError, ImportReport};
use calib_geom::Pose2;
use calib_tape::msg::{Header, LaserScan, Odometry, TFMessage, TransformStamped};
use calib_tape::topics::{self, frame};
use calib_tape::DeviceInfo;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Number of ranges per scan of the URG-04LX in these logs.
pub const BEAMS: usize = 682;
/// Angle between two beams of the URG-04LX (rad).
pub const STEP_RAD: f64 = std::f64::consts::TAU / 1024.0;

/// The robot's geometry, defaults as documented for the Mines ParisTech rover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BreezyOptions {
    /// Wheel radius in metres (0.077).
    pub wheel_radius_m: f64,
    /// Half the distance between the wheels in metres (0.165).
    pub half_axle_m: f64,
    /// Encoder ticks per wheel turn (2000).
    pub ticks_per_turn: f64,
    /// Largest valid range in metres (5.6).
    pub max_range_m: f32,
}

impl Default for BreezyOptions {
    fn default() -> Self {
        Self {
            wheel_radius_m: 0.077,
            half_axle_m: 0.165,
            ticks_per_turn: 2000.0,
            max_range_m: 5.6,
        }
    }
}

/// Imports a BreezySLAM log `src` to the tape `dst`.
pub fn import(
    src: &Path,
    dst: &Path,
    options: &BreezyOptions,
) -> Result<ImportReport, ImportError> {
    let text = read_text(src)?;
    let device = DeviceInfo {
        name: "laser".into(),
        model: "Hokuyo URG-04LX".into(),
        serial: String::new(),
    };
    let mut sink = Sink::create(dst, "breezyslam", src, vec![device])?;
    sink.report
        .warnings
        .push("the laser's mount on the robot is not documented: taken as base_link".into());
    let metres_per_tick = std::f64::consts::TAU * options.wheel_radius_m / options.ticks_per_turn;
    let mut pose = Pose2::default();
    let mut last: Option<(f64, i64, i64)> = None;
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let f: Vec<&str> = line.split_whitespace().collect();
        let err = |reason: String| ImportError::Parse {
            path: src.into(),
            line: i + 1,
            reason,
        };
        let t = field::<f64>(&f, 0, "timestamp_us").map_err(err)? * 1e-6;
        let left: i64 = field(&f, 2, "left_ticks").map_err(err)?;
        let right: i64 = field(&f, 3, "right_ticks").map_err(err)?;
        let ranges = (24..24 + BEAMS)
            .map(|k| field::<f32>(&f, k, "range_mm").map(|mm| mm / 1000.0))
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        if last.is_some_and(|(t0, _, _)| t <= t0) {
            return Err(err(format!("timestamp {t} s does not increase")));
        }
        let (v, w) = match last {
            None => {
                let tf = TFMessage {
                    transforms: vec![TransformStamped::fixed(
                        frame::BASE_LINK,
                        frame::LASER,
                        &Pose2::default().to_iso3(),
                    )],
                };
                sink.put(topics::TF_STATIC, t, &tf)?;
                (0.0, 0.0)
            }
            Some((t0, l0, r0)) => {
                let dl = (left - l0) as f64 * metres_per_tick;
                let dr = (right - r0) as f64 * metres_per_tick;
                let (ds, dth) = ((dl + dr) / 2.0, (dr - dl) / (2.0 * options.half_axle_m));
                pose = pose.compose(&Pose2::new(
                    ds * (dth / 2.0).cos(),
                    ds * (dth / 2.0).sin(),
                    dth,
                ));
                (ds / (t - t0), dth / (t - t0))
            }
        };
        last = Some((t, left, right));
        sink.put(topics::ODOM, t, &Odometry::planar(t, &pose, v, w))?;
        let half = (BEAMS - 1) as f64 / 2.0 * STEP_RAD;
        let scan = LaserScan {
            header: Header::new(t, frame::LASER),
            angle_min: -half as f32,
            angle_max: half as f32,
            angle_increment: STEP_RAD as f32,
            time_increment: (0.1 / 1024.0) as f32,
            scan_time: 0.1,
            range_min: 0.02,
            range_max: options.max_range_m,
            ranges,
            intensities: Vec::new(),
        };
        sink.put(topics::SCAN, t, &scan)?;
    }
    if last.is_none() {
        return Err(ImportError::Source {
            path: src.into(),
            reason: "no scan lines".into(),
        });
    }
    sink.finish()
}
