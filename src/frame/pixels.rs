//! Pixels, owned ([`Pixels`]) or borrowed in place ([`PixelView`]), in one of two formats: the
//! lowest room of [`crate::frame`], which the attachments and passes beside it read.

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

/// Colour pixels, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub enum Pixels {
    /// [`PixelFormat::Rgba8`]: encoded as the scene's `color` says, straight alpha.
    Rgba8(RgbaImage),
    /// [`PixelFormat::Rgba32Float`]: linear, unclamped, straight alpha.
    Rgba32F(Rgba32FImage),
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

/// Colour pixels borrowed from wherever they are (a [`Pixels`], a mapped readback buffer):
/// tightly packed rows, row 0 at the top, RGBA8 or RGBA32F in native byte order.
#[derive(Debug, Clone, Copy)]
pub struct PixelView<'a> {
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// 4 bytes a pixel (RGBA8) or 16 (RGBA32F).
    pub format: PixelFormat,
    /// Exactly `width × height` pixels, no row padding.
    pub bytes: &'a [u8],
}

impl<'a> PixelView<'a> {
    /// A view of `bytes`, which must hold exactly `width`×`height` pixels of `format`.
    pub fn new(width: u32, height: u32, format: PixelFormat, bytes: &'a [u8]) -> PixelView<'a> {
        let pixel = match format {
            PixelFormat::Rgba8 => 4,
            PixelFormat::Rgba32Float => 16,
        };
        assert_eq!(bytes.len(), width as usize * height as usize * pixel, "{width}x{height} pixels");
        PixelView { width, height, format, bytes }
    }

    /// An owned copy.
    pub fn to_pixels(&self) -> Pixels {
        match self.format {
            PixelFormat::Rgba8 => Pixels::Rgba8(
                RgbaImage::from_raw(self.width, self.height, self.bytes.to_vec()).expect("size checked"),
            ),
            PixelFormat::Rgba32Float => {
                let floats: Vec<f32> = bytemuck::pod_collect_to_vec(self.bytes);
                Pixels::Rgba32F(
                    Rgba32FImage::from_raw(self.width, self.height, floats).expect("size checked"),
                )
            }
        }
    }
}

impl Pixels {
    /// The pixels, borrowed.
    pub fn view(&self) -> PixelView<'_> {
        let (w, h) = self.dimensions();
        match self {
            Pixels::Rgba8(i) => PixelView::new(w, h, PixelFormat::Rgba8, i.as_raw()),
            Pixels::Rgba32F(i) => {
                PixelView::new(w, h, PixelFormat::Rgba32Float, bytemuck::cast_slice(i.as_raw()))
            }
        }
    }
}
