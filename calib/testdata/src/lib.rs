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
