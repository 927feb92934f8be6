//! What a render produces, whichever renderer made it: colour (and optionally depth) pixels,
//! owned ([`Frame`], [`Pixels`]) or borrowed in place ([`PixelView`]).

use image::{Rgba32FImage, RgbaImage};

use crate::passes::{Pass, PassImage, Passes};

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
    /// The colour output's format: RGBA8 for PNG (the default), RGBA32F for EXR.
    pub format: PixelFormat,
    /// Also return the D32 depth buffer, window z in 0..1. Single-sample renders only: with
    /// more samples the render is an error, not a frame without depth (the `depth` pass,
    /// metric and taken from one sample, works at any sample count).
    pub read_depth: bool,
    /// The passes to render besides colour ([`Pass::Color`] in it or not, colour is rendered).
    pub passes: Passes,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { format: PixelFormat::Rgba8, read_depth: false, passes: Passes::COLOR }
    }
}

/// Colour pixels, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub enum Pixels {
    /// [`PixelFormat::Rgba8`]: encoded as the scene's `color` says, straight alpha.
    Rgba8(RgbaImage),
    /// [`PixelFormat::Rgba32Float`]: linear, unclamped, straight alpha.
    Rgba32F(Rgba32FImage),
}

/// The result of one render.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The shaded image, always rendered, in [`RenderOptions::format`].
    pub color: Pixels,
    /// D32 depth values, row-major, row 0 at the top (when asked for and single-sampled).
    pub depth: Option<Vec<f32>>,
    /// The passes asked for other than colour, in [`Pass::ALL`] order.
    pub passes: Vec<PassImage>,
}

impl Frame {
    /// The pass `pass`, if it was rendered.
    pub fn pass(&self, pass: Pass) -> Option<&PassImage> {
        self.passes.iter().find(|p| p.pass == pass)
    }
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
