//! One pass as a NumPy `.npy` file (format version 1.0), what `numpy.load` reads without
//! options: little-endian `<f4` or `<u4`, C order, shape `(H, W)` for a one-channel pass and
//! `(H, W, C)` otherwise, row 0 at the top.
//!
//! The header is the one NumPy itself writes — `{'descr': '<f4', 'fortran_order': False,
//! 'shape': (1080, 1920, 3), }` — padded with spaces and ended by `\n` so that the data starts
//! at a multiple of [`ALIGN`] bytes, as NumPy does so that the data can be memory-mapped.

use crate::frame::passes::{PassData, PassImage};

/// The magic string and version 1.0.
const MAGIC: &[u8; 8] = b"\x93NUMPY\x01\x00";
/// Where the data starts: a multiple of this many bytes (NumPy's own `ARRAY_ALIGN`).
pub const ALIGN: usize = 64;

/// The `.npy` file of `image`.
pub fn encode_npy(image: &PassImage) -> Vec<u8> {
    let header = header(image);
    let mut bytes = Vec::with_capacity(header.len() + 4 * values(image));
    bytes.extend_from_slice(&header);
    match &image.data {
        PassData::F32(v) => v.iter().for_each(|x| bytes.extend_from_slice(&x.to_le_bytes())),
        PassData::U32(v) => v.iter().for_each(|x| bytes.extend_from_slice(&x.to_le_bytes())),
    }
    bytes
}

/// The width and height in the header of a `.npy` file as [`encode_npy`] writes it (shape
/// `(H, W)` or `(H, W, C)`), from its first bytes.
pub fn dimensions(bytes: &[u8]) -> Option<(u32, u32)> {
    let rest = bytes.strip_prefix(&MAGIC[..])?;
    let len = usize::from(u16::from_le_bytes([*rest.first()?, *rest.get(1)?]));
    let dict = std::str::from_utf8(rest.get(2..2 + len)?).ok()?;
    let shape = dict.split_once("'shape': (")?.1.split_once(')')?.0;
    let mut numbers = shape.split(',').map(str::trim).filter(|s| !s.is_empty()).map(str::parse::<u32>);
    let (h, w) = (numbers.next()?.ok()?, numbers.next()?.ok()?);
    Some((w, h))
}

/// The magic, the header length and the padded header: everything before the data.
fn header(image: &PassImage) -> Vec<u8> {
    let descr = match image.data {
        PassData::F32(_) => "<f4",
        PassData::U32(_) => "<u4",
    };
    let (h, w, c) = (image.height, image.width, image.channels());
    let shape = if c == 1 { format!("({h}, {w})") } else { format!("({h}, {w}, {c})") };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (8) + length (2) + dict + padding + '\n' is a multiple of ALIGN.
    let unpadded = MAGIC.len() + 2 + dict.len() + 1;
    dict.extend(std::iter::repeat_n(' ', unpadded.next_multiple_of(ALIGN) - unpadded));
    dict.push('\n');
    let len = u16::try_from(dict.len()).expect("a three-number shape fits a version 1.0 header");
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

fn values(image: &PassImage) -> usize {
    image.width as usize * image.height as usize * image.channels()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::passes::Pass;

    /// What a reader of `.npy` needs from a file: dtype, order, shape and where the data starts.
    #[derive(Debug, PartialEq)]
    struct Parsed {
        descr: String,
        fortran_order: bool,
        shape: Vec<usize>,
        data_start: usize,
    }

    /// A small `.npy` v1.0 header parser, strict about the layout NumPy writes.
    fn parse(bytes: &[u8]) -> Parsed {
        assert_eq!(&bytes[..8], MAGIC, "magic and version 1.0");
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let text = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
        assert!(text.ends_with('\n'), "header ends in a newline");
        let dict = text.trim_end().strip_prefix('{').unwrap().strip_suffix('}').unwrap();
        let field = |key: &str| -> &str {
            let start = dict.find(&format!("'{key}': ")).unwrap() + key.len() + 4;
            let rest = &dict[start..];
            let end =
                if rest.starts_with('(') { rest.find(')').unwrap() + 1 } else { rest.find(',').unwrap() };
            &rest[..end]
        };
        let shape = field("shape").trim_matches(|c| c == '(' || c == ')');
        Parsed {
            descr: field("descr").trim_matches('\'').to_string(),
            fortran_order: match field("fortran_order") {
                "False" => false,
                "True" => true,
                other => panic!("fortran_order {other}"),
            },
            shape: shape
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(|s| s.parse().unwrap())
                .collect(),
            data_start: 10 + len,
        }
    }

    #[test]
    fn header_bytes_are_numpys() {
        let image = PassImage::new(Pass::Depth, 3, 2, PassData::F32(vec![0.0; 6]));
        let bytes = encode_npy(&image);
        let mut want = b"\x93NUMPY\x01\x00\x76\x00".to_vec();
        let dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
        want.extend_from_slice(dict.as_bytes());
        want.extend(std::iter::repeat_n(b' ', 128 - 10 - dict.len() - 1));
        want.push(b'\n');
        assert_eq!(&bytes[..128], &want[..]);
        assert_eq!(bytes.len(), 128 + 6 * 4);
    }

    #[test]
    fn headers_parse_back_and_data_is_aligned_little_endian() {
        let normal =
            PassImage::new(Pass::Normal, 2, 1, PassData::F32(vec![1.0, -0.0, f32::INFINITY, 0.5, -2.0, 3.0]));
        let ids = PassImage::new(Pass::ObjectId, 1, 2, PassData::U32(vec![7, 0x0102_0304]));
        let big = PassImage::new(Pass::Color, 1920, 1080, PassData::F32(vec![0.25; 1920 * 1080 * 4]));
        for (image, descr, shape) in
            [(&normal, "<f4", vec![1, 2, 3]), (&ids, "<u4", vec![2, 1]), (&big, "<f4", vec![1080, 1920, 4])]
        {
            let bytes = encode_npy(image);
            let parsed = parse(&bytes);
            let want =
                Parsed { descr: descr.into(), fortran_order: false, shape, data_start: parsed.data_start };
            assert_eq!(parsed, want, "{}", image.pass);
            assert_eq!(parsed.data_start % ALIGN, 0, "{}", image.pass);
            assert_eq!(bytes.len() - parsed.data_start, 4 * values(image), "{}", image.pass);
        }
        let bytes = encode_npy(&ids);
        assert_eq!(&bytes[parse(&bytes).data_start..], [7, 0, 0, 0, 4, 3, 2, 1]);
        let bytes = encode_npy(&normal);
        let data = &bytes[parse(&bytes).data_start..];
        assert_eq!(&data[8..12], f32::INFINITY.to_le_bytes());
        assert_eq!(&data[4..8], (-0.0f32).to_le_bytes());
    }
}
