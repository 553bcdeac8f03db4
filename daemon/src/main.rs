//! `calibctl`: the command line of calibd. Offline subcommands run in-process on tapes and
//! files; each lives in `cmd/` and only parses, calls a library and prints.

mod cmd;

use clap::{Parser, Subcommand};

/// calibd's command line: record, inspect and calibrate drive tapes.
#[derive(Parser)]
#[command(name = "calibctl", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Summarize a tape: topics, rates, gaps, frames, metadata, drive events.
    Info(cmd::info::Args),
    /// Import a public log or dataset to a tape.
    Import(cmd::import::Args),
    /// Poses on a tape (ground truth, odometry) as a TUM trajectory.
    Export(cmd::export::Args),
    /// Simulate a calibration drive to a tape, with the truth alongside.
    Simulate(cmd::simulate::Args),
    /// Robot trajectory and map from the laser and odometry of a tape (GMapping-style SLAM).
    Slam2d(cmd::slam2d::Args),
    /// Camera trajectory from color and depth (ORB-SLAM2-style RGB-D SLAM).
    Vslam(cmd::vslam::Args),
    /// Trajectory metrics: ATE, RPE, the thesis's mean distance, reference points.
    Eval(cmd::eval::Args),
    /// Warp a depth image into the color camera (check a calibration by eye).
    Register(cmd::register::Args),
    /// A camera's mount from a robot trajectory and a camera trajectory (TUM files).
    Align(cmd::align::Args),
    /// Every camera's mount from a tape: passes 1 (laser and visual SLAM) and 2 (the aligner).
    Calibrate(cmd::calibrate::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Info(a) => cmd::info::run(a),
        Command::Import(a) => cmd::import::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Slam2d(a) => cmd::slam2d::run(a),
        Command::Vslam(a) => cmd::vslam::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Register(a) => cmd::register::run(a),
        Command::Align(a) => cmd::align::run(a),
        Command::Calibrate(a) => cmd::calibrate::run(a),
    }
}
