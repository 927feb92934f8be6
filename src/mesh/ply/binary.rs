//! A binary body read in bulk: vertex records decoded at fixed offsets, faces walked with one
//! decoder per value type chosen once, not a match per value. The happy path only: wherever
//! [`super`]'s value-by-value reader would report something (a list in a vertex, a face of
//! fewer than 3 corners, an index out of range, a non-finite position, a bad colour, the file
//! ending early), these return `None`, and the caller reads the element again that way, from
//! its start, so that the error names the element and byte as it always did.

use glam::Vec3;

use super::{Element, Property, Scalar};

/// One value of a type and byte order, from the start of a slice of at least its size (`None`
/// for a shorter one).
type Decode = fn(&[u8]) -> Option<f64>;

/// The decoder of `ty` in the byte order given, which the value-by-value reader uses too.
pub(super) fn decoder(ty: Scalar, big_endian: bool) -> Decode {
    macro_rules! decode {
        ($t:ty) => {
            if big_endian {
                |b: &[u8]| b.first_chunk().map(|&raw| <$t>::from_be_bytes(raw) as f64)
            } else {
                |b: &[u8]| b.first_chunk().map(|&raw| <$t>::from_le_bytes(raw) as f64)
            }
        };
    }
    match ty {
        Scalar::I8 => decode!(i8),
        Scalar::U8 => decode!(u8),
        Scalar::I16 => decode!(i16),
        Scalar::U16 => decode!(u16),
        Scalar::I32 => decode!(i32),
        Scalar::U32 => decode!(u32),
        Scalar::F32 => decode!(f32),
        Scalar::F64 => decode!(f64),
    }
}

/// Which properties of the vertex element [`vertices`] keeps (indices into its properties),
/// and the factor of the colours.
pub(super) struct Columns<'a> {
    pub position: &'a [usize],
    pub normal: Option<&'a [usize]>,
    pub color: Option<&'a [usize]>,
    pub color_scale: f32,
}

/// The vertices read, and the byte after them.
pub(super) struct Vertices {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    pub colors: Option<Vec<Vec3>>,
    pub end: usize,
}

/// The vertex element from byte `at`, where its properties are all scalars (so every record
/// has one size) and the file holds all of its records.
pub(super) fn vertices(
    bytes: &[u8],
    at: usize,
    big_endian: bool,
    element: &Element,
    columns: &Columns,
) -> Option<Vertices> {
    let mut layout = Vec::with_capacity(element.properties.len());
    let mut size = 0;
    for (_, property) in &element.properties {
        let Property::Scalar(ty) = *property else { return None };
        layout.push((size, decoder(ty, big_endian)));
        size += ty.size();
    }
    let end = at.checked_add(size.checked_mul(element.count)?)?;
    let body = bytes.get(at..end)?;
    if size == 0 {
        return None;
    }
    let vec3 = |record: &[u8], k: &[usize]| -> Option<Vec3> {
        let value = |i: usize| layout[i].1(&record[layout[i].0..]).map(|v| v as f32);
        Some(Vec3::new(value(k[0])?, value(k[1])?, value(k[2])?))
    };
    let count = element.count;
    let mut positions = Vec::with_capacity(count);
    let mut normals = columns.normal.map(|_| Vec::with_capacity(count));
    let mut colors = columns.color.map(|_| Vec::with_capacity(count));
    for record in body.chunks_exact(size) {
        let p = vec3(record, columns.position)?;
        if !p.is_finite() {
            return None;
        }
        positions.push(p);
        if let (Some(normals), Some(k)) = (&mut normals, columns.normal) {
            normals.push(vec3(record, k)?);
        }
        if let (Some(colors), Some(k)) = (&mut colors, columns.color) {
            let c = vec3(record, k)? * columns.color_scale;
            if !c.is_finite() || c.min_element() < 0.0 {
                return None;
            }
            colors.push(c);
        }
    }
    Some(Vertices { positions, normals, colors, end })
}

/// The face element from byte `at` into `triangles` (each polygon fanned from its first
/// corner), where its one list is the indices (`list`, of `count` and `item` types) and its
/// other properties are scalars; the byte after it.
#[allow(clippy::too_many_arguments)]
pub(super) fn faces(
    bytes: &[u8],
    mut at: usize,
    big_endian: bool,
    element: &Element,
    list: usize,
    (count, item): (Scalar, Scalar),
    vertices: usize,
    triangles: &mut Vec<[u32; 3]>,
) -> Option<usize> {
    let (mut before, mut after) = (0, 0);
    for (k, (_, property)) in element.properties.iter().enumerate() {
        match *property {
            Property::Scalar(ty) if k < list => before += ty.size(),
            Property::Scalar(ty) => after += ty.size(),
            Property::List { .. } if k == list => {}
            Property::List { .. } => return None,
        }
    }
    let (count_value, item_value) = (decoder(count, big_endian), decoder(item, big_endian));
    let (count_size, item_size) = (count.size(), item.size());
    let vertices = vertices as f64;
    for _ in 0..element.count {
        at = at.checked_add(before)?;
        let n = count_value(bytes.get(at..)?)?;
        at += count_size;
        if n.is_nan() || n < 3.0 {
            return None;
        }
        let n = n as usize;
        let end = at.checked_add(n.checked_mul(item_size)?)?;
        let corners = bytes.get(at..end)?;
        let index = |k: usize| {
            let i = item_value(&corners[k * item_size..])?;
            (0.0..vertices).contains(&i).then_some(i as u32)
        };
        let first = index(0)?;
        let mut previous = index(1)?;
        for k in 2..n {
            let next = index(k)?;
            triangles.push([first, previous, next]);
            previous = next;
        }
        at = end.checked_add(after)?;
        if at > bytes.len() {
            return None;
        }
    }
    Some(at)
}
