//! Depth images: the true surface depth of every pixel turned into what the device measures —
//! time-of-flight noise and flying pixels (Kinect v2) or quantized, noisy disparity with holes
//! (Xtion) — in millimetres, 0 where there is no valid return.

use crate::camera::{DepthModel, Device};
use crate::noise::{gauss, rng_for};
use crate::render::{cast_image, cull, RayTable, Rect};
use crate::world::{Hit, World};
use calib_geom::Pose3;
use nalgebra::Vector3;
use rand::Rng;
use rayon::prelude::*;

/// A 16UC1 depth image (millimetres, 0 = invalid) of `device` whose depth optical frame is at
/// `pose` in the map, frame number `frame` of stream `stream`.
pub fn render_depth(
    world: &World,
    device: &Device,
    pose: &Pose3,
    table: &RayTable,
    seed: u64,
    stream: &str,
    frame: u64,
) -> Vec<u16> {
    let hits = cast_image(world, pose, table);
    let depth: Vec<f64> = hits.iter().map(|h| h.map_or(f64::NAN, |h| h.t)).collect();
    let shadow_candidates = shadow_candidates(world, device, pose, table);
    let w = table.intr.width as usize;
    let (zmin, zmax) = device.depth_range;
    let fly_stream = format!("{stream}.flying");
    let rows: Vec<Vec<u16>> = (0..table.intr.height as usize)
        .into_par_iter()
        .map(|row| {
            let mut rng = rng_for(seed, stream, (frame << 20) | row as u64);
            let mut fly = rng_for(seed, &fly_stream, (frame << 20) | row as u64);
            (0..w)
                .map(|col| {
                    let i = row * w + col;
                    let Some(hit) = hits[i] else { return 0 };
                    let ray = &table.rays[i];
                    let z = match device.depth_model {
                        DepthModel::TimeOfFlight {
                            std0,
                            std_per_m,
                            flying_rate,
                            edge_jump,
                        } => {
                            let z = flying(
                                &depth,
                                w,
                                row,
                                col,
                                hit.t,
                                flying_rate,
                                edge_jump,
                                &mut fly,
                            );
                            time_of_flight(z, ray, &hit, pose, std0, std_per_m, &mut rng)
                        }
                        DepthModel::StructuredLight { .. } => {
                            let occluders = shadow_candidates.as_deref();
                            structured_light(world, device, pose, &hit, ray, occluders, &mut rng)
                        }
                    };
                    match z {
                        Some(z) if z >= zmin && z <= zmax => {
                            (z * 1000.0).round().min(65535.0) as u16
                        }
                        _ => 0,
                    }
                })
                .collect()
        })
        .collect();
    rows.into_iter().flatten().collect()
}

/// On a depth edge (a 4-neighbour more than `edge_jump` away), the pixel's return mixes both
/// surfaces with probability `rate`: its depth lands anywhere between them (a flying pixel).
#[allow(clippy::too_many_arguments)]
fn flying(
    depth: &[f64],
    w: usize,
    row: usize,
    col: usize,
    z: f64,
    rate: f64,
    edge_jump: f64,
    rng: &mut impl Rng,
) -> f64 {
    let h = depth.len() / w;
    let mut far = z;
    for (dr, dc) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
        let (r, c) = (row as i64 + dr, col as i64 + dc);
        if r < 0 || c < 0 || r >= h as i64 || c >= w as i64 {
            continue;
        }
        // A neighbour without a surface is NaN, which never compares greater.
        let n = depth[r as usize * w + c as usize];
        if (n - z).abs() > (far - z).abs() {
            far = n;
        }
    }
    let u: f64 = rng.gen();
    if (far - z).abs() > edge_jump && u < rate {
        z + (0.1 + 0.8 * rng.gen::<f64>()) * (far - z)
    } else {
        z
    }
}

/// Time of flight measures the radial distance; its noise grows with range and at grazing
/// incidence; no return beyond 85° incidence.
fn time_of_flight(
    z: f64,
    ray: &Vector3<f64>,
    hit: &Hit,
    pose: &Pose3,
    std0: f64,
    std_per_m: f64,
    rng: &mut impl Rng,
) -> Option<f64> {
    let len = ray.norm();
    let cos = (hit.normal.dot(&(pose.rotation * ray)) / len).abs();
    if cos < 85f64.to_radians().cos() {
        return None;
    }
    let range = z * len;
    let std = (std0 + std_per_m * range) / cos.max(0.3).sqrt();
    Some((range + gauss(rng, std)) / len)
}

/// Structured light: the projector must light the point, the incidence must not graze, and the
/// measured disparity is noisy and quantized.
fn structured_light(
    world: &World,
    device: &Device,
    pose: &Pose3,
    hit: &Hit,
    ray: &Vector3<f64>,
    occluders: Option<&[(usize, Rect)]>,
    rng: &mut impl Rng,
) -> Option<f64> {
    let DepthModel::StructuredLight {
        focal_baseline,
        disparity_std,
        subpixel,
        projector,
        max_incidence_deg,
        hole_rate,
    } = device.depth_model
    else {
        return None;
    };
    let view = pose.rotation * ray;
    if (hit.normal.dot(&view) / view.norm()).abs() < max_incidence_deg.to_radians().cos()
        || rng.gen::<f64>() < hole_rate
    {
        return None;
    }
    let proj = pose
        .transform_point(&Vector3::from(projector).into())
        .coords;
    let to_point = hit.point - proj;
    let shadow = match occluders {
        Some(c) => world.cast_among(&proj, &to_point, occluders_of(c, ray, projector[0] < 0.0)),
        None => world.cast(&proj, &to_point),
    };
    let lit = shadow.is_some_and(|h| h.t > 1.0 - 0.01 / to_point.norm());
    if !lit {
        return None;
    }
    let d = focal_baseline / hit.t + gauss(rng, disparity_std);
    let dq = (d * subpixel).round() / subpixel;
    (dq > 0.0).then(|| focal_baseline / dq)
}

/// Blocks that may shadow a pixel from the projector. With the projector on the optical frame's
/// x axis, the segment projector → point projects onto the point's own image row (same
/// normalized y), on the projector's side of the point: only blocks whose rectangle reaches
/// there can occlude. `None` (test all blocks) for a projector off the x axis.
fn shadow_candidates(
    world: &World,
    device: &Device,
    pose: &Pose3,
    table: &RayTable,
) -> Option<Vec<(usize, Rect)>> {
    let DepthModel::StructuredLight { projector, .. } = device.depth_model else {
        return None;
    };
    if projector[1] != 0.0 || projector[2] != 0.0 {
        return None;
    }
    let b = table.bounds;
    Some(cull(
        world,
        pose,
        &[f64::NEG_INFINITY, f64::INFINITY, b[2], b[3]],
    ))
}

/// The candidates whose rectangle spans the pixel's row on the projector's side of the pixel.
fn occluders_of<'a>(
    candidates: &'a [(usize, Rect)],
    ray: &'a Vector3<f64>,
    projector_left: bool,
) -> impl Iterator<Item = usize> + 'a {
    candidates
        .iter()
        .filter(move |(_, r)| {
            let side = if projector_left {
                r[0] <= ray.x
            } else {
                r[1] >= ray.x
            };
            ray.y >= r[2] && ray.y <= r[3] && side
        })
        .map(|(i, _)| *i)
}
