//! What a render produces, whichever renderer made it: colour (and optionally depth) pixels.

use image::{Rgba32FImage, RgbaImage};

/// The pixel format of a render.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PixelFormat {
    /// 8 bits per channel: UNORM for `color = "linear"`, sRGB-encoded for `color = "srgb"`.
    /// Channels are clamped to [0, 1].
    Rgba8,
    /// 32-bit float per channel, linear and unclamped (for `.exr` output).
    Rgba32Float,
}

/// How to render, beyond what the scene says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    pub format: PixelFormat,
    /// Also return the depth buffer (single-sample renders only).
    pub read_depth: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { format: PixelFormat::Rgba8, read_depth: false }
    }
}

/// Colour pixels, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub enum Pixels {
    Rgba8(RgbaImage),
    Rgba32F(Rgba32FImage),
}

/// The result of one render.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub color: Pixels,
    /// D32 depth values, row-major, row 0 at the top (when asked for and single-sampled).
    pub depth: Option<Vec<f32>>,
}

impl Pixels {
    /// Width and height.
    pub fn dimensions(&self) -> (u32, u32) {
        match self {
            Pixels::Rgba8(i) => i.dimensions(),
            Pixels::Rgba32F(i) => i.dimensions(),
        }
    }

    /// The 8-bit image, if this is one.
    pub fn as_rgba8(&self) -> Option<&RgbaImage> {
        match self {
            Pixels::Rgba8(i) => Some(i),
            Pixels::Rgba32F(_) => None,
        }
    }
}
