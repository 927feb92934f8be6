//! The passes a PNG can hold, and the PNG encoders for the ones the colour encoder does not
//! write: 16-bit for normals, IDs and the mask, 8-bit RGB for the shading terms.
//!
//! A PNG holds unsigned integers in 0..=255 or 0..=65535, so only a pass with a known range
//! fits one: normals (`-1..=1`, mapped to `0..=65535`), IDs (exact up to 65535), the mask
//! (`0..=1`), and the terms when their clamped (displayed) value is what is wanted. Depth,
//! distance and position are metric and unbounded (`+inf` on background): they go to `.exr` or
//! `.npy`, never to a PNG. See [`png_kind`].

use std::path::PathBuf;

use png::{BitDepth, ColorType, Compression, Filter};

use crate::error::{Error, InputError, Result};
use crate::frame::passes::{Pass, PassData, PassImage};

/// How a PNG holds a pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PngKind {
    /// 8-bit RGBA, encoded as renders are today ([`crate::output::encode`]): `color`.
    Rgba8,
    /// 8-bit RGB of the value clamped to 0..=1 ([`encode_png8_rgb`]): the terms.
    Rgb8,
    /// 16-bit RGB of `n·0.5 + 0.5` ([`encode_png16`]): `normal`.
    Rgb16,
    /// 16-bit grey ([`encode_png16`]): the IDs as they are, the mask scaled to 0..=65535.
    Gray16,
}

/// How a PNG holds `pass`; `None` where it cannot (depth, distance, position: metric floats).
pub fn png_kind(pass: Pass) -> Option<PngKind> {
    match pass {
        Pass::Color => Some(PngKind::Rgba8),
        Pass::Emissive | Pass::Ambient | Pass::Diffuse | Pass::Specular => Some(PngKind::Rgb8),
        Pass::Normal => Some(PngKind::Rgb16),
        Pass::ObjectId | Pass::MaterialId | Pass::Mask => Some(PngKind::Gray16),
        Pass::Depth | Pass::Distance | Pass::Position => None,
    }
}

/// A 16-bit PNG of a normal, ID or mask pass (big-endian samples, as PNG stores them).
///
/// - `normal`: RGB, `round((n·0.5 + 0.5)·65535)` clamped to 0..=65535 (NaN gives 0);
/// - `object_id`, `material_id`: grey, the ID itself; an ID over 65535 is an [`InputError`];
/// - `mask`: grey, `round(mask·65535)`, the mask clamped to 0..=1.
///
/// Any other pass is an [`InputError`] saying what it can be written to.
pub fn encode_png16(image: &PassImage) -> Result<Vec<u8>> {
    let pass = image.pass;
    let (color, samples): (ColorType, Vec<u16>) = match (png_kind(pass), &image.data) {
        (Some(PngKind::Rgb16), PassData::F32(v)) => {
            (ColorType::Rgb, v.iter().map(|&n| unorm16(n * 0.5 + 0.5)).collect())
        }
        (Some(PngKind::Gray16), PassData::F32(v)) => {
            (ColorType::Grayscale, v.iter().map(|&m| unorm16(m)).collect())
        }
        (Some(PngKind::Gray16), PassData::U32(v)) => {
            let ids = v.iter().map(|&id| u16::try_from(id).map_err(|_| id));
            let ids = ids.collect::<std::result::Result<Vec<u16>, u32>>().map_err(|id| {
                InputError::new(format!("{pass} {id} does not fit a 16-bit PNG; write .exr or .npy"))
            })?;
            (ColorType::Grayscale, ids)
        }
        _ => return Err(not_png16(pass).into()),
    };
    let bytes: Vec<u8> = samples.iter().flat_map(|s| s.to_be_bytes()).collect();
    write_png(image, color, BitDepth::Sixteen, &bytes)
}

/// An 8-bit RGB PNG of a term pass: each value clamped to 0..=1, times 255, rounded half to
/// even. Linear, with no transfer curve: the value the colour's sum clamps, scaled.
pub fn encode_png8_rgb(image: &PassImage) -> Result<Vec<u8>> {
    if png_kind(image.pass) != Some(PngKind::Rgb8) {
        return Err(InputError::new(format!(
            "{} is not written as an 8-bit RGB PNG (only the terms are: emissive, ambient, diffuse, specular)",
            image.pass
        ))
        .into());
    }
    let bytes: Vec<u8> = image.f32s().iter().map(|&x| unorm8(x)).collect();
    write_png(image, ColorType::Rgb, BitDepth::Eight, &bytes)
}

/// `round(x·65535)` of `x` clamped to 0..=1; NaN gives 0.
fn unorm16(x: f32) -> u16 {
    (x.clamp(0.0, 1.0) * 65535.0).round() as u16
}

/// `x` clamped to 0..=1, times 255, rounded half to even; NaN gives 0.
fn unorm8(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round_ties_even() as u8
}

/// Why `pass` has no 16-bit PNG, and what to write instead.
fn not_png16(pass: Pass) -> InputError {
    let message = match png_kind(pass) {
        None => format!("{pass} holds metric floats, which a PNG cannot hold; write .exr or .npy"),
        Some(PngKind::Rgba8) => format!("{pass} is written as an 8-bit PNG, not a 16-bit one"),
        Some(PngKind::Rgb8) => {
            format!(
                "{pass} is written as an 8-bit PNG (clamped to 0..=1) or as .exr or .npy, not a 16-bit PNG"
            )
        }
        Some(PngKind::Rgb16 | PngKind::Gray16) => unreachable!("{pass} has a 16-bit PNG"),
    };
    InputError::new(message)
}

/// The PNG of `bytes` (rows top first, samples as PNG stores them), fast deflate with the Sub
/// filter as [`crate::output::encode`] uses.
fn write_png(image: &PassImage, color: ColorType, depth: BitDepth, bytes: &[u8]) -> Result<Vec<u8>> {
    let fail = |e: png::EncodingError| Error::Encode {
        path: PathBuf::from(format!("{} pass", image.pass)),
        message: e.to_string(),
    };
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    encoder.set_compression(Compression::Fast);
    encoder.set_filter(Filter::Sub);
    let mut writer = encoder.write_header().map_err(fail)?;
    writer.write_image_data(bytes).map_err(fail)?;
    writer.finish().map_err(fail)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The decoded samples, their colour type and bit depth.
    fn decode(bytes: &[u8]) -> (ColorType, BitDepth, Vec<u8>) {
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        (info.color_type, info.bit_depth, buf)
    }

    fn u16s(bytes: &[u8]) -> Vec<u16> {
        bytes.chunks(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect()
    }

    #[test]
    fn normals_map_minus_one_to_zero_and_one_to_full_scale() {
        let n = vec![-1.0, 0.0, 1.0, 0.5, -2.0, f32::NAN];
        let image = PassImage::new(Pass::Normal, 2, 1, PassData::F32(n));
        let (color, depth, bytes) = decode(&encode_png16(&image).unwrap());
        assert_eq!((color, depth), (ColorType::Rgb, BitDepth::Sixteen));
        // 0.5·0.5 + 0.5 = 0.75 → 49151.25 → 49151; 0 → 32767.5 → 32768 (half away from zero).
        assert_eq!(u16s(&bytes), [0, 32768, 65535, 49151, 0, 0]);
    }

    #[test]
    fn ids_are_exact_and_too_large_ones_are_refused() {
        let image = PassImage::new(Pass::MaterialId, 2, 2, PassData::U32(vec![0, 1, 65535, 300]));
        let (color, depth, bytes) = decode(&encode_png16(&image).unwrap());
        assert_eq!((color, depth), (ColorType::Grayscale, BitDepth::Sixteen));
        assert_eq!(u16s(&bytes), [0, 1, 65535, 300], "rows top first");
        let big = PassImage::new(Pass::ObjectId, 1, 1, PassData::U32(vec![70_000]));
        let e = encode_png16(&big).unwrap_err().to_string();
        assert_eq!(e, "object_id 70000 does not fit a 16-bit PNG; write .exr or .npy");
    }

    #[test]
    fn mask_scales_to_full_range() {
        let image = PassImage::new(Pass::Mask, 4, 1, PassData::F32(vec![0.0, 0.25, 1.0, 1.5]));
        let (_, _, bytes) = decode(&encode_png16(&image).unwrap());
        assert_eq!(u16s(&bytes), [0, 16384, 65535, 65535]);
    }

    #[test]
    fn other_passes_say_where_to_go() {
        for pass in [Pass::Depth, Pass::Distance, Pass::Position, Pass::Color, Pass::Diffuse] {
            let image = PassImage::new(pass, 1, 1, PassData::F32(vec![0.0; pass.channels()]));
            let e = encode_png16(&image).unwrap_err().to_string();
            assert!(e.starts_with(pass.name()), "{e}");
            assert_eq!(e.contains(".exr or .npy"), pass != Pass::Color, "{e}");
        }
        let depth = PassImage::new(Pass::Depth, 1, 1, PassData::F32(vec![1.0]));
        assert!(encode_png8_rgb(&depth).is_err());
    }

    #[test]
    fn terms_clamp_and_round_half_to_even() {
        // Each tie lands exactly on k + 0.5 (checked below): 127.5 → 128, 1.5 → 2, 2.5 → 2,
        // 126.5 → 126, where rounding half away from zero would give 128, 2, 3, 127.
        let ties = [127.5f32, 1.5, 2.5, 126.5].map(|t| t / 255.0);
        for t in ties {
            assert_eq!((t * 255.0).fract(), 0.5, "{t}·255 is a tie");
        }
        let v = vec![-1.0, ties[0], 2.0, ties[1], ties[2], ties[3]];
        let image = PassImage::new(Pass::Specular, 2, 1, PassData::F32(v));
        let (color, depth, bytes) = decode(&encode_png8_rgb(&image).unwrap());
        assert_eq!((color, depth), (ColorType::Rgb, BitDepth::Eight));
        assert_eq!(bytes, [0, 128, 255, 2, 2, 126]);
    }

    #[test]
    fn only_depth_distance_and_position_have_no_png() {
        let none: Vec<Pass> = Pass::ALL.into_iter().filter(|&p| png_kind(p).is_none()).collect();
        assert_eq!(none, [Pass::Depth, Pass::Distance, Pass::Position]);
    }
}
