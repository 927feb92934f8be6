//! An animated PNG over a job's frames, in order: a turntable or a sweep that plays in any
//! browser, with no video codec to install.
//!
//! Streaming, so a long job holds one frame at a time: each frame is compressed into the file
//! as it is pushed. The file is written the way [`crate::output`] writes every output: a
//! regular file to a temporary file beside `path`, renamed over it by [`ApngWriter::finish`]
//! (a FIFO or a device is written into as frames come, [`crate::output::file`]). A job that
//! fails halfway (an error, a panic, an interrupt that unwinds) drops the writer, which
//! removes the temporary file and leaves an existing `path` as it was.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::OutputFile;

/// Plays forever, as viewers expect of a turntable.
const LOOP_FOREVER: u32 = 0;

/// An APNG being written, frame by frame.
pub struct ApngWriter {
    /// `None` once finished; dropped before the temporary file is removed.
    writer: Option<png::Writer<BufWriter<File>>>,
    /// The temporary file the encoder writes a clone of, persisted by `finish`.
    temp: Option<OutputFile>,
    path: PathBuf,
    frame_bytes: usize,
    frame_count: u32,
    pushed: u32,
}

impl ApngWriter {
    /// Starts `path` as a `width`×`height` RGBA8 animation of `frame_count` frames, each shown
    /// for `delay_ms` milliseconds, looping forever. Fails on zero frames or a zero size.
    pub fn create(path: &Path, width: u32, height: u32, frame_count: u32, delay_ms: u16) -> Result<Self> {
        let encode = |message: String| Error::Encode { path: path.to_path_buf(), message };
        if frame_count == 0 || width == 0 || height == 0 {
            return Err(encode(format!(
                "an animation of {frame_count} frames of {width}×{height} pixels is empty"
            )));
        }
        let frame_bytes = usize::try_from(u64::from(width) * u64::from(height) * 4)
            .map_err(|_| encode(format!("{width}×{height} frames are too large")))?;
        let mut temp = OutputFile::create(path)?;
        let sink = temp.file().try_clone().map_err(|e| Error::io(path, e))?;
        let mut this = ApngWriter {
            writer: None,
            temp: Some(temp),
            path: path.to_path_buf(),
            frame_bytes,
            frame_count,
            pushed: 0,
        };
        let mut encoder = png::Encoder::new(BufWriter::new(sink), width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        // As `output::encode` does for stills: fast deflate, the Sub filter.
        encoder.set_compression(png::Compression::Fast);
        encoder.set_filter(png::Filter::Sub);
        let fail = |e: png::EncodingError| encode(e.to_string());
        encoder.set_animated(frame_count, LOOP_FOREVER).map_err(fail)?;
        encoder.set_frame_delay(delay_ms, 1000).map_err(fail)?;
        this.writer = Some(encoder.write_header().map_err(fail)?);
        Ok(this)
    }

    /// Appends the next frame: `width * height * 4` bytes of RGBA8, rows top to bottom.
    pub fn push(&mut self, rgba8: &[u8]) -> Result<()> {
        if rgba8.len() != self.frame_bytes {
            return Err(self.error(format!("a frame is {} bytes, not {}", self.frame_bytes, rgba8.len())));
        }
        if self.pushed == self.frame_count {
            return Err(self.error(format!("the animation was started with {} frames", self.frame_count)));
        }
        let writer = self.writer.as_mut().expect("present until finish or drop");
        writer
            .write_image_data(rgba8)
            .map_err(|e| Error::Encode { path: self.path.clone(), message: e.to_string() })?;
        self.pushed += 1;
        Ok(())
    }

    /// Completes the file and renames it over `path`; fails, leaving `path` untouched, unless
    /// every frame announced to [`ApngWriter::create`] was pushed.
    pub fn finish(mut self) -> Result<()> {
        if self.pushed != self.frame_count {
            return Err(self.error(format!("{} of {} frames were pushed", self.pushed, self.frame_count)));
        }
        let writer = self.writer.take().expect("present until finish or drop");
        writer.finish().map_err(|e| self.error(e.to_string()))?;
        self.temp.take().expect("present until finish").persist()
    }

    fn error(&self, message: String) -> Error {
        Error::Encode { path: self.path.clone(), message }
    }
}

impl Drop for ApngWriter {
    fn drop(&mut self) {
        // The encoder's clone of the file first, then the temporary file (removed if not
        // persisted).
        drop(self.writer.take());
        drop(self.temp.take());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> TempDir {
            let dir = std::env::temp_dir().join(format!("vkshade-apng-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn entries(&self) -> Vec<String> {
            let mut names: Vec<String> = std::fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into())
                .collect();
            names.sort();
            names
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Frame `k` of a 5×3 animation: every pixel different, and different from frame to frame.
    fn frame(k: u8) -> Vec<u8> {
        (0..15u8).flat_map(|i| [i * 17, k * 50, 255 - i, 128 + k]).collect()
    }

    #[test]
    fn frames_and_delays_decode_as_pushed() {
        let dir = TempDir::new("decode");
        let path = dir.0.join("turntable.png");
        std::fs::write(&path, b"the previous run").unwrap();
        let mut writer = ApngWriter::create(&path, 5, 3, 3, 40).unwrap();
        for k in 0..3 {
            writer.push(&frame(k)).unwrap();
            assert_eq!(std::fs::read(&path).unwrap(), b"the previous run", "untouched until finish");
        }
        writer.finish().unwrap();
        assert_eq!(dir.entries(), ["turntable.png"], "no temporary file left");

        let decoder = png::Decoder::new(std::io::BufReader::new(File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let control = reader.info().animation_control.unwrap();
        assert_eq!((control.num_frames, control.num_plays), (3, LOOP_FOREVER));
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        for k in 0..3 {
            let info = reader.next_frame(&mut buf).unwrap();
            assert_eq!((info.width, info.height, info.color_type), (5, 3, png::ColorType::Rgba));
            let fc = reader.info().frame_control.unwrap();
            assert_eq!((fc.delay_num, fc.delay_den), (40, 1000), "frame {k}");
            assert_eq!(&buf[..info.buffer_size()], frame(k).as_slice(), "frame {k}");
        }
    }

    #[test]
    fn an_unfinished_writer_leaves_nothing_behind() {
        let dir = TempDir::new("drop");
        let path = dir.0.join("a.png");
        let mut writer = ApngWriter::create(&path, 5, 3, 2, 100).unwrap();
        writer.push(&frame(0)).unwrap();
        assert_eq!(dir.entries().len(), 1, "the temporary file exists while writing");
        drop(writer);
        assert!(dir.entries().is_empty(), "{:?}", dir.entries());

        std::fs::write(&path, b"old").unwrap();
        let mut writer = ApngWriter::create(&path, 5, 3, 2, 100).unwrap();
        writer.push(&frame(0)).unwrap();
        let e = writer.finish().unwrap_err().to_string();
        assert!(e.contains("1 of 2 frames"), "{e}");
        assert_eq!(dir.entries(), ["a.png"]);
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
    }

    #[test]
    fn wrong_frames_are_errors() {
        let dir = TempDir::new("errors");
        let path = dir.0.join("a.png");
        assert!(ApngWriter::create(&path, 5, 3, 0, 100).is_err());
        assert!(ApngWriter::create(&path, 0, 3, 1, 100).is_err());
        assert!(ApngWriter::create(&dir.0.join("no-dir/a.png"), 5, 3, 1, 100).is_err());
        let mut writer = ApngWriter::create(&path, 5, 3, 1, 100).unwrap();
        assert!(writer.push(&frame(0)[4..]).unwrap_err().to_string().contains("not 56"));
        writer.push(&frame(0)).unwrap();
        assert!(writer.push(&frame(1)).unwrap_err().to_string().contains("started with 1 frames"));
        writer.finish().unwrap();
        assert_eq!(dir.entries(), ["a.png"]);
    }
}
