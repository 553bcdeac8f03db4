//! The filter's input, independent of any file format: time-ordered scans with the odometry
//! pose at each scan's stamp, and the laser's mount on the robot.

use calib_geom::Pose2;
use serde::Serialize;

/// One laser scan with the odometry pose of `base_link` at its stamp.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// Capture time in seconds.
    pub stamp: f64,
    /// Ranges in metres, one per beam; NaN, inf, zero and out-of-range values are no-returns.
    pub ranges: Vec<f32>,
    /// Angle of the first beam in the laser frame, radians.
    pub angle_min: f64,
    /// Angle between beams, radians (negative for a clockwise scanner).
    pub angle_increment: f64,
    /// Shortest valid range, metres.
    pub range_min: f64,
    /// Longest valid range, metres; readings at or above it are no-returns.
    pub range_max: f64,
    /// Odometry pose of `base_link` in the `odom` frame at `stamp`.
    pub odom: Pose2,
}

/// A whole log: scans in time order and the laser mount (`base_link → laser`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlamInput {
    /// The scans.
    pub scans: Vec<Scan>,
    /// Pose of the laser in `base_link`.
    pub laser_mount: Pose2,
}

/// What [`SlamInput::sanitize`] found and did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct InputReport {
    /// Scans offered.
    pub scans_in: usize,
    /// Scans kept.
    pub scans_kept: usize,
    /// Scans dropped because their stamp repeated the previous one.
    pub duplicate_stamps: usize,
    /// Scans dropped because their stamp went backwards.
    pub out_of_order: usize,
    /// Scans dropped because a field (stamp, angles, odometry) was not finite, odometry was beyond
    /// [`MAX_COORDINATE`], or they had no beams.
    pub malformed: usize,
    /// Beams that are NaN, infinite, zero, below `range_min` or at/above `range_max` (no-returns).
    pub invalid_ranges: usize,
    /// Beams in all kept scans.
    pub total_ranges: usize,
    /// Gaps between consecutive scans longer than `gap_factor` × the median period: (from, to) in seconds.
    pub gaps: Vec<(f64, f64)>,
}

/// Odometry farther than this from its origin (metres) is treated as corrupt (it would make the grid huge).
pub const MAX_COORDINATE: f64 = 1.0e5;

/// A gap is reported when two scans are further apart than this many median periods.
pub const GAP_FACTOR: f64 = 5.0;

impl Scan {
    /// True when beam `r` is a usable return of this scan.
    pub fn is_valid_range(&self, r: f32) -> bool {
        r.is_finite() && r > 0.0 && (r as f64) >= self.range_min && (r as f64) < self.range_max
    }

    fn is_well_formed(&self) -> bool {
        self.stamp.is_finite()
            && self.angle_min.is_finite()
            && self.angle_increment.is_finite()
            && self.range_max.is_finite()
            && self.odom.x.is_finite()
            && self.odom.y.is_finite()
            && self.odom.theta.is_finite()
            && self.odom.x.abs() < MAX_COORDINATE
            && self.odom.y.abs() < MAX_COORDINATE
            && !self.ranges.is_empty()
    }
}

impl SlamInput {
    /// Drops malformed, repeated and backwards-stamped scans and reports them with the bad
    /// ranges and the time gaps; the kept scans strictly increase in stamp.
    pub fn sanitize(self) -> (SlamInput, InputReport) {
        let mut report = InputReport {
            scans_in: self.scans.len(),
            ..Default::default()
        };
        let mut kept: Vec<Scan> = Vec::with_capacity(self.scans.len());
        for s in self.scans {
            if !s.is_well_formed() {
                report.malformed += 1;
                continue;
            }
            match kept.last() {
                Some(p) if s.stamp == p.stamp => report.duplicate_stamps += 1,
                Some(p) if s.stamp < p.stamp => report.out_of_order += 1,
                _ => {
                    report.total_ranges += s.ranges.len();
                    report.invalid_ranges +=
                        s.ranges.iter().filter(|&&r| !s.is_valid_range(r)).count();
                    kept.push(s);
                }
            }
        }
        report.gaps = find_gaps(&kept);
        report.scans_kept = kept.len();
        (
            SlamInput {
                scans: kept,
                laser_mount: self.laser_mount,
            },
            report,
        )
    }
}

fn find_gaps(scans: &[Scan]) -> Vec<(f64, f64)> {
    let mut periods: Vec<f64> = scans.windows(2).map(|w| w[1].stamp - w[0].stamp).collect();
    if periods.is_empty() {
        return Vec::new();
    }
    periods.sort_by(f64::total_cmp);
    let limit = GAP_FACTOR * periods[periods.len() / 2];
    scans
        .windows(2)
        .filter(|w| w[1].stamp - w[0].stamp > limit)
        .map(|w| (w[0].stamp, w[1].stamp))
        .collect()
}
