//! The drive tape: every sensor of a calibration drive as ROS 2 messages in one MCAP file.
//!
//! A tape is MCAP with the `ros2` profile, `ros2msg` schemas and CDR messages, so Foxglove and
//! ROS 2 tools open it. [`TapeWriter`] writes it chunked and indexed (lz4 by default);
//! [`Tape`] reads it in log-time order through the index, or — when the tape was cut by a power
//! loss — by scanning its records, keeping every message of every complete chunk.
//! `docs/tape.md` lists the topics, frames and metadata.

mod cdr;
mod error;
mod info;
pub mod inspect;
pub mod msg;
mod qos;
mod reader;
mod recover;
pub mod topics;
pub mod trajectory;
mod writer;

pub use error::TapeError;
pub use info::{software_version, DeviceInfo, TapeInfo, GROUND_TRUTH_METADATA, TAPE_METADATA};
pub use msg::RosMessage;
pub use reader::{Messages, RawMessage, Tape, TopicInfo};
pub use writer::{Compression, TapeOptions, TapeWriter};

/// Encodes a message as CDR (with the encapsulation header), as it is stored on a tape.
pub fn encode<M: RosMessage>(msg: &M) -> Result<Vec<u8>, String> {
    cdr::encode(msg)
}

/// Decodes CDR bytes (with the encapsulation header) as a message.
pub fn decode<M: RosMessage>(bytes: &[u8]) -> Result<M, String> {
    cdr::decode(bytes)
}
