//! The OBJ happy path: tobj parses the file once, through [`Filter`], a line reader that hides
//! from tobj what vkshade reads itself (and what would make tobj split or reject the file)
//! and notes it on the way: `o`, `g`, `usemtl` (tobj would number the vertices afresh in every
//! group, cutting computed normals at group borders), `s`, `mtllib` (loaded by [`super::mtl`],
//! so tobj never parses MTL), `vt` and `l`. The filter looks at each line's first word only.
//!
//! tobj runs with `single_index` (one vertex per distinct position/normal pair, which is what
//! vkshade keeps) and without triangulation (vkshade fans the polygons from `face_arities`, as
//! tobj would). Whatever tobj's output cannot settle — an error, a face tobj dropped, some
//! corners with a `vn` and some without, a `vn` index where the file has no `vn`, inconsistent
//! vertex colours, a non-finite position — returns `None`, and the caller runs the scan
//! ([`super::obj`]) that names the line, or computes the warnings.

use std::collections::HashMap;
use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::assemble::{self, FileMesh};
use super::mtl::load_library;
use super::normals::NO_SMOOTHING_GROUP;
use super::{LoadOptions, Loaded, MaterialGroup};
use crate::error::InputError;
use crate::shading::material::Material;

/// Loads an OBJ from its text on the happy path; `Ok(None)` where the scan must decide.
pub(super) fn load(path: &Path, text: &str, options: &LoadOptions) -> Result<Option<Loaded>, InputError> {
    let Some((models, notes)) = tobj_parse(text) else { return Ok(None) };
    let mesh = &models[0].mesh;
    let arities: Vec<u32> = if mesh.face_arities.is_empty() {
        vec![3; mesh.indices.len() / 3]
    } else {
        mesh.face_arities.clone()
    };
    if arities.is_empty() || arities.len() != notes.faces || arities.iter().any(|&n| n < 3) {
        return Ok(None); // No faces, or one of 1 or 2 corners, which tobj drops.
    }
    let Some(VertexArrays { positions, normals, colors }) = vertex_arrays(mesh, &notes, text) else {
        return Ok(None);
    };
    let (triangles, face_of_triangle) = fan(&mesh.indices, &arities);
    // tobj's copy is read out: free it before the normals are computed (peak memory).
    drop(models);
    let smoothing = notes.has_smoothing.then(|| {
        let per_face = runs(&notes.smoothing, notes.faces, NO_SMOOTHING_GROUP);
        face_of_triangle.iter().map(|&f| per_face[f as usize]).collect::<Vec<u32>>()
    });
    let mut warnings = Vec::new();
    if notes.polylines > 0 {
        warnings.push(assemble::warning(
            path,
            None,
            format!("`l` (polyline) lines ignored: {}", notes.polylines),
        ));
    }
    let mut files = vec![path.to_path_buf()];
    let (materials, material_of_face) = materials(path, &notes, &mut warnings, &mut files)?;
    let file = FileMesh {
        positions: &positions,
        normals: normals.as_deref(),
        normal_name: "vn",
        colors: colors.as_deref(),
        triangles: &triangles,
        smoothing: smoothing.as_deref(),
    };
    let vertices = assemble::vertices(path, file, options, &mut warnings);
    let groups = groups(&face_of_triangle, &material_of_face);
    let mesh = assemble::mesh(path, vertices, groups, materials.iter().map(Material::from_mtl).collect())?;
    Ok(Some(Loaded { mesh, warnings, files }))
}

/// tobj's parse of `text` through the [`Filter`], with what the filter noted: `None` where
/// tobj fails (or panics), the filter saw a problem, or the file is not one model.
fn tobj_parse(text: &str) -> Option<(Vec<tobj::Model>, Notes)> {
    let mut filter = Filter::new(text);
    // tobj's `merging` and `reordering` features (off here) add fields, hence the update.
    #[allow(clippy::needless_update)]
    let tobj_options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    // `mtllib` lines never reach tobj, so it never calls the loader.
    let no_materials = |_: &Path| Err(tobj::LoadError::MaterialParseError);
    // In release builds tobj's index arithmetic wraps and its bounds checks reject the result;
    // with overflow checks (debug builds) a `vn` index of 0 panics inside tobj. Caught here so
    // that the scan names the line; the panic hook is left alone, so a debug build prints it.
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut filter, &tobj_options, no_materials)
    }));
    let Ok(Ok((models, _))) = parsed else { return None };
    let notes = filter.notes;
    (!notes.problem && models.len() == 1).then_some((models, notes))
}

/// The per-vertex arrays of tobj's mesh.
struct VertexArrays {
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    colors: Option<Vec<Vec3>>,
}

/// The per-vertex arrays of `mesh`, where the fast path can take them as they are: finite
/// positions, one normal per vertex from `vn` lines, non-negative colours on every `v` line.
fn vertex_arrays(mesh: &tobj::Mesh, notes: &Notes, text: &str) -> Option<VertexArrays> {
    let vertex_count = mesh.positions.len() / 3;
    let at = |flat: &[f32], i: usize| Vec3::from_slice(&flat[3 * i..3 * i + 3]);
    let positions: Vec<Vec3> = (0..vertex_count).map(|i| at(&mesh.positions, i)).collect();
    if positions.iter().any(|p| !p.is_finite()) {
        return None;
    }
    let normals: Option<Vec<Vec3>> = match mesh.normals.len() / 3 {
        0 => None,
        // Without `vn` lines the filter adds one, which only a bad face index can reach.
        n if n == vertex_count && notes.normals > 0 => Some((0..n).map(|i| at(&mesh.normals, i)).collect()),
        _ => return None,
    };
    let colors: Option<Vec<Vec3>> = match mesh.vertex_color.len() / 3 {
        0 => None,
        n if n == vertex_count && colours_on_every_vertex_line(text) => {
            Some((0..n).map(|i| at(&mesh.vertex_color, i)).collect())
        }
        _ => return None,
    };
    if colors.as_ref().is_some_and(|c| c.iter().any(|c| !c.is_finite() || c.min_element() < 0.0)) {
        return None;
    }
    Some(VertexArrays { positions, normals, colors })
}

/// Polygons fanned from their first corner (as tobj's `triangulate` does), and the face of
/// each triangle.
fn fan(indices: &[u32], arities: &[u32]) -> (Vec<[u32; 3]>, Vec<u32>) {
    let count = arities.iter().map(|&n| n as usize - 2).sum();
    let mut triangles = Vec::with_capacity(count);
    let mut faces = Vec::with_capacity(count);
    let mut first = 0;
    for (f, &n) in arities.iter().enumerate() {
        let corners = &indices[first..first + n as usize];
        for k in 1..corners.len() - 1 {
            triangles.push([corners[0], corners[k], corners[k + 1]]);
            faces.push(f as u32);
        }
        first += n as usize;
    }
    (triangles, faces)
}

/// A value per face from runs `(first face, value)`, `default` before the first.
fn runs(changes: &[(usize, u32)], faces: usize, default: u32) -> Vec<u32> {
    let mut out = vec![default; faces];
    for (k, &(first, value)) in changes.iter().enumerate() {
        let end = changes.get(k + 1).map_or(faces, |&(next, _)| next);
        out[first..end].fill(value);
    }
    out
}

/// The `mtllib` materials, and each face's index into them (`None`: no or an unknown material;
/// a warning names each unknown one once).
fn materials(
    path: &Path,
    notes: &Notes,
    warnings: &mut Vec<String>,
    files: &mut Vec<PathBuf>,
) -> Result<(Vec<tobj::Material>, Vec<Option<usize>>), InputError> {
    let mut materials = Vec::new();
    let mut by_name: HashMap<String, usize> = HashMap::new();
    for (name, line) in &notes.mtllib {
        let library = load_library(path, Some(*line), name)?;
        warnings.extend(library.warnings);
        files.extend(library.files);
        by_name.extend(library.names.into_iter().map(|(n, i)| (n, i + materials.len())));
        materials.extend(library.materials);
    }
    let mut warned = std::collections::HashSet::new();
    let mut per_name = Vec::with_capacity(notes.usemtl.len());
    for (face, name, line) in &notes.usemtl {
        let material = by_name.get(name).copied();
        if material.is_none() && warned.insert(name.as_str()) {
            warnings.push(assemble::warning(path, Some(*line), super::obj::unknown_material(name)));
        }
        per_name.push((*face, material.map_or(u32::MAX, |m| m as u32)));
    }
    let per_face = runs(&per_name, notes.faces, u32::MAX);
    Ok((materials, per_face.into_iter().map(|m| (m != u32::MAX).then_some(m as usize)).collect()))
}

/// Runs of consecutive triangles with one material.
fn groups(face_of_triangle: &[u32], material_of_face: &[Option<usize>]) -> Vec<MaterialGroup> {
    let mut groups: Vec<MaterialGroup> = Vec::new();
    for (t, &f) in face_of_triangle.iter().enumerate() {
        let material = material_of_face[f as usize];
        match groups.last_mut() {
            Some(last) if last.material == material => last.count += 3,
            _ => groups.push(MaterialGroup { first: 3 * t as u32, count: 3, material }),
        }
    }
    groups
}

/// Whether every `v` line has a colour (`v x y z r g b` of numbers): run only for a file
/// where tobj found colours, since tobj misplaces them where only some lines have them.
fn colours_on_every_vertex_line(text: &str) -> bool {
    text.lines().filter(|l| first_word(l) == "v").all(|l| {
        let values: Vec<&str> = l.split_whitespace().skip(1).collect();
        values.len() == 6 && values.iter().all(|v| v.parse::<f32>().is_ok())
    })
}

fn first_word(line: &str) -> &str {
    line.split_whitespace().next().unwrap_or("")
}

/// What the filter noted of the lines it hid.
#[derive(Debug, Default)]
struct Notes {
    /// `f` lines passed to tobj.
    faces: usize,
    /// `vn` lines passed to tobj.
    normals: usize,
    /// (first face, group) at each `s`.
    smoothing: Vec<(usize, u32)>,
    has_smoothing: bool,
    /// (first face, name, line) at each `usemtl`.
    usemtl: Vec<(usize, String, usize)>,
    /// (argument, line) of each `mtllib`.
    mtllib: Vec<(String, usize)>,
    polylines: usize,
    /// A hidden line the scan must report (an `s` or `usemtl` without a valid argument).
    problem: bool,
}

/// The OBJ text as tobj reads it: line by line, with the lines vkshade reads itself emptied
/// (so tobj's line count stays the file's), face corners' texture indices dropped (`1/2/3` is
/// `1//3`: tobj's `single_index` would split a position at every UV seam), and, for a file
/// with no `vn`, one `vn` appended, which only a face's bad normal index can reach (tobj
/// ignores such indices otherwise).
struct Filter<'a> {
    rest: &'a str,
    /// The current line as tobj is given it (less what it consumed), unless it was rewritten
    /// into `rewritten`, of which `rewritten_at..` is left.
    current: &'a [u8],
    rewritten: Vec<u8>,
    rewritten_at: usize,
    line: usize,
    appended: bool,
    notes: Notes,
}

impl<'a> Filter<'a> {
    fn new(text: &'a str) -> Self {
        Filter {
            rest: text,
            current: &[],
            rewritten: Vec::new(),
            rewritten_at: 0,
            line: 0,
            appended: false,
            notes: Notes::default(),
        }
    }

    /// `line`, an `f` line with texture indices, without them into `rewritten`; a texture
    /// index that is not a number is a problem for the scan to name.
    fn drop_texture_indices(&mut self, line: &str) {
        self.rewritten.clear();
        self.rewritten_at = 0;
        self.rewritten.push(b'f');
        for corner in line.split_whitespace().skip(1) {
            self.rewritten.push(b' ');
            let mut parts = corner.splitn(3, '/');
            let (v, vt, vn) = (parts.next().unwrap_or(""), parts.next(), parts.next());
            if vt.is_some_and(|vt| !vt.is_empty() && vt.parse::<i64>().is_err()) {
                self.notes.problem = true;
            }
            self.rewritten.extend_from_slice(v.as_bytes());
            if let Some(vn) = vn {
                self.rewritten.extend_from_slice(b"//");
                self.rewritten.extend_from_slice(vn.as_bytes());
            }
        }
        self.rewritten.push(b'\n');
    }

    /// Moves to the next line; what tobj gets of it (empty: see `rewritten`).
    fn advance(&mut self) -> &'a [u8] {
        let (line, rest) = match self.rest.find('\n') {
            Some(end) => (&self.rest[..end + 1], &self.rest[end + 1..]),
            None => (self.rest, ""),
        };
        self.rest = rest;
        if line.is_empty() {
            if self.notes.normals == 0 && !self.appended {
                self.appended = true;
                return b"\nvn 0 0 1\n";
            }
            return b"";
        }
        self.line += 1;
        let word = first_word(line);
        let argument = || line.split_once(' ').map_or("", |(_, rest)| rest.trim());
        let n = &mut self.notes;
        match word {
            "f" => {
                n.faces += 1;
                // `v/vt`, `v/vt/vn`; not `v//vn`.
                let bytes = line.as_bytes();
                let has_texture = bytes
                    .windows(3)
                    .any(|w| w[1] == b'/' && w[0] != b'/' && w[2] != b'/' && !w[2].is_ascii_whitespace());
                if has_texture {
                    self.drop_texture_indices(line);
                    return b"";
                }
            }
            "vn" => n.normals += 1,
            "o" | "g" | "vt" => return b"\n",
            "l" => {
                n.polylines += 1;
                return b"\n";
            }
            "s" => {
                n.has_smoothing = true;
                let group = match line.split_whitespace().nth(1) {
                    Some("off") => Some(NO_SMOOTHING_GROUP),
                    Some(g) => g.parse().ok(),
                    None => None,
                };
                match group {
                    Some(g) => n.smoothing.push((n.faces, g)),
                    None => n.problem = true,
                }
                return b"\n";
            }
            "usemtl" => {
                match argument() {
                    "" => n.problem = true,
                    name => n.usemtl.push((n.faces, name.to_string(), self.line)),
                }
                return b"\n";
            }
            "mtllib" => {
                n.mtllib.push((argument().to_string(), self.line));
                return b"\n";
            }
            _ => {}
        }
        line.as_bytes()
    }
}

impl Read for Filter<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let available = self.fill_buf()?;
        let n = available.len().min(out.len());
        out[..n].copy_from_slice(&available[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Filter<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        if self.current.is_empty() && self.rewritten_at == self.rewritten.len() {
            self.current = self.advance();
        }
        if self.current.is_empty() {
            return Ok(&self.rewritten[self.rewritten_at..]);
        }
        Ok(self.current)
    }

    fn consume(&mut self, amount: usize) {
        if self.current.is_empty() {
            self.rewritten_at += amount;
        } else {
            self.current = &self.current[amount..];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filtered(text: &str) -> (String, Notes) {
        let mut filter = Filter::new(text);
        let mut out = String::new();
        filter.read_to_string(&mut out).unwrap();
        (out, filter.notes)
    }

    #[test]
    fn the_filter_hides_what_vkshade_reads_and_keeps_line_numbers() {
        let text = "mtllib a.mtl\no x\nv 0 0 0\nvt 0 0\ns 1\nusemtl m\nf 1 1 1\ns off\nl 1 1\nf 1 1 1";
        let (out, notes) = filtered(text);
        assert_eq!(out, "\n\nv 0 0 0\n\n\n\nf 1 1 1\n\n\nf 1 1 1\nvn 0 0 1\n");
        assert_eq!(notes.faces, 2);
        assert_eq!(notes.smoothing, [(0, 1), (1, NO_SMOOTHING_GROUP)]);
        assert_eq!(notes.usemtl, [(0, "m".to_string(), 6)]);
        assert_eq!(notes.mtllib, [("a.mtl".to_string(), 1)]);
        assert_eq!(notes.polylines, 1);
        let (out, _) = filtered("vn 0 0 1\n");
        assert_eq!(out, "vn 0 0 1\n", "no normal is added to a file with normals");
        let (out, notes) = filtered("vn 0 0 1\nf 1/2/3 4/5 6//7 8\nf 1//2 3//4 5//6\nf 1/x 2 3");
        assert_eq!(out, "vn 0 0 1\nf 1//3 4 6//7 8\nf 1//2 3//4 5//6\nf 1 2 3\n");
        assert!(notes.problem, "`1/x` is for the scan to name");
    }

    #[test]
    fn runs_cover_every_face() {
        assert_eq!(runs(&[(1, 5), (3, 0)], 5, 9), [9, 5, 5, 0, 0]);
        assert_eq!(runs(&[], 2, 9), [9, 9]);
    }
}

/// Where an OBJ load's time goes: `VKSHADE_PROFILE_OBJ=FILE cargo test --release --lib
/// obj_fast::profile -- --ignored --nocapture`.
#[cfg(test)]
mod profile {
    use super::*;
    use std::time::Instant;

    #[test]
    #[ignore = "a measurement, not a test"]
    fn profile() {
        let Ok(file) = std::env::var("VKSHADE_PROFILE_OBJ") else { return };
        let bytes = std::fs::read(&file).unwrap();
        let mb = bytes.len() as f64 / 1e6;
        let t = Instant::now();
        let text = std::str::from_utf8(&bytes).unwrap();
        let utf8 = t.elapsed();
        let t = Instant::now();
        let mut filter = Filter::new(text);
        let mut sink = Vec::with_capacity(bytes.len());
        std::io::copy(&mut filter, &mut sink).unwrap();
        let filtered = t.elapsed();
        #[allow(clippy::needless_update)]
        let options = tobj::LoadOptions {
            single_index: true,
            ignore_points: true,
            ignore_lines: true,
            ..Default::default()
        };
        let t = Instant::now();
        let _ = tobj::load_obj_buf(&mut Filter::new(text), &options, |_| {
            Err(tobj::LoadError::MaterialParseError)
        });
        let tobj_single = t.elapsed();
        let t = Instant::now();
        let mut lines = 0usize;
        for line in std::io::BufRead::lines(&mut Filter::new(text)) {
            lines += line.unwrap().len();
        }
        let lines_only = t.elapsed();
        let t = Instant::now();
        let loaded = load(Path::new(&file), text, &LoadOptions::crease(60.0)).unwrap().unwrap();
        let whole = t.elapsed();
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        println!("{file}: {mb:.1} MB, {} triangles, {lines} bytes in lines", loaded.mesh.triangle_count());
        println!("  utf-8 check {:.0} ms, filter alone {:.0} ms", ms(utf8), ms(filtered));
        println!("  tobj's read_line loop alone (String per line) {:.0} ms", ms(lines_only));
        println!(
            "  tobj load_obj_buf through the filter {:.0} ms ({:.0} MB/s)",
            ms(tobj_single),
            mb / tobj_single.as_secs_f64()
        );
        println!(
            "  whole fast path (tobj + fan + normals + mesh) {:.0} ms ({:.0} MB/s)",
            ms(whole),
            mb / whole.as_secs_f64()
        );
    }
}
