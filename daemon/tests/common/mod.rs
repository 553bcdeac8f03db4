//! Shared by the CLI tests: run the built `calibctl`.

use std::process::Command;

/// Runs `calibctl ARGS`, asserts it succeeded (showing its stderr otherwise) and returns stdout.
pub fn calibctl(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_calibctl"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "calibctl {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}
