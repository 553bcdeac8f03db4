//! Any text as a CARMEN log, imported to a scratch tape.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir();
    let src = dir.join(format!("calibd-fuzz-{}.log", std::process::id()));
    let dst = src.with_extension("mcap");
    if std::fs::write(&src, data).is_ok() {
        let _ = calib_import::carmen::import(&src, &dst, &Default::default());
    }
});
