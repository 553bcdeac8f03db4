//! The per-frame loop: warp a depth image into the color camera with a z-buffer.
//!
//! For every depth pixel: scale its precomputed ray by the depth, move it into the color frame,
//! project it with the color camera (distortion applied per point), round to the nearest color
//! pixel and keep the nearest depth there. Holes stay 0; nothing is interpolated or dilated.

use rayon::prelude::*;

use crate::depth::DepthImage;
use crate::error::Result;
use crate::lut::{ProjectionLut, RayTable};
use crate::model::DepthColorModel;

/// A camera pair ready to register frames: the model and its precomputed tables.
#[derive(Clone, Debug)]
pub struct Registration {
    model: DepthColorModel,
    rays: RayTable,
    lut: ProjectionLut,
}

/// Marks a depth pixel that lands nowhere in the parallel path's target list.
const NOWHERE: u64 = u64::MAX;

impl Registration {
    /// Precomputes the tables of `model` (validated again here).
    pub fn new(model: DepthColorModel) -> Result<Self> {
        model.depth.validate("depth")?;
        model.color.validate("color")?;
        let rays = RayTable::new(&model.depth);
        let lut = ProjectionLut::new(&model, &rays);
        Ok(Registration { model, rays, lut })
    }

    /// The camera model.
    pub fn model(&self) -> &DepthColorModel {
        &self.model
    }

    /// The depth camera's undistorted rays.
    pub fn rays(&self) -> &RayTable {
        &self.rays
    }

    /// Where depth pixel `i` with `depth_mm` lands: color pixel index and color-frame depth (mm).
    pub fn map_pixel(&self, i: usize, depth_mm: u16) -> Option<(u32, u16)> {
        self.lut.map(i, depth_mm)
    }

    /// An empty image of the color camera's size.
    pub fn blank_output(&self) -> DepthImage {
        DepthImage::zeros(self.model.color.width, self.model.color.height)
    }

    /// Registers `depth` into a new image of the color camera's geometry (one thread).
    pub fn register(&self, depth: &DepthImage) -> Result<DepthImage> {
        let mut out = self.blank_output();
        self.register_into(depth, &mut out)?;
        Ok(out)
    }

    /// Registers `depth` into `out` (reused between frames), on the calling thread.
    pub fn register_into(&self, depth: &DepthImage, out: &mut DepthImage) -> Result<()> {
        self.check(depth, out)?;
        out.data.fill(0);
        for (i, &d) in depth.data.iter().enumerate() {
            if let Some((idx, z)) = self.lut.map(i, d) {
                keep_nearest(&mut out.data[idx as usize], z);
            }
        }
        Ok(())
    }

    /// Registers `depth` into `out` on the current rayon pool: the projection runs in parallel
    /// over depth rows into a target list, and the z-buffer merge runs in depth-pixel order,
    /// so the result is identical to [`Registration::register_into`] for any thread count.
    pub fn register_par_into(
        &self,
        depth: &DepthImage,
        out: &mut DepthImage,
        targets: &mut Vec<u64>,
    ) -> Result<()> {
        self.check(depth, out)?;
        let w = depth.width as usize;
        targets.resize(depth.data.len(), NOWHERE);
        targets
            .par_chunks_mut(w)
            .zip(depth.data.par_chunks(w))
            .enumerate()
            .for_each(|(row, (t, d))| {
                for (col, (slot, &mm)) in t.iter_mut().zip(d).enumerate() {
                    *slot = match self.lut.map(row * w + col, mm) {
                        Some((idx, z)) => (idx as u64) << 16 | z as u64,
                        None => NOWHERE,
                    };
                }
            });
        out.data.fill(0);
        for &t in targets.iter().filter(|&&t| t != NOWHERE) {
            keep_nearest(&mut out.data[(t >> 16) as usize], t as u16);
        }
        Ok(())
    }

    fn check(&self, depth: &DepthImage, out: &DepthImage) -> Result<()> {
        let (d, c) = (&self.model.depth, &self.model.color);
        depth.check_size(d.width, d.height, "depth image vs depth camera model")?;
        out.check_size(c.width, c.height, "output image vs color camera model")
    }
}

/// The z-buffer rule: the nearest depth wins, 0 means empty.
#[inline(always)]
fn keep_nearest(slot: &mut u16, z: u16) {
    if *slot == 0 || z < *slot {
        *slot = z;
    }
}
