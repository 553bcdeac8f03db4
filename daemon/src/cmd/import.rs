//! `calibctl import <kind> SRC -o TAPE`: public logs and datasets to tapes.

use anyhow::{bail, Context};
use calib_import::{breezyslam, carmen, sevenscenes, tum, ImportReport, Intrinsics};
use std::path::PathBuf;

/// Source formats.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Kind {
    /// CARMEN laser + odometry logs (FLASER, ROBOTLASER1, ODOM), plain or gzipped.
    Carmen,
    /// BreezySLAM URG-04LX + wheel-encoder logs.
    Breezyslam,
    /// TUM RGB-D folders (rgb.txt, depth.txt, groundtruth.txt).
    Tum,
    /// Microsoft 7-Scenes folders (frame-NNNNNN.*).
    #[value(name = "7scenes")]
    SevenScenes,
}

/// Arguments of `calibctl import`.
#[derive(clap::Args)]
pub struct Args {
    /// The source format.
    kind: Kind,
    /// The source file or folder.
    src: PathBuf,
    /// The tape to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Camera name for RGB-D sources (topic prefix).
    #[arg(long, default_value = "camera")]
    camera: String,
    /// Frame rate of a 7-Scenes sequence (it has no timestamps).
    #[arg(long, default_value_t = 30.0)]
    rate: f64,
    /// TUM intrinsics: a preset (fr1, fr2, fr3) or fx,fy,cx,cy.
    #[arg(long)]
    intrinsics: Option<String>,
    /// CARMEN: treat the laser poses as a corrected reference (default: when the log has NEFF lines).
    #[arg(long)]
    reference: Option<bool>,
}

fn intrinsics(s: &str) -> anyhow::Result<Intrinsics> {
    if let Some(i) = tum::preset(s) {
        return Ok(i);
    }
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--intrinsics {s:?}"))?;
    match v[..] {
        [fx, fy, cx, cy] => Ok(Intrinsics { fx, fy, cx, cy }),
        _ => bail!("--intrinsics wants a preset (fr1, fr2, fr3) or fx,fy,cx,cy; got {s:?}"),
    }
}

/// Runs `calibctl import`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let report: ImportReport = match a.kind {
        Kind::Carmen => {
            let o = carmen::CarmenOptions {
                poses_are_reference: a.reference,
                ..Default::default()
            };
            carmen::import(&a.src, &a.output, &o)?
        }
        Kind::Breezyslam => breezyslam::import(&a.src, &a.output, &Default::default())?,
        Kind::Tum => {
            let i = a
                .intrinsics
                .as_deref()
                .context("TUM folders need --intrinsics (fr1, fr2, fr3 or fx,fy,cx,cy)")?;
            tum::import(&a.src, &a.output, &a.camera, intrinsics(i)?)?
        }
        Kind::SevenScenes => sevenscenes::import(&a.src, &a.output, &a.camera, a.rate)?,
    };
    println!("wrote {}", a.output.display());
    for (topic, n) in &report.messages {
        println!("  {topic:<44} {n:>7}");
    }
    for w in &report.warnings {
        println!("note: {w}");
    }
    Ok(())
}
