//! CARMEN logs (`FLASER`, `ROBOTLASER1`, `ODOM`, `PARAM`; plain or gzipped) to a tape.
//!
//! - Each laser line becomes a `/scan` and, from the odometry pose it carries, an `/odom`
//!   message. `ODOM` lines become `/odom` instead when the log's odometry is raw and it has them.
//! - A log written by a SLAM system (it has `NEFF` lines, like the Radish "corrected" logs)
//!   carries corrected poses: they also go to `/ground_truth/base_pose` as the reference.
//! - `FLASER` lines carry no angles: they follow CARMEN's reader (`carmen_laser_guess_fov`,
//!   `carmen_laser_guess_angle_increment`), see [`flaser_angles`]. Beam `i` is at
//!   `−90° + i·step`; 180 and 360 beams are the 181/361 of a SICK with the last beam dropped
//!   (so they end at +89° / +89.5°, not centred: no half-beam offset).
//! - Stamps are the IPC timestamps; when those do not increase (some logs round them to six
//!   digits, or zero them), the logger timestamps, else stamps synthesized at
//!   [`CarmenOptions::synth_rate_hz`] — the report says which.

use crate::sink::{field, read_text, Sink};
use crate::{ImportError, ImportReport};
use calib_geom::Pose2;
use calib_tape::msg::{Header, LaserScan, Odometry, PoseStamped, TFMessage, TransformStamped};
use calib_tape::topics::{self, frame};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// How a CARMEN log is imported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CarmenOptions {
    /// Whether the laser lines' poses are a corrected reference (written to
    /// `/ground_truth/base_pose`). `None` (default): yes when the log has `NEFF` lines.
    pub poses_are_reference: Option<bool>,
    /// Scan rate used to synthesize stamps when the log's are unusable (default 5 Hz).
    pub synth_rate_hz: f64,
    /// Largest valid range in metres; readings at or past it are "no return". Default: the
    /// log's `robot_front_laser_max` parameter, else 80 m (SICK LMS).
    pub max_range: Option<f32>,
}

impl Default for CarmenOptions {
    fn default() -> Self {
        Self {
            poses_are_reference: None,
            synth_rate_hz: 5.0,
            max_range: None,
        }
    }
}

/// One laser line.
#[derive(Debug, Clone)]
struct Laser {
    line: usize,
    ranges: Vec<f32>,
    angle_min: f64,
    increment: f64,
    /// Laser pose in the world (corrected in corrected logs).
    laser_pose: Pose2,
    /// Robot odometry pose.
    odom: Pose2,
    /// Laser offset on the robot, when the line carries it (ROBOTLASER1).
    mount: Option<Pose2>,
    stamps: [f64; 2],
}

/// One ODOM line.
#[derive(Debug, Clone)]
struct Odom {
    line: usize,
    pose: Pose2,
    tv: f64,
    rv: f64,
    stamps: [f64; 2],
}

#[derive(Default)]
struct Log {
    lasers: Vec<Laser>,
    odoms: Vec<Odom>,
    neff_lines: usize,
    front_offset: Option<f64>,
    front_max: Option<f32>,
}

/// Imports the CARMEN log `src` to the tape `dst`.
pub fn import(
    src: &Path,
    dst: &Path,
    options: &CarmenOptions,
) -> Result<ImportReport, ImportError> {
    let log = parse(src)?;
    if log.lasers.is_empty() {
        return Err(ImportError::Source {
            path: src.into(),
            reason: "no FLASER or ROBOTLASER1 lines".into(),
        });
    }
    let mut sink = Sink::create(dst, "carmen", src, Vec::new())?;
    let (laser_t, odom_t, how) = choose_stamps(&log, options.synth_rate_hz);
    if let Some(w) = how {
        sink.report.warnings.push(w);
    }
    let mount =
        log.lasers[0]
            .mount
            .unwrap_or(Pose2::new(log.front_offset.unwrap_or(0.0), 0.0, 0.0));
    let tf = TFMessage {
        transforms: vec![TransformStamped::fixed(
            frame::BASE_LINK,
            frame::LASER,
            &mount.to_iso3(),
        )],
    };
    sink.put(topics::TF_STATIC, laser_t[0], &tf)?;

    let reference = options.poses_are_reference.unwrap_or(log.neff_lines > 0);
    let odom_from_lines = !reference && !log.odoms.is_empty();
    if reference {
        sink.report.warnings.push(
            "laser poses are corrected (NEFF lines or option): written as /ground_truth/base_pose"
                .into(),
        );
    }
    let max_range = options.max_range.or(log.front_max).unwrap_or(80.0);
    let mut odom_msgs: Vec<(f64, Odometry)> = if odom_from_lines {
        log.odoms
            .iter()
            .zip(&odom_t)
            .map(|(o, &t)| (t, Odometry::planar(t, &o.pose, o.tv, o.rv)))
            .collect()
    } else {
        laser_odometry(&log.lasers, &laser_t)
    };
    let mut scans = log
        .lasers
        .iter()
        .zip(&laser_t)
        .map(|(l, &t)| (t, l))
        .peekable();
    odom_msgs.reverse();
    // Interleave scans and odometry in time order.
    loop {
        let next_scan = scans.peek().map(|s| s.0);
        let next_odom = odom_msgs.last().map(|o| o.0);
        let take_scan = match (next_scan, next_odom) {
            (Some(ts), Some(to)) => ts <= to,
            (Some(_), None) => true,
            (None, Some(_)) => false,
            (None, None) => break,
        };
        if take_scan {
            let (t, l) = scans.next().expect("peeked");
            sink.put(topics::SCAN, t, &scan_msg(l, t, max_range))?;
            if reference {
                let base = l.laser_pose.compose(&mount.inverse());
                sink.put(
                    topics::GT_BASE_POSE,
                    t,
                    &PoseStamped::at(t, frame::MAP, &base.to_iso3()),
                )?;
            }
        } else {
            let (t, m) = odom_msgs.pop().expect("checked");
            sink.put(topics::ODOM, t, &m)?;
        }
    }
    sink.finish()
}

fn scan_msg(l: &Laser, t: f64, max_range: f32) -> LaserScan {
    let n = l.ranges.len();
    LaserScan {
        header: Header::new(t, frame::LASER),
        angle_min: l.angle_min as f32,
        angle_max: (l.angle_min + l.increment * (n.max(1) - 1) as f64) as f32,
        angle_increment: l.increment as f32,
        time_increment: 0.0,
        scan_time: 0.0,
        range_min: 0.0,
        range_max: max_range,
        ranges: l.ranges.clone(),
        intensities: Vec::new(),
    }
}

/// Odometry messages from the poses the laser lines carry, with speeds from differences.
fn laser_odometry(lasers: &[Laser], stamps: &[f64]) -> Vec<(f64, Odometry)> {
    (0..lasers.len())
        .map(|i| {
            let (v, w) = match i.checked_sub(1) {
                Some(j) if stamps[i] > stamps[j] => {
                    let d = lasers[j].odom.between(&lasers[i].odom);
                    let dt = stamps[i] - stamps[j];
                    (d.x / dt, d.theta / dt)
                }
                _ => (0.0, 0.0),
            };
            (
                stamps[i],
                Odometry::planar(stamps[i], &lasers[i].odom, v, w),
            )
        })
        .collect()
}

fn increasing(v: &[f64]) -> bool {
    !v.is_empty() && v.windows(2).all(|w| w[1] > w[0]) && v.iter().all(|t| t.is_finite())
}

/// Picks the stamp source for laser and odometry lines; says so when it is not the IPC stamp.
fn choose_stamps(log: &Log, synth_rate: f64) -> (Vec<f64>, Vec<f64>, Option<String>) {
    for k in [0, 1] {
        let lt: Vec<f64> = log.lasers.iter().map(|l| l.stamps[k]).collect();
        let ot: Vec<f64> = log.odoms.iter().map(|o| o.stamps[k]).collect();
        if increasing(&lt) && (ot.is_empty() || ot.windows(2).all(|w| w[1] >= w[0])) {
            let warning = (k == 1)
                .then(|| "IPC timestamps do not increase: used the logger timestamps".to_string());
            return (lt, ot, warning);
        }
    }
    // Synthesize: scan i at i / rate; odometry lines evenly between the scans around them.
    let dt = 1.0 / synth_rate;
    let lt: Vec<f64> = (0..log.lasers.len()).map(|i| i as f64 * dt).collect();
    let ot = log
        .odoms
        .iter()
        .map(|o| {
            let after = log.lasers.partition_point(|l| l.line < o.line);
            let t1 = after as f64 * dt;
            let before_line = after
                .checked_sub(1)
                .map(|i| log.lasers[i].line)
                .unwrap_or(0);
            let next_line = log.lasers.get(after).map(|l| l.line).unwrap_or(o.line + 1);
            let frac = (o.line - before_line) as f64 / (next_line - before_line).max(1) as f64;
            t1 - dt + frac * dt
        })
        .collect();
    let warning = format!("the log's timestamps do not increase: stamps synthesized at {synth_rate} Hz from line order");
    (lt, ot, Some(warning))
}

fn parse(src: &Path) -> Result<Log, ImportError> {
    let text = read_text(src)?;
    let mut log = Log::default();
    for (i, line) in text.lines().enumerate() {
        let f: Vec<&str> = line.split_whitespace().collect();
        let err = |reason: String| ImportError::Parse {
            path: PathBuf::from(src),
            line: i + 1,
            reason,
        };
        match f.first().copied() {
            Some("FLASER") => log.lasers.push(flaser(&f, i + 1).map_err(err)?),
            Some("ROBOTLASER1") => log.lasers.push(robotlaser1(&f, i + 1).map_err(err)?),
            Some("ODOM") => log.odoms.push(odom(&f, i + 1).map_err(err)?),
            Some("NEFF") => log.neff_lines += 1,
            Some("PARAM") => match f.get(1).copied() {
                Some("robot_frontlaser_offset") => {
                    log.front_offset = Some(field(&f, 2, "offset").map_err(err)?)
                }
                Some("robot_front_laser_max") => {
                    log.front_max = Some(field(&f, 2, "max range").map_err(err)?)
                }
                _ => {}
            },
            _ => {}
        }
    }
    Ok(log)
}

fn pose_at(f: &[&str], i: usize, what: &str) -> Result<Pose2, String> {
    Ok(Pose2::new(
        field(f, i, &format!("{what} x"))?,
        field(f, i + 1, &format!("{what} y"))?,
        field(f, i + 2, &format!("{what} theta"))?,
    ))
}

fn ranges(f: &[&str], from: usize, n: usize) -> Result<Vec<f32>, String> {
    (from..from + n)
        .map(|i| field::<f32>(f, i, "range"))
        .collect()
}

/// First beam angle and step of a `FLASER` line of `n` beams, as CARMEN's log reader guesses
/// them: 1° for 180/181 beams, 0.5° for 360/361, 0.25° for 400/401, else 180° over `n − 1`
/// steps; the first beam at −90°, except the 100° field of the 0.25° mode, which is centred
/// (CARMEN's reader also starts it at −90°, which would put it all on one side).
pub fn flaser_angles(n: usize) -> (f64, f64) {
    let step = match n {
        180 | 181 => PI / 180.0,
        360 | 361 => PI / 360.0,
        400 | 401 => PI / 720.0,
        _ => PI / (n.max(2) - 1) as f64,
    };
    let start = if matches!(n, 400 | 401) {
        -50f64.to_radians()
    } else {
        -PI / 2.0
    };
    (start, step)
}

fn flaser(f: &[&str], line: usize) -> Result<Laser, String> {
    let n: usize = field(f, 1, "num_readings")?;
    let (angle_min, increment) = flaser_angles(n);
    let p = 2 + n;
    Ok(Laser {
        line,
        ranges: ranges(f, 2, n)?,
        angle_min,
        increment,
        laser_pose: pose_at(f, p, "pose")?,
        odom: pose_at(f, p + 3, "odom")?,
        mount: None,
        stamps: [
            field(f, p + 6, "ipc_timestamp")?,
            field(f, p + 8, "logger_timestamp")?,
        ],
    })
}

fn robotlaser1(f: &[&str], line: usize) -> Result<Laser, String> {
    let angle_min: f64 = field(f, 2, "start_angle")?;
    let increment: f64 = field(f, 4, "angular_resolution")?;
    let n: usize = field(f, 8, "num_readings")?;
    let nr: usize = field(f, 9 + n, "num_remissions")?;
    let p = 10 + n + nr;
    let laser_pose = pose_at(f, p, "laser pose")?;
    let odom = pose_at(f, p + 3, "robot pose")?;
    Ok(Laser {
        line,
        ranges: ranges(f, 9, n)?,
        angle_min,
        increment,
        laser_pose,
        odom,
        mount: Some(odom.between(&laser_pose)),
        stamps: [
            field(f, p + 11, "timestamp")?,
            field(f, p + 13, "logger_timestamp")?,
        ],
    })
}

fn odom(f: &[&str], line: usize) -> Result<Odom, String> {
    Ok(Odom {
        line,
        pose: pose_at(f, 1, "odom")?,
        tv: field(f, 4, "tv")?,
        rv: field(f, 5, "rv")?,
        stamps: [
            field(f, 7, "ipc_timestamp")?,
            field(f, 9, "logger_timestamp")?,
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::flaser_angles;

    fn degrees(n: usize) -> (f64, f64) {
        let (start, step) = flaser_angles(n);
        (
            start.to_degrees(),
            (start + (n - 1) as f64 * step).to_degrees(),
        )
    }

    #[test]
    fn flaser_beams_follow_carmens_reader() {
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
        // A SICK's 181 / 361 beams over 180°, or those with the last one dropped.
        assert!(close(degrees(181), (-90.0, 90.0)));
        assert!(close(degrees(180), (-90.0, 89.0)));
        assert!(close(degrees(361), (-90.0, 90.0)));
        assert!(close(degrees(360), (-90.0, 89.5)));
        // The 100° mode at 0.25°, centred.
        assert!(close(degrees(401), (-50.0, 50.0)));
        assert!(close(degrees(400), (-50.0, 49.75)));
        // Anything else: 180° over n - 1 steps.
        assert!(close(degrees(91), (-90.0, 90.0)));
        assert!(close(degrees(90), (-90.0, 90.0)));
    }
}
