//! GMapping's scan matcher: each hit beam scores by the distance from its endpoint to the mean
//! hit of the nearest wall cell within `kernel_size` cells (a wall cell counts only when the
//! cell one step back along the beam is not a wall, so a beam can't match the far side of a
//! wall); the pose is improved by hill climbing with steps halved `iterations` times.

use crate::beams::Beams;
use crate::grid::Grid;
use crate::SlamConfig;
use calib_geom::Pose2;

/// The score (for matching) and the log-likelihood (for weighting) of a scan at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Σ exp(-d²/sigma) over beams that found a wall.
    pub score: f64,
    /// Σ -d²/lsigma over beams, `-0.5/lsigma` for a beam that found none.
    pub log_likelihood: f64,
    /// Number of beams that found a wall.
    pub matched: usize,
}

/// Scan matching against one particle's grid.
pub struct Matcher<'a> {
    cfg: &'a SlamConfig,
    mount: Pose2,
}

impl<'a> Matcher<'a> {
    /// A matcher for a laser at `mount` on the robot.
    pub fn new(cfg: &'a SlamConfig, mount: Pose2) -> Self {
        Self { cfg, mount }
    }

    /// Squared distance of each hit beam to its wall (`None` when it finds none), robot at `pose`.
    #[inline]
    fn for_each_beam(&self, grid: &Grid, pose: &Pose2, beams: &Beams, mut f: impl FnMut(Option<f64>)) {
        let lp = pose.compose(&self.mount);
        let (s, c) = lp.theta.sin_cos();
        let k = self.cfg.kernel_size;
        let th = self.cfg.occ_threshold;
        for (h, fr) in beams.hits.iter().zip(&beams.frees) {
            let (hx, hy) = (lp.x + c * h[0] - s * h[1], lp.y + s * h[0] + c * h[1]);
            let (fx, fy) = (lp.x + c * fr[0] - s * fr[1], lp.y + s * fr[0] + c * fr[1]);
            let ih = grid.to_cell(hx, hy);
            let iff = grid.to_cell(fx, fy);
            let (ox, oy) = (iff.0 - ih.0, iff.1 - ih.1);
            let mut best = f64::INFINITY;
            for dy in -k..=k {
                for dx in -k..=k {
                    let (px, py) = (ih.0 + dx, ih.1 + dy);
                    let Some(cell) = grid.cell(px, py) else { continue };
                    if cell.occupancy() <= th {
                        continue;
                    }
                    if grid.cell(px + ox, py + oy).is_some_and(|fc| fc.occupancy() >= th) {
                        continue;
                    }
                    let (mx, my) = grid.mean(px, py, cell);
                    best = best.min((hx - mx).powi(2) + (hy - my).powi(2));
                }
            }
            f(best.is_finite().then_some(best));
        }
    }

    /// The match score alone (what the hill climber maximises).
    pub fn score(&self, grid: &Grid, pose: &Pose2, beams: &Beams) -> f64 {
        let mut s = 0.0;
        let inv = 1.0 / self.cfg.sigma;
        self.for_each_beam(grid, pose, beams, |d2| {
            if let Some(d2) = d2 {
                s += (-inv * d2).exp();
            }
        });
        s
    }

    /// Score and log-likelihood together.
    pub fn fit(&self, grid: &Grid, pose: &Pose2, beams: &Beams) -> Fit {
        let (inv_s, inv_l) = (1.0 / self.cfg.sigma, 1.0 / self.cfg.lsigma);
        let no_hit = -0.5 * inv_l;
        let mut fit = Fit { score: 0.0, log_likelihood: 0.0, matched: 0 };
        self.for_each_beam(grid, pose, beams, |d2| match d2 {
            Some(d2) => {
                fit.score += (-inv_s * d2).exp();
                fit.log_likelihood -= inv_l * d2;
                fit.matched += 1;
            }
            None => fit.log_likelihood += no_hit,
        });
        fit
    }

    /// Hill climbing from `init`: try ±lstep in x and y and ±astep in heading, move to the best
    /// improvement; when none improves, halve the steps; stop after `iterations` halvings without
    /// improvement. Returns the best pose and its score.
    pub fn optimize(&self, grid: &Grid, init: Pose2, beams: &Beams) -> (Pose2, f64) {
        let mut current = init;
        let mut current_score = self.score(grid, &current, beams);
        let (mut ldelta, mut adelta) = (self.cfg.lstep, self.cfg.astep);
        let mut best_score = f64::NEG_INFINITY;
        let mut refinements = 0;
        loop {
            if best_score >= current_score {
                refinements += 1;
                ldelta *= 0.5;
                adelta *= 0.5;
            }
            best_score = current_score;
            let mut best_local = current;
            for step in [(ldelta, 0.0, 0.0), (-ldelta, 0.0, 0.0), (0.0, ldelta, 0.0), (0.0, -ldelta, 0.0), (0.0, 0.0, adelta), (0.0, 0.0, -adelta)] {
                let p = Pose2::new(current.x + step.0, current.y + step.1, current.theta + step.2);
                let s = self.score(grid, &p, beams);
                if s > current_score {
                    current_score = s;
                    best_local = p;
                }
            }
            current = best_local;
            if !(current_score > best_score || refinements < self.cfg.iterations) {
                break;
            }
        }
        (current, best_score)
    }
}
