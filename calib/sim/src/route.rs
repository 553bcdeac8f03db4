//! The route: the lap of segments turned into speed and turn-rate commands, rate limited to the
//! acceleration limits, smoothed, and integrated into the robot's true pose at every millisecond.

use crate::error::{invalid, Result};
use crate::scenario::{RouteConfig, Segment};
use calib_geom::{Pose2, Pose3};

/// Integration step of the true motion, seconds.
pub const ROUTE_DT: f64 = 0.001;

/// The robot's true state at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Pose of base_link in the map.
    pub pose: Pose2,
    /// Forward speed, m/s.
    pub v: f64,
    /// Turn rate, rad/s.
    pub w: f64,
}

/// The true motion of base_link over the drive.
#[derive(Debug, Clone)]
pub struct Route {
    states: Vec<State>,
}

impl Route {
    /// Plans and integrates the route of `cfg`.
    pub fn build(cfg: &RouteConfig) -> Result<Route> {
        let commands = commands(cfg)?;
        let (v, w) = sample_commands(&commands);
        let v = smooth(&rate_limit(&v, cfg.accel * ROUTE_DT), cfg.smoothing);
        let w = smooth(&rate_limit(&w, cfg.angular_accel * ROUTE_DT), cfg.smoothing);
        let start = Pose2::new(cfg.start[0], cfg.start[1], cfg.start[2].to_radians());
        Ok(Route {
            states: integrate(start, &v, &w),
        })
    }

    /// Length of the drive, seconds.
    pub fn duration(&self) -> f64 {
        (self.states.len() - 1) as f64 * ROUTE_DT
    }

    /// The integrated states, one per [`ROUTE_DT`].
    pub fn states(&self) -> &[State] {
        &self.states
    }

    /// The true state at `t` seconds (clamped to the drive), interpolated between steps.
    pub fn state_at(&self, t: f64) -> State {
        let x = (t / ROUTE_DT).clamp(0.0, (self.states.len() - 1) as f64);
        let i = (x.floor() as usize).min(self.states.len() - 2);
        let s = x - i as f64;
        let (a, b) = (&self.states[i], &self.states[i + 1]);
        State {
            pose: a.pose.interpolate(&b.pose, s),
            v: a.v + s * (b.v - a.v),
            w: a.w + s * (b.w - a.w),
        }
    }

    /// The true pose of base_link in the map at `t`, as SE(3) (z = 0).
    pub fn pose_at(&self, t: f64) -> Pose3 {
        self.state_at(t).pose.to_iso3()
    }
}

/// A piece of the command schedule: hold (v, w) for `seconds`.
struct Command {
    seconds: f64,
    v: f64,
    w: f64,
}

fn commands(cfg: &RouteConfig) -> Result<Vec<Command>> {
    let mut out = vec![Command {
        seconds: cfg.pause_start.max(0.0),
        v: 0.0,
        w: 0.0,
    }];
    for _ in 0..cfg.laps {
        for (i, seg) in cfg.segments.iter().enumerate() {
            let field = |k: &str| format!("route.segments[{i}].{k}");
            out.push(match *seg {
                Segment::Straight { length } => {
                    if length.is_nan() || length < 0.0 {
                        return Err(invalid(field("length"), "must not be negative"));
                    }
                    Command {
                        seconds: length / cfg.speed,
                        v: cfg.speed,
                        w: 0.0,
                    }
                }
                Segment::Arc { radius, angle_deg } => {
                    if radius.is_nan() || radius <= 0.0 {
                        return Err(invalid(field("radius"), "must be positive"));
                    }
                    let w = (cfg.speed / radius).min(cfg.turn_rate);
                    let angle = angle_deg.to_radians();
                    Command {
                        seconds: angle.abs() / w,
                        v: w * radius,
                        w: w * angle.signum(),
                    }
                }
                Segment::Spin { angle_deg } => {
                    let angle = angle_deg.to_radians();
                    Command {
                        seconds: angle.abs() / cfg.turn_rate,
                        v: 0.0,
                        w: cfg.turn_rate * angle.signum(),
                    }
                }
                Segment::Pause { seconds } => Command {
                    seconds: seconds.max(0.0),
                    v: 0.0,
                    w: 0.0,
                },
            });
        }
    }
    // Let the ramps and the smoothing settle before the final pause.
    let settle = cfg.speed / cfg.accel + cfg.turn_rate / cfg.angular_accel + cfg.smoothing;
    out.push(Command {
        seconds: settle + cfg.pause_end.max(0.0),
        v: 0.0,
        w: 0.0,
    });
    Ok(out)
}

/// The commands at every step of [`ROUTE_DT`]: each command holds for a whole number of steps,
/// its value scaled so that its integral (distance, angle) is exact; then one zero step.
fn sample_commands(commands: &[Command]) -> (Vec<f64>, Vec<f64>) {
    let (mut v, mut w) = (Vec::new(), Vec::new());
    for c in commands {
        let steps = (c.seconds / ROUTE_DT).ceil() as usize;
        let k = if steps > 0 {
            c.seconds / (steps as f64 * ROUTE_DT)
        } else {
            0.0
        };
        v.extend(std::iter::repeat_n(c.v * k, steps));
        w.extend(std::iter::repeat_n(c.w * k, steps));
    }
    v.push(0.0);
    w.push(0.0);
    (v, w)
}

/// Follows `x` with steps of at most `step` (a trapezoidal profile: bounded acceleration).
fn rate_limit(x: &[f64], step: f64) -> Vec<f64> {
    let mut y = Vec::with_capacity(x.len());
    let mut cur = 0.0;
    for &target in x {
        cur += (target - cur).clamp(-step, step);
        y.push(cur);
    }
    y
}

/// Centred moving average over `seconds` (zero outside the drive): makes accelerations continuous
/// and keeps every command's integral (distance, turned angle).
fn smooth(x: &[f64], seconds: f64) -> Vec<f64> {
    let h = (seconds / ROUTE_DT / 2.0).round() as usize;
    if h == 0 {
        return x.to_vec();
    }
    let mut prefix = vec![0.0; x.len() + 1];
    for (i, v) in x.iter().enumerate() {
        prefix[i + 1] = prefix[i] + v;
    }
    let n = (2 * h + 1) as f64;
    (0..x.len())
        .map(|i| (prefix[(i + h + 1).min(x.len())] - prefix[i.saturating_sub(h)]) / n)
        .collect()
}

fn integrate(start: Pose2, v: &[f64], w: &[f64]) -> Vec<State> {
    let mut pose = start;
    let mut out = Vec::with_capacity(v.len());
    for i in 0..v.len() {
        out.push(State {
            pose,
            v: v[i],
            w: w[i],
        });
        // Exact for constant (v, w) over the step up to O(dt²) via the midpoint heading.
        let mid = pose.theta + 0.5 * w[i] * ROUTE_DT;
        pose = Pose2::new(
            pose.x + v[i] * ROUTE_DT * mid.cos(),
            pose.y + v[i] * ROUTE_DT * mid.sin(),
            pose.theta + w[i] * ROUTE_DT,
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_geom::normalize_angle;

    #[test]
    fn figure_eight_respects_limits_turns_both_ways_and_closes() {
        let cfg = RouteConfig::default();
        let r = Route::build(&cfg).unwrap();
        let s = r.states();
        let vmax = s.iter().map(|x| x.v).fold(0.0, f64::max);
        let wmax = s.iter().map(|x| x.w.abs()).fold(0.0, f64::max);
        assert!(vmax <= cfg.speed + 1e-9 && vmax > 0.9 * cfg.speed, "{vmax}");
        assert!(wmax <= cfg.turn_rate + 1e-9 && wmax > 0.25, "{wmax}");
        assert!(
            s.iter().any(|x| x.w > 0.25) && s.iter().any(|x| x.w < -0.25),
            "both turn directions"
        );
        for p in s.windows(2) {
            assert!((p[1].v - p[0].v).abs() <= cfg.accel * ROUTE_DT + 1e-12);
            assert!((p[1].w - p[0].w).abs() <= cfg.angular_accel * ROUTE_DT + 1e-12);
        }
        let end = s.last().unwrap();
        let start = &s[0];
        assert!(end.v == 0.0 && end.w == 0.0);
        // Rate limiting and smoothing keep the turned angle; the lap closes to a few centimetres.
        assert!(normalize_angle(end.pose.theta - start.pose.theta).abs() < 1e-6);
        let gap =
            ((end.pose.x - start.pose.x).powi(2) + (end.pose.y - start.pose.y).powi(2)).sqrt();
        assert!(gap < 0.10, "closure gap {gap} m after 3 laps");
        // Stays inside the 6 × 5 m room with half a metre to spare.
        assert!(s
            .iter()
            .all(|x| x.pose.x > 0.5 && x.pose.x < 5.5 && x.pose.y > 0.5 && x.pose.y < 4.5));
        assert!(
            r.duration() > 120.0 && r.duration() < 240.0,
            "{}",
            r.duration()
        );
    }

    #[test]
    fn spin_keeps_position_and_turns_the_commanded_angle() {
        let cfg = RouteConfig {
            laps: 1,
            segments: vec![Segment::Spin { angle_deg: 450.0 }],
            ..RouteConfig::default()
        };
        let r = Route::build(&cfg).unwrap();
        let total: f64 = r.states().iter().map(|s| s.w * ROUTE_DT).sum();
        assert!((total - 450f64.to_radians()).abs() < 1e-6, "{total}");
        let e = r.states().last().unwrap().pose;
        assert!((e.x - 3.0).abs() < 1e-12 && (e.y - 2.5).abs() < 1e-12);
    }
}
