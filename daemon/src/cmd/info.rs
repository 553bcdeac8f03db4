//! `calibctl info TAPE [--json]`: what a tape holds.

use anyhow::Context;
use calib_tape::inspect::{inspect, TapeReport};
use calib_tape::Tape;
use std::path::PathBuf;

/// Arguments of `calibctl info`.
#[derive(clap::Args)]
pub struct Args {
    /// The tape (MCAP).
    tape: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `calibctl info`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let tape = Tape::open(&args.tape)?;
    let report = inspect(&tape).with_context(|| format!("reading {}", args.tape.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", render(&args.tape, &report));
    }
    Ok(())
}

fn render(path: &std::path::Path, r: &TapeReport) -> String {
    let mut s = format!(
        "tape     {}\nprofile  {}   {}\n",
        path.display(),
        r.profile,
        if r.indexed {
            "indexed"
        } else {
            "no summary: records scanned"
        }
    );
    if let Some(t) = &r.truncated {
        s += &format!("CUT      {t}; every complete chunk before it was read\n");
    }
    if let Some(i) = &r.info {
        s += &format!("robot    {}\nsoftware {}\n", i.robot, i.software_version);
        for d in &i.devices {
            s += &format!(
                "device   {} ({}) serial {}\n",
                d.name,
                d.model,
                if d.serial.is_empty() { "-" } else { &d.serial }
            );
        }
    }
    for name in r.metadata.keys() {
        s += &format!("metadata {name}\n");
    }
    s += &format!(
        "\n{:<42} {:<44} {:>7} {:>8} {:>14} {:>14} {:>5}  frames\n",
        "topic", "type", "count", "rate Hz", "first s", "last s", "gaps"
    );
    for t in &r.topics {
        s += &format!(
            "{:<42} {:<44} {:>7} {:>8.2} {:>14.3} {:>14.3} {:>5}  {}{}\n",
            t.topic,
            t.type_name,
            t.count,
            t.rate_hz,
            t.first_s,
            t.last_s,
            t.gap_count,
            t.frame_ids.join(","),
            if t.header_stamps { "" } else { " (log times)" }
        );
        for g in &t.gaps {
            s += &format!(
                "{:<42}   gap of {:.3} s after {:.3} s\n",
                "", g.length_s, g.after_s
            );
        }
        if t.gap_count > t.gaps.len() {
            s += &format!("{:<42}   … {} gaps in all\n", "", t.gap_count);
        }
        if t.out_of_order > 0 {
            s += &format!("{:<42}   {} stamps out of order\n", "", t.out_of_order);
        }
    }
    if !r.events.is_empty() {
        s += "\ndrive events\n";
        for e in &r.events {
            s += &format!(
                "  {:>10.3} s  {:<16} {} {}\n",
                e.t,
                e.kind,
                e.name,
                if e.name.is_empty() {
                    String::new()
                } else {
                    format!("at ({:.3}, {:.3})", e.xy[0], e.xy[1])
                }
            );
        }
    }
    s
}
