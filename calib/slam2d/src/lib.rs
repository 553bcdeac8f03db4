//! calib-slam2d
