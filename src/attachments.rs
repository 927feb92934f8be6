//! The attachments every renderer draws into, defined once for the Vulkan path and the CPU
//! reference: the colour format an output needs, and the depth buffer (32-bit float, cleared
//! to [`DEPTH_CLEAR`], tested LESS, with writes).

use crate::frame::PixelFormat;
use crate::scene::ColorEncoding;

/// The value the depth buffer is cleared to: the far plane (Vulkan's z runs 0..1).
pub const DEPTH_CLEAR: f32 = 1.0;

/// Bytes of one depth value (D32).
pub const DEPTH_BYTES: u64 = 4;

/// The colour attachment's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorFormat {
    /// `R8G8B8A8_UNORM`: values written as computed, as OpenGL 1.x did.
    Unorm8,
    /// `R8G8B8A8_SRGB`: linear values, sRGB-encoded on store.
    Srgb8,
    /// `R32G32B32A32_SFLOAT`: linear and unclamped.
    Float32,
}

impl ColorFormat {
    /// The attachment for pixels of `format`, encoded as the scene's `encoding` says.
    pub fn new(format: PixelFormat, encoding: ColorEncoding) -> ColorFormat {
        match (format, encoding) {
            (PixelFormat::Rgba32Float, _) => ColorFormat::Float32,
            (PixelFormat::Rgba8, ColorEncoding::Linear) => ColorFormat::Unorm8,
            (PixelFormat::Rgba8, ColorEncoding::Srgb) => ColorFormat::Srgb8,
        }
    }

    /// Bytes per pixel.
    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            ColorFormat::Float32 => 16,
            ColorFormat::Unorm8 | ColorFormat::Srgb8 => 4,
        }
    }

    /// Whether shaded colours are clamped to [0, 1] before they are stored (`FLAG_CLAMP`):
    /// everywhere but the unclamped float target.
    pub fn clamps(self) -> bool {
        self != ColorFormat::Float32
    }

    /// The pixel format read back from it.
    pub fn pixel_format(self) -> PixelFormat {
        match self {
            ColorFormat::Float32 => PixelFormat::Rgba32Float,
            ColorFormat::Unorm8 | ColorFormat::Srgb8 => PixelFormat::Rgba8,
        }
    }
}
