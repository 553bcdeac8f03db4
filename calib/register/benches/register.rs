//! Per-frame registration time, Kinect v2 sizes (512×424 into 1920×1080): ours on one and two
//! threads, at full and half color resolution, and OpenCV's `rgbd::registerDepth`.
//!
//! Run: `cargo bench -p calib-register --bench register`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use calib_register::{DepthColorModel, DepthImage, Distortion, Registration};
use common::ocv::CvModel;
use common::{kinect_like, render_depth, Scene};

/// CPU time of the calling thread, seconds: unlike wall time it does not count the time other
/// processes on this shared machine hold the core.
fn thread_cpu() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Per-run milliseconds of `f` over `n` runs after 10 warm-up runs: median wall time, and
/// median CPU time of this thread (meaningful for single-threaded runs only).
fn time(n: usize, mut f: impl FnMut()) -> (f64, f64) {
    for _ in 0..10 {
        f();
    }
    let (mut wall, mut cpu): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|_| {
            let (t, c) = (Instant::now(), thread_cpu());
            f();
            (t.elapsed().as_secs_f64() * 1e3, (thread_cpu() - c) * 1e3)
        })
        .unzip();
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[n / 2], cpu[n / 2])
}

fn model() -> (DepthColorModel, &'static str) {
    match calib_testdata::shared("kinect2/001530565347", "bench register") {
        Some(dir) => (
            calib_register::load_kinect2(&dir).unwrap(),
            "Kinect v2 001530565347",
        ),
        None => (kinect_like(), "Kinect v2-like synthetic model"),
    }
}

fn main() {
    let n = 200;
    let (model, name) = model();
    let depth = render_depth(&model, &Scene::standard(), 2.0, 1);
    let valid = depth.data.iter().filter(|&&d| d > 0).count();
    println!(
        "model: {name}; depth 512x424 with {valid} valid pixels (plane + box scene); {n} runs"
    );

    let t = Instant::now();
    let reg = Registration::new(model.clone()).unwrap();
    println!(
        "tables (rays + projection LUT): {:.1} ms once",
        t.elapsed().as_secs_f64() * 1e3
    );

    let mut out = reg.blank_output();
    let (med, cpu) = time(n, || reg.register_into(&depth, &mut out).unwrap());
    println!("ours 1 thread  -> 1920x1080: wall {med:.3} ms, CPU {cpu:.3} ms");
    let ours_1 = cpu;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut targets = calib_register::Targets::default();
    let (med, _) = time(n, || {
        pool.install(|| reg.register_par_into(&depth, &mut out, &mut targets))
            .unwrap()
    });
    println!("ours 2 threads -> 1920x1080: wall {med:.3} ms");

    let half = Registration::new(model.clone().with_color_size(960, 540).unwrap()).unwrap();
    let mut out_half = half.blank_output();
    let (med, cpu) = time(n, || half.register_into(&depth, &mut out_half).unwrap());
    println!("ours 1 thread  ->  960x540 : wall {med:.3} ms, CPU {cpu:.3} ms");

    let mut plain = model.clone();
    plain.color.dist = Distortion::default();
    let plain = Registration::new(plain).unwrap();
    let (med, cpu) = time(n, || plain.register_into(&depth, &mut out).unwrap());
    println!("ours 1 thread, color distortion off (bound for a distortion table): wall {med:.3} ms, CPU {cpu:.3} ms");

    let (med, cpu) = time(n, || {
        let _ = reg.cloud(&depth, &model.depth_to_color).unwrap();
    });
    println!("back-projection to a color-frame cloud: wall {med:.3} ms, CPU {cpu:.3} ms");

    opencv_side(&model, &depth, n, ours_1);
}

fn opencv_side(model: &DepthColorModel, depth: &DepthImage, n: usize, ours_1: f64) {
    let cv = CvModel::new(model);
    let mat = cv.depth_mat(depth);
    let mut out = opencv::core::Mat::default();
    opencv::core::set_num_threads(1).unwrap();
    let (med, cpu) = time(n / 4, || cv.register(&mat, &mut out));
    let ratio = cpu / ours_1;
    println!("OpenCV registerDepth 1 thread -> 1920x1080: wall {med:.3} ms, CPU {cpu:.3} ms; ours 1 thread is {ratio:.1}x faster (CPU)");
    opencv::core::set_num_threads(2).unwrap();
    let (med, _) = time(n / 4, || cv.register(&mat, &mut out));
    println!("OpenCV registerDepth 2 threads -> 1920x1080: wall {med:.3} ms");
}
