//! Any bytes as a tape: open, list, read and decode everything; errors are fine, panics and
//! unbounded allocations are not.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(tape) = calib_tape::Tape::from_bytes(std::path::Path::new("fuzz.mcap"), data.to_vec()) {
        let _ = tape.topics();
        if let Ok(messages) = tape.messages(&[]) {
            for m in messages.flatten() {
                let _ = m.decode::<calib_tape::msg::Image>();
                let _ = m.decode::<calib_tape::msg::LaserScan>();
            }
        }
    }
});
