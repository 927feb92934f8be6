//! Writing images: PNG (8-bit) or OpenEXR (linear float). A regular file is written
//! atomically — the bytes go to a temporary file in the same directory, which is then renamed
//! over the target, so a failed render never leaves a broken file or destroys an existing one;
//! a FIFO, a character device or `-` (standard output) is written into, never replaced
//! (`mod@file`).

pub(crate) mod animation;
pub(crate) mod exr;
pub(crate) mod file;
pub(crate) mod npy;
pub(crate) mod palette;
pub(crate) mod png16;
pub(crate) mod sheet;
pub(crate) mod synthetic;
pub(crate) mod temp;

use std::io::Write;
use std::path::Path;

use image::codecs::openexr::OpenExrEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};

use crate::error::{Error, InputError, Result};
use crate::frame::attachments::srgb_encode;
use crate::frame::passes::{Pass, PassData, PassImage, Passes};
use crate::frame::{PixelFormat, PixelView, Pixels};
use crate::scene::ColorEncoding;
pub use exr::encode_layers as encode_exr;
pub use file::STDOUT;
pub(crate) use file::{Destination, OutputFile};
pub use npy::encode_npy;
pub use png16::encode_png16;
pub use sheet::{GAP as SHEET_GAP, SheetLayout};
pub use synthetic::synthetic_passes;
pub(crate) use temp::TempFile;
pub use temp::remove_live as remove_temp_files;

/// The kinds of file vkshade writes, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// `.png`: colour 8-bit RGBA; the terms 8-bit RGB (clamped); normals, IDs and the mask
    /// 16-bit (`png16`); metric passes not at all.
    Png,
    /// `.exr`: 32-bit float, linear and unclamped; several passes as named layers (`exr`).
    Exr,
    /// `.npy`: one pass as a NumPy array, float32 (IDs uint32), H×W or H×W×C (`npy`).
    Npy,
}

impl OutputKind {
    /// The kind for `path`'s extension; PNG for a stream without one (`-`, `/dev/stdout`, a
    /// FIFO).
    pub fn for_path(path: &Path) -> std::result::Result<OutputKind, InputError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(OutputKind::Png),
            Some("exr") => Ok(OutputKind::Exr),
            Some("npy") => Ok(OutputKind::Npy),
            None if Destination::of(path).is_ok_and(Destination::is_stream) => Ok(OutputKind::Png),
            _ => Err(InputError::new(format!(
                "{}: unsupported output type (use .png for 8-bit, .exr for linear float, .npy for arrays)",
                path.display()
            ))),
        }
    }

    /// The pixel format a render for this kind of file needs.
    pub fn pixel_format(self) -> PixelFormat {
        match self {
            OutputKind::Png => PixelFormat::Rgba8,
            OutputKind::Exr | OutputKind::Npy => PixelFormat::Rgba32Float,
        }
    }

    /// Whether one file of this kind holds several passes.
    pub fn holds_many(self) -> bool {
        self == OutputKind::Exr
    }

    /// Why this kind of file cannot hold `pass`, if it cannot.
    pub fn refuses(self, pass: Pass) -> Option<String> {
        match self {
            OutputKind::Png if png16::png_kind(pass).is_none() => Some(format!(
                "the {pass} pass holds metric floats, which a PNG cannot: write it to .exr or .npy"
            )),
            _ => None,
        }
    }

    /// The extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            OutputKind::Png => "png",
            OutputKind::Exr => "exr",
            OutputKind::Npy => "npy",
        }
    }
}

/// Encodes the file of `kind` holding `passes` of a frame whose colour is `color` and whose
/// other passes `pass` gives; `path` names it in errors. Colour goes to PNG as rendered (8-bit)
/// and to EXR and `.npy` as linear float RGBA (render it as [`PixelFormat::Rgba32Float`]); a
/// term goes to an 8-bit PNG encoded as the colour is (`encoding`: sRGB or linear), so that
/// it looks like the picture it is part of.
pub fn encode_passes(
    kind: OutputKind,
    passes: Passes,
    color: PixelView,
    pass: &dyn Fn(Pass) -> Option<PassImage>,
    encoding: ColorEncoding,
    path: &Path,
) -> Result<Vec<u8>> {
    let image = |p: Pass| -> Result<PassImage> {
        if p == Pass::Color {
            return PassImage::color(color).ok_or_else(|| Error::Encode {
                path: path.to_path_buf(),
                message: "colour was rendered in 8 bits, not as float".into(),
            });
        }
        pass(p).ok_or_else(|| Error::Encode {
            path: path.to_path_buf(),
            message: format!("the {p} pass was not rendered"),
        })
    };
    let single = || {
        let mut it = passes.iter();
        match (it.next(), it.next()) {
            (Some(p), None) => Ok(p),
            _ => Err(Error::Encode {
                path: path.to_path_buf(),
                message: format!("a .{} file holds one pass, not {}", kind.extension(), passes.names()),
            }),
        }
    };
    let relabel = |e: Error| match e {
        Error::Encode { message, .. } => Error::Encode { path: path.to_path_buf(), message },
        e => e,
    };
    match kind {
        OutputKind::Exr if passes == Passes::COLOR => encode(color, path),
        OutputKind::Exr => {
            let images = passes.iter().map(image).collect::<Result<Vec<_>>>()?;
            exr::encode_layers(&images).map_err(relabel)
        }
        OutputKind::Npy => Ok(npy::encode_npy(&image(single()?)?)),
        OutputKind::Png => match single()? {
            Pass::Color => encode(color, path),
            p if p.is_term() => {
                let mut term = image(p)?;
                if let (ColorEncoding::Srgb, PassData::F32(values)) = (encoding, &mut term.data) {
                    values.iter_mut().for_each(|v| *v = srgb_encode(v.clamp(0.0, 1.0)));
                }
                png16::encode_png8_rgb(&term).map_err(relabel)
            }
            p => png16::encode_png16(&image(p)?).map_err(relabel),
        },
    }
}

/// The width and height of the image file vkshade wrote at `path` (PNG, EXR or `.npy`), read
/// from its header; `None` if it is not one (missing, another format, truncated).
pub fn dimensions(path: &Path) -> Option<(u32, u32)> {
    match OutputKind::for_path(path).ok()? {
        OutputKind::Png => image::image_dimensions(path).ok(),
        OutputKind::Exr => {
            let meta = ::exr::meta::MetaData::read_from_file(path, false).ok()?;
            let size = meta.headers.first()?.layer_size;
            Some((u32::try_from(size.width()).ok()?, u32::try_from(size.height()).ok()?))
        }
        OutputKind::Npy => {
            use std::io::Read;
            let mut head = Vec::new();
            std::fs::File::open(path).ok()?.take(4096).read_to_end(&mut head).ok()?;
            npy::dimensions(&head)
        }
    }
}

/// Encodes `pixels` for `path` (PNG for 8-bit pixels, EXR for float) and writes it ([`fn@write`]).
///
/// ```
/// use vkshade::frame::Pixels;
///
/// # fn main() -> vkshade::Result<()> {
/// let gray = image::RgbaImage::from_pixel(64, 48, image::Rgba([128, 128, 128, 255]));
/// let path = std::env::temp_dir().join("vkshade-doc-save.png");
/// vkshade::output::save(&Pixels::Rgba8(gray), &path)?; // replaced atomically
/// assert_eq!(vkshade::output::dimensions(&path), Some((64, 48)));
/// # std::fs::remove_file(&path).ok();
/// # Ok(())
/// # }
/// ```
pub fn save(pixels: &Pixels, path: &Path) -> Result<()> {
    save_view(pixels.view(), path)
}

/// [`save`] for borrowed pixels (a rendered frame's mapped readback, say).
pub fn save_view(pixels: PixelView, path: &Path) -> Result<()> {
    let bytes = encode(pixels, path)?;
    write(path, &bytes)
}

/// The encoded file: PNG for 8-bit pixels, OpenEXR for float pixels (`path` names it in errors).
pub fn encode(pixels: PixelView, path: &Path) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let fail = |e: image::ImageError| Error::Encode { path: path.to_path_buf(), message: e.to_string() };
    let (w, h) = (pixels.width, pixels.height);
    match pixels.format {
        PixelFormat::Rgba8 => {
            // Fast deflate with the Sub filter: a 1920×1080 render encodes in a few tens of
            // milliseconds, files about 1.5× the size of the slowest setting.
            PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Sub)
                .write_image(pixels.bytes, w, h, ExtendedColorType::Rgba8)
                .map_err(fail)?;
        }
        PixelFormat::Rgba32Float => {
            OpenExrEncoder::new(std::io::Cursor::new(&mut bytes))
                .write_image(pixels.bytes, w, h, ExtendedColorType::Rgba32F)
                .map_err(fail)?;
        }
    }
    Ok(bytes)
}

/// Writes an output: a regular file atomically ([`write_atomic`]), a FIFO, a character device
/// or `-` in place (`mod@file`).
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut out = OutputFile::create(path)?;
    out.file().write_all(bytes).map_err(|e| Error::io(path, e))?;
    out.persist()
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename
/// (`temp`: short temporary names, removed on failure and on signals; the mode of an existing
/// file kept; symbolic links written through); a `path` that is not a regular file is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut temp = TempFile::create(path)?;
    temp.file().write_all(bytes).map_err(|e| Error::io(path, e))?;
    temp.persist()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("vkshade-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.bin");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let entries: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(entries.len(), 1, "no temporary file left behind");
        let missing = dir.join("no-such-dir").join("b.bin");
        assert!(write_atomic(&missing, b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writers_sharing_a_process_id_draw_different_temporary_names() {
        let dir = std::env::temp_dir().join(format!("vkshade-temp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.json");
        let a = TempFile::create(&path).unwrap();
        let b = TempFile::create(&path).unwrap();
        assert_ne!(a.path(), b.path());
        // Another writer's temporary file, as a shard in another pid namespace would leave it.
        let theirs = dir.join(format!("{}{}-000000000000.tmp", temp::PREFIX, std::process::id()));
        std::fs::write(&theirs, b"theirs").unwrap();
        write_atomic(&path, b"ours").unwrap();
        assert_eq!(std::fs::read(&theirs).unwrap(), b"theirs", "left alone");
        assert_eq!(std::fs::read(&path).unwrap(), b"ours");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn output_kind_from_extension() {
        assert_eq!(OutputKind::for_path(Path::new("a.PNG")).unwrap(), OutputKind::Png);
        assert_eq!(OutputKind::for_path(Path::new("a.exr")).unwrap(), OutputKind::Exr);
        assert!(OutputKind::for_path(Path::new("a.jpg")).is_err());
    }
}
