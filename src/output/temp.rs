//! The temporary files of atomic writes.
//!
//! A write goes to `.vkshade-PID-RANDOM.tmp` beside its target and is renamed over it once
//! complete. The name is short whatever the target's (a 255-byte output name still fits
//! `NAME_MAX`), never one that exists (another is drawn: writers in different pid namespaces
//! share pids), and recognisable: a `.vkshade-*.tmp` file is always a write that did not
//! finish, safe to delete when no vkshade runs there. Each [`TempFile`] is listed while it
//! lives; dropping it removes the file, and [`remove_live`] removes every listed one, which
//! the binary does when a signal ends it. Only SIGKILL (or a power cut) can leave one behind.
//!
//! The target keeps what the user made of it: an existing file's permission bits pass to its
//! replacement, and a symbolic link is written through (its target is replaced, the link
//! stays). Only a regular file is ever replaced: a target that is anything else (a FIFO, a
//! device, a directory, a socket) is refused, so that a rename can never put a file where
//! `/dev/null` was ([`super::file`] writes into FIFOs and devices instead).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, Ordering};

use crate::error::{Error, Result};

/// What every temporary file's name starts with.
pub const PREFIX: &str = ".vkshade-";

/// The temporary files alive in this process.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// A temporary file beside a target, removed on drop unless [`TempFile::persist`]ed.
#[derive(Debug)]
pub struct TempFile {
    file: Option<File>,
    path: PathBuf,
    /// Where it goes: the output, or what the output's symbolic links lead to.
    target: PathBuf,
}

impl TempFile {
    /// The file's path.
    #[cfg(test)]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A new, empty temporary file for writing `target` atomically.
    pub fn create(target: &Path) -> Result<TempFile> {
        use std::hash::{BuildHasher, Hasher};
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let target = resolve_links(target)?;
        if let Ok(meta) = std::fs::symlink_metadata(&target) {
            if !meta.is_file() {
                let why = "not a regular file: an atomic write replaces only regular files";
                return Err(Error::io(&target, std::io::Error::new(std::io::ErrorKind::InvalidInput, why)));
            }
        }
        let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let mut last = None;
        for _ in 0..16 {
            // std's RandomState is seeded from the operating system's randomness.
            let mut hasher = std::collections::hash_map::RandomState::new().build_hasher();
            hasher.write_u32(COUNTER.fetch_add(1, Ordering::Relaxed));
            let path = dir.join(format!("{PREFIX}{}-{:012x}.tmp", std::process::id(), hasher.finish() >> 16));
            // Listed before it exists, so that a signal arriving in between still finds it.
            lock_live().push(path.clone());
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(file) => return Ok(TempFile { file: Some(file), path, target }),
                Err(e) => {
                    unlist(&path);
                    if e.kind() != std::io::ErrorKind::AlreadyExists {
                        return Err(Error::io(&target, e));
                    }
                    last = Some(e);
                }
            }
        }
        Err(Error::io(&target, last.expect("every try found its name taken")))
    }

    /// The open file.
    pub fn file(&mut self) -> &mut File {
        self.file.as_mut().expect("open until persisted")
    }

    /// Syncs the file and renames it over the target, which keeps an existing target's
    /// permission bits.
    pub fn persist(mut self) -> Result<()> {
        let target = self.target.clone();
        let file = self.file.take().expect("open until persisted");
        let result = (|| {
            file.sync_all()?;
            if let Ok(existing) = std::fs::metadata(&target) {
                file.set_permissions(existing.permissions())?;
            }
            drop(file);
            std::fs::rename(&self.path, &target)
        })();
        match result {
            Ok(()) => {
                unlist(&self.path);
                self.path = PathBuf::new();
                Ok(())
            }
            Err(e) => Err(Error::io(&target, e)),
        }
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        drop(self.file.take());
        if !self.path.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.path);
            unlist(&self.path);
        }
    }
}

/// Removes every temporary file this process has open, for a process that a signal ends.
pub fn remove_live() {
    remove_live_in(Path::new(""));
}

/// [`remove_live`] for the temporary files under `dir` only (all of them for `""`).
fn remove_live_in(dir: &Path) {
    lock_live().retain(|path| {
        let remove = path.starts_with(dir);
        if remove {
            let _ = std::fs::remove_file(path);
        }
        !remove
    });
}

fn lock_live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was held leaves it usable: it holds only paths.
    LIVE.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn unlist(path: &Path) {
    let mut live = lock_live();
    if let Some(i) = live.iter().position(|p| p == path) {
        live.swap_remove(i);
    }
}

/// The file a write to `path` replaces: `path`, or where its chain of symbolic links ends
/// (which need not exist yet).
fn resolve_links(path: &Path) -> Result<PathBuf> {
    let mut path = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&path).map_err(|e| Error::io(&path, e))?;
                path = match path.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(path),
        }
    }
    Err(Error::io(&path, std::io::Error::other("too many levels of symbolic links")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vkshade-temp-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_name_at_name_max_still_gets_a_temporary_file() {
        let dir = scratch("long");
        let name = format!("{}.png", "n".repeat(251));
        let mut temp = TempFile::create(&dir.join(&name)).unwrap();
        assert!(temp.path().file_name().unwrap().len() < 40, "{}", temp.path().display());
        temp.file().write_all(b"x").unwrap();
        temp.persist().unwrap();
        assert_eq!(entries(&dir), [name]);
    }

    #[test]
    fn dropped_and_signalled_temporaries_are_removed() {
        let dir = scratch("drop");
        drop(TempFile::create(&dir.join("a.png")).unwrap());
        let kept = TempFile::create(&dir.join("b.png")).unwrap();
        assert_eq!(entries(&dir).len(), 1);
        assert!(entries(&dir)[0].starts_with(PREFIX));
        // As a signal would, but only this test's: other tests' writes run alongside.
        remove_live_in(&dir);
        assert!(entries(&dir).is_empty(), "removed as a signal would");
        drop(kept);
    }

    #[cfg(unix)]
    #[test]
    fn the_replacement_keeps_the_mode_and_a_link_is_written_through() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("mode");
        let target = dir.join("real.png");
        std::fs::write(&target, b"old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o444)).unwrap();
        std::os::unix::fs::symlink("real.png", dir.join("link.png")).unwrap();
        let mut temp = TempFile::create(&dir.join("link.png")).unwrap();
        temp.file().write_all(b"new").unwrap();
        temp.persist().unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert!(std::fs::symlink_metadata(dir.join("link.png")).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::metadata(&target).unwrap().permissions().mode() & 0o777, 0o444);
        assert_eq!(entries(&dir), ["link.png", "real.png"]);
    }

    #[cfg(unix)]
    #[test]
    fn only_a_regular_file_is_replaced() {
        let dir = scratch("nodes");
        std::os::unix::fs::symlink("/dev/null", dir.join("null.png")).unwrap();
        std::fs::create_dir(dir.join("sub.png")).unwrap();
        for name in ["null.png", "sub.png"] {
            let e = TempFile::create(&dir.join(name)).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{name}: {e}");
        }
        assert_eq!(entries(&dir), ["null.png", "sub.png"], "nothing made, nothing replaced");
    }
}
