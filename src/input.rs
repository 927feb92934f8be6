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

/// [`read`] as UTF-8 text, a leading byte-order mark dropped. UTF-16 or UTF-32 text is an
/// error that names its encoding ([`check_utf8`]).
pub fn read_text(path: &Path, limit: Limit) -> std::io::Result<String> {
    let bytes = read(path, limit)?;
    check_utf8(&bytes)?;
    let text = String::from_utf8(bytes)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text ({e})")))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// Refuses text that is UTF-16 or UTF-32, not UTF-8 (kind `InvalidData`, `UTF-16LE text: save
/// it as UTF-8`), which would otherwise read as nothing (NUL bytes between the letters) or as
/// invalid UTF-8. Every text input (scene, views file, OBJ, MTL, a PLY header) is checked.
pub fn check_utf8(bytes: &[u8]) -> std::io::Result<()> {
    match wide_encoding(bytes) {
        Some(encoding) => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("{encoding} text: save it as UTF-8"),
        )),
        None => Ok(()),
    }
}

/// The bytes the BOM-less test of [`wide_encoding`] looks at: a line or two of text.
const SNIFF_BYTES: usize = 256;

/// `UTF-16LE`, `UTF-16BE`, `UTF-32LE` or `UTF-32BE` where `bytes` start with that encoding's
/// byte-order mark, or, without one, where three in four characters of the first
/// `SNIFF_BYTES` are ASCII with NUL bytes beside them (UTF-8 text has no NUL bytes, and
/// vkshade's text formats are mostly ASCII). `None` for anything else, binary files included.
pub fn wide_encoding(bytes: &[u8]) -> Option<&'static str> {
    const BOMS: [(&[u8], &str); 4] = [
        // UTF-32LE first: its mark begins with UTF-16LE's.
        (&[0xff, 0xfe, 0, 0], "UTF-32LE"),
        (&[0, 0, 0xfe, 0xff], "UTF-32BE"),
        (&[0xff, 0xfe], "UTF-16LE"),
        (&[0xfe, 0xff], "UTF-16BE"),
    ];
    if let Some((_, name)) = BOMS.iter().find(|(bom, _)| bytes.starts_with(bom)) {
        return Some(name);
    }
    let head = &bytes[..bytes.len().min(SNIFF_BYTES)];
    let ascii = |b: &u8| b.is_ascii_graphic() || b.is_ascii_whitespace();
    // A unit of `width` bytes holding an ASCII character at byte `at` and zeros around it.
    let ascii_units = |width: usize, at: usize| {
        let units = head.chunks_exact(width);
        let n = units.len();
        let ascii_units =
            units.filter(|u| ascii(&u[at]) && u.iter().enumerate().all(|(i, &b)| i == at || b == 0)).count();
        n >= 2 && 4 * ascii_units >= 3 * n
    };
    [(4, 0, "UTF-32LE"), (4, 3, "UTF-32BE"), (2, 0, "UTF-16LE"), (2, 1, "UTF-16BE")]
        .into_iter()
        .find(|&(width, at, _)| ascii_units(width, at))
        .map(|(_, _, name)| name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_and_utf32_are_named_with_or_without_a_byte_order_mark() {
        let text = "v 0 0 0\nf 1 2 3\n# é\n";
        let le: Vec<u8> = text.encode_utf16().flat_map(u16::to_le_bytes).collect();
        let be: Vec<u8> = text.encode_utf16().flat_map(u16::to_be_bytes).collect();
        let le32: Vec<u8> = text.chars().flat_map(|c| (c as u32).to_le_bytes()).collect();
        let be32: Vec<u8> = text.chars().flat_map(|c| (c as u32).to_be_bytes()).collect();
        for (bytes, name) in [
            ([&[0xff, 0xfe][..], &le].concat(), "UTF-16LE"),
            ([&[0xfe, 0xff][..], &be].concat(), "UTF-16BE"),
            (le.clone(), "UTF-16LE"),
            (be.clone(), "UTF-16BE"),
            ([&[0xff, 0xfe, 0, 0][..], &le32].concat(), "UTF-32LE"),
            (le32, "UTF-32LE"),
            (be32, "UTF-32BE"),
        ] {
            assert_eq!(wide_encoding(&bytes), Some(name), "{bytes:?}");
        }
        // UTF-8 (with or without its mark), binary data and a lone NUL are not wide text.
        let binary_stl = [&[0u8; 80][..], &1u32.to_le_bytes(), &[0; 50]].concat();
        for bytes in [text.as_bytes(), "\u{feff}é ü".as_bytes(), &binary_stl, b"ply\n\0", b"a\0"] {
            assert_eq!(wide_encoding(bytes), None, "{bytes:?}");
        }
    }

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
        let utf16: Vec<u8> = "[image]\n".encode_utf16().flat_map(u16::to_le_bytes).collect();
        std::fs::write(&bom, [&[0xff, 0xfe][..], &utf16].concat()).unwrap();
        let e = read_text(&bom, Limit::Scene).unwrap_err();
        assert_eq!(e.to_string(), "UTF-16LE text: save it as UTF-8");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
