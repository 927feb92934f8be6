//! Stanford PLY: ASCII, binary little endian and binary big endian, parsed here.
//!
//! Read from the `vertex` element: `x y z` (required), `nx ny nz` (all three or none), and
//! `red green blue` with an optional `alpha` (dropped): `uchar` divided by 255, `ushort` by
//! 65535, `float`/`double` as they are. From the `face` element: the list `vertex_indices` (or
//! `vertex_index`), of any count and index type; polygons are fanned from their first corner,
//! as OBJ's are. Every other element and property is skipped — in binary files by its size.
//!
//! Errors name the file and where: the header line, the body line (ASCII), or the byte offset
//! and the element (`face 17`, 0-based) in a binary body. Nothing in a file makes this panic or
//! allocate much more than the file's size (`tests::mutated_files_are_errors_not_panics`).

use std::path::Path;

use glam::Vec3;

use super::assemble::{self, FileMesh};
use super::{LoadOptions, Loaded};
use crate::error::InputError;

mod binary;

/// Loads the PLY file at `path`.
pub fn load_ply(path: &Path, options: &LoadOptions) -> Result<Loaded, InputError> {
    // Binary or not, a PLY file starts with an ASCII header.
    let bytes = super::read_text_file(path)?;
    let parsed = parse(&bytes).map_err(|e| e.in_file(path))?;
    drop(bytes); // read out: freed before the normals are computed (peak memory)
    let mut warnings = Vec::new();
    let file = FileMesh {
        positions: &parsed.positions,
        normals: parsed.normals.as_deref(),
        normal_name: "nx ny nz",
        colors: parsed.colors.as_deref(),
        triangles: &parsed.triangles,
        smoothing: None,
    };
    let vertices = assemble::vertices(path, file, options, &mut warnings);
    let groups = assemble::one_group(parsed.triangles.len());
    let mesh = assemble::mesh(path, vertices, groups, Vec::new())?;
    Ok(Loaded { mesh, warnings, files: vec![path.to_path_buf()] })
}

/// What a PLY file holds that vkshade uses.
#[derive(Debug, Default, PartialEq)]
pub(crate) struct Ply {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    pub colors: Option<Vec<Vec3>>,
    pub triangles: Vec<[u32; 3]>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Binary { big_endian: bool },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Property {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone, PartialEq)]
struct Element {
    name: String,
    count: usize,
    /// (name, type) in file order.
    properties: Vec<(String, Property)>,
}

impl Element {
    fn find(&self, name: &str) -> Option<usize> {
        self.properties.iter().position(|(n, _)| n == name)
    }
}

/// Parses a whole PLY file; errors carry a line or a byte offset but no file.
pub(crate) fn parse(bytes: &[u8]) -> Result<Ply, InputError> {
    parse_with(bytes, true)
}

/// [`parse`], reading a binary body's vertices and faces in bulk ([`binary`]) where they allow
/// it if `bulk`, else value by value.
fn parse_with(bytes: &[u8], bulk: bool) -> Result<Ply, InputError> {
    let (format, elements, body_start, body_line) = header(bytes)?;
    let mut body = match format {
        Format::Ascii => Body::Ascii { tokens: Tokens::new(bytes, body_start, body_line) },
        Format::Binary { big_endian } => Body::Binary { bytes, at: body_start, big_endian, bulk },
    };
    let mut ply = Ply::default();
    let mut vertex_count = None;
    for element in &elements {
        match element.name.as_str() {
            "vertex" if vertex_count.is_none() => {
                read_vertices(&mut body, element, &mut ply)?;
                vertex_count = Some(element.count);
            }
            "face" => read_faces(&mut body, element, vertex_count.unwrap_or(0), &mut ply)?,
            _ => skip(&mut body, element)?,
        }
    }
    if vertex_count.is_none() {
        return Err(InputError::new("no `vertex` element"));
    }
    if ply.triangles.is_empty() {
        return Err(InputError::new("no triangles (no `face` element with a `vertex_indices` list)"));
    }
    Ok(ply)
}

/// The header: format, elements, and where the body starts (byte, and 1-based line).
fn header(bytes: &[u8]) -> Result<(Format, Vec<Element>, usize, usize), InputError> {
    let mut at = 0;
    let mut line_number = 0;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(len) = bytes[at..].iter().position(|&b| b == b'\n') else {
            return Err(InputError::new("the header has no `end_header` line").at(line_number + 1, None));
        };
        let line = String::from_utf8_lossy(&bytes[at..at + len]);
        at += len + 1;
        line_number += 1;
        let fail = |message: String| InputError::new(message).at(line_number, None);
        let words: Vec<&str> = line.split_whitespace().collect();
        if line_number == 1 {
            if words != ["ply"] {
                return Err(fail("not a PLY file (the first line is not `ply`)".into()));
            }
            continue;
        }
        match words.as_slice() {
            ["format", kind, _version] => {
                format = Some(match *kind {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Binary { big_endian: false },
                    "binary_big_endian" => Format::Binary { big_endian: true },
                    _ => return Err(fail(format!("unknown format `{kind}`"))),
                })
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, count] => {
                let count =
                    count.parse().map_err(|_| fail(format!("cannot parse element count `{count}`")))?;
                elements.push(Element { name: name.to_string(), count, properties: Vec::new() });
            }
            ["property", rest @ ..] => {
                let element =
                    elements.last_mut().ok_or_else(|| fail("a property before any element".into()))?;
                let scalar = |name: &str| {
                    Scalar::from_name(name).ok_or_else(|| fail(format!("unknown property type `{name}`")))
                };
                let (name, property) = match rest {
                    ["list", count, item, name] => {
                        let count = scalar(count)?;
                        if !count.is_integer() {
                            return Err(fail("a list's count type must be an integer type".into()));
                        }
                        (name, Property::List { count, item: scalar(item)? })
                    }
                    [ty, name] => (name, Property::Scalar(scalar(ty)?)),
                    _ => return Err(fail(format!("cannot parse `{}`", line.trim()))),
                };
                element.properties.push((name.to_string(), property));
            }
            ["end_header"] => break,
            _ => return Err(fail(format!("cannot parse header line `{}`", line.trim()))),
        }
    }
    let format = format.ok_or_else(|| InputError::new("the header has no `format` line").at(2, None))?;
    Ok((format, elements, at, line_number + 1))
}

/// The body, read one value at a time.
enum Body<'a> {
    Ascii {
        tokens: Tokens<'a>,
    },
    /// `bulk`: vertices and faces through [`binary`] where they allow it.
    Binary {
        bytes: &'a [u8],
        at: usize,
        big_endian: bool,
        bulk: bool,
    },
}

impl Body<'_> {
    /// Bytes (binary) or a lower bound of tokens (ASCII: a value and a separator) left, to
    /// bound allocations by what the file can hold.
    fn room(&self, value_size: usize) -> usize {
        match self {
            Body::Ascii { tokens } => (tokens.bytes.len() - tokens.at) / 2,
            Body::Binary { bytes, at, .. } => (bytes.len() - at) / value_size.max(1),
        }
    }

    /// An error at the current place, about instance `index` of `element`.
    fn fail(&self, element: &str, index: usize, message: impl std::fmt::Display) -> InputError {
        match self {
            Body::Ascii { tokens } => {
                InputError::new(format!("{element} {index}: {message}")).at(tokens.line, None)
            }
            Body::Binary { at, .. } => InputError::new(format!("byte {at}, {element} {index}: {message}")),
        }
    }

    fn value(&mut self, ty: Scalar) -> Result<f64, BodyError> {
        match self {
            Body::Ascii { tokens } => {
                let token = tokens.next().ok_or(BodyError::EndsEarly)?;
                let parsed = if ty.is_integer() {
                    token.parse::<i64>().ok().map(|v| v as f64)
                } else {
                    token.parse::<f64>().ok()
                };
                let token_error = |kind| BodyError::Value { token: token.to_string(), ty, kind };
                let v = parsed.ok_or_else(|| token_error(ValueFault::Unparsable))?;
                if ty.is_integer() && !in_range(ty, v) {
                    return Err(token_error(ValueFault::OutOfRange));
                }
                Ok(v)
            }
            Body::Binary { bytes, at, big_endian, .. } => {
                let size = ty.size();
                let Some(raw) = bytes.get(*at..*at + size) else {
                    return Err(BodyError::EndsAt { bytes: bytes.len() });
                };
                *at += size;
                Ok(binary::decoder(ty, *big_endian)(raw).expect("a slice of the value's size"))
            }
        }
    }

    /// Skips one value of type `ty` without decoding it (binary) or parsing it (ASCII).
    fn skip_value(&mut self, ty: Scalar) -> Result<(), BodyError> {
        match self {
            Body::Ascii { tokens } => tokens.next().map(drop).ok_or(BodyError::EndsEarly),
            Body::Binary { bytes, at, .. } if *at + ty.size() <= bytes.len() => {
                *at += ty.size();
                Ok(())
            }
            Body::Binary { bytes, .. } => Err(BodyError::EndsAt { bytes: bytes.len() }),
        }
    }

    /// A list's length: a non-negative whole number.
    fn count(&mut self, ty: Scalar) -> Result<usize, BodyError> {
        let n = self.value(ty)?;
        if n < 0.0 {
            return Err(BodyError::NegativeLength { n });
        }
        Ok(n as usize)
    }
}

/// What is wrong with a value of the body; [`Body::fail`] adds the element and the place.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum BodyError {
    /// An ASCII body ends before the header's last value.
    #[error("the file ends early")]
    EndsEarly,
    /// A binary body ends before the header's last value.
    #[error("the file ends early (at byte {bytes})")]
    EndsAt {
        /// The file's length.
        bytes: usize,
    },
    /// An ASCII token that is no value of its type.
    #[error("{}", match kind {
        ValueFault::Unparsable => format!("cannot parse `{token}` as {ty:?}"),
        ValueFault::OutOfRange => format!("{token} is out of range for {ty:?}"),
    })]
    Value {
        /// The token as written.
        token: String,
        /// The property's type.
        ty: Scalar,
        /// Why it is no value of `ty`.
        kind: ValueFault,
    },
    /// A list length below zero.
    #[error("a list has a negative length ({n})")]
    NegativeLength {
        /// The length as read.
        n: f64,
    },
    /// A list longer than the bytes (or tokens) left.
    #[error("a list of {n} {items} runs past the end of the file")]
    ListPastEnd {
        /// The list's length.
        n: usize,
        /// `values`, or `indices` for a face.
        items: &'static str,
    },
    /// A face's vertex index outside the vertex element.
    #[error("vertex index {index} is out of range ({vertices} vertices)")]
    VertexIndex {
        /// The index as read.
        index: f64,
        /// The vertices there are.
        vertices: usize,
    },
}

/// Why an ASCII token is no value of its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ValueFault {
    /// Not a number of that kind at all.
    Unparsable,
    /// An integer outside the type's range.
    OutOfRange,
}

fn in_range(ty: Scalar, v: f64) -> bool {
    let (lo, hi) = match ty {
        Scalar::I8 => (i8::MIN as f64, i8::MAX as f64),
        Scalar::U8 => (0.0, u8::MAX as f64),
        Scalar::I16 => (i16::MIN as f64, i16::MAX as f64),
        Scalar::U16 => (0.0, u16::MAX as f64),
        Scalar::I32 => (i32::MIN as f64, i32::MAX as f64),
        Scalar::U32 => (0.0, u32::MAX as f64),
        Scalar::F32 | Scalar::F64 => return true,
    };
    (lo..=hi).contains(&v)
}

/// Whitespace-separated ASCII tokens, with the line each is on.
#[derive(Clone)]
pub(super) struct Tokens<'a> {
    bytes: &'a [u8],
    at: usize,
    /// 1-based line of the last token returned (or of `at` before the first).
    pub(super) line: usize,
}

impl<'a> Tokens<'a> {
    pub(super) fn new(bytes: &'a [u8], at: usize, line: usize) -> Self {
        Tokens { bytes, at, line }
    }

    pub(super) fn next(&mut self) -> Option<&'a str> {
        while let Some(&b) = self.bytes.get(self.at) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.at += 1;
        }
        let start = self.at;
        while self.bytes.get(self.at).is_some_and(|b| !b.is_ascii_whitespace()) {
            self.at += 1;
        }
        // A token that is not UTF-8 is not a number either; "" fails every parse.
        (self.at > start).then(|| std::str::from_utf8(&self.bytes[start..self.at]).unwrap_or(""))
    }
}

/// Which property of `element` holds each of `names`: all, or none (`None`); some is an error.
fn all_or_none(element: &Element, names: &[&str], what: &str) -> Result<Option<Vec<usize>>, InputError> {
    let found: Vec<Option<usize>> = names.iter().map(|n| element.find(n)).collect();
    if found.iter().all(Option::is_some) {
        return Ok(Some(found.into_iter().flatten().collect()));
    }
    if found.iter().any(Option::is_some) {
        return Err(InputError::new(format!(
            "the vertex element has some of {what} ({}) but not all",
            names.join(" ")
        )));
    }
    Ok(None)
}

fn read_vertices(body: &mut Body, element: &Element, ply: &mut Ply) -> Result<(), InputError> {
    let scalar_index = |names: &[&str], what| -> Result<Option<Vec<usize>>, InputError> {
        let found = all_or_none(element, names, what)?;
        if let Some(found) = &found {
            if let Some(&i) = found.iter().find(|&&i| !matches!(element.properties[i].1, Property::Scalar(_)))
            {
                return Err(InputError::new(format!(
                    "vertex property `{}` is a list",
                    element.properties[i].0
                )));
            }
        }
        Ok(found)
    };
    let position = scalar_index(&["x", "y", "z"], "the position")?
        .ok_or_else(|| InputError::new("the vertex element has no x, y and z"))?;
    let normal = scalar_index(&["nx", "ny", "nz"], "the normal")?;
    let color = scalar_index(&["red", "green", "blue"], "the colour")?;
    let color_scale = match &color {
        Some(c) => match element.properties[c[0]].1 {
            Property::Scalar(Scalar::U8) => 1.0 / 255.0,
            Property::Scalar(Scalar::U16) => 1.0 / 65535.0,
            Property::Scalar(Scalar::F32 | Scalar::F64) => 1.0,
            ref ty => {
                return Err(InputError::new(format!(
                    "vertex colours of type {ty:?} (uchar, ushort or float)"
                )));
            }
        },
        None => 1.0,
    };
    if let Body::Binary { bytes, at, big_endian, bulk: true } = body {
        let columns = binary::Columns {
            position: &position,
            normal: normal.as_deref(),
            color: color.as_deref(),
            color_scale,
        };
        if let Some(read) = binary::vertices(bytes, *at, *big_endian, element, &columns) {
            *at = read.end;
            (ply.positions, ply.normals, ply.colors) = (read.positions, read.normals, read.colors);
            return Ok(());
        }
    }
    let capacity = element.count.min(body.room(element.properties.len()));
    ply.positions.reserve(capacity);
    let mut normals = normal.as_ref().map(|_| Vec::with_capacity(capacity));
    let mut colors = color.as_ref().map(|_| Vec::with_capacity(capacity));
    let mut values = vec![0.0f64; element.properties.len()];
    for index in 0..element.count {
        for (value, (_, property)) in values.iter_mut().zip(&element.properties) {
            let read = match *property {
                Property::Scalar(ty) => body.value(ty).map(|v| *value = v),
                Property::List { count, item } => skip_list(body, count, item),
            };
            read.map_err(|m| body.fail("vertex", index, m))?;
        }
        let vec3 = |i: &[usize]| Vec3::new(values[i[0]] as f32, values[i[1]] as f32, values[i[2]] as f32);
        let p = vec3(&position);
        if !p.is_finite() {
            return Err(body.fail("vertex", index, format!("non-finite position {p}")));
        }
        ply.positions.push(p);
        if let (Some(normals), Some(i)) = (&mut normals, &normal) {
            normals.push(vec3(i));
        }
        if let (Some(colors), Some(i)) = (&mut colors, &color) {
            let c = vec3(i) * color_scale;
            if !c.is_finite() || c.min_element() < 0.0 {
                return Err(body.fail("vertex", index, format!("colour {c} is not finite and >= 0")));
            }
            colors.push(c);
        }
    }
    ply.normals = normals;
    ply.colors = colors;
    Ok(())
}

fn skip_list(body: &mut Body, count: Scalar, item: Scalar) -> Result<(), BodyError> {
    let n = body.count(count)?;
    if n > body.room(item.size()) {
        return Err(BodyError::ListPastEnd { n, items: "values" });
    }
    (0..n).try_for_each(|_| body.skip_value(item))
}

fn read_faces(body: &mut Body, element: &Element, vertices: usize, ply: &mut Ply) -> Result<(), InputError> {
    let indices = element.find("vertex_indices").or_else(|| element.find("vertex_index"));
    let Some(indices) = indices else { return skip(body, element) };
    let Property::List { count: count_type, item } = element.properties[indices].1 else {
        return Err(InputError::new("the face property `vertex_indices` is not a list"));
    };
    if !item.is_integer() {
        return Err(InputError::new("the face property `vertex_indices` is not a list of integers"));
    }
    ply.triangles.reserve(element.count.min(body.room(4)));
    if let Body::Binary { bytes, at, big_endian, bulk: true } = body {
        let read = ply.triangles.len();
        let types = (count_type, item);
        match binary::faces(bytes, *at, *big_endian, element, indices, types, vertices, &mut ply.triangles) {
            Some(end) => {
                *at = end;
                return Ok(());
            }
            None => ply.triangles.truncate(read), // read again below, to name the problem
        }
    }
    let mut corners: Vec<u32> = Vec::new();
    for index in 0..element.count {
        for (k, (_, property)) in element.properties.iter().enumerate() {
            let read = match *property {
                _ if k == indices => read_polygon(body, count_type, item, vertices, &mut corners),
                Property::Scalar(ty) => body.skip_value(ty),
                Property::List { count, item } => skip_list(body, count, item),
            };
            read.map_err(|m| body.fail("face", index, m))?;
        }
        if corners.len() < 3 {
            return Err(body.fail(
                "face",
                index,
                format!("a face needs at least 3 vertices (got {})", corners.len()),
            ));
        }
        // A fan from the first corner, as OBJ's polygons.
        ply.triangles.extend(corners.windows(2).skip(1).map(|w| [corners[0], w[0], w[1]]));
    }
    Ok(())
}

/// One face's corners into `corners`, checked against the number of vertices.
fn read_polygon(
    body: &mut Body,
    count: Scalar,
    item: Scalar,
    vertices: usize,
    corners: &mut Vec<u32>,
) -> Result<(), BodyError> {
    corners.clear();
    let n = body.count(count)?;
    if n > body.room(item.size()) {
        return Err(BodyError::ListPastEnd { n, items: "indices" });
    }
    for _ in 0..n {
        let i = body.value(item)?;
        if !(0.0..vertices as f64).contains(&i) {
            return Err(BodyError::VertexIndex { index: i, vertices });
        }
        corners.push(i as u32);
    }
    Ok(())
}

fn skip(body: &mut Body, element: &Element) -> Result<(), InputError> {
    let fixed: Option<usize> = element
        .properties
        .iter()
        .map(|(_, p)| match p {
            Property::Scalar(ty) => Some(ty.size()),
            Property::List { .. } => None,
        })
        .sum();
    if let (Body::Binary { bytes, at, .. }, Some(size)) = (&mut *body, fixed) {
        // Fixed-size instances: one jump.
        let end = size.checked_mul(element.count).and_then(|n| n.checked_add(*at));
        match end {
            Some(end) if end <= bytes.len() => *at = end,
            _ => {
                let message =
                    format!("the file ends inside element `{}` (at byte {})", element.name, bytes.len());
                return Err(InputError::new(message));
            }
        }
        return Ok(());
    }
    for index in 0..element.count {
        for (_, property) in &element.properties {
            let read = match *property {
                Property::Scalar(ty) => body.skip_value(ty),
                Property::List { count, item } => skip_list(body, count, item),
            };
            read.map_err(|m| body.fail(&element.name, index, m))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const CUBE_ASCII: &str = "ply
format ascii 1.0
comment a unit cube, two quads and two triangles per pair of faces
element vertex 8
property float x
property float y
property float z
property uchar red
property uchar green
property uchar blue
element face 6
property list uchar int vertex_indices
end_header
0 0 0 255 0 0
1 0 0 255 0 0
1 1 0 255 0 0
0 1 0 255 0 0
0 0 1 0 0 255
1 0 1 0 0 255
1 1 1 0 0 255
0 1 1 0 0 255
4 0 3 2 1
4 4 5 6 7
4 0 1 5 4
4 2 3 7 6
4 1 2 6 5
4 3 0 4 7
";

    /// `ply` in binary, with `big_endian` byte order: the same cube, an extra `uint` per
    /// vertex and an `edge` element to skip, and `ushort` list counts.
    fn binary_cube(big_endian: bool) -> Vec<u8> {
        let format = if big_endian { "binary_big_endian" } else { "binary_little_endian" };
        let mut out = format!(
            "ply\nformat {format} 1.0\nelement vertex 8\nproperty double x\nproperty float y\n\
             property float z\nproperty uint flags\nproperty float nx\nproperty float ny\n\
             property float nz\nelement edge 2\nproperty int a\nproperty int b\n\
             element face 6\nproperty uchar kind\nproperty list ushort uint vertex_index\nend_header\n"
        )
        .into_bytes();
        let mut put = |b: &[u8]| {
            let mut b = b.to_vec();
            if big_endian {
                b.reverse();
            }
            out.extend(b);
        };
        let ply = parse(CUBE_ASCII.as_bytes()).unwrap();
        for p in &ply.positions {
            put(&(p.x as f64).to_le_bytes());
            put(&p.y.to_le_bytes());
            put(&p.z.to_le_bytes());
            put(&7u32.to_le_bytes());
            for c in (*p - 0.5).to_array() {
                put(&c.to_le_bytes());
            }
        }
        for v in [0i32, 1, 1, 2] {
            put(&v.to_le_bytes());
        }
        for face in CUBE_ASCII.lines().skip(21) {
            let corners: Vec<u32> = face.split(' ').skip(1).map(|s| s.parse().unwrap()).collect();
            put(&[9]);
            put(&(corners.len() as u16).to_le_bytes());
            for c in corners {
                put(&c.to_le_bytes());
            }
        }
        out
    }

    #[test]
    fn ascii_cube_with_colours() {
        let ply = parse(CUBE_ASCII.as_bytes()).unwrap();
        assert_eq!(ply.positions.len(), 8);
        assert_eq!(ply.triangles.len(), 12);
        assert_eq!(&ply.triangles[..2], &[[0, 3, 2], [0, 2, 1]]);
        let colors = ply.colors.unwrap();
        assert_eq!((colors[0], colors[7]), (Vec3::X, Vec3::Z));
        assert!(ply.normals.is_none());
    }

    #[test]
    fn binary_both_byte_orders_equal_ascii() {
        let ascii = parse(CUBE_ASCII.as_bytes()).unwrap();
        for big_endian in [false, true] {
            let ply = parse(&binary_cube(big_endian)).unwrap();
            assert_eq!(ply.positions, ascii.positions, "big endian: {big_endian}");
            assert_eq!(ply.triangles, ascii.triangles, "big endian: {big_endian}");
            assert_eq!(ply.normals.unwrap()[6], Vec3::splat(0.5));
            assert!(ply.colors.is_none());
        }
    }

    #[test]
    fn errors_name_the_line_or_byte() {
        for (text, line, says) in [
            ("plx\n", Some(1), "not a PLY file"),
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty floot x\nend_header\n", Some(4), "floot"),
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", Some(5), "end_header"),
            (
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
                None,
                "some of the position",
            ),
        ] {
            let e = parse(text.as_bytes()).unwrap_err();
            assert_eq!((e.line, e.message.contains(says)), (line, true), "{e}");
        }
        let bad_index = CUBE_ASCII.replace("4 1 2 6 5", "4 1 2 6 8");
        let e = parse(bad_index.as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(26), "{e}");
        assert!(e.message.contains("face 4: vertex index 8 is out of range (8 vertices)"), "{e}");
        let bad_number = CUBE_ASCII.replace("1 1 0 255", "1 x 0 255");
        let e = parse(bad_number.as_bytes()).unwrap_err();
        assert_eq!((e.line, e.message.contains("vertex 2: cannot parse `x`")), (Some(16), true), "{e}");
        let mut truncated = binary_cube(false);
        truncated.truncate(truncated.len() - 3);
        let e = parse(&truncated).unwrap_err();
        assert!(e.message.contains("face 5: a list of 4 indices runs past the end"), "{e}");
        assert!(e.message.starts_with("byte "), "{e}");
    }

    #[test]
    fn loads_as_a_mesh_with_colours_following_split_vertices() {
        let dir = std::env::temp_dir().join(format!("vkshade-ply-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("cube.ply");
        std::fs::write(&path, CUBE_ASCII).unwrap();
        let loaded = load_ply(&path, &LoadOptions::crease(30.0));
        let _ = std::fs::remove_dir_all(&dir);
        let mesh = loaded.unwrap().mesh;
        // Split at every 90° edge: 4 vertices per face.
        assert_eq!(mesh.positions.len(), 24);
        let colors = mesh.colors.as_ref().unwrap();
        for (p, c) in mesh.positions.iter().zip(colors) {
            assert_eq!(*c, if p.z == 0.0 { Vec3::X } else { Vec3::Z }, "at {p}");
        }
    }

    /// Deterministic mutations of valid files: truncations, byte flips, and header and count
    /// edits. Every one must give `Ok` or `Err`, never a panic, quickly.
    #[test]
    fn binary_bodies_read_in_bulk_as_value_by_value() {
        // The cube with colours too (uchar red green blue after the position).
        let mut coloured = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n\
            property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n\
            property uchar blue\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
            .to_vec();
        for (i, p) in
            [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.5]].iter().enumerate()
        {
            p.iter().for_each(|c| coloured.extend(c.to_le_bytes()));
            coloured.extend([40 * i as u8, 255, 7]);
        }
        for face in [[0i32, 1, 2, 3], [3, 2, 1, 0]] {
            coloured.push(4);
            face.iter().for_each(|i| coloured.extend(i.to_le_bytes()));
        }
        // The bulk reader itself reads it whole (not the fallback).
        let (_, elements, at, _) = header(&coloured).unwrap();
        let columns = binary::Columns {
            position: &[0, 1, 2],
            normal: None,
            color: Some(&[3, 4, 5]),
            color_scale: 1.0 / 255.0,
        };
        let vertices = binary::vertices(&coloured, at, false, &elements[0], &columns).unwrap();
        assert_eq!(vertices.colors.unwrap()[1], Vec3::new(40.0, 255.0, 7.0) * (1.0 / 255.0));
        let mut triangles = Vec::new();
        let types = (Scalar::U8, Scalar::I32);
        let end = binary::faces(&coloured, vertices.end, false, &elements[1], 0, types, 4, &mut triangles);
        assert_eq!((end, triangles.len()), (Some(coloured.len()), 4));
        let seeds = [binary_cube(false), binary_cube(true), coloured];
        let (mut cases, mut bulk_read) = (0, 0);
        for seed in &seeds {
            assert!(parse_with(seed, true).is_ok_and(|p| p == parse_with(seed, false).unwrap()));
            for input in super::super::fuzz::mutations(seed, 1500) {
                let (bulk, by_value) = (parse_with(&input, true), parse_with(&input, false));
                match (&bulk, &by_value) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b),
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                    _ => panic!("bulk {bulk:?}, value by value {by_value:?}"),
                }
                bulk_read += usize::from(bulk.is_ok());
                cases += 1;
            }
        }
        assert!(cases >= 4500 && bulk_read > 100, "{bulk_read} of {cases} mutations read");
    }

    #[test]
    fn mutated_files_are_errors_not_panics() {
        let seeds = [CUBE_ASCII.as_bytes().to_vec(), binary_cube(false), binary_cube(true)];
        let start = std::time::Instant::now();
        let mut cases = 0;
        for seed in &seeds {
            for input in super::super::fuzz::mutations(seed, 1500) {
                let _ = parse(&input);
                cases += 1;
            }
        }
        assert!(cases >= 4500);
        assert!(start.elapsed().as_secs_f32() < 2.0, "{cases} cases took {:?}", start.elapsed());
    }
}
