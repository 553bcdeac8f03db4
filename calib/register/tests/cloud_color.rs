//! Back-projection to point clouds and the color lookup per depth pixel, on the analytic scene.

mod common;

use calib_register::{ColorizeConfig, Registration};
use common::{kinect_like, render_depth, Scene};
use image::{Rgb, RgbImage};
use nalgebra::{Point3, Vector3};

#[test]
fn cloud_points_lie_on_the_scene_in_any_frame() {
    let model = kinect_like().with_depth_shift(-20.0).unwrap();
    let scene = Scene::standard();
    let depth = render_depth(&model, &scene, 0.0, 0);
    let reg = Registration::new(model.clone()).unwrap();
    let in_depth = reg.cloud(&depth, &calib_geom::Pose3::identity()).unwrap();
    assert_eq!(
        in_depth.points.len(),
        depth.data.iter().filter(|&&d| d > 0).count()
    );
    let mut worst: f64 = 0.0;
    for p in &in_depth.points {
        let p = Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let t = scene.cast(&Vector3::zeros(), &(p / p.z)).unwrap();
        worst = worst.max((t - p.z).abs());
    }
    // Depth was rounded to whole millimetres.
    assert!(worst < 0.0006, "worst {worst} m");
    let in_color = reg.cloud(&depth, &model.depth_to_color).unwrap();
    assert_eq!(in_color.pixels, in_depth.pixels);
    for (a, b) in in_depth.points.iter().zip(&in_color.points) {
        let want = model.depth_to_color * Point3::new(a[0] as f64, a[1] as f64, a[2] as f64);
        assert!((want - Point3::new(b[0] as f64, b[1] as f64, b[2] as f64)).norm() < 1e-5);
    }
}

#[test]
fn colors_come_from_the_projected_pixel_and_occluded_points_get_none() {
    let model = kinect_like();
    let scene = Scene::standard();
    let depth = render_depth(&model, &scene, 0.0, 0);
    let reg = Registration::new(model.clone()).unwrap();
    // A color image that encodes its own pixel coordinates.
    let color = RgbImage::from_fn(1920, 1080, |u, v| {
        Rgb([
            (u % 256) as u8,
            (v % 256) as u8,
            (u / 256 * 16 + v / 256) as u8,
        ])
    });
    let colored = reg
        .colorize(&depth, &color, &ColorizeConfig::default())
        .unwrap();
    let color_origin = model.depth_to_color.inverse().translation.vector;
    let (mut visible, mut visible_ok, mut hidden, mut hidden_ok) = (0, 0, 0, 0);
    for (i, &mm) in depth.data.iter().enumerate() {
        let Some((idx, _)) = reg.map_pixel(i, mm) else {
            assert!(!colored.valid[i]);
            continue;
        };
        if colored.valid[i] {
            let [r, g, b] = colored.rgb[i];
            let (u, v) = (
                r as u32 + (b as u32 / 16) * 256,
                g as u32 + (b as u32 % 16) * 256,
            );
            assert_eq!(v * 1920 + u, idx, "depth pixel {i}");
        }
        // Ground truth: does the color camera see this surface point?
        let ray = model
            .depth
            .pixel_ray((i % 512) as f64, (i / 512) as f64)
            .unwrap();
        let p = ray * scene.cast(&Vector3::zeros(), &ray).unwrap();
        let to_p = p - color_origin;
        let seen = scene
            .cast(&color_origin, &to_p)
            .is_some_and(|t| t > 1.0 - 0.01 / to_p.norm());
        if seen {
            visible += 1;
            visible_ok += colored.valid[i] as usize;
        } else {
            hidden += 1;
            hidden_ok += !colored.valid[i] as usize;
        }
    }
    let (vis, hid) = (
        visible_ok as f64 / visible as f64,
        hidden_ok as f64 / hidden as f64,
    );
    eprintln!("visible {visible} ({vis:.4} colored), hidden {hidden} ({hid:.4} rejected)");
    assert!(
        hidden > 1000,
        "the box hides part of the wall from the color camera"
    );
    assert!(vis > 0.99 && hid > 0.99, "visible {vis}, hidden {hid}");
}

#[test]
fn colorize_rejects_a_color_image_of_the_wrong_size() {
    let reg = Registration::new(kinect_like()).unwrap();
    let depth = calib_register::DepthImage::zeros(512, 424);
    let e = reg
        .colorize(&depth, &RgbImage::new(640, 480), &ColorizeConfig::default())
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "color image vs color camera model: size 640x480 does not match the expected 1920x1080"
    );
}
