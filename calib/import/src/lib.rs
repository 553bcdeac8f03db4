//! calib-import
