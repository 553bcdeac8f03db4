//! `calibctl export TAPE --topic T -o OUT.tum`: poses on a tape (ground truth, odometry) as a
//! TUM trajectory, for `calibctl eval`.

use calib_tape::{trajectory::read_trajectory, Tape};
use std::path::PathBuf;

/// Arguments of `calibctl export`.
#[derive(clap::Args)]
pub struct Args {
    /// The tape.
    tape: PathBuf,
    /// A PoseStamped or Odometry topic, e.g. /ground_truth/base_pose or /odom.
    #[arg(long, default_value = calib_tape::topics::GT_BASE_POSE)]
    topic: String,
    /// The TUM file to write.
    #[arg(short, long)]
    output: PathBuf,
}

/// Runs `calibctl export`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let tape = Tape::open(&a.tape)?;
    let traj = read_trajectory(&tape, &a.topic)?;
    if traj.is_empty() {
        anyhow::bail!("{}: no poses on {}", a.tape.display(), a.topic);
    }
    calib_geom::write_tum(&a.output, &traj)?;
    println!(
        "wrote {} poses of {} to {}",
        traj.len(),
        a.topic,
        a.output.display()
    );
    Ok(())
}
