//! Past the thesis: height, roll and pitch of the camera from the floor. The caller supplies
//! floor points in the optical frame (back-projected depth); a RANSAC plane gives the up
//! direction and the distance to the floor, and a bootstrap over the inliers their spread.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::optical::points_to_body;
use crate::plane::{fit_plane_ls, fit_plane_ransac, roll_pitch_from_normal, Plane};
use crate::{AlignError, FloorConfig};

/// A value with its standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard deviation (same unit).
    pub std: f64,
}

/// The floor seen from the camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorEstimate {
    /// Height of the camera body origin above the floor, metres.
    pub height_m: Estimate,
    /// ROS roll of the camera relative to the floor, radians.
    pub roll: Estimate,
    /// ROS pitch of the camera relative to the floor, radians.
    pub pitch: Estimate,
    /// Points on the floor plane.
    pub inliers: usize,
    /// RMS distance of the inliers from the plane, metres.
    pub rms_m: f64,
}

/// Height, roll and pitch of a floor plane given in camera body coordinates, its normal
/// oriented towards the camera.
fn attitude(plane: &Plane) -> (f64, f64, f64) {
    let p = if plane.d < 0.0 {
        plane.flipped()
    } else {
        *plane
    };
    let (roll, pitch) = roll_pitch_from_normal(&p.normal);
    (p.d, roll, pitch)
}

/// Fits the floor to points in the optical frame and bootstraps the spread of the answer.
pub fn floor_from_points(
    points_optical: &[Vector3<f64>],
    cfg: &FloorConfig,
) -> Result<FloorEstimate, AlignError> {
    if let Some(index) = points_optical
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(AlignError::NonFinite {
            what: "floor points",
            index,
        });
    }
    let pts = points_to_body(points_optical);
    let fit = fit_plane_ransac(&pts, &cfg.ransac, "floor plane")?;
    if fit.inliers.len() < cfg.min_inliers {
        return Err(AlignError::TooFewPoses {
            what: "floor plane inliers",
            got: fit.inliers.len(),
            need: cfg.min_inliers,
        });
    }
    let (h, r, p) = attitude(&fit.plane);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.ransac.seed);
    let n = fit.inliers.len();
    let samples: Vec<(f64, f64, f64)> = (0..cfg.bootstrap)
        .filter_map(|_| {
            let idx: Vec<usize> = (0..n).map(|_| fit.inliers[rng.gen_range(0..n)]).collect();
            fit_plane_ls(idx.iter().map(|&i| &pts[i])).map(|(pl, _)| attitude(&pl))
        })
        .collect();
    let std = |f: fn(&(f64, f64, f64)) -> f64| {
        let m = samples.iter().map(f).sum::<f64>() / samples.len().max(1) as f64;
        (samples.iter().map(|s| (f(s) - m).powi(2)).sum::<f64>()
            / (samples.len().max(2) - 1) as f64)
            .sqrt()
    };
    Ok(FloorEstimate {
        height_m: Estimate {
            value: h,
            std: std(|s| s.0),
        },
        roll: Estimate {
            value: r,
            std: std(|s| s.1),
        },
        pitch: Estimate {
            value: p,
            std: std(|s| s.2),
        },
        inliers: n,
        rms_m: fit.rms_m,
    })
}

/// Parses floor points, one `x y z` (metres, optical frame) per line; blank lines and lines
/// starting with `#` are skipped. `file` names the source in errors.
pub fn parse_points(text: &str, file: &str) -> Result<Vec<Vector3<f64>>, AlignError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let err = |reason: String| AlignError::Parse {
            file: file.to_string(),
            line: i + 1,
            reason,
        };
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 3 {
            return Err(err(format!("expected 3 fields `x y z`, found {}", f.len())));
        }
        let mut v = [0.0; 3];
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            v[k] = f[k]
                .parse()
                .map_err(|_| err(format!("field {name}: `{}` is not a number", f[k])))?;
        }
        out.push(Vector3::from(v));
    }
    Ok(out)
}

/// Inverse-variance fusion of two estimates of the same quantity. A zero standard deviation
/// wins outright; two infinite ones give their mean with infinite spread.
pub fn fuse(a: Estimate, b: Estimate) -> Estimate {
    let (wa, wb) = (1.0 / a.std.powi(2), 1.0 / b.std.powi(2));
    if wa.is_infinite() || wb.is_infinite() {
        return if wa >= wb { a } else { b };
    }
    if wa + wb == 0.0 {
        return Estimate {
            value: 0.5 * (a.value + b.value),
            std: f64::INFINITY,
        };
    }
    Estimate {
        value: (wa * a.value + wb * b.value) / (wa + wb),
        std: (1.0 / (wa + wb)).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_geom::pose_from_xyz_rpy;

    fn floor_points(mount: &calib_geom::Pose3, noise: f64, clutter: usize) -> Vec<Vector3<f64>> {
        crate::synth::floor_points(mount, 4000, noise, clutter, 9)
    }

    #[test]
    fn recovers_height_roll_and_pitch_of_a_tilted_camera() {
        let mount = pose_from_xyz_rpy([0.2, 0.0, 0.9], [0.03, 0.25, -0.4]);
        let f =
            floor_from_points(&floor_points(&mount, 0.0, 1000), &FloorConfig::default()).unwrap();
        assert!((f.height_m.value - 0.9).abs() < 1e-9, "{f:?}");
        assert!((f.roll.value - 0.03).abs() < 1e-9 && (f.pitch.value - 0.25).abs() < 1e-9);
        assert_eq!(f.inliers, 4000);
    }

    #[test]
    fn spread_reflects_the_depth_noise() {
        let mount = pose_from_xyz_rpy([0.2, 0.0, 0.9], [0.03, 0.25, -0.4]);
        let f =
            floor_from_points(&floor_points(&mount, 0.005, 500), &FloorConfig::default()).unwrap();
        assert!(
            (f.height_m.value - 0.9).abs() < 3.0 * f.height_m.std.max(1e-4),
            "{f:?}"
        );
        assert!(f.height_m.std > 1e-5 && f.height_m.std < 1e-3);
        assert!((f.pitch.value - 0.25).abs() < 4.0 * f.pitch.std && f.pitch.std < 1e-3);
    }

    #[test]
    fn points_files_parse_and_name_the_bad_field() {
        let p = parse_points("# floor\n0 1 2.5\n\n-1e-3 0.5 3\n", "f.txt").unwrap();
        assert_eq!(
            p,
            vec![Vector3::new(0.0, 1.0, 2.5), Vector3::new(-1e-3, 0.5, 3.0)]
        );
        let e = parse_points("0 1 2\n0 x 2\n", "f.txt").unwrap_err();
        assert_eq!(e.to_string(), "f.txt:2: field y: `x` is not a number");
        assert!(parse_points("1 2\n", "g")
            .unwrap_err()
            .to_string()
            .starts_with("g:1: expected 3 fields"));
    }

    #[test]
    fn fusion_weights_by_inverse_variance() {
        let f = fuse(
            Estimate {
                value: 1.0,
                std: 1.0,
            },
            Estimate {
                value: 2.0,
                std: 2.0,
            },
        );
        assert!((f.value - 1.2).abs() < 1e-12 && (f.std - (0.8f64).sqrt()).abs() < 1e-12);
        assert_eq!(
            fuse(
                Estimate {
                    value: 1.0,
                    std: 0.0
                },
                Estimate {
                    value: 5.0,
                    std: 1.0
                }
            )
            .value,
            1.0
        );
    }

    #[test]
    fn bad_points_are_refused() {
        let mut pts = floor_points(&pose_from_xyz_rpy([0.0, 0.0, 0.9], [0.0, 0.2, 0.0]), 0.0, 0);
        pts[3].x = f64::NAN;
        assert!(matches!(
            floor_from_points(&pts, &FloorConfig::default()),
            Err(AlignError::NonFinite { index: 3, .. })
        ));
        assert!(
            floor_from_points(&pts[4..100], &FloorConfig::default()).is_err(),
            "too few inliers"
        );
    }
}
