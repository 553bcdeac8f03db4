//! One module per `calibctl` subcommand.

pub mod align;
pub mod calibrate;
pub mod eval;
pub mod export;
pub mod import;
pub mod info;
pub mod register;
pub mod simulate;
pub mod slam2d;
pub mod vslam;

/// The text of a configuration file given on the command line, with its name for errors;
/// `None` when none was given.
pub fn config_text(path: Option<&std::path::Path>) -> anyhow::Result<Option<(String, String)>> {
    use anyhow::Context;
    let Some(p) = path else { return Ok(None) };
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    Ok(Some((text, p.display().to_string())))
}
