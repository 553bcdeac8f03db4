//! `calibctl vslam`: RGB-D SLAM of one camera; writes keyframes.tum, frames.tum, tracking.json.

use calib_vslam::dataset::SevenScenes;
use calib_vslam::output::write_outputs;
use calib_vslam::sequence::{run as run_sequence, Subsample};
use calib_vslam::{SlamConfig, TrackState};
use std::path::PathBuf;

/// Arguments of `calibctl vslam`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A 7-Scenes-style folder (frame-NNNNNN.color.jpg, .depth.png in mm).
    pub frames: PathBuf,
    /// Output directory.
    #[arg(short, long, default_value = "vslam")]
    pub out: PathBuf,
    /// Configuration (TOML, fields of calib_vslam::SlamConfig; absent keys keep the defaults).
    #[arg(short, long)]
    pub config: Option<PathBuf>,
    /// Use every n-th frame.
    #[arg(long, default_value_t = 1)]
    pub every: usize,
    /// Stop after this many input frames.
    #[arg(long)]
    pub max_frames: Option<usize>,
    /// ORB features per frame (overrides the config).
    #[arg(long)]
    pub features: Option<usize>,
    /// ORB pyramid levels (overrides the config).
    #[arg(long)]
    pub levels: Option<u8>,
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
    let seq = SevenScenes::open(&args.frames)?;
    let t = std::time::Instant::now();
    let sub = Subsample {
        every: args.every,
        max_frames: args.max_frames,
    };
    let slam = run_sequence((0..seq.len).map(|i| seq.frame(i)), cfg, sub)?;
    write_outputs(&slam, &args.out)?;
    let count = |s: TrackState| slam.records().iter().filter(|r| r.state == s).count();
    println!(
        "{} frames in {:.1} s: {} ok, {} relocalized, {} lost, {} uninitialized; {} keyframes, {} map points",
        slam.records().len(),
        t.elapsed().as_secs_f64(),
        count(TrackState::Ok),
        count(TrackState::Relocalized),
        count(TrackState::Lost),
        count(TrackState::Uninitialized),
        slam.map().good_keyframes().count(),
        slam.map().n_good_points()
    );
    println!(
        "wrote {}/keyframes.tum, frames.tum, tracking.json",
        args.out.display()
    );
    Ok(())
}
