//! `calibctl calibrate`: passes 1 and 2 on a tape — each camera's mount on the robot, with
//! progress bars, a table of the mounts (and their error when the tape carries the truth), and
//! the files in the output directory.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::Context;
use calib_pipeline::{calibrate, CalibrateConfig, Extrinsics, Progress};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Arguments of `calibctl calibrate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The drive tape (MCAP).
    pub tape: PathBuf,
    /// Output directory: extrinsics.json/.yaml/.urdf.xacro, report.json, slam2d/, vslam/<cam>/.
    #[arg(short, long, default_value = "calibration")]
    pub out: PathBuf,
    /// Configuration (TOML, fields of calib_pipeline::CalibrateConfig; absent keys keep the defaults).
    #[arg(short, long)]
    pub config: Option<PathBuf>,
    /// Calibrate only this camera (repeatable; overrides the config's list).
    #[arg(long)]
    pub camera: Vec<String>,
    /// Print the extrinsics JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = match super::config_text(args.config.as_deref())? {
        Some((text, name)) => CalibrateConfig::from_toml(&text, &name)?,
        None => CalibrateConfig::default(),
    };
    if !args.camera.is_empty() {
        cfg.cameras = args.camera.clone();
    }
    let bars = Bars::new(args.json);
    let cal = calibrate(&args.tape, &cfg, &bars)
        .with_context(|| format!("calibrating {}", args.tape.display()))?;
    cal.write(&args.out)?;
    if args.json {
        println!("{}", cal.extrinsics.to_json());
        return Ok(());
    }
    print_table(&cal.extrinsics);
    let t = &cal.report.timings;
    println!(
        "\npass 1 {:.1} s (laser SLAM {:.1} s; visual SLAM {}), pass 2 {}; total {:.1} s",
        t.pass1_s,
        t.slam2d_s,
        seconds(&t.vslam_s),
        seconds(&t.align_s),
        t.total_s
    );
    println!(
        "wrote {0}/extrinsics.json, extrinsics.yaml, extrinsics.urdf.xacro, report.json, slam2d/, vslam/",
        args.out.display()
    );
    Ok(())
}

/// `name 1.2 s, …` of per-camera times.
fn seconds(t: &BTreeMap<String, f64>) -> String {
    t.iter()
        .map(|(k, v)| format!("{k} {v:.1} s"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The mounts with their spreads and verdicts, and the truth error when known.
fn print_table(e: &Extrinsics) {
    let num = |v: Option<f64>, scale: f64, digits: usize| {
        v.map_or("—".to_string(), |v| format!("{:.digits$}", v * scale))
    };
    println!(
        "{:<10} {:>22} {:>22} {:>18} {:>22} {:>9} {:<7} {:<6}",
        "camera", "x y z (cm)", "± (cm)", "r p y (°)", "± (°)", "dt (ms)", "height", "verdict"
    );
    let triple =
        |v: [Option<f64>; 3], scale: f64, digits: usize| v.map(|x| num(x, scale, digits)).join(" ");
    for (name, c) in &e.cameras {
        println!(
            "{:<10} {:>22} {:>22} {:>18} {:>22} {:>9} {:<7} {:<6}",
            name,
            triple(c.xyz_m, 100.0, 2),
            triple(c.stddev.xyz_m, 100.0, 2),
            triple(c.rpy_deg, 1.0, 2),
            triple(c.stddev.rpy_deg, 1.0, 3),
            num(c.time_offset_s, 1000.0, 1),
            format!("{:?}", c.height_source).to_lowercase(),
            calib_pipeline::extrinsics::verdict_name(c.verdict),
        );
        if !c.reason.is_empty() {
            println!("{:<10} {}", "", c.reason);
        }
        if let Some(t) = e.ground_truth_error.as_ref().and_then(|g| g.get(name)) {
            println!(
                "{:<10} {:>22} {:>22} {:>18} {:>22} {:>9}",
                "  − truth",
                triple(t.xyz_m, 100.0, 2),
                "",
                triple(t.rpy_deg, 1.0, 2),
                "",
                num(t.time_offset_s, 1000.0, 1)
            );
        }
    }
}

/// One indicatif bar per task (laser SLAM, each camera's SLAM, floor and alignment).
struct Bars {
    multi: MultiProgress,
    bars: Mutex<BTreeMap<String, ProgressBar>>,
}

impl Bars {
    fn new(hidden: bool) -> Self {
        let multi = MultiProgress::new();
        if hidden {
            multi.set_draw_target(ProgressDrawTarget::hidden());
        }
        Bars {
            multi,
            bars: Mutex::new(BTreeMap::new()),
        }
    }

    fn with(&self, task: &str, f: impl FnOnce(&ProgressBar)) {
        if let Some(b) = self.bars.lock().expect("bars").get(task) {
            f(b);
        }
    }
}

impl Progress for Bars {
    fn start(&self, task: &str, total: u64) {
        let bar = self.multi.add(if total > 0 {
            ProgressBar::new(total)
        } else {
            ProgressBar::new_spinner()
        });
        let template = if total > 0 {
            "{spinner} {prefix:<16} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta} {msg}"
        } else {
            "{spinner} {prefix:<16} {elapsed_precise} {msg}"
        };
        bar.set_style(ProgressStyle::with_template(template).expect("valid progress template"));
        bar.set_prefix(task.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        self.bars
            .lock()
            .expect("bars")
            .insert(task.to_string(), bar);
    }

    fn update(&self, task: &str, done: u64) {
        self.with(task, |b| b.set_position(done));
    }

    fn finish(&self, task: &str, summary: &str) {
        self.with(task, |b| b.finish_with_message(summary.to_string()));
    }
}
