//! Loop closing (ORB-SLAM2's LoopClosing, run synchronously after local mapping): detect a
//! revisited place with the bag-of-words database, keep candidates consistent over consecutive
//! keyframes, verify them geometrically (`loop_verify.rs`) and correct the map
//! (`loop_correct.rs`: fuse the duplicated points, optimise the essential graph).

use crate::keyframe::KfId;
use crate::loop_correct;
use crate::loop_verify::verify;
use crate::map::Map;
use crate::output::LoopRecord;
use crate::place::{PlaceConfig, PlaceDatabase};
use std::collections::BTreeSet;

/// Loop-closing options (ORB-SLAM2's values as defaults).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct LoopClosingConfig {
    /// Detect and close loops (default true).
    pub enabled: bool,
    /// Vocabulary and database.
    pub place: PlaceConfig,
    /// Consecutive keyframes a candidate group must recur in, after the first (default 3).
    pub consistency: usize,
    /// No detection within this many keyframes after a closed loop (default 10).
    pub min_keyframes_between: usize,
    /// Descriptor matches needed to try the RANSAC (default 20).
    pub min_matches: usize,
    /// RANSAC draws (default 300).
    pub ransac_iterations: usize,
    /// RANSAC inliers needed (default 20).
    pub min_ransac_inliers: usize,
    /// Inliers of the final refinement needed to accept the loop (default 40).
    pub min_inliers: usize,
    /// Covisibility edges of at least this weight enter the essential graph (default 100).
    pub essential_weight: usize,
    /// Levenberg–Marquardt iterations of the pose-graph optimisation (default 20).
    pub pgo_iterations: usize,
}

impl Default for LoopClosingConfig {
    fn default() -> Self {
        LoopClosingConfig {
            enabled: true,
            place: PlaceConfig::default(),
            consistency: 3,
            min_keyframes_between: 10,
            min_matches: 20,
            ransac_iterations: 300,
            min_ransac_inliers: 20,
            min_inliers: 40,
            essential_weight: 100,
            pgo_iterations: 20,
        }
    }
}

/// The loop closer's state: the database, the consistent candidate groups, the loops so far.
#[derive(Debug, Clone, Default)]
pub struct LoopCloser {
    db: PlaceDatabase,
    groups: Vec<(BTreeSet<KfId>, usize)>,
    last_loop: Option<KfId>,
    /// Loop edges (current, matched) closed so far; they stay in the essential graph.
    pub loop_edges: Vec<(KfId, KfId)>,
}

/// Keyframes covisible with `kf` by at least `weight` points.
pub fn connected(map: &Map, kf: KfId, weight: usize) -> BTreeSet<KfId> {
    map.kfs[kf]
        .covis
        .iter()
        .filter(|(&k, &w)| w >= weight && !map.kfs[k].bad)
        .map(|(&k, _)| k)
        .collect()
}

impl LoopCloser {
    /// Runs loop closing for new keyframe `kf`; returns the loop closed, if any.
    pub fn process(
        &mut self,
        map: &mut Map,
        kf: KfId,
        cfg: &LoopClosingConfig,
    ) -> Option<LoopRecord> {
        if map.kfs[kf].bad || !self.db.add(map, kf, &cfg.place) {
            return None;
        }
        if self
            .last_loop
            .is_some_and(|l| kf < l + cfg.min_keyframes_between)
        {
            return None;
        }
        for cand in self.consistent_candidates(map, kf, cfg) {
            if let Some(v) = verify(map, kf, cand, cfg) {
                let inliers = v.matches.len();
                let old = map.kfs[kf].t_cw;
                let correction = (
                    (v.t_cw.inverse().translation.vector - old.inverse().translation.vector).norm(),
                    v.t_cw.rotation.angle_to(&old.rotation).to_degrees(),
                );
                let frames = (map.kfs[kf].frame.index, map.kfs[cand].frame.index);
                loop_correct::correct(map, kf, &v, &self.loop_edges, cfg);
                self.loop_edges.push((kf, cand));
                self.last_loop = Some(kf);
                self.groups.clear();
                return Some(LoopRecord {
                    keyframe: kf,
                    matched: cand,
                    inliers,
                    frames,
                    correction,
                });
            }
        }
        None
    }

    /// ORB-SLAM2's DetectLoop: candidates scoring at least the lowest score among the
    /// keyframe's connected neighbours, whose group (candidate + its connected keyframes)
    /// shares a keyframe with a group of the previous keyframes for `consistency` keyframes.
    fn consistent_candidates(&mut self, map: &Map, kf: KfId, cfg: &LoopClosingConfig) -> Vec<KfId> {
        let weight = cfg.place.connected_weight;
        let neighbours = connected(map, kf, weight);
        if neighbours.is_empty() {
            return Vec::new();
        }
        let min_score = neighbours
            .iter()
            .map(|&n| self.db.similarity(kf, n))
            .fold(f64::INFINITY, f64::min);
        let mut exclude = neighbours;
        exclude.insert(kf);
        let candidates = self.db.loop_candidates(map, kf, min_score, &exclude);
        let mut next: Vec<(BTreeSet<KfId>, usize)> = Vec::new();
        let mut carried = vec![false; self.groups.len()];
        let mut enough = Vec::new();
        for cand in candidates {
            let mut group = connected(map, cand, weight);
            group.insert(cand);
            let mut consistent = false;
            for (g, (prev, n)) in self.groups.iter().enumerate() {
                if group.is_disjoint(prev) {
                    continue;
                }
                consistent = true;
                if !carried[g] {
                    next.push((group.clone(), n + 1));
                    carried[g] = true;
                }
                if n + 1 >= cfg.consistency && !enough.contains(&cand) {
                    enough.push(cand);
                }
            }
            if !consistent {
                next.push((group, 0));
            }
        }
        self.groups = next;
        enough
    }
}
