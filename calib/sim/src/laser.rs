//! The 2D laser: a level fan of beams swept over one mirror turn per scan; each beam is cast from
//! where the laser is at that beam's instant, with range noise, dropouts and a maximum range.

use crate::noise::{gauss, rng_for};
use crate::route::Route;
use crate::scenario::LaserConfig;
use crate::world::World;
use calib_tape::msg::{Header, LaserScan};
use nalgebra::Vector3;
use rand::Rng;

/// Number of beams of a scan.
pub fn beam_count(cfg: &LaserConfig) -> usize {
    ((cfg.angle_max_deg - cfg.angle_min_deg) / cfg.increment_deg).round() as usize + 1
}

/// Seconds between two beams: the mirror turns once per scan.
pub fn time_increment(cfg: &LaserConfig) -> f64 {
    cfg.increment_deg / 360.0 / cfg.rate
}

/// The scan whose first beam is captured at true time `capture`, number `index` of the stream.
///
/// Ranges follow REP 117: NaN for a dropout, +∞ beyond `range_max`, −∞ nearer than `range_min`.
pub fn scan(
    world: &World,
    cfg: &LaserConfig,
    route: &Route,
    capture: f64,
    index: u64,
    seed: u64,
    header: Header,
) -> LaserScan {
    let mount = cfg.mount.pose();
    let dt = time_increment(cfg);
    let mut rng = rng_for(seed, "laser", index);
    let ranges = (0..beam_count(cfg))
        .map(|i| {
            let a = (cfg.angle_min_deg + i as f64 * cfg.increment_deg).to_radians();
            let laser = route.pose_at(capture + i as f64 * dt) * mount;
            let dir = laser.rotation * Vector3::new(a.cos(), a.sin(), 0.0);
            let noise = gauss(&mut rng, cfg.range_std);
            if rng.gen::<f64>() < cfg.dropout {
                return f32::NAN;
            }
            match world.cast(&laser.translation.vector, &dir) {
                Some(h) if h.t > cfg.range_max => f32::INFINITY,
                Some(h) if h.t < cfg.range_min => f32::NEG_INFINITY,
                Some(h) => (h.t + noise) as f32,
                None => f32::NAN,
            }
        })
        .collect();
    LaserScan {
        header,
        angle_min: cfg.angle_min_deg.to_radians() as f32,
        angle_max: cfg.angle_max_deg.to_radians() as f32,
        angle_increment: cfg.increment_deg.to_radians() as f32,
        time_increment: dt as f32,
        scan_time: (1.0 / cfg.rate) as f32,
        range_min: cfg.range_min as f32,
        range_max: cfg.range_max as f32,
        ranges,
        intensities: Vec::new(),
    }
}
