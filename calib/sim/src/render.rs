//! Rendering camera images by ray casting: one ray per pixel from a precomputed table of pixel
//! directions; blocks are culled per frame by their bounding rectangle in normalized image
//! coordinates, so each pixel tests only the few blocks that can cover it. Rows run in parallel
//! (rayon); every row's noise has its own seeded stream, so the result does not depend on threads.

use crate::camera::Intrinsics;
use crate::noise::{pixel_noise3, rng_for};
use crate::world::{Hit, World};
use calib_geom::Pose3;
use nalgebra::Vector3;
use rayon::prelude::*;

/// An imager's pixel rays and each row's extent in normalized y, computed once per camera.
#[derive(Debug, Clone)]
pub struct RayTable {
    /// The intrinsics.
    pub intr: Intrinsics,
    /// `(x, y, 1)` per pixel, row-major (undistorted normalized coordinates).
    pub rays: Vec<Vector3<f64>>,
    rows: Vec<(f64, f64)>,
}

impl RayTable {
    /// The table of `intr`.
    pub fn new(intr: &Intrinsics) -> RayTable {
        let rays = intr.rays();
        let rows = rays
            .chunks(intr.width as usize)
            .map(|r| r.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d.y), hi.max(d.y))))
            .collect();
        RayTable { intr: *intr, rays, rows }
    }
}

/// A block's bounding rectangle in normalized image coordinates: x min, x max, y min, y max.
type Rect = [f64; 4];

/// What a camera at `pose` (map ← optical) can see: the candidate blocks and their rectangles.
fn cull(world: &World, pose: &Pose3) -> Vec<(usize, Rect)> {
    let inv = pose.inverse();
    let mut out = Vec::new();
    for (i, b) in world.blocks.iter().enumerate() {
        let corners = (0..8).map(|k| {
            let c = Vector3::new(
                if k & 1 == 0 { b.min.x } else { b.max.x },
                if k & 2 == 0 { b.min.y } else { b.max.y },
                if k & 4 == 0 { b.min.z } else { b.max.z },
            );
            inv.transform_point(&c.into()).coords
        });
        let corners: Vec<Vector3<f64>> = corners.collect();
        if corners.iter().all(|c| c.z <= 1e-6) {
            continue;
        }
        let rect = if corners.iter().any(|c| c.z <= 1e-6) {
            [f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY]
        } else {
            corners.iter().fold([f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY], |r, c| {
                let (x, y) = (c.x / c.z, c.y / c.z);
                [r[0].min(x), r[1].max(x), r[2].min(y), r[3].max(y)]
            })
        };
        out.push((i, rect));
    }
    out
}

/// Casts every pixel's ray of a camera at `pose` (map ← optical frame) and maps each hit with
/// `pixel(hit, ray, row_rng)` into one output row; rows run in parallel.
fn cast_rows<T: Send, R>(
    world: &World,
    pose: &Pose3,
    table: &RayTable,
    row_rng: impl Fn(usize) -> R + Sync,
    pixel: impl Fn(Option<Hit>, &Vector3<f64>, &mut R) -> T + Sync,
) -> Vec<T> {
    let candidates = cull(world, pose);
    let origin = pose.translation.vector;
    let rot = pose.rotation.to_rotation_matrix();
    let w = table.intr.width as usize;
    let rows: Vec<Vec<T>> = table
        .rays
        .par_chunks(w)
        .enumerate()
        .map(|(row, rays)| {
            let (ylo, yhi) = table.rows[row];
            let here: Vec<(usize, Rect)> = candidates.iter().filter(|(_, r)| r[2] <= yhi && r[3] >= ylo).copied().collect();
            let mut rng = row_rng(row);
            rays.iter()
                .map(|ray| {
                    let dir = rot * ray;
                    let blocks = here.iter().filter(|(_, r)| ray.x >= r[0] && ray.x <= r[1] && ray.y >= r[2] && ray.y <= r[3]);
                    let hit = world.cast_among(&origin, &dir, blocks.map(|(i, _)| *i));
                    pixel(hit, ray, &mut rng)
                })
                .collect()
        })
        .collect();
    rows.into_iter().flatten().collect()
}

/// The surface seen by every pixel of a camera at `pose` (map ← optical frame); the hit's `t` is
/// the z depth in the optical frame.
pub fn cast_image(world: &World, pose: &Pose3, table: &RayTable) -> Vec<Option<Hit>> {
    cast_rows(world, pose, table, |_| (), |hit, _, _| hit)
}

/// An rgb8 color image of a camera at `pose` (map ← optical frame): surface colour, lighting and
/// sensor noise of std `noise` grey levels, seeded per row from (`seed`, `stream`, `frame`).
pub fn render_color(world: &World, pose: &Pose3, table: &RayTable, noise: f32, seed: u64, stream: &str, frame: u64) -> Vec<u8> {
    let f = table.intr.fx.min(table.intr.fy);
    let px: Vec<[u8; 3]> = cast_rows(
        world,
        pose,
        table,
        |row| rng_for(seed, stream, (frame << 20) | row as u64),
        |hit, ray, rng| {
            let c = match hit {
                Some(h) => {
                    let dir = pose.rotation * ray;
                    let range = h.t * ray.norm();
                    let cos = (h.normal.dot(&dir) / dir.norm()).abs().max(0.1);
                    world.shade(&h, range / (f * cos))
                }
                None => [0.0; 3],
            };
            let n = pixel_noise3(rng, noise);
            [0, 1, 2].map(|k| (c[k] + n[k]).round().clamp(0.0, 255.0) as u8)
        },
    );
    px.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{optical_rotation, Device, DeviceModel};
    use crate::scenario::{BoxItem, RoomConfig, TextureConfig};
    use nalgebra::Translation3;

    #[test]
    fn culled_casts_equal_full_casts() {
        let mut cfg = RoomConfig::default();
        cfg.boxes.push(BoxItem { min: [4.0, 1.0, 0.0], max: [4.6, 3.0, 1.5], ..Default::default() });
        cfg.boxes.push(BoxItem { min: [2.6, 1.0, 0.0], max: [2.9, 1.3, 0.4], ..Default::default() });
        let world = World::build(&cfg, &TextureConfig { dir: None, featureless: true }).unwrap();
        let intr = Device::new(DeviceModel::Kinect2, 1.0, 1.0).depth;
        let table = RayTable::new(&intr);
        let pose = Pose3::from_parts(Translation3::new(2.0, 2.0, 1.0), optical_rotation()) * calib_geom::pose_from_xyz_rpy([0.0; 3], [0.3, -0.2, 0.1]);
        let fast = cast_image(&world, &pose, &table);
        let rot = pose.rotation;
        for (i, ray) in table.rays.iter().enumerate().step_by(7) {
            let full = world.cast(&pose.translation.vector, &(rot * ray));
            let (a, b) = (fast[i].unwrap().t, full.unwrap().t);
            assert!((a - b).abs() < 1e-9, "pixel {i}: {a} vs {b}");
        }
        assert!(fast.iter().all(|h| h.is_some()));
    }
}
