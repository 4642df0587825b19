//! Row-major image buffers. Row 0 is the top of the image; pixel (r, c) is at `r * width + c`.

/// An RGB image, `[height, width, 3]` u8, row-major.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RgbImage {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// `[height, width, 3]` bytes.
    pub data: Vec<u8>,
}

/// A depth image, `[height, width]` f32 metres along the optical axis (z-depth, as habitat's depth
/// sensor); 0 where the ray hit nothing within range.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct DepthImage {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// `[height, width]` metres.
    pub data: Vec<f32>,
}

impl RgbImage {
    /// A black image.
    pub fn new(height: usize, width: usize) -> Self {
        Self {
            height,
            width,
            data: vec![0; height * width * 3],
        }
    }
}

impl DepthImage {
    /// An all-zero depth image.
    pub fn new(height: usize, width: usize) -> Self {
        Self {
            height,
            width,
            data: vec![0.0; height * width],
        }
    }

    /// Depth at row `r`, column `c` (metres).
    pub fn at(&self, r: usize, c: usize) -> f32 {
        self.data[r * self.width + c]
    }
}
