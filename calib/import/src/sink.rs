//! The tape an importer writes, counting what goes in.

use crate::{ImportError, ImportReport};
use calib_tape::{RosMessage, TapeInfo, TapeOptions, TapeWriter};
use std::path::Path;

/// A tape being written by an importer.
pub(crate) struct Sink {
    writer: TapeWriter,
    pub report: ImportReport,
}

impl Sink {
    /// Creates the tape and writes its `calibd.tape` record for `source` of `kind`.
    pub fn create(
        dst: &Path,
        kind: &str,
        source: &Path,
        devices: Vec<calib_tape::DeviceInfo>,
    ) -> Result<Sink, ImportError> {
        let mut writer = TapeWriter::create(dst, TapeOptions::default())?;
        writer.write_info(&TapeInfo {
            robot: format!("imported from {kind}"),
            devices,
            software_version: calib_tape::software_version(),
            config_toml: format!(
                "[import]\nkind = \"{kind}\"\nsource = \"{}\"\n",
                source.display()
            ),
        })?;
        Ok(Sink {
            writer,
            report: ImportReport::default(),
        })
    }

    /// Writes a message whose capture and receipt times are both `t` seconds.
    pub fn put<M: RosMessage>(&mut self, topic: &str, t: f64, msg: &M) -> Result<(), ImportError> {
        self.writer
            .write(topic, (t.max(0.0) * 1e9).round() as u64, msg)?;
        self.report.count(topic);
        Ok(())
    }

    /// Closes the tape and returns the report.
    pub fn finish(self) -> Result<ImportReport, ImportError> {
        self.writer.finish()?;
        Ok(self.report)
    }
}

/// Opens a file as text lines, gunzipping `*.gz`.
pub(crate) fn read_text(path: &Path) -> Result<String, ImportError> {
    use std::io::Read;
    let io = |source| ImportError::Io {
        path: path.into(),
        source,
    };
    let raw = std::fs::read(path).map_err(io)?;
    let bytes = if raw.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(&raw[..])
            .read_to_end(&mut out)
            .map_err(io)?;
        out
    } else {
        raw
    };
    String::from_utf8(bytes).map_err(|e| ImportError::Parse {
        path: path.into(),
        line: 0,
        reason: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })
}

/// Parses whitespace-separated field `i` of a line as `T`, naming it in the error.
pub(crate) fn field<T: std::str::FromStr>(f: &[&str], i: usize, name: &str) -> Result<T, String> {
    let s = f
        .get(i)
        .ok_or_else(|| format!("field {i} ({name}) is missing"))?;
    s.parse()
        .map_err(|_| format!("field {i} ({name}) = {s:?} is not a number"))
}
