//! The occupancy grid of one particle: GMapping's cells (hit and visit counts with the mean hit
//! position) in square tiles shared copy-on-write between particles through `Arc`.
//!
//! Cell `(ix, iy)` covers `[ix·δ, (ix+1)·δ) × [iy·δ, (iy+1)·δ)` in the map frame. Tiles are
//! created on first write; a tile shared by several particles is copied by the first one that
//! writes to it (`Arc::make_mut`), so a resampled population shares all but what it changed since.

use crate::beams::Beams;
use calib_geom::Pose2;
use std::sync::Arc;

/// Tiles are `TILE × TILE` cells (32 × 32; 16 × 16 was tried, see docs/slam2d.md).
pub const TILE_SHIFT: i32 = 5;
/// Tile side in cells.
pub const TILE: i32 = 1 << TILE_SHIFT;
const TILE_MASK: i32 = TILE - 1;

/// One cell: how often beams ended in it (`hits`) or crossed it (`visits` counts both), and the
/// running mean of the hit positions relative to the cell centre (precise anywhere in the map).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Cell {
    /// Beams that ended here.
    pub hits: u32,
    /// Beams that ended here or passed through.
    pub visits: u32,
    /// Mean hit x offset from the cell centre, metres.
    pub mx: f32,
    /// Mean hit y offset from the cell centre, metres.
    pub my: f32,
}

impl Cell {
    /// True when `hits / visits > th` (a wall for the matcher).
    #[inline]
    pub fn is_wall(&self, th: f64) -> bool {
        self.hits as f64 > th * self.visits as f64
    }

    /// True when seen and `hits / visits ≥ th`.
    #[inline]
    pub fn is_not_free(&self, th: f64) -> bool {
        self.visits > 0 && self.hits as f64 >= th * self.visits as f64
    }

    /// Occupancy `hits / visits`, or -1 for a cell never seen.
    #[inline]
    pub fn occupancy(&self) -> f64 {
        if self.visits == 0 {
            -1.0
        } else {
            self.hits as f64 / self.visits as f64
        }
    }
}

/// A square block of cells, row-major.
pub type Tile = [Cell; (TILE * TILE) as usize];

/// Index of cell `(ix, iy)` inside its tile.
#[inline]
pub fn tile_index(ix: i32, iy: i32) -> usize {
    ((iy & TILE_MASK) * TILE + (ix & TILE_MASK)) as usize
}

/// Position `(lx, ly)` of cell `(ix, iy)` inside its tile.
#[inline]
pub fn in_tile(ix: i32, iy: i32) -> (i32, i32) {
    (ix & TILE_MASK, iy & TILE_MASK)
}

/// `floor` as i32 without a libm call (valid for |v| < 2³¹).
#[inline]
pub fn fast_floor(v: f64) -> i32 {
    let i = v as i32;
    if (i as f64) > v {
        i - 1
    } else {
        i
    }
}

const EMPTY: Cell = Cell {
    hits: 0,
    visits: 0,
    mx: 0.0,
    my: 0.0,
};

/// A growing tiled grid with copy-on-write tiles.
#[derive(Debug, Clone)]
pub struct Grid {
    delta: f64,
    inv_delta: f64,
    /// Tile coordinates of `tiles[0]`.
    tx0: i32,
    ty0: i32,
    /// Width and height in tiles.
    tw: i32,
    th: i32,
    tiles: Vec<Option<Arc<Tile>>>,
}

impl Grid {
    /// An empty grid of cell size `delta` metres.
    pub fn new(delta: f64) -> Grid {
        Grid {
            delta,
            inv_delta: 1.0 / delta,
            tx0: 0,
            ty0: 0,
            tw: 0,
            th: 0,
            tiles: Vec::new(),
        }
    }

    /// Cell size in metres.
    pub fn delta(&self) -> f64 {
        self.delta
    }

    /// The cell containing map point `(x, y)`.
    #[inline]
    pub fn to_cell(&self, x: f64, y: f64) -> (i32, i32) {
        (
            fast_floor(x * self.inv_delta),
            fast_floor(y * self.inv_delta),
        )
    }

    /// The tile holding cell `(ix, iy)`, if allocated; index it with [`tile_index`].
    #[inline]
    pub fn tile_of(&self, ix: i32, iy: i32) -> Option<&Tile> {
        let tx = (ix >> TILE_SHIFT) - self.tx0;
        let ty = (iy >> TILE_SHIFT) - self.ty0;
        if tx < 0 || ty < 0 || tx >= self.tw || ty >= self.th {
            return None;
        }
        self.tiles[(ty * self.tw + tx) as usize].as_deref()
    }

    /// Centre of cell `(ix, iy)` in metres.
    #[inline]
    pub fn centre(&self, ix: i32, iy: i32) -> (f64, f64) {
        (
            (ix as f64 + 0.5) * self.delta,
            (iy as f64 + 0.5) * self.delta,
        )
    }

    /// The cell at `(ix, iy)`, or `None` where nothing was ever seen.
    #[inline]
    pub fn cell(&self, ix: i32, iy: i32) -> Option<&Cell> {
        Some(&self.tile_of(ix, iy)?[tile_index(ix, iy)])
    }

    /// Mean hit position of an occupied cell, in metres.
    #[inline]
    pub fn mean(&self, ix: i32, iy: i32, c: &Cell) -> (f64, f64) {
        let (cx, cy) = self.centre(ix, iy);
        (cx + c.mx as f64, cy + c.my as f64)
    }

    /// Cell bounds `(min_ix, min_iy, max_ix, max_iy)` (inclusive) of the allocated tiles, if any.
    pub fn bounds(&self) -> Option<(i32, i32, i32, i32)> {
        if self.tiles.is_empty() {
            return None;
        }
        Some((
            self.tx0 * TILE,
            self.ty0 * TILE,
            (self.tx0 + self.tw) * TILE - 1,
            (self.ty0 + self.th) * TILE - 1,
        ))
    }

    /// Number of tiles allocated in this grid (some may be shared with other grids).
    pub fn tile_count(&self) -> usize {
        self.tiles.iter().filter(|t| t.is_some()).count()
    }

    /// Identities of the tiles (for counting memory shared between grids).
    pub fn tile_ptrs(&self) -> impl Iterator<Item = usize> + '_ {
        self.tiles.iter().flatten().map(|t| Arc::as_ptr(t) as usize)
    }

    /// Bytes of one tile.
    pub const TILE_BYTES: usize = std::mem::size_of::<Tile>();

    /// Grows the tile table so that cells `[ix0, ix1] × [iy0, iy1]` fit.
    fn ensure(&mut self, ix0: i32, iy0: i32, ix1: i32, iy1: i32) {
        let (a0, b0, a1, b1) = (
            ix0 >> TILE_SHIFT,
            iy0 >> TILE_SHIFT,
            ix1 >> TILE_SHIFT,
            iy1 >> TILE_SHIFT,
        );
        if self.tw > 0
            && a0 >= self.tx0
            && b0 >= self.ty0
            && a1 < self.tx0 + self.tw
            && b1 < self.ty0 + self.th
        {
            return;
        }
        // Grow with a margin of 8 tiles to avoid re-growing on every scan.
        let (nx0, ny0, nx1, ny1) = if self.tw == 0 {
            (a0 - 8, b0 - 8, a1 + 8, b1 + 8)
        } else {
            let m = |grow: bool| if grow { 8 } else { 0 };
            (
                a0.min(self.tx0) - m(a0 < self.tx0),
                b0.min(self.ty0) - m(b0 < self.ty0),
                a1.max(self.tx0 + self.tw - 1) + m(a1 >= self.tx0 + self.tw),
                b1.max(self.ty0 + self.th - 1) + m(b1 >= self.ty0 + self.th),
            )
        };
        let (nw, nh) = (nx1 - nx0 + 1, ny1 - ny0 + 1);
        let mut tiles = vec![None; (nw * nh) as usize];
        for ty in 0..self.th {
            for tx in 0..self.tw {
                let old = self.tiles[(ty * self.tw + tx) as usize].take();
                let (gx, gy) = (tx + self.tx0 - nx0, ty + self.ty0 - ny0);
                tiles[(gy * nw + gx) as usize] = old;
            }
        }
        (self.tx0, self.ty0, self.tw, self.th, self.tiles) = (nx0, ny0, nw, nh, tiles);
    }

    /// Mutable tile holding cell `(ix, iy)`; the caller has called `ensure` for it. Copies a
    /// shared tile first.
    #[inline]
    fn tile_mut(&mut self, ix: i32, iy: i32) -> &mut Tile {
        let tx = (ix >> TILE_SHIFT) - self.tx0;
        let ty = (iy >> TILE_SHIFT) - self.ty0;
        let slot = &mut self.tiles[(ty * self.tw + tx) as usize];
        Arc::make_mut(slot.get_or_insert_with(|| Arc::new([EMPTY; (TILE * TILE) as usize])))
    }

    /// Mutable cell; the caller has called `ensure` for it. Copies a shared tile first.
    #[inline]
    fn cell_mut(&mut self, ix: i32, iy: i32) -> &mut Cell {
        &mut self.tile_mut(ix, iy)[tile_index(ix, iy)]
    }

    /// Integrates a scan taken from laser pose `laser` (in the map frame): every cell a beam
    /// crosses gets a visit, the end cell of a hit beam gets a hit at the exact endpoint.
    pub fn integrate(&mut self, laser: &Pose2, beams: &Beams) {
        if beams.all.is_empty() {
            return;
        }
        let (s, c) = laser.theta.sin_cos();
        let o = self.to_cell(laser.x, laser.y);
        let ends: Vec<(f64, f64)> = beams
            .all
            .iter()
            .map(|r| {
                let (lx, ly) = (r.dir[0] * r.range, r.dir[1] * r.range);
                (laser.x + c * lx - s * ly, laser.y + s * lx + c * ly)
            })
            .collect();
        let (mut x0, mut y0, mut x1, mut y1) = (o.0, o.1, o.0, o.1);
        for &(x, y) in &ends {
            let (ix, iy) = self.to_cell(x, y);
            (x0, y0, x1, y1) = (x0.min(ix), y0.min(iy), x1.max(ix), y1.max(iy));
        }
        self.ensure(x0, y0, x1, y1);
        for (ray, &(ex, ey)) in beams.all.iter().zip(&ends) {
            let e = self.to_cell(ex, ey);
            self.trace_free(o, e);
            if ray.hit {
                let (cx, cy) = self.centre(e.0, e.1);
                let cell = self.cell_mut(e.0, e.1);
                cell.visits += 1;
                cell.hits += 1;
                let n = cell.hits as f32;
                cell.mx += ((ex - cx) as f32 - cell.mx) / n;
                cell.my += ((ey - cy) as f32 - cell.my) / n;
            }
        }
    }

    /// Bresenham line from `a` to `b`, excluding `b`: one visit per crossed cell. The tile is
    /// looked up (and unshared) once per stretch of the line inside it.
    fn trace_free(&mut self, a: (i32, i32), b: (i32, i32)) {
        let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
        let (sx, sy) = (
            if a.0 < b.0 { 1 } else { -1 },
            if a.1 < b.1 { 1 } else { -1 },
        );
        let (mut x, mut y, mut err) = (a.0, a.1, dx + dy);
        while (x, y) != b {
            let tile_id = (x >> TILE_SHIFT, y >> TILE_SHIFT);
            let tile = self.tile_mut(x, y);
            while (x, y) != b && (x >> TILE_SHIFT, y >> TILE_SHIFT) == tile_id {
                tile[tile_index(x, y)].visits += 1;
                let e2 = 2 * err;
                if e2 >= dy {
                    err += dy;
                    x += sx;
                }
                if e2 <= dx {
                    err += dx;
                    y += sy;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beams::Ray;

    #[test]
    fn integrates_a_beam_and_shares_tiles_until_written() {
        let mut g = Grid::new(0.05);
        let beams = Beams {
            all: vec![Ray {
                dir: [1.0, 0.0],
                range: 2.0,
                hit: true,
            }],
            ..Default::default()
        };
        g.integrate(&Pose2::new(0.01, 0.01, 0.0), &beams);
        let (ix, iy) = g.to_cell(2.01, 0.01);
        let c = *g.cell(ix, iy).unwrap();
        assert_eq!((c.hits, c.visits), (1, 1));
        let (mx, my) = g.mean(ix, iy, &c);
        assert!((mx - 2.01).abs() < 1e-6 && (my - 0.01).abs() < 1e-6);
        // 40 free cells from x = 0 to 1.95 on the way.
        let free = (0..ix)
            .filter(|&i| g.cell(i, iy).is_some_and(|c| c.visits == 1 && c.hits == 0))
            .count();
        assert_eq!(free, 40);
        // A clone shares every tile; writing copies only the tile written.
        let mut h = g.clone();
        let shared: std::collections::HashSet<usize> = g.tile_ptrs().collect();
        h.integrate(&Pose2::new(0.01, 0.01, 0.0), &beams);
        let after: std::collections::HashSet<usize> = h.tile_ptrs().collect();
        assert_eq!(after.len(), shared.len());
        assert!(after.intersection(&shared).count() < shared.len());
        assert_eq!(g.cell(ix, iy).unwrap().hits, 1);
        assert_eq!(h.cell(ix, iy).unwrap().hits, 2);
    }

    #[test]
    fn grows_in_every_direction() {
        let mut g = Grid::new(0.1);
        for (x, y) in [(0.0, 0.0), (-30.0, 5.0), (40.0, -20.0), (3.0, 60.0)] {
            let beams = Beams {
                all: vec![Ray {
                    dir: [1.0, 0.0],
                    range: 1.0,
                    hit: true,
                }],
                ..Default::default()
            };
            g.integrate(&Pose2::new(x, y, 0.0), &beams);
        }
        for (x, y) in [(1.0, 0.0), (-29.0, 5.0), (41.0, -20.0), (4.0, 60.0)] {
            let (ix, iy) = g.to_cell(x + 0.001, y + 0.001);
            assert_eq!(g.cell(ix, iy).map(|c| c.hits), Some(1), "hit at {x},{y}");
        }
    }
}
