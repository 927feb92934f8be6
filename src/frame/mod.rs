//! What a render produces, whichever renderer made it: colour (and optionally depth) pixels,
//! owned ([`Frame`], [`Pixels`]) or borrowed in place ([`PixelView`]).

pub(crate) mod attachments;
pub(crate) mod passes;
pub(crate) mod pixels;

pub use passes::{Pass, PassData, PassImage, PassType, Passes, PassesError, Viewpoint};
pub use pixels::{PixelFormat, PixelView, Pixels};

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
