//! The encoder threads: each takes a rendered frame from the queue, encodes and writes its files
//! (each atomically), hands its pixels to the sheet and the animation, and reports the frame's
//! manifest line back to the rendering thread; a frame an earlier run wrote is read back for
//! the sheet and the animation only.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, Sender};
use std::time::Instant;

use super::collect::Collectors;
use crate::error::{Error, Result};
use crate::frame::passes::{Pass, PassImage};
use crate::frame::{PixelFormat, PixelView};
use crate::job::manifest::ManifestLine;
use crate::job::{FrameFile, Job};
use crate::renderer::RenderedFrame;
use crate::scene::ColorEncoding;

/// A frame handed to an encoder.
pub(super) enum Work {
    /// Encode and write a rendered frame; `line` is its manifest line so far.
    Encode { rendered: RenderedFrame, encoding: ColorEncoding, files: Vec<FrameFile>, line: ManifestLine },
    /// A frame an earlier run wrote: read its image back for the sheet and the animation.
    Load { frame: usize, path: PathBuf },
}

/// What an encoder reports.
pub(super) enum Done {
    Written(ManifestLine),
    Failed(usize, Error),
}

/// Writes a frame's `files` (each atomically, its directory made if needed) from its colour
/// and its other passes (`pass`); `encoding` is the colour's, for 8-bit term files.
pub fn write_files(
    files: &[FrameFile],
    color: PixelView,
    pass: &dyn Fn(Pass) -> Option<PassImage>,
    encoding: ColorEncoding,
) -> Result<()> {
    for file in files {
        let path = Path::new(&file.path);
        make_parent(path)?;
        let bytes = if file.preview {
            let id = file.passes.iter().next().and_then(pass).ok_or_else(|| Error::Encode {
                path: path.to_path_buf(),
                message: "the ID pass was not rendered".into(),
            })?;
            let preview = crate::output::palette::id_preview(&id);
            let view =
                PixelView::new(preview.width(), preview.height(), PixelFormat::Rgba8, preview.as_raw());
            crate::output::encode(view, path)?
        } else {
            crate::output::encode_passes(file.kind, file.passes, color, pass, encoding, path)?
        };
        crate::output::write(path, &bytes)?;
    }
    Ok(())
}

/// An encoder thread: takes work until the queue closes.
pub(super) fn encode_loop(work: &Mutex<Receiver<Work>>, done: &Sender<Done>, collectors: &Collectors) {
    loop {
        let next = work.lock().unwrap_or_else(|e| e.into_inner()).recv();
        let Ok(item) = next else { return };
        match item {
            Work::Encode { rendered, encoding, files, mut line } => {
                let started = Instant::now();
                let frame = line.frame;
                let pixels = rendered.color();
                let written = write_files(&files, pixels, &|p| rendered.pass(p), encoding);
                if written.is_ok() {
                    collectors.add(frame, pixels, encoding);
                }
                drop(rendered);
                line.encode_ms = started.elapsed().as_secs_f64() * 1e3;
                let _ = done.send(match written {
                    Ok(()) => Done::Written(line),
                    Err(e) => Done::Failed(frame, e),
                });
            }
            Work::Load { frame, path } => {
                if let Ok(img) = image::open(&path) {
                    let img = img.to_rgba8();
                    let view = PixelView::new(img.width(), img.height(), PixelFormat::Rgba8, img.as_raw());
                    collectors.add(frame, view, ColorEncoding::Linear);
                }
            }
        }
    }
}

/// Makes the directory `path` goes in, as a job writes into folders of its own.
pub(super) fn make_parent(path: &Path) -> Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir)
            .map_err(|source| Error::OutputDirectory { dir: dir.to_path_buf(), source }),
        None => Ok(()),
    }
}

/// Makes every directory the files of `frames` go in, before anything is rendered, so that an
/// output path that cannot be written fails at once, naming the directory. (A job of several
/// frames makes each frame's as it writes it, so that with `keep_going` one bad folder fails
/// one frame.)
pub fn make_output_dirs(job: &Job, frames: &[usize]) -> Result<()> {
    let dirs: std::collections::BTreeSet<PathBuf> = frames
        .iter()
        .flat_map(|&k| job.files_for(&job.frame(k)))
        .filter_map(|f| Path::new(&f.path).parent().map(Path::to_path_buf))
        .collect();
    dirs.iter().try_for_each(|dir| make_parent(&dir.join("x")))
}
