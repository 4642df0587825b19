//! PNG output of images.

use anyhow::{Context, Result};
use aprr_types::{DepthImage, RgbImage};
use std::path::Path;

/// Writes an RGB image.
pub fn save_rgb(path: &Path, img: &RgbImage) -> Result<()> {
    Ok(aprr_eval::save_rgb(path, img)?)
}

/// Writes depth as 16-bit grey in millimetres (0 = no return).
pub fn save_depth(path: &Path, img: &DepthImage) -> Result<()> {
    let mm: Vec<u16> = img
        .data
        .iter()
        .map(|d| (d * 1000.0).round().clamp(0.0, 65535.0) as u16)
        .collect();
    let buf = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(
        img.width as u32,
        img.height as u32,
        mm,
    )
    .context("depth buffer size")?;
    buf.save(path)
        .with_context(|| format!("writing {}", path.display()))
}
