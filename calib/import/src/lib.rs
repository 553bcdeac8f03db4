//! Importers from public robotics logs and RGB-D datasets to drive tapes, so every calibration
//! pass can be run and measured on real recordings.
//!
//! - [`carmen`]: CARMEN laser + odometry logs (`FLASER`, `ROBOTLASER1`, `ODOM`), plain or gzipped.
//! - [`breezyslam`]: the BreezySLAM Hokuyo URG-04LX + wheel-encoder logs.
//! - [`tum`]: TUM RGB-D folders (`rgb.txt`, `depth.txt`, optional `groundtruth.txt`).
//! - [`sevenscenes`]: Microsoft 7-Scenes sequences (`frame-NNNNNN.*`).

pub mod breezyslam;
pub mod carmen;
mod error;
mod report;
mod rgbd;
pub mod sevenscenes;
mod sink;
pub mod tum;

pub use error::ImportError;
pub use report::ImportReport;
pub use rgbd::Intrinsics;
