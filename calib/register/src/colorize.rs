//! The inverse lookup — a color for each depth pixel — and a blended picture for checking by eye.

use image::RgbImage;
use serde::{Deserialize, Serialize};

use crate::depth::DepthImage;
use crate::error::{RegisterError, Result};
use crate::register::Registration;

/// How colors are looked up for depth pixels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ColorizeConfig {
    /// Half size of the window (color pixels) searched for a nearer surface; default 2.
    pub occlusion_window: u32,
    /// A depth pixel is hidden when a surface in the window is nearer by more than this
    /// fraction of its depth; default 0.02.
    pub occlusion_tolerance: f64,
}

impl Default for ColorizeConfig {
    fn default() -> Self {
        ColorizeConfig {
            occlusion_window: 2,
            occlusion_tolerance: 0.02,
        }
    }
}

/// A color per depth pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColoredDepth {
    /// Depth image width.
    pub width: u32,
    /// Depth image height.
    pub height: u32,
    /// The color seen at each depth pixel (black where not `valid`).
    pub rgb: Vec<[u8; 3]>,
    /// Whether the pixel has depth, projects into the color image and is not hidden there.
    pub valid: Vec<bool>,
}

impl Registration {
    /// Looks up the color of every depth pixel in `color` (the color camera's image), marking
    /// pixels hidden from the color camera by a nearer surface as invalid.
    pub fn colorize(
        &self,
        depth: &DepthImage,
        color: &RgbImage,
        cfg: &ColorizeConfig,
    ) -> Result<ColoredDepth> {
        let cam = &self.model().color;
        let (w, h) = color.dimensions();
        if (w, h) != (cam.width, cam.height) {
            return Err(RegisterError::SizeMismatch {
                what: "color image vs color camera model".into(),
                got_w: w,
                got_h: h,
                want_w: cam.width,
                want_h: cam.height,
            });
        }
        let zbuf = self.register(depth)?;
        let n = depth.data.len();
        let mut out = ColoredDepth {
            width: depth.width,
            height: depth.height,
            rgb: vec![[0; 3]; n],
            valid: vec![false; n],
        };
        for (i, &mm) in depth.data.iter().enumerate() {
            let Some((idx, z)) = self.map_pixel(i, mm) else {
                continue;
            };
            let (u, v) = (idx % w, idx / w);
            if nearest_in_window(&zbuf, u, v, cfg.occlusion_window) as f64
                * (1.0 + cfg.occlusion_tolerance)
                < z as f64
            {
                continue;
            }
            out.rgb[i] = color.get_pixel(u, v).0;
            out.valid[i] = true;
        }
        Ok(out)
    }
}

/// The nearest non-zero depth within `r` pixels of `(u, v)` (clipped at the image borders).
fn nearest_in_window(img: &DepthImage, u: u32, v: u32, r: u32) -> u16 {
    let (u0, u1) = (u.saturating_sub(r), (u + r).min(img.width - 1));
    let (v0, v1) = (v.saturating_sub(r), (v + r).min(img.height - 1));
    (v0..=v1)
        .flat_map(|y| (u0..=u1).map(move |x| img.at(x, y)))
        .filter(|&d| d > 0)
        .min()
        .unwrap_or(u16::MAX)
}

/// `color` with the registered depth blended over it in false color (near red, far blue) with
/// opacity `alpha`; `registered` is resampled (nearest) when its size differs.
pub fn overlay(color: &RgbImage, registered: &DepthImage, alpha: f32) -> RgbImage {
    let valid = registered.data.iter().copied().filter(|&d| d > 0);
    let (lo, hi) = valid.fold((u16::MAX, 0), |(lo, hi), d| (lo.min(d), hi.max(d)));
    let span = (hi.saturating_sub(lo)).max(1) as f32;
    let (w, h) = color.dimensions();
    let mut out = color.clone();
    for (x, y, px) in out.enumerate_pixels_mut() {
        let rx = (x as u64 * registered.width as u64 / w as u64) as u32;
        let ry = (y as u64 * registered.height as u64 / h as u64) as u32;
        let d = registered.at(rx, ry);
        if d == 0 {
            continue;
        }
        let f = (d - lo) as f32 / span;
        let tint = [
            255.0 * (1.0 - f),
            255.0 * (1.0 - (2.0 * f - 1.0).abs()),
            255.0 * f,
        ];
        for (c, t) in px.0.iter_mut().zip(tint) {
            *c = (*c as f32 * (1.0 - alpha) + t * alpha).round() as u8;
        }
    }
    out
}

/// Reads an 8-bit color image (PNG or JPEG), converted to RGB.
pub fn load_rgb(path: &std::path::Path) -> Result<RgbImage> {
    let img = image::open(path).map_err(|source| RegisterError::Image {
        path: path.to_owned(),
        source,
    })?;
    Ok(img.to_rgb8())
}

/// Writes an RGB image (format from the extension).
pub fn save_rgb(img: &RgbImage, path: &std::path::Path) -> Result<()> {
    img.save(path).map_err(|source| RegisterError::Image {
        path: path.to_owned(),
        source,
    })
}
