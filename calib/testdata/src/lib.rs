//! Locates the shared recordings (`../shared/data` beside the project) for tests and benchmarks.
//!
//! When a file is absent the test is reported as skipped: a `SKIPPED:` line with the reason goes
//! to stderr and to `target/skipped-tests.txt` (which `tests/run` prints at the end), and the test
//! returns early. With `CALIBD_REQUIRE_DATA=1` (CI sets it) an absent file fails the test instead.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The shared data folder: `$CALIBD_SHARED_DATA`, or `../shared/data` from the workspace root.
pub fn data_root() -> PathBuf {
    if let Ok(p) = std::env::var("CALIBD_SHARED_DATA") {
        return PathBuf::from(p);
    }
    workspace_root().join("../shared/data")
}

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The path of `rel` under the shared data folder, or `None` after reporting the skip.
///
/// Use as `let Some(p) = calib_testdata::shared("laser/mit-csail.clf", "mit_csail_map") else { return };`
pub fn shared(rel: &str, test: &str) -> Option<PathBuf> {
    let p = data_root().join(rel);
    if p.exists() {
        return Some(p);
    }
    let reason = format!("SKIPPED: {test}: shared data {} is absent", p.display());
    if std::env::var("CALIBD_REQUIRE_DATA").is_ok_and(|v| v == "1") {
        panic!("{reason} (CALIBD_REQUIRE_DATA=1)");
    }
    eprintln!("{reason}");
    let log = workspace_root().join("target/skipped-tests.txt");
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
    {
        let _ = writeln!(f, "{reason}");
    }
    None
}

/// A fresh scratch directory under the target folder for one test.
pub fn scratch(test: &str) -> PathBuf {
    let d = workspace_root().join("target/test-scratch").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// User + system CPU seconds this process has used so far, for benchmarks (Linux
/// `/proc/self/stat`, 100 ticks a second; 0 where unavailable).
pub fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // After the command name: state, ppid, …; utime and stime are the 12th and 13th fields.
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map_or("", |s| s.1)
        .split_whitespace()
        .collect();
    let tick = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (tick(11) + tick(12)) / 100.0
}
