//! Optional clean-up for sparse registrations: drop background that shows through the gaps
//! between foreground samples.
//!
//! When a depth pixel covers several color pixels (Kinect v2 into full 1920×1080: about 3×3),
//! a z-buffer alone cannot hide a background sample that lands in a gap between foreground
//! samples. This pass clears every registered pixel that has a nearer surface within the
//! footprint of one depth pixel. It is not needed when the color resolution is at most the
//! depth sampling density (every color pixel then receives a foreground sample).

use crate::depth::DepthImage;
use crate::register::Registration;

impl Registration {
    /// The half window (color pixels) spanned by one depth pixel near the image centre, rounded
    /// up: 0 when depth samples are denser than color pixels.
    pub fn footprint_radius(&self) -> u32 {
        let m = self.model();
        let ratio = (m.color.fx / m.depth.fx).max(m.color.fy / m.depth.fy);
        if ratio <= 1.0 {
            0
        } else {
            (ratio / 2.0 + 0.5).ceil() as u32
        }
    }

    /// Clears pixels of `registered` that have a nearer depth within [`Self::footprint_radius`]
    /// by more than `tolerance` (a fraction of the depth, e.g. 0.03). Deterministic: decisions
    /// read the unfiltered image.
    pub fn filter_occluded(&self, registered: &mut DepthImage, tolerance: f64) {
        let r = self.footprint_radius() as i64;
        if r == 0 {
            return;
        }
        let src = registered.clone();
        let (w, h) = (src.width as i64, src.height as i64);
        for (i, &z) in src.data.iter().enumerate().filter(|(_, &z)| z > 0) {
            let (u, v) = (i as i64 % w, i as i64 / w);
            let limit = (z as f64 / (1.0 + tolerance)) as u16;
            let hidden = (v.saturating_sub(r).max(0)..=(v + r).min(h - 1)).any(|y| {
                let row = &src.data[(y * w) as usize..((y + 1) * w) as usize];
                row[(u - r).max(0) as usize..=(u + r).min(w - 1) as usize]
                    .iter()
                    .any(|&n| n > 0 && n < limit)
            });
            if hidden {
                registered.data[i] = 0;
            }
        }
    }
}
