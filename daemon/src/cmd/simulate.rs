//! `calibctl simulate [SCENARIO.toml | --scenario NAME] --seed N -o TAPE`: a simulated drive
//! tape with the truth alongside (calib-sim).

use anyhow::{bail, Context};
use calib_sim::{simulate, Scenario, SimOptions, BUILTIN_NAMES};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `calibctl simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML); see calib/sim/scenarios/ for the built-ins.
    scenario_file: Option<PathBuf>,
    /// A built-in scenario instead of a file: thesis, straight, spin, featureless, floor_only, short.
    #[arg(long, conflicts_with = "scenario_file")]
    scenario: Option<String>,
    /// Seed of every random draw (same scenario and seed: the same tape, byte for byte).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The tape to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Cut the drive after this many seconds.
    #[arg(long)]
    duration: Option<f64>,
    /// Scale of every camera's color resolution, (0, 1].
    #[arg(long)]
    color_scale: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `calibctl simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = match (&args.scenario_file, &args.scenario) {
        (Some(p), _) => Scenario::load(p)?,
        (None, Some(name)) => Scenario::builtin(name)?,
        (None, None) => bail!(
            "give a scenario file or --scenario NAME (built-ins: {})",
            BUILTIN_NAMES.join(", ")
        ),
    };
    let opts = SimOptions {
        seed: args.seed,
        duration: args.duration,
        color_scale: args.color_scale,
        ..SimOptions::default()
    };
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {elapsed_precise} eta {eta}")
            .context("progress style")?,
    );
    bar.set_message(format!("simulating {}", scenario.name));
    let summary = simulate(&scenario, &opts, &args.output, &mut |p| {
        bar.set_position((1000.0 * p.done / p.total.max(1e-9)) as u64);
    })
    .with_context(|| format!("simulating {} to {}", scenario.name, args.output.display()))?;
    bar.finish_and_clear();
    println!(
        "{}: {:.1} s drive, {:.1} MB, seed {}",
        args.output.display(),
        summary.duration,
        summary.bytes as f64 / 1e6,
        args.seed
    );
    for (topic, n) in &summary.messages {
        println!("  {topic:<40} {n:>7}");
    }
    Ok(())
}
