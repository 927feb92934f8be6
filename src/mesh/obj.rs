//! Wavefront OBJ + MTL: parsed by `tobj`, checked and indexed here.
//!
//! Design decisions:
//!
//! - **tobj parses the file once** on the happy path (`obj_fast`): one model, one
//!   vertex per position/normal pair, polygons fanned here from tobj's face sizes. The scan in
//!   this file runs only where tobj's output cannot settle the file — an error tobj reports (it
//!   names the line tobj does not), a face of fewer than 3 corners, normals on some corners but
//!   not others (the warning counts them), inconsistent colours, a non-finite position — and
//!   then loads the file the way it always did: tobj's per-model values read back through the
//!   scan's own file indices.
//! - **Nothing the file keeps apart is merged**, unless asked (`weld`). A vertex is a (position
//!   index, normal index) pair of the file. With computed normals a vertex is a position index
//!   split only at creases and smoothing-group borders ([`super::normals`]).
//! - **Smoothing groups** (`s N`, `s off`, `s 0`), as Blender's and 3ds Max's importers read
//!   them: faces share computed normals only within one group, faces in none (`off`, `0`, or
//!   before the first `s` of a file that has `s` lines) are faceted, and the crease angle still
//!   splits within a group (`crease_angle = 180` leaves the groups alone to decide). A file
//!   without `s` lines is one group. File normals (`vn`) are used as they are.
//! - **Vertex colours** (`v x y z r g b`) are kept as written ([`super::Mesh::colors`]); every
//!   `v` line has one, or none does.
//! - **Texture coordinates are ignored**: their `vt` lines never reach tobj, so their form
//!   (tobj rejects the spec's 1- and 3-component ones) and range do not matter.
//! - **One mesh per file.** Every `o`/`g` goes into it and triangles keep the file's order. A
//!   [`MaterialGroup`] is a run of consecutive faces with one material, so a material used in
//!   two separate runs gets two groups.
//! - **Stricter than tobj** where tobj would guess: a face has at least 3 corners, a `vn` index
//!   needs a `vn`. Polylines (`l`) are dropped with a warning (tobj would fan one of 3 points
//!   into a triangle). tobj's own rule for indices stands: a face may name a vertex defined
//!   further down.
//! - **tobj never parses MTL** (4.0 panics on `Kd 0.5`, one value meaning grey, which the MTL
//!   spec allows): `mesh/mtl.rs` does. The process's panic hook is never touched.

use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::HashSet;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::str::SplitWhitespace;

use glam::Vec3;

use super::assemble::warning;
use super::mtl::load_library;
use super::normals::{self, CornersByPosition, NO_SMOOTHING_GROUP, Vertices};
use super::{MaterialGroup, Mesh, NormalSource};
use crate::error::InputError;
use crate::shading::material::Material;

/// A loaded OBJ, and what was wrong with it that did not stop it loading.
#[derive(Debug, Clone)]
pub struct LoadedObj {
    /// The mesh, indexed, with a normal per vertex and its material groups.
    pub mesh: Mesh,
    /// One line each: `file:line: message`.
    pub warnings: Vec<String>,
    /// The files read: the OBJ and its MTL files.
    pub files: Vec<PathBuf>,
}

/// Loads the OBJ at `path` with its `mtllib` materials ([`super::load`] for any format).
pub fn load(path: &Path, options: &super::LoadOptions) -> Result<super::Loaded, InputError> {
    let loaded = load_with(path, options)?;
    Ok(super::Loaded { mesh: loaded.mesh, warnings: loaded.warnings, files: loaded.files })
}

/// Loads the OBJ at `path` with its `mtllib` materials; where the file has no normals for every
/// corner, normals are computed with `crease_angle_degrees` ([`normals::smooth_normals`]).
#[cfg(test)]
pub(crate) fn load_obj(path: &Path, crease_angle_degrees: f32) -> Result<LoadedObj, InputError> {
    load_with(path, &super::LoadOptions::crease(crease_angle_degrees))
}

fn load_with(path: &Path, options: &super::LoadOptions) -> Result<LoadedObj, InputError> {
    let in_file = |e: InputError| e.in_file(path);
    let bytes = super::read_text_file(path)?;
    // A leading byte-order mark is not part of the first line.
    let text = super::text(bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(&bytes));
    if let Some(loaded) = super::obj_fast::load(path, &text, options)? {
        return Ok(LoadedObj { mesh: loaded.mesh, warnings: loaded.warnings, files: loaded.files });
    }
    let scan = Scan::new(&text).map_err(in_file)?;
    if let Some(e) = colour_problem(&text) {
        return Err(in_file(e));
    }
    let mut warnings = Vec::new();
    if scan.polylines > 0 {
        warnings.push(warning(path, None, format!("`l` (polyline) lines ignored: {}", scan.polylines)));
    }
    let tobj_text = if scan.polylines + scan.texcoords > 0 {
        Cow::Owned(without_lines(&text, &["l", "vt"]))
    } else {
        Cow::Borrowed(text.as_ref())
    };
    let mut files = vec![path.to_path_buf()];
    let (models, tobj_materials) = parse_with_tobj(path, &tobj_text, &scan, &mut warnings, &mut files)?;
    if scan.triangles.is_empty() {
        return Err(in_file(InputError::new("no triangles")));
    }
    warn_unknown_materials(path, &scan, &tobj_materials, &mut warnings);
    let (positions, file_normals, colors) = gather(&scan, &models).map_err(in_file)?;
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        let mut e = InputError::new(format!("vertex {} has a non-finite position {}", i + 1, positions[i]));
        if let Some(line) = nth_line_with(&text, "v", i) {
            e = e.at(line, None);
        }
        return Err(in_file(e));
    }
    let (vertices, colors, normal_source) =
        vertex_normals(path, &scan, &positions, &file_normals, colors.as_deref(), options, &mut warnings);
    let mesh = Mesh {
        name: path.display().to_string(),
        positions: vertices.positions,
        normals: vertices.normals,
        colors,
        indices: vertices.indices,
        groups: material_groups(&models),
        materials: tobj_materials.iter().map(Material::from_mtl).collect(),
        normal_source,
    };
    mesh.check().map_err(|e| in_file(InputError::new(e.to_string())))?;
    Ok(LoadedObj { mesh, warnings, files })
}

/// A face corner without a `vn` index.
const NO_NORMAL: u32 = u32::MAX;

/// What is wrong with a line: the 1-based column where known, and the message.
type Problem = (Option<usize>, String);

/// The face lines of an OBJ in the file's own (0-based) indices, and the lines tobj uses by
/// name.
struct Scan<'a> {
    position_count: usize,
    normal_count: usize,
    /// Position index of each corner; polygons fanned from their first corner, as tobj does.
    triangles: Vec<[u32; 3]>,
    /// Normal index of each corner, or [`NO_NORMAL`].
    triangle_normals: Vec<[u32; 3]>,
    /// Smoothing group of each triangle, where the file has `s` lines.
    smoothing: Option<Vec<u32>>,
    group: u32,
    /// `(name, line)` of each `usemtl` and `mtllib`, extracted as tobj extracts them.
    usemtl: Vec<(&'a str, usize)>,
    mtllib: Vec<(&'a str, usize)>,
    polylines: usize,
    texcoords: usize,
}

impl<'a> Scan<'a> {
    fn new(text: &'a str) -> Result<Self, InputError> {
        let mut scan = Scan {
            position_count: 0,
            normal_count: 0,
            triangles: Vec::new(),
            triangle_normals: Vec::new(),
            smoothing: None,
            group: NO_SMOOTHING_GROUP,
            usemtl: Vec::new(),
            mtllib: Vec::new(),
            polylines: 0,
            texcoords: 0,
        };
        for (i, line) in text.lines().enumerate() {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("v") => scan.position_count += 1,
                Some("vn") => scan.normal_count += 1,
                Some("f") => scan
                    .face(line, words)
                    .map_err(|(column, message)| InputError::new(message).at(i + 1, column))?,
                Some("l") => scan.polylines += 1,
                Some("s") => {
                    scan.group = match words.next() {
                        Some("off") => NO_SMOOTHING_GROUP,
                        Some(g) => g.parse().map_err(|_| {
                            let message = format!("cannot parse smoothing group `{g}` (a number, or off)");
                            InputError::new(message).at(i + 1, Some(column(line, g)))
                        })?,
                        None => return Err(InputError::new("s needs a group number or off").at(i + 1, None)),
                    };
                    let faces_so_far = scan.triangles.len();
                    scan.smoothing.get_or_insert_with(|| vec![NO_SMOOTHING_GROUP; faces_so_far]);
                }
                Some("vt") => scan.texcoords += 1,
                Some("usemtl") => match tobj_argument(line) {
                    "" => return Err(InputError::new("usemtl needs a material name").at(i + 1, None)),
                    name => scan.usemtl.push((name, i + 1)),
                },
                Some("mtllib") => scan.mtllib.push((tobj_argument(line), i + 1)),
                _ => {}
            }
        }
        Ok(scan)
    }

    /// Adds one `f` line's triangles.
    fn face(&mut self, line: &str, words: SplitWhitespace) -> Result<(), Problem> {
        let mut corners = 0;
        let (mut first, mut previous) = ((0, 0), (0, 0));
        for word in words {
            let corner = self.corner(word).map_err(|e| (Some(column(line, word)), e.to_string()))?;
            if corners >= 2 {
                self.triangles.push([first.0, previous.0, corner.0]);
                self.triangle_normals.push([first.1, previous.1, corner.1]);
                if let Some(smoothing) = &mut self.smoothing {
                    smoothing.push(self.group);
                }
            }
            if corners == 0 {
                first = corner;
            }
            previous = corner;
            corners += 1;
        }
        if corners < 3 {
            return Err((None, format!("a face needs at least 3 vertices (got {corners})")));
        }
        Ok(())
    }

    /// One face corner, `v`, `v/vt`, `v//vn` or `v/vt/vn`: its position and normal index.
    fn corner(&self, word: &str) -> Result<(u32, u32), CornerError> {
        let mut parts = word.split('/');
        let (v, vt, vn) = (parts.next(), parts.next(), parts.next());
        if parts.any(|p| !p.is_empty()) {
            return Err(CornerError::Unparsable { word: word.to_string() });
        }
        let position = match v {
            Some(v) if !v.is_empty() => resolve(v, self.position_count, "face index", "vertices")?,
            _ => return Err(CornerError::NoPosition { word: word.to_string() }),
        };
        if let Some(vt) = vt.filter(|vt| !vt.is_empty()) {
            // Unused, but tobj rejects an index that does not parse.
            vt.parse::<i64>().map_err(|_| CornerError::TextureIndex { text: vt.to_string() })?;
        }
        let normal = match vn {
            Some(vn) if !vn.is_empty() => resolve(vn, self.normal_count, "face normal index", "normals")?,
            _ => NO_NORMAL,
        };
        Ok((position, normal))
    }
}

/// A 1-based (or, negative, relative) OBJ index into the `defined` elements above it.
fn resolve(
    text: &str,
    defined: usize,
    what: &'static str,
    elements: &'static str,
) -> Result<u32, CornerError> {
    let index: i64 = text.parse().map_err(|_| CornerError::Index { what, text: text.to_string() })?;
    let resolved = if index > 0 { index - 1 } else { defined as i64 + index };
    if resolved < 0 || resolved >= defined as i64 {
        return Err(CornerError::IndexOutOfRange { what, index, defined, elements });
    }
    Ok(resolved as u32)
}

/// What is wrong with one face corner (`v/vt/vn`); the caller adds the line and column.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
enum CornerError {
    /// More than three `/`-separated parts.
    #[error("cannot parse face vertex `{word}`")]
    Unparsable {
        /// The corner as written.
        word: String,
    },
    /// No `v` part.
    #[error("face vertex `{word}` has no position index")]
    NoPosition {
        /// The corner as written.
        word: String,
    },
    /// A `vt` part that is no integer.
    #[error("cannot parse face texture index `{text}`")]
    TextureIndex {
        /// The `vt` part.
        text: String,
    },
    /// A `v` or `vn` part that is no integer.
    #[error("cannot parse {what} `{text}`")]
    Index {
        /// `face index` or `face normal index`.
        what: &'static str,
        /// The part as written.
        text: String,
    },
    /// An index to no element defined above it.
    #[error("{what} {index} is out of range ({defined} {elements} so far)")]
    IndexOutOfRange {
        /// `face index` or `face normal index`.
        what: &'static str,
        /// The index as written (negative: relative).
        index: i64,
        /// The elements defined above the face.
        defined: usize,
        /// `vertices` or `normals`.
        elements: &'static str,
    },
}

/// The argument of `usemtl` / `mtllib` the way tobj takes it: after the first space, trimmed.
fn tobj_argument(line: &str) -> &str {
    line.split_once(' ').map_or("", |(_, rest)| rest.trim())
}

/// 1-based byte column of `word`, a slice of `line`.
fn column(line: &str, word: &str) -> usize {
    word.as_ptr() as usize - line.as_ptr() as usize + 1
}

/// `text` with the lines starting with one of `keywords` emptied, so that line numbers stay.
fn without_lines(text: &str, keywords: &[&str]) -> String {
    let drop = |line: &str| keyword(line).is_some_and(|k| keywords.contains(&k));
    let lines: Vec<&str> = text.lines().map(|l| if drop(l) { "" } else { l }).collect();
    lines.join("\n")
}

/// The first word of an OBJ or MTL line.
fn keyword(line: &str) -> Option<&str> {
    line.split_whitespace().next()
}

/// The 1-based line of the `n`th (0-based) line starting with `word`.
fn nth_line_with(text: &str, word: &str, n: usize) -> Option<usize> {
    let mut matching = text.lines().enumerate().filter(|&(_, l)| keyword(l) == Some(word));
    matching.nth(n).map(|(i, _)| i + 1)
}

/// Runs tobj on the OBJ text, loading `mtllib`s through [`load_library`].
fn parse_with_tobj(
    path: &Path,
    text: &str,
    scan: &Scan,
    warnings: &mut Vec<String>,
    files: &mut Vec<PathBuf>,
) -> Result<(Vec<tobj::Model>, Vec<tobj::Material>), InputError> {
    // tobj's `merging` and `reordering` features (off here) add fields, hence the update.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let library_warnings = RefCell::new(Vec::new());
    let library_files = RefCell::new(Vec::new());
    let library_error = RefCell::new(None);
    let loader = |mtllib: &Path| {
        let name = mtllib.to_string_lossy();
        let line = scan.mtllib.iter().find(|(n, _)| *n == name).map(|&(_, line)| line);
        match load_library(path, line, &name) {
            Ok(library) => {
                library_warnings.borrow_mut().extend(library.warnings);
                library_files.borrow_mut().extend(library.files);
                // Collected into tobj's map type (an `ahash` map vkshade does not name).
                Ok((library.materials, library.names.into_iter().collect()))
            }
            Err(e) => {
                library_error.borrow_mut().get_or_insert(e);
                Err(tobj::LoadError::MaterialParseError)
            }
        }
    };
    // See `obj_fast`: only a debug build's overflow checks can make tobj panic here.
    let result =
        panic::catch_unwind(AssertUnwindSafe(|| tobj::load_obj_buf(&mut text.as_bytes(), &options, loader)))
            .map_err(|_| InputError::new("cannot parse (tobj panicked)").in_file(path))?;
    warnings.extend(library_warnings.into_inner());
    files.extend(library_files.into_inner());
    if let Some(e) = library_error.into_inner() {
        return Err(e);
    }
    let (models, materials) = result.map_err(|e| tobj_error(path, text, e))?;
    // Only an MTL failure, returned above, makes tobj's materials an error.
    Ok((models, materials.unwrap_or_default()))
}

/// An InputError for tobj's `error`, at the first line that explains it where one does.
fn tobj_error(path: &Path, text: &str, error: tobj::LoadError) -> InputError {
    find_bad_line(text).unwrap_or_else(|| InputError::new(format!("cannot parse: {error}"))).in_file(path)
}

/// The first line tobj rejects that the scan did not check: numbers on `v` and `vn` lines.
fn find_bad_line(text: &str) -> Option<InputError> {
    text.lines().enumerate().find_map(|(i, line)| {
        let mut words = line.split_whitespace();
        let problem = match words.next() {
            Some("v") => vertex_problem(line, words),
            Some("vn") => numbers_problem(line, &mut words, 3, "normal"),
            _ => None,
        };
        problem.map(|(column, message)| InputError::new(message).at(i + 1, column))
    })
}

/// What tobj finds wrong with a `v` line: `x y z`, then nothing, `w` (not 0) or `r g b`.
fn vertex_problem(line: &str, mut words: SplitWhitespace) -> Option<Problem> {
    numbers_problem(line, &mut words, 3, "vertex").or_else(|| {
        let rest: Vec<&str> = words.collect();
        match rest[..] {
            [] | [_, _, _] => None,
            [w] => match w.parse::<f32>() {
                Ok(0.0) => Some((Some(column(line, w)), "w is 0".into())),
                Ok(_) => None,
                Err(_) => Some((Some(column(line, w)), format!("cannot parse `{w}` as a number"))),
            },
            _ => Some((None, "a vertex has 3 (x y z), 4 (x y z w) or 6 (x y z r g b) numbers".into())),
        }
    })
}

/// Whether the next `n` words are numbers.
fn numbers_problem(line: &str, words: &mut SplitWhitespace, n: usize, what: &str) -> Option<Problem> {
    for k in 0..n {
        match words.next() {
            None => return Some((None, format!("a {what} needs {n} numbers (got {k})"))),
            Some(w) if w.parse::<f32>().is_err() => {
                return Some((Some(column(line, w)), format!("cannot parse `{w}` as a number")));
            }
            Some(_) => {}
        }
    }
    None
}

/// The file's positions and normals by file index, read from tobj's per-model copies through
/// the scan's corners (unused ones stay zero). Fails if tobj saw other corners than the scan.
fn gather(scan: &Scan, models: &[tobj::Model]) -> Result<Gathered, InputError> {
    let corner_positions = scan.triangles.as_flattened();
    let corner_normals = scan.triangle_normals.as_flattened();
    let tobj_corners: usize = models.iter().map(|m| m.mesh.indices.len()).sum();
    if tobj_corners != corner_positions.len() {
        let message =
            format!("tobj read {tobj_corners} face corners where vkshade read {}", corner_positions.len());
        return Err(InputError::new(message));
    }
    let at = |flat: &[f32], i: u32| Vec3::from_slice(&flat[3 * i as usize..]);
    let mut positions = vec![Vec3::ZERO; scan.position_count];
    let mut normals = vec![Vec3::ZERO; scan.normal_count];
    let has_colors = models.iter().any(|m| !m.mesh.vertex_color.is_empty());
    let mut colors = has_colors.then(|| vec![Vec3::ZERO; scan.position_count]);
    let mut c = 0;
    for mesh in models.iter().map(|m| &m.mesh) {
        let has_normals = mesh.normal_indices.len() == mesh.indices.len();
        for (k, &local) in mesh.indices.iter().enumerate() {
            positions[corner_positions[c] as usize] = at(&mesh.positions, local);
            if let Some(colors) = &mut colors {
                colors[corner_positions[c] as usize] = at(&mesh.vertex_color, local);
            }
            if has_normals && corner_normals[c] != NO_NORMAL {
                normals[corner_normals[c] as usize] = at(&mesh.normals, mesh.normal_indices[k]);
            }
            c += 1;
        }
    }
    Ok((positions, normals, colors))
}

/// Positions and normals by file index, and colours by position index where the file has them.
type Gathered = (Vec<Vec3>, Vec<Vec3>, Option<Vec<Vec3>>);

/// The first `v` line whose colour is bad: not three numbers >= 0, or given where the first
/// `v` line has none (or missing where it has one).
fn colour_problem(text: &str) -> Option<InputError> {
    let mut first_has_colour = None;
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("v") {
            continue;
        }
        let values: Vec<&str> = words.collect();
        let has_colour = values.len() == 6;
        if has_colour {
            for v in &values[3..] {
                if !v.parse::<f32>().is_ok_and(|c| c.is_finite() && c >= 0.0) {
                    let message = format!("cannot parse `{v}` as a colour component (a number >= 0)");
                    return Some(InputError::new(message).at(i + 1, Some(column(line, v))));
                }
            }
        }
        match first_has_colour {
            None => first_has_colour = Some(has_colour),
            Some(first) if first != has_colour => {
                let message = if first {
                    "this vertex has no colour, but the first one has (v x y z r g b)"
                } else {
                    "this vertex has a colour, but the first one has none"
                };
                return Some(InputError::new(message).at(i + 1, None));
            }
            Some(_) => {}
        }
    }
    None
}

/// The mesh's vertices: the file's normals where every corner has one, otherwise computed.
fn vertex_normals(
    path: &Path,
    scan: &Scan,
    positions: &[Vec3],
    file_normals: &[Vec3],
    colors: Option<&[Vec3]>,
    options: &super::LoadOptions,
    warnings: &mut Vec<String>,
) -> (Vertices, Option<Vec<Vec3>>, NormalSource) {
    let corner_normals = scan.triangle_normals.as_flattened();
    let with_normal = corner_normals.iter().filter(|&&n| n != NO_NORMAL).count();
    if with_normal == corner_normals.len() {
        let vertices = file_vertices(path, scan, positions, file_normals, warnings);
        let colors = colors.map(|colors| {
            let mut out = vec![Vec3::ZERO; vertices.positions.len()];
            for (&v, &p) in vertices.indices.iter().zip(scan.triangles.as_flattened()) {
                out[v as usize] = colors[p as usize];
            }
            out
        });
        return (vertices, colors, NormalSource::File);
    }
    if with_normal > 0 {
        let message = format!(
            "{with_normal} of {} face corners have a normal (vn); computing normals for all",
            corner_normals.len()
        );
        warnings.push(warning(path, None, message));
    }
    let file = super::assemble::FileMesh {
        positions,
        normals: None,
        normal_name: "vn",
        colors,
        triangles: &scan.triangles,
        smoothing: scan.smoothing.as_deref(),
    };
    super::assemble::vertices(path, file, options, warnings)
}

/// One vertex per distinct (position, normal) index pair of the file, with unit normals. A
/// zero or non-finite `vn` takes its face's normal (a warning says how many).
fn file_vertices(
    path: &Path,
    scan: &Scan,
    positions: &[Vec3],
    file_normals: &[Vec3],
    warnings: &mut Vec<String>,
) -> Vertices {
    let corners = scan.triangles.iter().copied().zip(scan.triangle_normals.iter().copied());
    let (corner_normals, bad) = normals::file_corner_normals(positions, file_normals, corners);
    warnings.extend(normals::bad_normals_warning(path, "vn", bad));
    let by_position = CornersByPosition::new(positions.len(), &scan.triangles);
    let vn = scan.triangle_normals.as_flattened();
    normals::weld(positions, &scan.triangles, &by_position, &corner_normals, |c| vn[c])
}

/// tobj's models as material groups, neighbours with the same material merged.
fn material_groups(models: &[tobj::Model]) -> Vec<MaterialGroup> {
    let mut groups: Vec<MaterialGroup> = Vec::new();
    let mut first = 0;
    for mesh in models.iter().map(|m| &m.mesh).filter(|m| !m.indices.is_empty()) {
        let count = mesh.indices.len() as u32;
        match groups.last_mut() {
            Some(last) if last.material == mesh.material_id => last.count += count,
            _ => groups.push(MaterialGroup { first, count, material: mesh.material_id }),
        }
        first += count;
    }
    groups
}

/// One warning per `usemtl` name that no loaded MTL defines; tobj gives its faces no material.
fn warn_unknown_materials(
    path: &Path,
    scan: &Scan,
    materials: &[tobj::Material],
    warnings: &mut Vec<String>,
) {
    let known: HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    let mut warned = HashSet::new();
    for &(name, line) in &scan.usemtl {
        if !known.contains(name) && warned.insert(name) {
            warnings.push(warning(path, Some(line), unknown_material(name)));
        }
    }
}

/// The warning for `usemtl NAME` naming no material of the mtllib files, saying what its faces
/// are drawn with instead.
pub(super) fn unknown_material(name: &str) -> String {
    format!(
        "usemtl {name}: no such material in the mtllib files; its faces get the object's `material`, \
         else the default grey plastic"
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;
    use std::time::Instant;

    fn mesh_file(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes").join(name)
    }

    /// Writes `files` (name, text) into a fresh directory for test `test`, loads the first with
    /// a crease of 180° and removes the directory again.
    fn load_fixture(test: &str, files: &[(&str, &str)]) -> Result<LoadedObj, InputError> {
        let dir = std::env::temp_dir().join(format!("vkshade-obj-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in files {
            std::fs::write(dir.join(name), text).unwrap();
        }
        let loaded = load_obj(&dir.join(files[0].0), 180.0);
        let _ = std::fs::remove_dir_all(&dir);
        loaded
    }

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    fn load_err(test: &str, files: &[(&str, &str)]) -> InputError {
        load_fixture(test, files).unwrap_err()
    }

    #[test]
    fn kd_with_one_value_is_grey_not_a_panic() {
        let obj = format!("mtllib m.mtl\n{QUAD}usemtl grey\nf 1 2 3 4\n");
        let loaded =
            load_fixture("kd1", &[("a.obj", &obj), ("m.mtl", "newmtl grey\nKd 0.5 # one value\nKs 1 1 1\n")])
                .unwrap();
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let mesh = loaded.mesh;
        assert_eq!(mesh.materials.len(), 1);
        assert_eq!(mesh.materials[0].diffuse, Vec3::splat(0.5));
        assert_eq!(mesh.materials[0].specular, Vec3::ONE);
        assert_eq!(mesh.groups, [MaterialGroup { first: 0, count: 6, material: Some(0) }]);
    }

    #[test]
    fn one_mtllib_line_may_name_several_files() {
        let obj = format!("mtllib m.mtl n.mtl\n{QUAD}usemtl b\nf 1 2 3\n");
        let n = "newmtl b\nd -halo 0.5\nKe 0.25\n";
        let loaded = load_fixture("mtllibs", &[("a.obj", &obj), ("m.mtl", "newmtl a\n"), ("n.mtl", n)]);
        let mesh = loaded.unwrap().mesh;
        assert_eq!(mesh.materials.len(), 2);
        assert_eq!(mesh.groups[0].material, Some(1));
        assert_eq!(mesh.materials[1].emissive, Vec3::splat(0.25));
    }

    #[test]
    fn bad_mtl_statements_are_errors_at_their_line() {
        for (mtl, line, says) in [
            ("newmtl a\nKa spectral sun.rfl\n", 2, "spectral"),
            ("newmtl a\n\nKd xyz 1 1 1\n", 3, "xyz"),
            ("newmtl a\nKd 0.5 0.5\n", 2, "1 or 3"),
            ("newmtl a\nNs shiny\n", 2, "shiny"),
        ] {
            let obj = format!("mtllib m.mtl\n{QUAD}usemtl a\nf 1 2 3\n");
            let e = load_err("badmtl", &[("a.obj", &obj), ("m.mtl", mtl)]);
            assert_eq!(e.file.as_deref().and_then(Path::file_name), Some("m.mtl".as_ref()), "{e}");
            assert_eq!(e.line, Some(line), "{e}");
            assert!(e.message.contains(says), "{e}");
        }
    }

    #[test]
    fn missing_mtl_and_unknown_material_are_warnings() {
        let obj = format!("mtllib gone.mtl\n{QUAD}usemtl a\nf 1 2 3\nusemtl a\nf 1 3 4\n");
        let loaded = load_fixture("nomtl", &[("a.obj", &obj)]).unwrap();
        assert_eq!(loaded.warnings.len(), 2, "{:?}", loaded.warnings);
        assert!(
            loaded.warnings[0].contains("a.obj:1: mtllib gone.mtl: cannot read"),
            "{:?}",
            loaded.warnings
        );
        assert!(loaded.warnings[1].contains(":6: usemtl a:"), "{:?}", loaded.warnings);
        assert_eq!(loaded.mesh.groups, [MaterialGroup { first: 0, count: 6, material: None }]);
    }

    #[test]
    fn face_errors_name_line_and_column() {
        for (faces, line, says) in [
            ("f 1 2 9\n", 5, "face index 9 is out of range (4 vertices so far)"),
            ("f 1 2 3\nf -1 -2 -5\n", 6, "face index -5 is out of range"),
            ("f 0 1 2\n", 5, "face index 0 is out of range"),
            ("f 1//1 2//1 3//1\n", 5, "face normal index 1 is out of range (0 normals so far)"),
            ("f 1 2\n", 5, "at least 3 vertices (got 2)"),
            ("f 1 2 x\n", 5, "cannot parse face index `x`"),
        ] {
            let e = load_err("face", &[("a.obj", &format!("{QUAD}{faces}"))]);
            assert_eq!((e.line, e.message.contains(says)), (Some(line), true), "{e}");
        }
        let e = load_err("column", &[("a.obj", &format!("{QUAD}f 1 2 9\n"))]);
        assert_eq!(e.column, Some(7));
    }

    #[test]
    fn errors_tobj_finds_are_placed_by_a_second_scan() {
        for (text, line, says) in [
            ("v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n", 2, "cannot parse `x`"),
            ("v 0 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, "w is 0"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0\nf 1 2 3\n", 4, "normal needs 3 numbers"),
            ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", 2, "vertex needs 3 numbers (got 2)"),
            ("v 0 0 0\nv 1 0 0 1 1\nv 0 1 0\nf 1 2 3\n", 2, "a vertex has 3 (x y z), 4"),
        ] {
            let e = load_err("tobj", &[("a.obj", text)]);
            assert_eq!((e.line, e.message.contains(says)), (Some(line), true), "{e}");
        }
    }

    #[test]
    fn non_finite_positions_are_errors_at_their_line() {
        let e = load_err("nan", &[("a.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")]);
        assert_eq!((e.line, e.message.contains("non-finite")), (Some(3), true), "{e}");
        let e = load_err("inf", &[("a.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n")]);
        assert_eq!(e.line, Some(2), "{e}");
    }

    #[test]
    fn unreadable_or_empty_files_are_errors_naming_the_file() {
        let missing = std::env::temp_dir().join("vkshade-no-such-file.obj");
        let e = load_obj(&missing, 30.0).unwrap_err();
        assert_eq!(e.file.as_deref(), Some(missing.as_path()));
        assert!(e.message.starts_with("cannot read: "), "{e}");
        let e = load_err("empty", &[("a.obj", &format!("{QUAD}l 1 2 3\n"))]);
        assert_eq!(e.message, "no triangles");
        assert!(e.file.is_some());
    }

    #[test]
    fn groups_share_vertices_and_runs_of_a_material_merge() {
        // Two coplanar triangles in different `g` groups sharing an edge: smoothing must not
        // split the shared positions at the group boundary.
        let obj = format!(
            "mtllib m.mtl\n{QUAD}g one\nusemtl b\nf 1 2 3\ng two\nusemtl b\nf 1 3 4\nusemtl a\nf 1 2 4\n"
        );
        let loaded =
            load_fixture("groups", &[("a.obj", &obj), ("m.mtl", "newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 1 0\n")]);
        let mesh = loaded.unwrap().mesh;
        assert_eq!(mesh.positions.len(), 4);
        let b = mesh.materials.iter().position(|m| m.name == "b");
        let a = mesh.materials.iter().position(|m| m.name == "a");
        let groups = [
            MaterialGroup { first: 0, count: 6, material: b },
            MaterialGroup { first: 6, count: 3, material: a },
        ];
        assert_eq!(mesh.groups, groups);
    }

    #[test]
    fn file_normals_keep_distinct_vn_apart_and_replace_bad_ones() {
        // Positions 1 and 3 appear with two normal indices of one direction: two vertices each.
        let obj = format!("{QUAD}vn 0 0 2\nvn 0 0 1\nvn 0 0 0\nf 1//1 2//1 3//1\nf 1//2 3//2 4//3\n");
        let loaded = load_fixture("vn", &[("a.obj", &obj)]).unwrap();
        let mesh = loaded.mesh;
        assert_eq!(mesh.normal_source, NormalSource::File);
        assert_eq!(mesh.positions.len(), 6);
        assert!(mesh.normals.iter().all(|&n| n == Vec3::Z));
        assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
        assert!(loaded.warnings[0].contains("non-finite normal (vn): 1;"), "{:?}", loaded.warnings);
    }

    #[test]
    fn partly_missing_normals_are_computed_for_all_with_a_warning() {
        let obj = format!("{QUAD}vn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n");
        let loaded = load_fixture("somevn", &[("a.obj", &obj)]).unwrap();
        assert_eq!(loaded.mesh.normal_source, NormalSource::Computed { crease_angle_degrees: 180.0 });
        assert_eq!(loaded.mesh.positions.len(), 4);
        assert!(loaded.warnings[0].contains("3 of 6 face corners"), "{:?}", loaded.warnings);
    }

    #[test]
    fn texture_coordinates_are_ignored_whatever_their_form() {
        let obj = format!("{QUAD}vt 0.5\nvt 0 1 0\nf 1/1 2/2 3/9\nf 1/x 3 4\n");
        let e = load_err("vt", &[("a.obj", &obj)]);
        assert_eq!((e.line, e.message.contains("texture index `x`")), (Some(8), true), "{e}");
        let obj = format!("{QUAD}vt 0.5\nvt 0 1 0\nf 1/1 2/2 3/9\nf 1/-1 3 4\n");
        let loaded = load_fixture("vt", &[("a.obj", &obj)]).unwrap();
        assert_eq!(loaded.mesh.triangle_count(), 2);
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    }

    #[test]
    fn polylines_are_dropped_with_a_warning() {
        let loaded = load_fixture("lines", &[("a.obj", &format!("{QUAD}l 1 2 3 4\nf 1 2 3\n"))]).unwrap();
        assert_eq!(loaded.mesh.triangle_count(), 1);
        assert!(loaded.warnings[0].contains("polyline) lines ignored: 1"), "{:?}", loaded.warnings);
    }

    #[test]
    fn tobj_still_panics_on_one_value_kd() {
        // If this fails, tobj no longer panics, and its MTL parser could replace `mtl.rs`'s.
        // The panic message this prints is expected.
        let result = panic::catch_unwind(|| tobj::load_mtl_buf(&mut "newmtl a\nKd 0.5\n".as_bytes()));
        assert!(result.is_err());
    }

    /// Two triangles folded 90° along the edge 1–3.
    const FOLD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 1 1 1\n";

    fn vertex_count(test: &str, faces: &str) -> usize {
        load_fixture(test, &[("a.obj", &format!("{FOLD}{faces}"))]).unwrap().mesh.positions.len()
    }

    #[test]
    fn smoothing_groups_split_computed_normals() {
        // The fixture's crease is 180°: without groups the fold is smooth.
        assert_eq!(vertex_count("s-none", "f 1 2 3\nf 1 3 4\n"), 4);
        assert_eq!(vertex_count("s-same", "s 1\nf 1 2 3\nf 1 3 4\n"), 4);
        assert_eq!(vertex_count("s-two", "s 1\nf 1 2 3\ns 2\nf 1 3 4\n"), 6);
        assert_eq!(vertex_count("s-off", "s off\nf 1 2 3\nf 1 3 4\n"), 6);
        assert_eq!(vertex_count("s-0", "s 0\nf 1 2 3\ns 1\nf 1 3 4\n"), 6);
        // Faces before the first `s` are in none, as in the spec.
        assert_eq!(vertex_count("s-late", "f 1 2 3\ns 1\nf 1 3 4\n"), 6);
        let e = load_err("s-bad", &[("a.obj", &format!("{FOLD}s x\nf 1 2 3\n"))]);
        assert_eq!((e.line, e.message.contains("smoothing group `x`")), (Some(5), true), "{e}");
    }

    #[test]
    fn weld_merges_equal_positions_before_computing_normals() {
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 4 5 6\n";
        let dir = std::env::temp_dir().join(format!("vkshade-obj-{}-weld", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.obj"), obj).unwrap();
        let load = |weld| {
            super::super::load(
                &dir.join("a.obj"),
                &super::super::LoadOptions { crease_angle_degrees: 60.0, weld },
            )
        };
        let (apart, welded) = (load(false).unwrap().mesh, load(true).unwrap().mesh);
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!((apart.positions.len(), welded.positions.len()), (6, 4));
        assert_eq!(welded.normal_source, NormalSource::Welded { crease_angle_degrees: 60.0 });
    }

    #[test]
    fn vertex_colours_are_read_and_follow_split_vertices() {
        let obj = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 1 1 1 0.5 0.5 0.5\nf 1 2 3\nf 1 3 4\n";
        let loaded = load_fixture("colours", &[("a.obj", obj)]).unwrap();
        let mesh = loaded.mesh;
        let colors = mesh.colors.as_ref().expect("colours");
        let of = |p: Vec3| colors[mesh.positions.iter().position(|&q| q == p).unwrap()];
        assert_eq!((of(Vec3::ZERO), of(Vec3::ONE)), (Vec3::X, Vec3::splat(0.5)));
        let obj = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0\nf 1 2 3\n";
        let e = load_err("colours-mixed", &[("a.obj", obj)]);
        assert_eq!((e.line, e.message.contains("no colour")), (Some(3), true), "{e}");
        let obj = "v 0 0 0 1 0 0\nv 1 0 0 0 -1 0\nv 1 1 0 1 1 1\nf 1 2 3\n";
        let e = load_err("colours-negative", &[("a.obj", obj)]);
        assert_eq!((e.line, e.message.contains("colour component")), (Some(2), true), "{e}");
        let plain = load_fixture("no-colours", &[("a.obj", &format!("{QUAD}f 1 2 3\n"))]).unwrap();
        assert!(plain.mesh.colors.is_none());
    }

    #[test]
    fn suzanne_quads_with_file_normals() {
        let loaded = load_obj(&mesh_file("suzanne.obj"), 30.0).unwrap();
        let mesh = loaded.mesh;
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        assert_eq!(mesh.normal_source, NormalSource::File);
        // 500 faces: 32 triangles and 468 quads.
        assert_eq!(mesh.triangle_count(), 32 + 2 * 468);
        assert_eq!(mesh.triangle_count(), 968);
        // Every `f` corner is `i//i`: one vertex per position.
        assert_eq!(mesh.positions.len(), 507);
        // `normalize` rounds to within an ulp or two of unit length.
        const UNIT_TOLERANCE: f32 = 1e-6;
        assert!(mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < UNIT_TOLERANCE));
    }

    #[test]
    fn stanford_bunny_loads_fast() {
        let start = Instant::now();
        let loaded = load_obj(&mesh_file("stanford-bunny.obj"), 30.0).unwrap();
        let elapsed = start.elapsed();
        println!("stanford-bunny.obj: {} triangles in {elapsed:.1?}", loaded.mesh.triangle_count());
        assert_eq!(loaded.mesh.triangle_count(), 69_451);
        assert_eq!(loaded.mesh.normal_source, NormalSource::Computed { crease_angle_degrees: 30.0 });
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    }

    #[test]
    fn every_test_mesh_loads() {
        for name in ["cow.obj", "fandisk.obj", "spot.obj", "teapot.obj"] {
            let loaded = load_obj(&mesh_file(name), 30.0).unwrap_or_else(|e| panic!("{e}"));
            assert!(loaded.mesh.triangle_count() > 0, "{name}");
        }
    }
}
