//! Pictures of results as PNG or SVG (by the file's extension): a [`Figure`] draws itself on any
//! plotters backend and [`write_figure`] renders it to a file. The text is set (and, for the SVG,
//! measured) in the DejaVu Sans Mono font shipped in `assets/`, registered as [`FONT`]: no system
//! fonts are needed.

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

pub use plotters;

/// The font family figures set their text in.
pub const FONT: &str = "sans-serif";

/// A figure could not be written.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct PlotError {
    /// The file.
    pub path: String,
    /// What failed.
    pub message: String,
}

/// Something that draws itself.
pub trait Figure {
    /// Picture size (pixels).
    fn size(&self) -> (u32, u32);
    /// Draws on `root` (already the figure's size).
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Makes the shipped font the backends' [`FONT`] (once per process).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let bytes = include_bytes!("../assets/DejaVuSansMono.ttf");
        // The font is a valid TrueType file, checked by the PNG test.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, bytes);
    });
}

/// The message of a plotters drawing error.
pub fn drawing_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Writes `figure` to `path`: a PNG when it ends in `.png`, else an SVG.
pub fn write_figure(path: &Path, figure: &impl Figure) -> Result<(), PlotError> {
    let err = |message: String| PlotError {
        path: path.display().to_string(),
        message,
    };
    register_font();
    let size = figure.size();
    if path.extension().is_some_and(|e| e == "png") {
        let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
        figure
            .draw(BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area())
            .map_err(err)?;
        let file = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
        let png = PngEncoder::new_with_quality(
            std::io::BufWriter::new(file),
            CompressionType::Best,
            FilterType::Adaptive,
        );
        png.write_image(&rgb, size.0, size.1, ExtendedColorType::Rgb8)
            .map_err(|e| err(e.to_string()))
    } else {
        figure
            .draw(SVGBackend::new(path, size).into_drawing_area())
            .map_err(err)
    }
}
