//! calib-vslam
