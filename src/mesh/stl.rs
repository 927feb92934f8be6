//! STL, ASCII and binary, parsed here.
//!
//! - **Which form**: a file whose size is exactly `84 + 50 · n`, `n` being the count at bytes
//!   80..84, is binary, even when its 80-byte header starts with `solid` (many exporters write
//!   that); otherwise one that starts with `solid` is ASCII, and anything else is a binary
//!   file of the wrong size, an error saying so.
//! - **Shared vertices**: STL has none, every triangle has its own three corners. Equal
//!   positions are merged on load ([`super::weld`]), always, so crease-angle normals are smooth
//!   where the surface is and split at its sharp edges, as for an OBJ without `vn`.
//! - **Facet normals are ignored**: the winding orients each triangle (counter-clockwise seen
//!   from outside, which the format requires too), and shading uses the computed normals.
//!   Exporters often write `0 0 0` or stale facet normals, and a per-facet normal would make
//!   every STL faceted.
//! - ASCII loops with more than three vertices are fanned from the first, as OBJ polygons are.
//!
//! Errors name the file and the line (ASCII) or the byte offset and triangle (binary).

use std::path::Path;

use glam::Vec3;

use super::assemble::{self, FileMesh};
use super::ply::Tokens;
use super::{LoadOptions, Loaded};
use crate::error::InputError;

const HEADER_BYTES: usize = 80;
/// 12 little-endian f32 (normal, three vertices) and a u16 attribute count.
const TRIANGLE_BYTES: usize = 50;

/// Loads the STL file at `path`; positions are always welded.
pub fn load_stl(path: &Path, options: &LoadOptions) -> Result<Loaded, InputError> {
    let bytes = super::read_file(path)?;
    let corners = parse(&bytes).map_err(|e| e.in_file(path))?;
    drop(bytes); // read out: freed before the positions are welded (peak memory)
    let triangles: Vec<[u32; 3]> =
        (0..corners.len() as u32 / 3).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let file = FileMesh {
        positions: &corners,
        normals: None,
        normal_name: "",
        colors: None,
        triangles: &triangles,
        smoothing: None,
    };
    let options = LoadOptions { weld: true, ..*options };
    let mut warnings = Vec::new();
    let vertices = assemble::vertices(path, file, &options, &mut warnings);
    let mesh = assemble::mesh(path, vertices, assemble::one_group(triangles.len()), Vec::new())?;
    Ok(Loaded { mesh, warnings, files: vec![path.to_path_buf()] })
}

/// The corners of every triangle, three each, of an STL file in either form.
pub(crate) fn parse(bytes: &[u8]) -> Result<Vec<Vec3>, InputError> {
    let count =
        bytes.get(HEADER_BYTES..HEADER_BYTES + 4).map(|b| u32::from_le_bytes(b.try_into().expect("4")));
    let binary_size =
        count.and_then(|n| (n as usize).checked_mul(TRIANGLE_BYTES)?.checked_add(HEADER_BYTES + 4));
    if binary_size == Some(bytes.len()) {
        return binary(bytes);
    }
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    if bytes[start..].get(..5).is_some_and(|w| w.eq_ignore_ascii_case(b"solid")) {
        return ascii(bytes);
    }
    if let Some(encoding) = crate::input::wide_encoding(bytes) {
        return Err(InputError::new(format!("cannot read: {encoding} text: save it as UTF-8")));
    }
    Err(InputError::new(match (count, binary_size) {
        (Some(n), Some(size)) => format!(
            "not an ASCII STL (no `solid`), and as binary STL its {n} triangles need {size} bytes, \
             but the file has {}",
            bytes.len()
        ),
        _ => format!("not an STL file: {} bytes, no `solid` and too short for a binary header", bytes.len()),
    }))
}

fn binary(bytes: &[u8]) -> Result<Vec<Vec3>, InputError> {
    let body = &bytes[HEADER_BYTES + 4..];
    let mut corners = Vec::with_capacity(body.len() / TRIANGLE_BYTES * 3);
    for (t, triangle) in body.chunks_exact(TRIANGLE_BYTES).enumerate() {
        let f = |i: usize| f32::from_le_bytes(triangle[4 * i..4 * i + 4].try_into().expect("4"));
        for k in 1..4 {
            let p = Vec3::new(f(3 * k), f(3 * k + 1), f(3 * k + 2));
            if !p.is_finite() {
                let at = HEADER_BYTES + 4 + t * TRIANGLE_BYTES + 12 * k;
                return Err(InputError::new(format!("byte {at}, triangle {t}: non-finite vertex {p}")));
            }
            corners.push(p);
        }
    }
    if corners.is_empty() {
        return Err(InputError::new("no triangles"));
    }
    Ok(corners)
}

fn ascii(bytes: &[u8]) -> Result<Vec<Vec3>, InputError> {
    let mut tokens = Tokens::new(bytes, 0, 1);
    let mut corners = Vec::new();
    let mut polygon: Vec<Vec3> = Vec::new();
    let fail = |tokens: &Tokens, message: String| InputError::new(message).at(tokens.line, None);
    let is = |word: &str, keyword: &str| word.eq_ignore_ascii_case(keyword);
    let expect = |tokens: &mut Tokens, keyword: &str| match tokens.next() {
        Some(w) if is(w, keyword) => Ok(()),
        Some(w) => Err(fail(tokens, format!("expected `{keyword}`, found `{w}`"))),
        None => Err(fail(tokens, format!("the file ends where `{keyword}` should be"))),
    };
    let number = |tokens: &mut Tokens| -> Result<f32, InputError> {
        let w = tokens.next().ok_or_else(|| fail(tokens, "the file ends inside a number triple".into()))?;
        w.parse::<f32>().map_err(|_| fail(tokens, format!("cannot parse `{w}` as a number")))
    };
    let mut in_solid = false;
    while let Some(word) = tokens.next() {
        if is(word, "solid") && !in_solid {
            // The name is the rest of the line.
            let line = tokens.line;
            while tokens.line == line && peek_same_line(&tokens) {
                tokens.next();
            }
            in_solid = true;
        } else if is(word, "endsolid") && in_solid {
            let line = tokens.line;
            while tokens.line == line && peek_same_line(&tokens) {
                tokens.next();
            }
            in_solid = false;
        } else if is(word, "facet") && in_solid {
            expect(&mut tokens, "normal")?;
            for _ in 0..3 {
                number(&mut tokens)?;
            }
            expect(&mut tokens, "outer")?;
            expect(&mut tokens, "loop")?;
            polygon.clear();
            loop {
                match tokens.next() {
                    Some(w) if is(w, "vertex") => {
                        let p = Vec3::new(number(&mut tokens)?, number(&mut tokens)?, number(&mut tokens)?);
                        if !p.is_finite() {
                            return Err(fail(&tokens, format!("non-finite vertex {p}")));
                        }
                        polygon.push(p);
                    }
                    Some(w) if is(w, "endloop") => break,
                    Some(w) => {
                        return Err(fail(&tokens, format!("expected `vertex` or `endloop`, found `{w}`")));
                    }
                    None => return Err(fail(&tokens, "the file ends inside a facet".into())),
                }
            }
            if polygon.len() < 3 {
                return Err(fail(
                    &tokens,
                    format!("a facet needs at least 3 vertices (got {})", polygon.len()),
                ));
            }
            expect(&mut tokens, "endfacet")?;
            for w in polygon.windows(2).skip(1) {
                corners.extend([polygon[0], w[0], w[1]]);
            }
        } else {
            let expected = if in_solid { "`facet` or `endsolid`" } else { "`solid`" };
            return Err(fail(&tokens, format!("expected {expected}, found `{word}`")));
        }
    }
    if in_solid {
        return Err(fail(&tokens, "the file ends before `endsolid`".into()));
    }
    if corners.is_empty() {
        return Err(InputError::new("no triangles"));
    }
    Ok(corners)
}

/// Whether another token follows on the current line.
fn peek_same_line(tokens: &Tokens) -> bool {
    let mut probe = tokens.clone();
    let line = probe.line;
    probe.next().is_some() && probe.line == line
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular tetrahedron's four faces, as ASCII STL.
    const TETRA: &str = "solid tetra made by hand
facet normal 0 0 0
  outer loop
    vertex 1 1 1
    vertex -1 -1 1
    vertex 1 -1 -1
  endloop
endfacet
facet normal 0 0 0
  outer loop
    vertex 1 1 1
    vertex -1 1 -1
    vertex -1 -1 1
  endloop
endfacet
facet normal 0 0 0
  outer loop
    vertex 1 1 1
    vertex 1 -1 -1
    vertex -1 1 -1
  endloop
endfacet
FACET NORMAL 0 0 0
  OUTER LOOP
    VERTEX -1 -1 1
    VERTEX -1 1 -1
    VERTEX 1 -1 -1
  ENDLOOP
ENDFACET
endsolid tetra
";

    /// `corners` as binary STL whose header starts with `solid`, as many exporters write it.
    fn binary_stl(corners: &[Vec3]) -> Vec<u8> {
        let mut out = b"solid but binary".to_vec();
        out.resize(HEADER_BYTES, b' ');
        out.extend((corners.len() as u32 / 3).to_le_bytes());
        for t in corners.chunks(3) {
            out.extend([0u8; 12]);
            for c in t.iter().flat_map(|p| p.to_array()) {
                out.extend(c.to_le_bytes());
            }
            out.extend([0u8; 2]);
        }
        out
    }

    #[test]
    fn ascii_and_binary_read_the_same_corners() {
        let ascii = parse(TETRA.as_bytes()).unwrap();
        assert_eq!(ascii.len(), 12);
        assert_eq!(ascii[3], Vec3::ONE);
        assert_eq!(parse(&binary_stl(&ascii)).unwrap(), ascii);
    }

    #[test]
    fn a_binary_file_of_the_wrong_size_says_so() {
        let mut stl = binary_stl(&parse(TETRA.as_bytes()).unwrap());
        stl[0] = b'x';
        stl.pop();
        let e = parse(&stl).unwrap_err();
        assert!(e.message.contains("4 triangles need 284 bytes, but the file has 283"), "{e}");
    }

    #[test]
    fn ascii_errors_name_their_line() {
        for (from, to, line, says) in [
            ("vertex -1 1 -1\n    vertex -1 -1 1", "vertex -1 1 -1\n    vertex -1 x 1", 13, "`x`"),
            ("  endloop\nendfacet\nfacet", "  endloop\nfacet\nfacet", 8, "expected `endfacet`"),
            ("endsolid tetra\n", "", 30, "before `endsolid`"),
        ] {
            let e = parse(TETRA.replacen(from, to, 1).as_bytes()).unwrap_err();
            assert_eq!((e.line, e.message.contains(says)), (Some(line), true), "{e}");
        }
    }

    #[test]
    fn welded_on_load_so_smooth_normals_are_shared() {
        let dir = std::env::temp_dir().join(format!("vkshade-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("tetra.stl");
        std::fs::write(&path, TETRA).unwrap();
        let smooth = load_stl(&path, &LoadOptions::crease(180.0));
        let sharp = load_stl(&path, &LoadOptions::crease(60.0));
        let _ = std::fs::remove_dir_all(&dir);
        let (smooth, sharp) = (smooth.unwrap().mesh, sharp.unwrap().mesh);
        assert_eq!(smooth.positions.len(), 4);
        // A tetrahedron's faces meet at about 109°: split at 60°, one vertex per corner.
        assert_eq!(sharp.positions.len(), 12);
        for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
            assert!(n.dot(p.normalize()) > 0.999, "{n} at {p}");
        }
    }

    #[test]
    fn mutated_files_are_errors_not_panics() {
        let corners = parse(TETRA.as_bytes()).unwrap();
        let seeds = [TETRA.as_bytes().to_vec(), binary_stl(&corners)];
        let start = std::time::Instant::now();
        for seed in &seeds {
            for input in super::super::fuzz::mutations(seed, 2000) {
                let _ = parse(&input);
            }
        }
        assert!(start.elapsed().as_secs_f32() < 2.0, "took {:?}", start.elapsed());
    }
}
