//! The manifest: one JSON line per finished frame, appended as frames finish (JSON Lines). A line
//! is written only after every file of its frame is in place, so a line says "complete"; a run
//! that is killed leaves at worst a torn last line, which readers skip. `--resume` skips the
//! frames whose line is there and still this job's (`run::resumed_frames`).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::output::OutputFile;

/// One finished frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestLine {
    /// Index in the whole job (views × sweep values, view-major).
    pub frame: usize,
    /// Index of its view.
    pub view: usize,
    /// The files written for it, as the output template gave them.
    pub files: Vec<String>,
    /// Each swept key's value in this frame.
    pub values: BTreeMap<String, serde_json::Value>,
    /// The camera it was rendered with: size, K, world_to_camera (OpenCV), near, far.
    pub camera: serde_json::Value,
    /// Submit to pixels-ready on the host, and encoding plus writing, in milliseconds.
    pub render_ms: f64,
    /// Encoding and writing its files, on an encoder thread, milliseconds.
    pub encode_ms: f64,
    /// Every file of the frame is written.
    pub complete: bool,
}

/// The lines of the manifest at `path` that parse; a missing file has none. A manifest that is
/// not a regular file (a FIFO, `/dev/stdout`) cannot be read back: an error, not a wait.
pub fn read(path: &Path) -> Result<Vec<ManifestLine>> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) || path.as_os_str() == crate::output::STDOUT {
        let why = "a resumed run reads its manifest back, and this is not a regular file";
        return Err(Error::io(path, std::io::Error::new(std::io::ErrorKind::InvalidInput, why)));
    }
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(text.lines().filter_map(|l| serde_json::from_str(l).ok()).collect()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// The manifest being written.
pub struct Manifest {
    file: File,
    path: PathBuf,
}

impl Manifest {
    /// Starts the manifest at `path` with `kept` (the lines of an earlier run that a resumed
    /// run keeps; none for a fresh run). A regular file is replaced atomically, then appended
    /// to; a FIFO, a device or `-` is written into as lines come (JSON Lines to follow a job).
    pub fn create(path: &Path, kept: &[ManifestLine]) -> Result<Manifest> {
        let mut text = String::new();
        for line in kept {
            text.push_str(&serde_json::to_string(line).expect("a manifest line serialises"));
            text.push('\n');
        }
        let mut out = OutputFile::create(path)?;
        out.file().write_all(text.as_bytes()).map_err(|e| Error::io(path, e))?;
        let file = match out {
            OutputFile::Stream { file, .. } => file,
            replace => {
                replace.persist()?;
                std::fs::OpenOptions::new().append(true).open(path).map_err(|e| Error::io(path, e))?
            }
        };
        Ok(Manifest { file, path: path.to_path_buf() })
    }

    /// Appends `line` (one `write` of the whole line, so that a reader never sees half of it
    /// unless the process dies inside that call).
    pub fn append(&mut self, line: &ManifestLine) -> Result<()> {
        let mut text = serde_json::to_string(line).expect("a manifest line serialises");
        text.push('\n');
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| Error::io(&self.path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(frame: usize, files: &[&str]) -> ManifestLine {
        ManifestLine {
            frame,
            view: frame,
            files: files.iter().map(|f| f.to_string()).collect(),
            values: BTreeMap::from([("shininess".to_string(), serde_json::json!(10.0))]),
            camera: serde_json::json!({"width": 4}),
            render_ms: 1.5,
            encode_ms: 0.5,
            complete: true,
        }
    }

    #[test]
    fn lines_round_trip_and_torn_lines_are_skipped() {
        let dir = std::env::temp_dir().join(format!("vkshade-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.jsonl");
        let mut m = Manifest::create(&path, &[line(0, &["a.png"])]).unwrap();
        m.append(&line(1, &["b.png"])).unwrap();
        drop(m);
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.push_str("{\"frame\": 2, \"vi"); // killed mid-line
        std::fs::write(&path, text).unwrap();
        let lines = read(&path).unwrap();
        assert_eq!(lines, vec![line(0, &["a.png"]), line(1, &["b.png"])]);
        assert!(read(&dir.join("none.jsonl")).unwrap().is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
