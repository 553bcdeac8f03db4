//! A particle: its pose, weights, map, and its path as a node of the shared trajectory tree.

use crate::grid::Grid;
use calib_geom::Pose2;
use std::sync::Arc;

/// One filter update of one particle's path; parents are shared by the descendants of a resampled particle.
#[derive(Debug)]
pub struct Node {
    /// The particle's pose after the update.
    pub pose: Pose2,
    /// Index of the scan of that update.
    pub scan: usize,
    parent: Option<Arc<Node>>,
}

impl Drop for Node {
    // Unlinks long chains iteratively so dropping a path never recurses thousands of levels deep.
    fn drop(&mut self) {
        let mut next = self.parent.take();
        while let Some(n) = next {
            match Arc::try_unwrap(n) {
                Ok(mut node) => next = node.parent.take(),
                Err(_) => break,
            }
        }
    }
}

/// One hypothesis of the robot's path and the map built along it.
#[derive(Debug, Clone)]
pub struct Particle {
    /// Current pose of `base_link` in the map.
    pub pose: Pose2,
    /// Log-weight since the last resampling.
    pub log_weight: f64,
    /// Log-weight summed over the whole path (picks the best particle, as GMapping does).
    pub log_weight_sum: f64,
    /// The particle's map.
    pub grid: Grid,
    /// The newest node of its path.
    pub node: Option<Arc<Node>>,
}

impl Particle {
    /// A particle at `pose` with an empty map.
    pub fn new(pose: Pose2, delta: f64) -> Self {
        Self {
            pose,
            log_weight: 0.0,
            log_weight_sum: 0.0,
            grid: Grid::new(delta),
            node: None,
        }
    }

    /// Appends the current pose as the path node of scan `scan`.
    pub fn push_node(&mut self, scan: usize) {
        let parent = self.node.take();
        self.node = Some(Arc::new(Node {
            pose: self.pose,
            scan,
            parent,
        }));
    }

    /// The path as `(scan index, pose)`, oldest first.
    pub fn path(&self) -> Vec<(usize, Pose2)> {
        let mut out = Vec::new();
        let mut n = self.node.as_deref();
        while let Some(node) = n {
            out.push((node.scan, node.pose));
            n = node.parent.as_deref();
        }
        out.reverse();
        out
    }
}
