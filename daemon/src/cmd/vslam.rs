//! `calibctl vslam`: RGB-D SLAM of one camera of a tape (or a 7-Scenes-style folder); writes
//! keyframes.tum, frames.tum, tracking.json.

use anyhow::Context;
use calib_vslam::dataset::SevenScenes;
use calib_vslam::output::{write_outputs, Tracking};
use calib_vslam::sequence::{run as run_sequence, Subsample};
use calib_vslam::{run_tape, write_run, SlamConfig, TapeOptions, TrackState};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `calibctl vslam`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A drive tape (MCAP), or a 7-Scenes-style folder (frame-NNNNNN.color.jpg, .depth.png in mm).
    pub input: PathBuf,
    /// The camera of the tape (`/<camera>/color/...`); default: the tape's only camera.
    #[arg(long)]
    pub camera: Option<String>,
    /// Output directory.
    #[arg(short, long, default_value = "vslam")]
    pub out: PathBuf,
    /// Configuration (TOML, fields of calib_vslam::SlamConfig; absent keys keep the defaults).
    #[arg(short, long)]
    pub config: Option<PathBuf>,
    /// Use every n-th frame (default: 2 for tapes, 1 for folders).
    #[arg(long)]
    pub every: Option<usize>,
    /// Minimum motion: skip frames predicted to have moved less than this since the last one
    /// fed (metres; with --min-rotation: skip only when both are below).
    #[arg(long)]
    pub min_translation: Option<f64>,
    /// Minimum motion: rotation threshold, degrees.
    #[arg(long)]
    pub min_rotation: Option<f64>,
    /// Stop after this many input frames.
    #[arg(long)]
    pub max_frames: Option<usize>,
    /// Tapes: color resolution scale (default 0.5 for 1920×1080 Kinect v2 color, else 1).
    #[arg(long)]
    pub color_scale: Option<f64>,
    /// Tapes: largest color–depth stamp difference of a pair, seconds (default 0.04).
    #[arg(long)]
    pub pair_tolerance: Option<f64>,
    /// ORB features per frame (overrides the config).
    #[arg(long)]
    pub features: Option<usize>,
    /// ORB pyramid levels (overrides the config).
    #[arg(long)]
    pub levels: Option<u8>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

impl Args {
    fn subsample(&self, every: usize) -> Subsample {
        Subsample {
            every: self.every.unwrap_or(every),
            max_frames: self.max_frames,
            min_translation: self.min_translation.unwrap_or(0.0),
            min_rotation_deg: self.min_rotation.unwrap_or(0.0),
            ..Subsample::default()
        }
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = match super::config_text(args.config.as_deref())? {
        Some((text, name)) => SlamConfig::from_toml(&text, &name)?,
        None => SlamConfig::default(),
    };
    if let Some(n) = args.features {
        cfg.frame.orb.n_features = n;
    }
    if let Some(l) = args.levels {
        cfg.frame.orb.n_levels = l;
    }
    let t = std::time::Instant::now();
    let tracking = if args.input.is_dir() {
        let seq = SevenScenes::open(&args.input)?;
        let slam = run_sequence((0..seq.len).map(|i| seq.frame(i)), cfg, args.subsample(1))?;
        write_outputs(&slam, &args.out)?;
        Tracking::of(&slam)
    } else {
        let defaults = TapeOptions::default();
        let opts = TapeOptions {
            camera: args.camera.clone().unwrap_or_default(),
            color_scale: args.color_scale,
            subsample: args.subsample(defaults.subsample.every),
            pair_tolerance_s: args.pair_tolerance.unwrap_or(defaults.pair_tolerance_s),
            ..defaults.clone()
        };
        let bar = if args.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(1)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} vslam [{bar:40}] {pos}/{len} frames, eta {eta}",
            )
            .context("progress style")?,
        );
        let run = run_tape(&args.input, &opts, cfg, &mut |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
        .with_context(|| format!("vslam on {}", args.input.display()))?;
        bar.finish_and_clear();
        println!(
            "camera {}: {} color frames read, {} fed ({} without depth); SLAM camera {}x{} fx {:.1}",
            run.camera, run.frames_read, run.frames_fed, run.unpaired, run.width, run.height, run.intrinsics.fx
        );
        write_run(&args.out, &run)?;
        run.tracking
    };
    let count = |s: TrackState| tracking.frames.iter().filter(|r| r.state == s).count();
    println!(
        "{} frames in {:.1} s: {} ok, {} relocalized, {} lost, {} uninitialized; {} keyframes, {} map points",
        tracking.frames.len(),
        t.elapsed().as_secs_f64(),
        count(TrackState::Ok),
        count(TrackState::Relocalized),
        count(TrackState::Lost),
        count(TrackState::Uninitialized),
        tracking.keyframes,
        tracking.map_points
    );
    println!(
        "wrote {}/keyframes.tum, frames.tum, tracking.json",
        args.out.display()
    );
    Ok(())
}
