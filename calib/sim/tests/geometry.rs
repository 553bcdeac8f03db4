//! Sensor sanity against the modelled geometry: depth pixels back-projected with the true poses
//! land on the room's surfaces within the device noise; laser ranges match the room.

use calib_sim::{
    beam_count, render_depth, scan, time_increment, CameraRig, DeviceModel, Intrinsics, Rig, Route,
    Scenario, Segment, World,
};
use calib_tape::msg::Header;
use nalgebra::{Isometry3, Translation3, Vector3};

fn thesis() -> (Scenario, World, Route) {
    let mut sc = Scenario::builtin("thesis").unwrap();
    sc.textures.featureless = true;
    let world = World::build(&sc.room, &sc.textures).unwrap();
    let route = Route::build(&sc.route).unwrap();
    (sc, world, route)
}

/// Depth frame number `k` of `cam` at true time `t`, with the depth optical frame's true pose.
fn depth_frame(
    world: &World,
    route: &Route,
    cam: &CameraRig,
    t: f64,
    k: usize,
) -> (Isometry3<f64>, Vec<u16>) {
    let pose = route.pose_at(t) * cam.base_to_depth();
    let mm = render_depth(
        world,
        &cam.device,
        &pose,
        &cam.depth_rays,
        3,
        "test.depth",
        k as u64,
    );
    (pose, mm)
}

/// Fraction of valid depth pixels whose back-projection lies within the device's noise of a
/// surface, the fraction of valid pixels, and the median distance.
fn depth_fit(
    world: &World,
    intr: &Intrinsics,
    depth_std: impl Fn(f64) -> f64,
    mm: &[u16],
    pose: &Isometry3<f64>,
) -> (f64, f64, f64) {
    let mut dists = Vec::new();
    let mut within = 0usize;
    for (i, &d) in mm.iter().enumerate() {
        if d == 0 {
            continue;
        }
        let (u, v) = (
            (i % intr.width as usize) as f64,
            (i / intr.width as usize) as f64,
        );
        let z = d as f64 / 1000.0;
        let p = pose
            .transform_point(&(intr.pixel_ray(u, v).unwrap() * z).into())
            .coords;
        let dist = world.distance_to_surface(&p);
        // 4 σ at the worst incidence the model allows (σ grows as 1/√cos down to cos 0.3), plus rounding to mm.
        if dist < 4.0 * depth_std(z) / 0.3f64.sqrt() + 0.0005 {
            within += 1;
        }
        dists.push(dist);
    }
    let n = dists.len();
    dists.sort_by(f64::total_cmp);
    (
        within as f64 / n as f64,
        n as f64 / mm.len() as f64,
        dists[n / 2],
    )
}

#[test]
fn depth_pixels_land_on_the_modelled_surfaces_within_the_noise() {
    let (sc, world, route) = thesis();
    let rig = Rig::new(&sc, Some(0.25), 3);
    for cam in &rig.cameras {
        for (k, t) in [4.0, 17.0, 29.0, 44.0].into_iter().enumerate() {
            let (pose, mm) = depth_frame(&world, &route, cam, t, k);
            let std = |z: f64| cam.device.depth_std(z);
            let (fit, valid, median) = depth_fit(&world, &cam.device.depth, std, &mm, &pose);
            // Kinect v2 flying pixels at depth edges are the only allowed outliers.
            let min_fit = if cam.device.model == DeviceModel::Kinect2 {
                0.97
            } else {
                0.995
            };
            assert!(
                fit > min_fit,
                "{} t={t}: {fit} of {valid} valid pixels fit",
                cam.cfg.name
            );
            assert!(valid > 0.5, "{} t={t}: only {valid} valid", cam.cfg.name);
            assert!(
                median < 2.0 * cam.device.depth_std(2.0),
                "{} t={t}: median {median}",
                cam.cfg.name
            );
            // A pose 6 cm off on every axis does not fit: the check can tell.
            let off = Translation3::new(0.06, 0.06, 0.06) * pose;
            let (fit_off, _, _) = depth_fit(&world, &cam.device.depth, std, &mm, &off);
            assert!(
                fit_off < 0.6,
                "{} t={t}: shifted pose still fits {fit_off}",
                cam.cfg.name
            );
        }
    }
}

#[test]
fn kinect_flying_pixels_sit_between_foreground_and_background() {
    let (sc, world, route) = thesis();
    let rig = Rig::new(&sc, Some(0.25), 3);
    let cam = rig
        .cameras
        .iter()
        .find(|c| c.device.model == DeviceModel::Kinect2)
        .unwrap();
    let mut flying = 0;
    for (k, t) in [4.0, 17.0, 29.0, 44.0, 60.0, 90.0].into_iter().enumerate() {
        let (pose, mm) = depth_frame(&world, &route, cam, t, k);
        let clean = calib_sim::cast_image(&world, &pose, &cam.depth_rays);
        let w = cam.device.depth.width as usize;
        for (i, &d) in mm.iter().enumerate() {
            let (Some(h), true) = (clean[i], d > 0) else {
                continue;
            };
            let err = (d as f64 / 1000.0 - h.t).abs();
            if err > 0.05 {
                // Off by more than the noise allows: must be next to a depth jump it lies within.
                let nb = [i.wrapping_sub(1), i + 1, i.wrapping_sub(w), i + w];
                let z = d as f64 / 1000.0;
                // The mixed depth then gets the ToF noise: allow 4 σ (worst incidence) beyond either surface.
                let tol = 4.0 * cam.device.depth_std(z) / 0.3f64.sqrt();
                let inside = nb
                    .iter()
                    .filter_map(|&j| clean.get(j).copied().flatten())
                    .any(|n| z > h.t.min(n.t) - tol && z < h.t.max(n.t) + tol);
                assert!(
                    inside,
                    "pixel {i} at {d} mm, surface {} m: not between two surfaces",
                    h.t
                );
                flying += 1;
            }
        }
    }
    assert!(
        flying > 20,
        "only {flying} flying pixels over six frames with boxes and tables in view"
    );
}

#[test]
fn laser_ranges_match_the_room() {
    let (mut sc, world, _) = thesis();
    let cfg = sc.laser.clone().unwrap();
    let mount_x = cfg.mount.xyz[0];
    // Standing still at (2, 2.5) facing +x: walls at known distances.
    sc.route.start = [2.0, 2.5, 0.0];
    sc.route.segments = vec![Segment::Pause { seconds: 1.0 }];
    sc.route.laps = 1;
    let still = Route::build(&sc.route).unwrap();
    let s = scan(&world, &cfg, &still, 0.5, 0, 9, Header::default());
    assert_eq!(s.ranges.len(), beam_count(&cfg));
    let beam = |deg: f64| {
        s.ranges[((deg - cfg.angle_min_deg) / cfg.increment_deg).round() as usize] as f64
    };
    let tol = 4.0 * cfg.range_std;
    assert!(
        (beam(0.0) - (6.0 - 2.0 - mount_x)).abs() < tol,
        "ahead {}",
        beam(0.0)
    );
    assert!((beam(90.0) - 2.5).abs() < tol, "left {}", beam(90.0));
    assert!((beam(-90.0) - 2.5).abs() < tol, "right {}", beam(-90.0));

    // Driving: every return lies on a surface, measured from where the laser was at its beam's instant.
    let (sc, world, route) = thesis();
    let cfg = sc.laser.clone().unwrap();
    let (mut fit, mut valid, mut nan) = (0usize, 0usize, 0usize);
    for (k, t) in [10.0, 20.0, 33.0, 47.0, 58.0].into_iter().enumerate() {
        let s = scan(&world, &cfg, &route, t, k as u64, 9, Header::default());
        for (i, r) in s.ranges.iter().enumerate() {
            if r.is_nan() {
                nan += 1;
                continue;
            }
            let a = (cfg.angle_min_deg + i as f64 * cfg.increment_deg).to_radians();
            let laser = route.pose_at(t + i as f64 * time_increment(&cfg)) * cfg.mount.pose();
            let p = laser
                .transform_point(&(Vector3::new(a.cos(), a.sin(), 0.0) * *r as f64).into())
                .coords;
            valid += 1;
            if world.distance_to_surface(&p) < 4.0 * cfg.range_std {
                fit += 1;
            }
        }
    }
    assert!(
        fit as f64 > 0.999 * valid as f64,
        "{fit} of {valid} returns on a surface"
    );
    let n = (valid + nan) as f64;
    let expected = cfg.dropout * n;
    assert!(
        (nan as f64 - expected).abs() < 4.0 * expected.sqrt() + 1.0,
        "{nan} dropouts, expected {expected}"
    );
}
