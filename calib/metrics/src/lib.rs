//! calib-metrics
