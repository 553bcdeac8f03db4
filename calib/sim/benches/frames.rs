//! Per-frame costs of the thesis rig: ray table setup, color and depth rendering, JPEG encoding.
//! `cargo bench -p calib-sim --bench frames`.

use calib_sim::{
    cast_image, encode_jpeg, render_color, render_depth, upsample, Rig, Route, Scenario, World,
};
use std::time::Instant;

fn time<T>(label: &str, reps: usize, mut f: impl FnMut() -> T) -> T {
    let (start, cpu) = (Instant::now(), calib_testdata::cpu_seconds());
    let mut out = f();
    for _ in 1..reps {
        out = f();
    }
    let n = reps as f64;
    println!(
        "{label:<28} {:>8.1} ms wall {:>8.1} ms cpu",
        start.elapsed().as_secs_f64() * 1e3 / n,
        (calib_testdata::cpu_seconds() - cpu) * 1e3 / n
    );
    out
}

fn main() {
    let sc = Scenario::builtin("thesis").expect("thesis");
    let world = World::build(&sc.room, &sc.textures).expect("world");
    let route = Route::build(&sc.route).expect("route");
    let rig = time("rig (ray tables)", 1, || Rig::new(&sc, None, 1));
    for cam in &rig.cameras {
        let name = &cam.cfg.name;
        let pose = route.pose_at(20.0) * cam.base_to_color();
        time(&format!("{name} color cast only"), 20, || {
            cast_image(&world, &pose, &cam.color_rays)
        });
        let rgb = time(&format!("{name} color render"), 20, || {
            render_color(&world, &pose, &cam.color_rays, 2.0, 1, "c", 0)
        });
        let k = cam.device.color;
        let rgb = if cam.color_rays.intr != k {
            time(&format!("{name} color resample"), 5, || {
                upsample(&rgb, &cam.color_rays.intr, &k)
            })
        } else {
            rgb
        };
        time(&format!("{name} color jpeg"), 5, || {
            encode_jpeg(&rgb, &k).expect("jpeg").len()
        });
        let pose = route.pose_at(20.0) * cam.base_to_depth();
        time(&format!("{name} depth render"), 5, || {
            render_depth(&world, &cam.device, &pose, &cam.depth_rays, 1, "d", 0)
        });
    }
}
