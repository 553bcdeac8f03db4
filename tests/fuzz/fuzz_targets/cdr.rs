//! Any bytes as the CDR of every message type.
#![no_main]
use calib_tape::msg::*;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = calib_tape::decode::<Image>(data);
    let _ = calib_tape::decode::<CameraInfo>(data);
    let _ = calib_tape::decode::<LaserScan>(data);
    let _ = calib_tape::decode::<Odometry>(data);
    let _ = calib_tape::decode::<TFMessage>(data);
    let _ = calib_tape::decode::<DriveEvent>(data);
});
