use std::path::PathBuf;

/// Errors of the tape crate. Each names the file and, where there is one, the byte offset and record.
#[derive(Debug, thiserror::Error)]
pub enum TapeError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The MCAP library refused an operation while writing.
    #[error("{path}: writing MCAP: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What the MCAP writer said.
        source: mcap::McapError,
    },
    /// A record of the file is damaged.
    #[error("{path}: corrupt {record} record at byte {offset}: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// Byte offset of the record's opcode.
        offset: u64,
        /// Kind of record (`chunk`, `schema`, `header`, ...).
        record: String,
        /// What is wrong.
        reason: String,
    },
    /// A message's bytes could not be decoded as its type.
    #[error(
        "{path}: message on {topic} at log time {log_time} ns is not a valid {type_name}: {reason}"
    )]
    Decode {
        /// The file.
        path: PathBuf,
        /// Topic of the message.
        topic: String,
        /// Its declared type.
        type_name: String,
        /// Its log time.
        log_time: u64,
        /// What the CDR decoder said.
        reason: String,
    },
    /// A topic holds another type than the one asked for.
    #[error("{path}: topic {topic} holds {found}, not {expected}")]
    WrongType {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The type asked for.
        expected: String,
        /// The type on the tape.
        found: String,
    },
    /// A message could not be encoded.
    #[error("encoding {type_name} for {topic}: {reason}")]
    Encode {
        /// The topic.
        topic: String,
        /// The type.
        type_name: String,
        /// What the CDR encoder said.
        reason: String,
    },
    /// A metadata record holds a value that is not what it should be.
    #[error("{path}: metadata {name}: {reason}")]
    Metadata {
        /// The file.
        path: PathBuf,
        /// The metadata record's name.
        name: String,
        /// What is wrong.
        reason: String,
    },
}
