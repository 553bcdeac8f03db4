//! calib-metrics against evo (PyPI `evo`) on the TUM RGB-D trajectories in ../shared/data:
//! evo's Python API computes ATE and RPE on the same files, and our numbers must equal its.

use calib_geom::read_tum;
use calib_metrics::{
    ate, mean_distance, rpe, Alignment, AteConfig, DeltaUnit, DistanceConfig, RpeConfig, Stats,
};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// Largest allowed difference from evo: 0.1 mm (and 1e-4 degrees, 1e-4 in scale).
const TOL: f64 = 1e-4;

/// evo's numbers for one pair of files as printed by `tests/evo_reference.py`.
fn evo(reference: &Path, estimate: &Path, align: &str) -> Value {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/evo_reference.py");
    let out = Command::new("python3")
        .arg(script)
        .args([reference.as_os_str(), estimate.as_os_str()])
        .arg(align)
        .output()
        .unwrap_or_else(|e| panic!("cannot run python3 ({e}): install python3 and `pip install evo` (CI installs both)"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{script} failed ({}); is evo installed? `pip install evo` (CI installs it)\n{stderr}",
        out.status
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("evo script printed no JSON ({e}):\n{stderr}"))
}

/// Asserts every statistic equals evo's to `TOL` and the counts are equal.
fn same_stats(ours: &Stats, theirs: &Value, what: &str) {
    assert_eq!(
        ours.count as u64,
        theirs["count"].as_u64().unwrap(),
        "{what}: count"
    );
    let fields = [
        ("rmse", ours.rmse),
        ("mean", ours.mean),
        ("median", ours.median),
        ("std", ours.std),
        ("min", ours.min),
        ("max", ours.max),
    ];
    for (name, v) in fields {
        let e = theirs[name].as_f64().unwrap();
        eprintln!(
            "{what} {name}: ours {v:.9} evo {e:.9} (diff {:.1e})",
            (v - e).abs()
        );
        assert!((v - e).abs() < TOL, "{what} {name}: ours {v} evo {e}");
    }
}

/// With SE(3) and Sim(3) alignment: ATE (translation and rotation), RPE over 1 frame (translation and rotation) and over
/// 0.05 m of path, and the mean distance after interpolation (evo's interpolating association;
/// evo interpolates positions linearly, we on the SE(3) geodesic, which differs by far less than
/// `TOL` between poses 10 ms apart).
fn check_against_evo(reference: &Path, estimate: &Path) {
    let (r, e) = (read_tum(reference).unwrap(), read_tum(estimate).unwrap());
    for (align, name) in [(Alignment::Se3, "se3"), (Alignment::Sim3, "sim3")] {
        let theirs = evo(reference, estimate, name);
        let a = ate(
            &r,
            &e,
            &AteConfig {
                align,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            a.translation.count as u64,
            theirs["pairs"].as_u64().unwrap(),
            "{name}: matched pairs"
        );
        let scale = theirs["scale"].as_f64().unwrap();
        assert!(
            (a.alignment.scaling() - scale).abs() < TOL,
            "{name}: scale ours {} evo {scale}",
            a.alignment.scaling()
        );
        same_stats(&a.translation, &theirs["ate"], &format!("{name} ATE (m)"));
        same_stats(
            &a.rotation_deg,
            &theirs["ate_r_deg"],
            &format!("{name} ATE rotation (deg)"),
        );
        let p = rpe(
            &r,
            &e,
            &RpeConfig {
                align,
                ..Default::default()
            },
        )
        .unwrap();
        same_stats(
            &p.translation,
            &theirs["rpe_t"],
            &format!("{name} RPE translation (m)"),
        );
        same_stats(
            &p.rotation_deg,
            &theirs["rpe_r_deg"],
            &format!("{name} RPE rotation (deg)"),
        );
        let metres = RpeConfig {
            align,
            delta: 0.05,
            delta_unit: DeltaUnit::Metres,
            ..Default::default()
        };
        let p = rpe(&r, &e, &metres).unwrap();
        same_stats(
            &p.translation,
            &theirs["rpe_t_5cm"],
            &format!("{name} RPE translation over 0.05 m (m)"),
        );
        let d = mean_distance(
            &r,
            &e,
            &DistanceConfig {
                align,
                max_diff: 0.1,
            },
        )
        .unwrap();
        same_stats(
            &d.distance,
            &theirs["ate_interpolated"],
            &format!("{name} interpolated distance (m)"),
        );
    }
}

#[test]
fn fr2_desk_orb_equals_evo() {
    let Some(reference) = calib_testdata::shared(
        "trajectories/fr2_desk_groundtruth.txt",
        "fr2_desk_orb_equals_evo",
    ) else {
        return;
    };
    let Some(estimate) =
        calib_testdata::shared("trajectories/fr2_desk_ORB.txt", "fr2_desk_orb_equals_evo")
    else {
        return;
    };
    check_against_evo(&reference, &estimate);
}

#[test]
fn fr1_xyz_rgbdslam_equals_evo() {
    let test = "fr1_xyz_rgbdslam_equals_evo";
    let Some(reference) =
        calib_testdata::shared("trajectories/freiburg1_xyz-groundtruth.txt", test)
    else {
        return;
    };
    let Some(estimate) = calib_testdata::shared("trajectories/freiburg1_xyz-rgbdslam.txt", test)
    else {
        return;
    };
    check_against_evo(&reference, &estimate);
}
