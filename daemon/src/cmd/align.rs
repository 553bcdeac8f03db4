//! `calibctl align`: a camera's mount on the robot from the robot trajectory (base_link in
//! map) and the camera trajectory (optical frame), both TUM files; prints the result.

use std::path::PathBuf;

use anyhow::Context;
use calib_align::{align, floor::parse_points, AlignConfig, CameraMount};
use calib_geom::read_tum;

/// Arguments of `calibctl align`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot trajectory, TUM (base_link in the map frame).
    robot: PathBuf,
    /// Camera trajectory, TUM (color optical frame relative to its first keyframe).
    camera: PathBuf,
    /// Aligner configuration, TOML (any subset of fields; the rest keep their defaults).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Hand-measured camera height above base_link, metres (overrides the config's height_m).
    #[arg(long)]
    height: Option<f64>,
    /// Floor points in the optical frame, one `x y z` per line, for height, roll and pitch.
    #[arg(long)]
    floor_points: Option<PathBuf>,
    /// Print the full result as JSON instead of a summary.
    #[arg(long)]
    json: bool,
}

/// Runs `calibctl align`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = match &args.config {
        Some(p) => AlignConfig::from_toml(
            &std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?,
        )
        .with_context(|| format!("{}", p.display()))?,
        None => AlignConfig::default(),
    };
    if let Some(h) = args.height {
        cfg.height_m = h;
    }
    let robot = read_tum(&args.robot)?;
    let camera = read_tum(&args.camera)?;
    let floor = match &args.floor_points {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            Some(parse_points(&text, &p.display().to_string())?)
        }
        None => None,
    };
    let m = align(&robot, &camera, floor.as_deref(), &cfg)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&m)?);
    } else {
        print_summary(&m);
    }
    Ok(())
}

fn print_summary(m: &CameraMount) {
    let show = |v: Option<f64>, unit: &str, digits: usize, none: &str| {
        v.map_or(none.to_string(), |v| format!("{v:.digits$} {unit}"))
    };
    let num = |v, unit, digits| show(v, unit, digits, "refused");
    let sd = |v, unit, digits| show(v, unit, digits, "n/a");
    println!(
        "verdict: {:?}{}",
        m.verdict,
        if m.reason.is_empty() {
            String::new()
        } else {
            format!(" ({})", m.reason)
        }
    );
    for (i, name) in ["x", "y", "z"].iter().enumerate() {
        println!(
            "{name}: {}  ± {}",
            num(m.xyz_m[i], "m", 4),
            sd(m.stddev.xyz_m[i], "m", 4)
        );
    }
    for (i, name) in ["roll", "pitch", "yaw"].iter().enumerate() {
        println!(
            "{name}: {}  ± {}",
            num(m.rpy_deg[i], "°", 3),
            sd(m.stddev.rpy_deg[i], "°", 3)
        );
    }
    println!("height from: {:?}", m.height_source);
    println!("time offset: {}", num(m.time_offset_s, "s", 4));
    println!(
        "scale: {}{}",
        num(m.scale, "", 4),
        if m.scale_flagged { " (flagged)" } else { "" }
    );
    if let Some(t) = &m.thesis {
        println!("thesis path: xyz {:.4?} m, rpy {:.3?}°", t.xyz_m, t.rpy_deg);
    }
}
