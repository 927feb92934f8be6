//! Where an output's bytes go, by what the path names — so that a write never destroys a file
//! it was not asked to write:
//!
//! - **a regular file, or nothing yet**: replaced atomically through a [`TempFile`] beside it
//!   (the node a chain of symbolic links ends at, which must itself be a regular file);
//! - **a FIFO or a character device** (`/dev/stdout`, a terminal, `/dev/null`, `/dev/full`),
//!   directly or through symbolic links, and [`STDOUT`] (`-`, standard output): written into
//!   as it is, never replaced, every write error reported (a full device fails the write);
//! - **anything else** (a directory, a block device, a socket): refused, naming what it is.

use std::fs::File;
use std::path::Path;

use super::TempFile;
use crate::error::{Error, Result};

/// The output path that means standard output.
pub const STDOUT: &str = "-";

/// What a write to a path does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Destination {
    /// Replace a regular file (or make a new one) atomically.
    Replace,
    /// Write into a FIFO or a character device in place.
    Stream,
    /// Write to standard output (the path [`STDOUT`]).
    Stdout,
}

impl Destination {
    /// What a write to `path` does; an error for a node vkshade never writes (a directory, a
    /// block device, a socket). A path whose folder is missing or unreadable is a new file
    /// here: writing it reports the folder.
    pub fn of(path: &Path) -> Result<Destination> {
        if path.as_os_str() == STDOUT {
            return Ok(Destination::Stdout);
        }
        // metadata follows symbolic links: what the write would reach.
        let Ok(meta) = std::fs::metadata(path) else { return Ok(Destination::Replace) };
        let kind = meta.file_type();
        if kind.is_file() {
            return Ok(Destination::Replace);
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if kind.is_fifo() || kind.is_char_device() {
                return Ok(Destination::Stream);
            }
        }
        Err(Error::io(path, std::io::Error::new(std::io::ErrorKind::InvalidInput, refusal(&meta))))
    }

    /// Whether the bytes go into an existing stream (a FIFO, a device, standard output).
    pub fn is_stream(self) -> bool {
        self != Destination::Replace
    }
}

/// Why a node that is neither a regular file, a FIFO nor a character device is not written.
fn refusal(meta: &std::fs::Metadata) -> String {
    let what = if meta.is_dir() { "a directory" } else { kind_name(meta) };
    format!(
        "is {what}: vkshade writes regular files (replaced atomically), FIFOs and character devices \
         (written into), and never replaces anything else"
    )
}

#[cfg(unix)]
fn kind_name(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let kind = meta.file_type();
    if kind.is_block_device() {
        "a block device"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

#[cfg(not(unix))]
fn kind_name(_: &std::fs::Metadata) -> &'static str {
    "not a regular file"
}

/// An output being written: a temporary file renamed over its target on [`OutputFile::persist`],
/// or a stream written in place.
#[derive(Debug)]
pub enum OutputFile {
    /// A regular file, replaced when complete; removed if dropped before.
    Replace(TempFile),
    /// A FIFO, a character device or standard output.
    Stream {
        /// The open stream (standard output's descriptor duplicated).
        file: File,
    },
}

impl OutputFile {
    /// Opens `path` for writing as its [`Destination`] says. Opening a FIFO waits for its
    /// reader, as a shell's `>` does.
    pub fn create(path: &Path) -> Result<OutputFile> {
        let stream = |file: std::io::Result<File>| {
            file.map(|file| OutputFile::Stream { file }).map_err(|e| Error::io(path, e))
        };
        match Destination::of(path)? {
            Destination::Replace => TempFile::create(path).map(OutputFile::Replace),
            Destination::Stream => stream(std::fs::OpenOptions::new().write(true).open(path)),
            Destination::Stdout => stream(stdout()),
        }
    }

    /// The open file.
    pub fn file(&mut self) -> &mut File {
        match self {
            OutputFile::Replace(temp) => temp.file(),
            OutputFile::Stream { file } => file,
        }
    }

    /// Completes the output: the temporary file synced and renamed over its target; a
    /// stream's bytes are already written (a `File` holds none back).
    pub fn persist(self) -> Result<()> {
        match self {
            OutputFile::Replace(temp) => temp.persist(),
            OutputFile::Stream { .. } => Ok(()),
        }
    }
}

/// Standard output as a `File` of its own (a duplicate of descriptor 1), so that a stream is
/// one type whatever it is.
#[cfg(unix)]
fn stdout() -> std::io::Result<File> {
    use std::os::fd::AsFd;
    Ok(File::from(std::io::stdout().as_fd().try_clone_to_owned()?))
}

#[cfg(not(unix))]
fn stdout() -> std::io::Result<File> {
    Err(std::io::Error::new(std::io::ErrorKind::Unsupported, "standard output as a file needs Unix"))
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::io::Write;
    use std::path::PathBuf;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vkshade-outfile-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn devices_are_written_into_never_replaced() {
        let dir = scratch("dev");
        let link = dir.join("null.png");
        std::os::unix::fs::symlink("/dev/null", &link).unwrap();
        for path in [Path::new("/dev/null"), &link] {
            assert_eq!(Destination::of(path).unwrap(), Destination::Stream);
            let mut out = OutputFile::create(path).unwrap();
            out.file().write_all(b"bytes").unwrap();
            out.persist().unwrap();
        }
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary file beside the link");
    }

    #[test]
    fn a_full_device_is_a_write_error() {
        let mut out = OutputFile::create(Path::new("/dev/full")).unwrap();
        let e = out.file().write_all(&[0; 4096]).unwrap_err();
        assert_eq!(e.raw_os_error(), Some(28), "ENOSPC: {e}");
    }

    #[test]
    fn directories_and_block_devices_are_refused_and_regular_files_replaced() {
        let dir = scratch("kinds");
        let e = OutputFile::create(&dir).unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        assert_eq!(Destination::of(&dir.join("new.png")).unwrap(), Destination::Replace);
        assert_eq!(Destination::of(Path::new(STDOUT)).unwrap(), Destination::Stdout);
        if let Some(block) =
            ["/dev/loop0", "/dev/sda", "/dev/vda"].into_iter().find(|p| Path::new(p).exists())
        {
            let e = Destination::of(Path::new(block)).unwrap_err().to_string();
            assert!(e.contains("a block device"), "{e}");
        }
    }
}
