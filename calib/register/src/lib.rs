//! calib-register
