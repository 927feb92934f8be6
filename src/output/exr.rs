//! Every pass of a frame in one OpenEXR file: one part, one channel list, the channels named
//! the way Blender and Nuke name a multi-layer file's (`layer.channel`).
//!
//! The colour is the plain `R`, `G`, `B`, `A` that every viewer shows as the image; each other
//! pass is a layer of its own:
//!
//! | pass | channels | type |
//! |---|---|---|
//! | `color` | `R`, `G`, `B`, `A` | FLOAT |
//! | `depth`, `distance` | `depth.Z`, `distance.Z` | FLOAT |
//! | `normal`, `position` | `normal.X`, `normal.Y`, `normal.Z` (and `position.*`) | FLOAT |
//! | `object_id`, `material_id` | `object_id.X`, `material_id.X` | UINT |
//! | `mask` | `mask.X` | FLOAT |
//! | `emissive` … `specular` | `emissive.R`, `emissive.G`, `emissive.B` (and so on) | FLOAT |
//!
//! Scan lines, ZIP-compressed 16 lines to a block (lossless, so `+inf` backgrounds and the
//! IDs come back bit for bit), in increasing Y: row 0 of every pass is the top of the image,
//! as EXR's data window has it.

use std::path::PathBuf;

use ::exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, SmallVec, Vec2,
    WritableImage,
};

use crate::error::{Error, Result};
use crate::frame::passes::{Pass, PassData, PassImage};

/// How the file's pixels are stored: ZIP over 16 scan lines (lossless), in increasing Y.
///
/// Measured on the 12 passes of a 1920×1080 [`synthetic_passes`] frame, 2 cores, encode plus
/// [`write_atomic`] (which syncs): uncompressed 214 MiB in 1.2 s, ZIP16 15 MiB in 0.6–0.75 s,
/// RLE 35 MiB in 0.42 s, PIZ 19 MiB in 1.3 s. RLE only wins on flat regions such as that
/// frame's background; ZIP also shrinks smooth float surfaces, and every reader has it.
///
/// [`synthetic_passes`]: crate::output::synthetic::synthetic_passes
/// [`write_atomic`]: crate::output::write_atomic
const ENCODING: Encoding = Encoding::SMALL_LOSSLESS;

/// The EXR channel names of `pass`, in the order of its values per pixel.
pub fn channel_names(pass: Pass) -> Vec<String> {
    let suffixes: &[&str] = match pass {
        Pass::Color => return ["R", "G", "B", "A"].map(String::from).to_vec(),
        Pass::Depth | Pass::Distance => &["Z"],
        Pass::Normal | Pass::Position => &["X", "Y", "Z"],
        Pass::ObjectId | Pass::MaterialId | Pass::Mask => &["X"],
        Pass::Emissive | Pass::Ambient | Pass::Diffuse | Pass::Specular => &["R", "G", "B"],
    };
    debug_assert_eq!(suffixes.len(), pass.channels());
    suffixes.iter().map(|s| format!("{}.{s}", pass.name())).collect()
}

/// One multi-layer OpenEXR file of `images`, which must be distinct passes of one size.
pub fn encode_layers(images: &[PassImage]) -> Result<Vec<u8>> {
    let first = images.first().expect("at least one pass to write");
    let (width, height) = (first.width, first.height);
    let mut channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    for (i, image) in images.iter().enumerate() {
        assert_eq!((image.width, image.height), (width, height), "{}: size of the other passes", image.pass);
        assert!(!images[..i].iter().any(|other| other.pass == image.pass), "{} given twice", image.pass);
        for (c, name) in channel_names(image.pass).into_iter().enumerate() {
            channels.push(AnyChannel::new(name.as_str(), samples(image, c)));
        }
    }
    let size = Vec2(width as usize, height as usize);
    let layer = Layer::new(size, LayerAttributes::default(), ENCODING, AnyChannels::sort(channels));
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .to_buffered(&mut bytes)
        .map_err(|e| Error::Encode { path: PathBuf::from("multi-layer EXR"), message: e.to_string() })?;
    Ok(bytes.into_inner())
}

/// Channel `c` of `image`, one value per pixel.
fn samples(image: &PassImage, c: usize) -> FlatSamples {
    let n = image.channels();
    match &image.data {
        PassData::F32(v) => FlatSamples::F32(v.iter().skip(c).step_by(n).copied().collect()),
        PassData::U32(v) => FlatSamples::U32(v.iter().skip(c).step_by(n).copied().collect()),
    }
}

#[cfg(test)]
mod tests {
    use ::exr::prelude::{ReadChannels, ReadLayers};

    use super::*;
    use crate::output::synthetic::synthetic_passes;

    /// The channels of a file read back, by name.
    fn read_back(bytes: &[u8]) -> Vec<(String, FlatSamples)> {
        let image = ::exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .unwrap();
        assert_eq!(image.layer_data.len(), 1, "one part");
        let layer = &image.layer_data[0];
        assert_eq!(layer.encoding.line_order, ::exr::prelude::LineOrder::Increasing);
        assert_eq!(layer.encoding.blocks, ::exr::prelude::Blocks::ScanLines);
        layer.channel_data.list.iter().map(|c| (c.name.to_string(), c.sample_data.clone())).collect()
    }

    #[test]
    fn every_pass_comes_back_bit_exact_under_its_names() {
        let (w, h) = (7, 5);
        let passes = synthetic_passes(w, h);
        let channels = read_back(&encode_layers(&passes).unwrap());
        let total: usize = Pass::ALL.iter().map(|&p| p.channels()).sum();
        assert_eq!(channels.len(), total);
        for image in &passes {
            for (c, name) in channel_names(image.pass).iter().enumerate() {
                let (_, got) = channels.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name}"));
                match (samples(image, c), got) {
                    (FlatSamples::F32(want), FlatSamples::F32(got)) => {
                        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&want), bits(got), "{name}");
                    }
                    (FlatSamples::U32(want), FlatSamples::U32(got)) => assert_eq!(&want, got, "{name}"),
                    (_, got) => panic!("{name}: wrong sample type {got:?}"),
                }
            }
        }
    }

    #[test]
    fn a_plain_rgba_reader_sees_the_colour() {
        // The `image` crate reads R, G, B, A and ignores the other layers, as viewers do.
        let passes = synthetic_passes(6, 4);
        let rgba = image::load_from_memory(&encode_layers(&passes).unwrap()).unwrap().into_rgba32f();
        let color = passes[0].f32s();
        assert_eq!(passes[0].pass, Pass::Color);
        assert_eq!(rgba.dimensions(), (6, 4));
        assert_eq!(
            rgba.as_raw().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            color.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn rows_are_top_first_and_odd_values_survive() {
        // 2×2: row 0 holds +inf and a negative value, row 1 the largest finite and -0.
        let depth =
            PassImage::new(Pass::Depth, 2, 2, PassData::F32(vec![f32::INFINITY, -3.5, f32::MAX, -0.0]));
        let ids = PassImage::new(Pass::ObjectId, 2, 2, PassData::U32(vec![0, 1, 70_000, u32::MAX]));
        let channels = read_back(&encode_layers(&[depth, ids]).unwrap());
        let names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["depth.Z", "object_id.X"]);
        let FlatSamples::F32(z) = &channels[0].1 else { panic!("depth is FLOAT") };
        assert_eq!(
            z.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            [f32::INFINITY, -3.5, f32::MAX, -0.0].map(f32::to_bits)
        );
        assert_eq!(channels[1].1, FlatSamples::U32(vec![0, 1, 70_000, u32::MAX]));
    }

    #[test]
    fn channel_names_follow_the_layer_dot_channel_convention() {
        assert_eq!(channel_names(Pass::Color), ["R", "G", "B", "A"]);
        assert_eq!(channel_names(Pass::Depth), ["depth.Z"]);
        assert_eq!(channel_names(Pass::Normal), ["normal.X", "normal.Y", "normal.Z"]);
        assert_eq!(channel_names(Pass::MaterialId), ["material_id.X"]);
        assert_eq!(channel_names(Pass::Specular), ["specular.R", "specular.G", "specular.B"]);
        for p in Pass::ALL {
            assert_eq!(channel_names(p).len(), p.channels(), "{p}");
        }
    }

    #[test]
    #[should_panic(expected = "size of the other passes")]
    fn passes_of_different_sizes_are_a_bug() {
        let a = PassImage::new(Pass::Mask, 1, 1, PassData::F32(vec![1.0]));
        let b = PassImage::new(Pass::Depth, 2, 1, PassData::F32(vec![1.0, 2.0]));
        let _ = encode_layers(&[a, b]);
    }
}
