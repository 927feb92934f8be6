//! Reading the files vkshade is given: each opened once, required to be a regular file, and
//! read with a size cap, so that `/dev/zero`, a FIFO or a runaway file is a one-line error,
//! not a hang or an exhausted machine.

use std::io::Read;
use std::path::Path;

/// The most bytes vkshade reads from one file of each kind. Each is far above any real input
/// of its kind and far below the memory that reading it would take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// A scene or job file (TOML), a views file (transforms.json): 64 MiB.
    Scene,
    /// A mesh file (OBJ, PLY, STL): 4 GiB, above a 4 M-triangle OBJ with normals (~0.3 GB).
    Mesh,
    /// A material library (MTL): 64 MiB.
    Material,
    /// A pipeline cache file: 1 GiB.
    Cache,
}

impl Limit {
    /// The cap in bytes.
    pub const fn bytes(self) -> u64 {
        match self {
            Limit::Scene | Limit::Material => 64 << 20,
            Limit::Mesh => 4 << 30,
            Limit::Cache => 1 << 30,
        }
    }
}

/// The file's bytes. Errors (kind `InvalidInput`, message in words) for anything but a regular
/// file and for a file over `limit`; other I/O errors as the system gives them.
pub fn read(path: &Path, limit: Limit) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind};
    // stat before open: opening a FIFO for reading would block until a writer came.
    let kind = std::fs::metadata(path)?.file_type();
    if !kind.is_file() {
        let what =
            if kind.is_dir() { "a directory" } else { "not a regular file (a device, FIFO or socket)" };
        return Err(Error::new(ErrorKind::InvalidInput, what));
    }
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(Error::new(ErrorKind::InvalidInput, "not a regular file (it changed while opened)"));
    }
    let cap = limit.bytes();
    let too_large =
        || Error::new(ErrorKind::InvalidInput, format!("larger than the {} MiB limit", cap >> 20));
    if meta.len() > cap {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // Read one byte past the cap, for a file that grows while it is read.
    file.take(cap + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read`] as UTF-8 text, a leading byte-order mark dropped.
pub fn read_text(path: &Path, limit: Limit) -> std::io::Result<String> {
    let bytes = read(path, limit)?;
    let text = String::from_utf8(bytes)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text ({e})")))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_files_are_refused_without_blocking() {
        for path in ["/dev/zero", "/dev/null", "/"] {
            let e = read(Path::new(path), Limit::Scene).expect_err(path);
            assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput, "{path}: {e}");
        }
        let dir = std::env::temp_dir().join(format!("vkshade-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("fifo");
        let _ = std::fs::remove_file(&fifo);
        if std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
            let e = read(&fifo, Limit::Scene).expect_err("a FIFO");
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
        let bom = dir.join("bom.toml");
        std::fs::write(&bom, "\u{feff}[image]\n").unwrap();
        assert_eq!(read_text(&bom, Limit::Scene).unwrap(), "[image]\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
