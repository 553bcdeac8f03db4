//! calib-align
