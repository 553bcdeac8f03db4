//! GMapping's scan matcher: each hit beam scores by the distance from its endpoint to the mean
//! hit of the nearest wall cell within `kernel_size` cells (a wall cell counts only when the
//! cell one step back along the beam is not a wall, so a beam can't match the far side of a
//! wall); the pose is improved by hill climbing with steps halved `iterations` times.

use crate::beams::Beams;
use crate::grid::{in_tile, tile_index, Cell, Grid, TILE};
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

/// The search settings of [`nearest_wall`].
#[derive(Clone, Copy)]
struct Window {
    /// Half-width in cells.
    k: i32,
    /// Wall threshold on hits/visits.
    th: f64,
    /// Distance to the line through the two nearest means instead of to the nearest.
    point_to_line: bool,
}

/// Squared distance from the endpoint `hit` (in cell `ih`) to the mean of the nearest wall cell
/// within `w.k` cells whose neighbour at `off` (towards the laser) is not a wall; `cell(dx, dy)`
/// reads the cell at `ih + (dx, dy)`.
#[inline(always)]
fn nearest_wall<'g>(
    grid: &Grid,
    w: Window,
    ih: (i32, i32),
    off: (i32, i32),
    hit: (f64, f64),
    cell: impl Fn(i32, i32) -> Option<&'g Cell>,
) -> f64 {
    let Window {
        k,
        th,
        point_to_line,
    } = w;
    // Nearest and second-nearest wall means.
    let (mut d1, mut d2) = (f64::INFINITY, f64::INFINITY);
    let (mut m1, mut m2) = ((0.0, 0.0), (0.0, 0.0));
    for dy in -k..=k {
        for dx in -k..=k {
            let Some(c) = cell(dx, dy) else { continue };
            if !c.is_wall(th) || cell(dx + off.0, dy + off.1).is_some_and(|fc| fc.is_not_free(th)) {
                continue;
            }
            let m = grid.mean(ih.0 + dx, ih.1 + dy, c);
            let d = (hit.0 - m.0).powi(2) + (hit.1 - m.1).powi(2);
            if d < d1 {
                (d2, m2) = (d1, m1);
                (d1, m1) = (d, m);
            } else if d < d2 {
                (d2, m2) = (d, m);
            }
        }
    }
    if point_to_line && d2.is_finite() {
        // Distance to the wall line through the two nearest means, when they are a cell apart.
        let (ux, uy) = (m2.0 - m1.0, m2.1 - m1.1);
        let len2 = ux * ux + uy * uy;
        if len2 > 0.25 * grid.delta() * grid.delta() {
            let (px, py) = (hit.0 - m1.0, hit.1 - m1.1);
            let cross = ux * py - uy * px;
            return d1.min(cross * cross / len2);
        }
    }
    d1
}

impl<'a> Matcher<'a> {
    /// A matcher for a laser at `mount` on the robot.
    pub fn new(cfg: &'a SlamConfig, mount: Pose2) -> Self {
        Self { cfg, mount }
    }

    /// Squared distance of each hit beam to its wall (`None` when it finds none), robot at `pose`.
    #[inline]
    fn for_each_beam(
        &self,
        grid: &Grid,
        pose: &Pose2,
        beams: &Beams,
        mut f: impl FnMut(Option<f64>),
    ) {
        let lp = pose.compose(&self.mount);
        let (s, c) = lp.theta.sin_cos();
        let k = self.cfg.kernel_size;
        let window = Window {
            k,
            th: self.cfg.occ_threshold,
            point_to_line: self.cfg.point_to_line,
        };
        for (h, fr) in beams.hits.iter().zip(&beams.frees) {
            let (hx, hy) = (lp.x + c * h[0] - s * h[1], lp.y + s * h[0] + c * h[1]);
            let (fx, fy) = (lp.x + c * fr[0] - s * fr[1], lp.y + s * fr[0] + c * fr[1]);
            let ih = grid.to_cell(hx, hy);
            let iff = grid.to_cell(fx, fy);
            let off = (iff.0 - ih.0, iff.1 - ih.1);
            let (lx, ly) = in_tile(ih.0, ih.1);
            let margin = k + 1;
            let best = if lx >= margin && ly >= margin && lx < TILE - margin && ly < TILE - margin {
                // The whole window and its free-side cells lie in one tile: index it directly.
                match grid.tile_of(ih.0, ih.1) {
                    Some(tile) => {
                        let base = tile_index(ih.0, ih.1) as i32;
                        nearest_wall(grid, window, ih, off, (hx, hy), |dx, dy| {
                            Some(&tile[(base + dy * TILE + dx) as usize])
                        })
                    }
                    None => f64::INFINITY,
                }
            } else {
                nearest_wall(grid, window, ih, off, (hx, hy), |dx, dy| {
                    grid.cell(ih.0 + dx, ih.1 + dy)
                })
            };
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
        let mut fit = Fit {
            score: 0.0,
            log_likelihood: 0.0,
            matched: 0,
        };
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
        // The move that undoes the last accepted one can't improve (moves are accepted only on
        // strict improvement), so it is skipped until the steps change.
        let mut undo: Option<usize> = None;
        loop {
            if best_score >= current_score {
                refinements += 1;
                ldelta *= 0.5;
                adelta *= 0.5;
                undo = None;
            }
            best_score = current_score;
            let mut best_local = None;
            let moves = [
                (ldelta, 0.0, 0.0),
                (-ldelta, 0.0, 0.0),
                (0.0, ldelta, 0.0),
                (0.0, -ldelta, 0.0),
                (0.0, 0.0, adelta),
                (0.0, 0.0, -adelta),
            ];
            for (m, step) in moves.iter().enumerate() {
                if undo == Some(m) {
                    continue;
                }
                let p = Pose2::new(
                    current.x + step.0,
                    current.y + step.1,
                    current.theta + step.2,
                );
                let s = self.score(grid, &p, beams);
                if s > current_score {
                    current_score = s;
                    best_local = Some((m, p));
                }
            }
            if let Some((m, p)) = best_local {
                current = p;
                undo = Some(m ^ 1);
            }
            if !(current_score > best_score || refinements < self.cfg.iterations) {
                break;
            }
        }
        (current, best_score)
    }
}
