//! One rendered frame: RGB, depth and the privileged instance-id image.

use aprr_types::{DepthImage, InstanceId, RgbImage};

/// Per-pixel instance ids, `[H, W]`, row-major. Ground truth: it reaches agents only through the
/// explicitly named `gt` perception mode.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct InstanceImage {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// `[H, W]` ids; [`InstanceId::NONE`] where nothing was hit.
    pub data: Vec<InstanceId>,
}

impl InstanceImage {
    /// An image of [`InstanceId::NONE`].
    pub fn new(height: usize, width: usize) -> Self {
        Self {
            height,
            width,
            data: vec![InstanceId::NONE; height * width],
        }
    }

    /// Number of pixels showing `id`.
    pub fn count(&self, id: InstanceId) -> usize {
        self.data.iter().filter(|&&p| p == id).count()
    }
}

/// A rendered frame at one resolution.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Frame {
    /// Colour, `[H, W, 3]` u8.
    pub rgb: RgbImage,
    /// z-depth, `[H, W]` metres.
    pub depth: DepthImage,
    /// Instance ids, `[H, W]` (privileged).
    pub instances: InstanceImage,
}

impl Frame {
    /// A zeroed frame of the given size.
    pub fn new(height: usize, width: usize) -> Self {
        Self {
            rgb: RgbImage::new(height, width),
            depth: DepthImage::new(height, width),
            instances: InstanceImage::new(height, width),
        }
    }
}
