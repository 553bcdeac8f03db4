//! calib-sim
