//! The attachments every renderer draws into, defined once for the Vulkan path and the CPU
//! reference: the colour format an output needs, and the depth buffer (32-bit float, cleared
//! to [`DEPTH_CLEAR`], tested LESS, with writes).

use crate::frame::pixels::PixelFormat;
use crate::scene::ColorEncoding;

/// The value the depth buffer is cleared to: the far plane (Vulkan's z runs 0..1).
pub const DEPTH_CLEAR: f32 = 1.0;

/// The IDs word (the fourth channel of [`PassAttachment::PositionId`]): bit 31 set where a
/// fragment was drawn, bits 29-30 the covered samples less one (set by the 4-sample pick, 0
/// when drawn), bits 0-28 the 1-based object ID. Where bit 31 is clear, or the ID is 0, no
/// triangle is: single-sample IDs are cleared with the colour's clear value, whose alpha, a
/// float in 0..1, has bit 31 clear (or is -0, ID 0); 4-sample ones with zeros.
pub mod id_word {
    /// Bit 31: drawn.
    pub const COVERED: u32 = 1 << 31;
    /// The object ID's bits.
    pub const OBJECT: u32 = (1 << 29) - 1;
    /// The largest object ID the word holds.
    #[cfg(test)]
    pub const MAX_OBJECT_ID: u32 = OBJECT;

    /// The word of a pixel drawn by object `object_id` with `covered` samples (1..=4).
    pub fn new(object_id: u32, covered: u32) -> u32 {
        debug_assert!((1..=OBJECT).contains(&object_id) && (1..=4).contains(&covered));
        COVERED | (covered - 1) << 29 | object_id
    }

    /// The object ID and covered samples of `word`, or `None` where no triangle is.
    pub fn decode(word: u32) -> Option<(u32, u32)> {
        let object_id = word & OBJECT;
        (word & COVERED != 0 && object_id != 0).then_some((object_id, (word >> 29 & 3) + 1))
    }
}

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

    /// Turns pixels rendered over a premultiplied transparent background
    /// ([`crate::scene::ImageSettings::clear_color`]) into straight alpha, in place: each colour
    /// divided by its alpha (in linear light for sRGB), and 0 where the alpha is 0. Opaque
    /// pixels are unchanged, bit for bit.
    pub fn unpremultiply(self, bytes: &mut [u8]) {
        match self {
            ColorFormat::Float32 => {
                for p in bytemuck::cast_slice_mut::<u8, f32>(bytes).chunks_exact_mut(4) {
                    let a = p[3];
                    if a != 1.0 {
                        for c in &mut p[..3] {
                            *c = if a > 0.0 { *c / a } else { 0.0 };
                        }
                    }
                }
            }
            ColorFormat::Unorm8 | ColorFormat::Srgb8 => {
                for p in bytes.chunks_exact_mut(4) {
                    let a = p[3];
                    if a == 255 {
                        continue;
                    }
                    let alpha = a as f32 / 255.0;
                    for c in &mut p[..3] {
                        let value = *c as f32 / 255.0;
                        let straight = match self {
                            ColorFormat::Srgb8 => srgb_encode(srgb_decode(value) / alpha),
                            _ => value / alpha,
                        };
                        *c = if a == 0 { 0 } else { (straight.clamp(0.0, 1.0) * 255.0).round() as u8 };
                    }
                }
            }
        }
    }

    /// The pixel format read back from it.
    pub fn pixel_format(self) -> PixelFormat {
        match self {
            ColorFormat::Float32 => PixelFormat::Rgba32Float,
            ColorFormat::Unorm8 | ColorFormat::Srgb8 => PixelFormat::Rgba8,
        }
    }
}

/// The attachments of the render passes ([`crate::frame::passes`]) beyond colour and depth, each at
/// the fragment output location of the same number (`glsl/passes.glsl` is the twin).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PassAttachment {
    /// `RGBA32UI`: the world position's bits in xyz, the [`id_word`] in w.
    PositionId = 1,
    /// `RGBA32UI`: the shading normal's bits in xyz, the 1-based material ID in w.
    NormalMaterial = 2,
    /// `RGBA32F` each, the three together: the four terms of the equation, twelve floats in
    /// order (emissive rgb, ambient rgb, diffuse rgb, specular rgb), four to an attachment
    /// ([`term_word`]); packed, since on lavapipe a frame's cost grows with the number of
    /// attachments written more than with their bytes.
    Terms0 = 3,
    /// Ambient gb, diffuse rg.
    Terms1 = 4,
    /// Diffuse b, specular rgb.
    Terms2 = 5,
}

impl PassAttachment {
    /// The geometry group: made together, never averaged; eight 32-bit words, packed for the
    /// same reason as the terms.
    pub const GEOMETRY: [PassAttachment; 2] = [PassAttachment::PositionId, PassAttachment::NormalMaterial];
    /// The term group: made together, averaged with 4 samples.
    pub const TERMS: [PassAttachment; 3] =
        [PassAttachment::Terms0, PassAttachment::Terms1, PassAttachment::Terms2];

    /// The fragment output location, and index in the subpass's colour attachments.
    pub fn location(self) -> u32 {
        self as u32
    }

    /// Whether it holds integers (`RGBA32UI`) rather than floats (`RGBA32F`).
    pub fn is_integer(self) -> bool {
        PassAttachment::GEOMETRY.contains(&self)
    }

    /// Whether 4-sample renders resolve (average) it; the others are picked, one sample's.
    pub fn averaged(self) -> bool {
        PassAttachment::TERMS.contains(&self)
    }

    /// Bytes per pixel (four 32-bit channels).
    pub fn bytes_per_pixel(self) -> u64 {
        16
    }

    /// A name for debug labels.
    pub fn name(self) -> &'static str {
        match self {
            PassAttachment::PositionId => "position and ID",
            PassAttachment::NormalMaterial => "normal and material",
            PassAttachment::Terms0 => "terms 0",
            PassAttachment::Terms1 => "terms 1",
            PassAttachment::Terms2 => "terms 2",
        }
    }
}

/// Where channel `channel` (0..3) of term `term` (0..4: emissive, ambient, diffuse, specular)
/// lies in the term attachments: the index into [`PassAttachment::TERMS`] and the component.
pub fn term_word(term: usize, channel: usize) -> (usize, usize) {
    let word = 3 * term + channel;
    (word / 4, word % 4)
}

/// Which groups of [`PassAttachment`]s a render pass has: what a set of passes needs. Each
/// group is all or nothing, so that each mode has four shader variants, not one per set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct PassGroups {
    /// Position, normal and IDs (for depth, distance, normal, position, IDs and mask).
    pub geometry: bool,
    /// The four terms.
    pub terms: bool,
}

impl PassGroups {
    /// Colour and depth only.
    pub const NONE: PassGroups = PassGroups { geometry: false, terms: false };

    /// The attachments, in location order.
    pub fn attachments(self) -> Vec<PassAttachment> {
        let geometry = PassAttachment::GEOMETRY.iter().filter(|_| self.geometry);
        let terms = PassAttachment::TERMS.iter().filter(|_| self.terms);
        geometry.chain(terms).copied().collect()
    }

    /// Whether a single-sample frame takes its coverage from the depth buffer: the terms
    /// without the geometry attachments, whose ID words say it otherwise ([`id_word`]).
    pub fn coverage_from_depth(self) -> bool {
        self.terms && !self.geometry
    }

    /// Colour attachments of the drawing subpass: one past the highest location used.
    pub fn color_slots(self) -> u32 {
        self.attachments().last().map_or(1, |a| a.location() + 1)
    }

    /// The shader variant's file suffix (`build.rs`): `""`, `-g`, `-t` or `-gt`.
    pub fn shader_suffix(self) -> &'static str {
        match (self.geometry, self.terms) {
            (false, false) => "",
            (true, false) => "-g",
            (false, true) => "-t",
            (true, true) => "-gt",
        }
    }
}

/// The sRGB transfer function, linear → encoded (exact; for host-side conversions).
pub fn srgb_encode(c: f32) -> f32 {
    if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// Its inverse, encoded → linear.
pub fn srgb_decode(c: f32) -> f32 {
    if c <= 0.040_45 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_words_round_trip_and_no_clear_alpha_reads_as_drawn() {
        for (object_id, covered) in [(1, 1), (7, 4), (id_word::MAX_OBJECT_ID, 3)] {
            assert_eq!(id_word::decode(id_word::new(object_id, covered)), Some((object_id, covered)));
        }
        // Single-sample words are cleared with the colour's clear value: its alpha, any float
        // in 0..=1 (and -0), is never a drawn pixel's word; nor are 4-sample zeros.
        for alpha in [0.0f32, -0.0, 1e-45, 1e-40, 0.5, 1.0] {
            assert_eq!(id_word::decode(alpha.to_bits()), None, "alpha {alpha}");
        }
        assert_eq!(id_word::decode(0), None);
    }

    #[test]
    fn the_terms_fill_three_attachments_in_order() {
        let words: Vec<_> = (0..4).flat_map(|t| (0..3).map(move |c| term_word(t, c))).collect();
        let expected: Vec<_> = (0..3).flat_map(|a| (0..4).map(move |c| (a, c))).collect();
        assert_eq!(words, expected);
    }
}
