//! `calibctl register`: warp one depth image into the color camera, to check a calibration by eye.

use std::path::PathBuf;

use anyhow::{bail, Context};
use calib_register::{load_calibration, load_rgb, overlay, save_rgb, DepthImage, Registration};

/// Register a depth image into the color camera's geometry.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Kinect v2 calibration folder (calib_ir.yaml, calib_color.yaml, calib_pose.yaml,
    /// calib_depth.yaml) or an Xtion calibration .toml.
    #[arg(long)]
    pub calib: PathBuf,
    /// Depth image in the depth camera's geometry: 16-bit PNG or PGM in millimetres.
    #[arg(long)]
    pub depth: PathBuf,
    /// Output size WxH (e.g. 960x540); default the color camera's full resolution.
    #[arg(long, value_parser = parse_size)]
    pub color_size: Option<(u32, u32)>,
    /// Clear background pixels that show through gaps between sparse foreground samples.
    #[arg(long)]
    pub filter_occluded: bool,
    /// Registered depth, 16-bit PNG in millimetres.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Color image to blend the registered depth over; the picture goes to OUT_overlay.png.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WxH"))?;
    let w = w
        .parse()
        .map_err(|_| format!("width `{w}` is not a number"))?;
    let h = h
        .parse()
        .map_err(|_| format!("height `{h}` is not a number"))?;
    Ok((w, h))
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut model = load_calibration(&args.calib)?;
    if let Some((w, h)) = args.color_size {
        model = model.with_color_size(w, h)?;
    }
    let depth = DepthImage::load_png(&args.depth)?;
    let reg = Registration::new(model)?;
    let mut out = reg
        .register(&depth)
        .with_context(|| format!("registering {}", args.depth.display()))?;
    if args.filter_occluded {
        reg.filter_occluded(&mut out, 0.03);
    }
    out.save_png(&args.output)?;
    let filled = out.data.iter().filter(|&&d| d > 0).count();
    println!(
        "{}: {}x{} registered depth, {filled} pixels with depth ({:.1} %)",
        args.output.display(),
        out.width,
        out.height,
        100.0 * filled as f64 / out.data.len() as f64
    );
    if let Some(color) = &args.overlay {
        let color_img = load_rgb(color)?;
        let (cw, ch) = color_img.dimensions();
        if cw * out.height != ch * out.width {
            bail!(
                "{}: {cw}x{ch} does not have the aspect of the registered {}x{}",
                color.display(),
                out.width,
                out.height
            );
        }
        let stem = args
            .output
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let path = args.output.with_file_name(format!("{stem}_overlay.png"));
        save_rgb(&overlay(&color_img, &out, 0.5), &path)?;
        println!("{}: overlay on {}", path.display(), color.display());
    }
    Ok(())
}
