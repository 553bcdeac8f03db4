//! One module per `calibctl` subcommand.

pub mod align;
pub mod eval;
pub mod export;
pub mod import;
pub mod info;
pub mod register;
pub mod simulate;
pub mod slam2d;
pub mod vslam;
