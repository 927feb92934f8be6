//! From what a file holds — vertices (position, maybe a normal and a colour) and triangles
//! indexing them — to a [`Mesh`]'s vertices: the file's normals where it has them, otherwise
//! computed ([`super::normals`]), with the colours following every vertex that is split.
//! Shared by the OBJ, PLY and STL loaders, so each format only parses.

use std::path::Path;

use glam::Vec3;

use super::normals::{self, CornersByPosition, Vertices};
use super::weld::{bits, weld};
use super::{LoadOptions, MaterialGroup, Mesh, NormalSource};
use crate::error::InputError;

/// A file's vertices and triangles, as parsed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FileMesh<'a> {
    pub positions: &'a [Vec3],
    /// One per position, where the file gives them all.
    pub normals: Option<&'a [Vec3]>,
    /// What the file calls them, for messages (`vn`).
    pub normal_name: &'static str,
    /// One per position, where the file gives them.
    pub colors: Option<&'a [Vec3]>,
    /// Three position indices each, counter-clockwise; checked to be in range.
    pub triangles: &'a [[u32; 3]],
    /// One smoothing group per triangle ([`normals::NO_SMOOTHING_GROUP`]: faceted), where the
    /// file has them.
    pub smoothing: Option<&'a [u32]>,
}

/// The mesh's vertices and, per vertex, its colour; `warnings` gets a line when some file
/// normals are unusable.
pub(crate) fn vertices(
    path: &Path,
    file: FileMesh,
    options: &LoadOptions,
    warnings: &mut Vec<String>,
) -> (Vertices, Option<Vec<Vec3>>, NormalSource) {
    let (vertices, source) = match file.normals {
        Some(file_normals) => (file_vertices(path, file, file_normals, warnings), NormalSource::File),
        None => {
            let crease_angle_degrees = options.crease_angle_degrees;
            let source = if options.weld {
                NormalSource::Welded { crease_angle_degrees }
            } else {
                NormalSource::Computed { crease_angle_degrees }
            };
            (computed_vertices(file, options), source)
        }
    };
    let colors = file.colors.map(|colors| {
        let mut out = vec![Vec3::ZERO; vertices.positions.len()];
        for (&v, &p) in vertices.indices.iter().zip(file.triangles.as_flattened()) {
            out[v as usize] = colors[p as usize];
        }
        out
    });
    (vertices, colors, source)
}

/// Normals computed from the triangles, after merging equal positions if asked.
fn computed_vertices(file: FileMesh, options: &LoadOptions) -> Vertices {
    let crease = options.crease_angle_degrees;
    if !options.weld {
        return normals::smooth_normals_in_groups(
            file.positions,
            file.triangles,
            crease,
            file.smoothing,
            |_| (),
        );
    }
    let welded = weld(file.positions);
    let triangles = welded.triangles(file.triangles);
    let corner_sources = file.triangles.as_flattened();
    // Merged positions keep different colours apart (colours are finite: checked on load).
    let colour = |c: usize| file.colors.map(|colors| bits(colors[corner_sources[c] as usize]));
    normals::smooth_normals_in_groups(&welded.positions, &triangles, crease, file.smoothing, colour)
}

/// One vertex per file vertex, with its normal normalised; a zero or non-finite normal takes
/// the face's normal at each of its corners (a warning says how many).
fn file_vertices(path: &Path, file: FileMesh, file_normals: &[Vec3], warnings: &mut Vec<String>) -> Vertices {
    let corners = file.triangles.iter().map(|&t| (t, t));
    let (corner_normals, bad) = normals::file_corner_normals(file.positions, file_normals, corners);
    warnings.extend(normals::bad_normals_warning(path, file.normal_name, bad));
    let by_position = CornersByPosition::new(file.positions.len(), file.triangles);
    normals::weld(file.positions, file.triangles, &by_position, &corner_normals, |_| ())
}

/// The [`Mesh`] of `vertices`, checked.
pub(crate) fn mesh(
    path: &Path,
    (vertices, colors, normal_source): (Vertices, Option<Vec<Vec3>>, NormalSource),
    groups: Vec<MaterialGroup>,
    materials: Vec<crate::shading::material::Material>,
) -> Result<Mesh, InputError> {
    let mesh = Mesh {
        name: path.display().to_string(),
        positions: vertices.positions,
        normals: vertices.normals,
        colors,
        indices: vertices.indices,
        groups,
        materials,
        normal_source,
    };
    mesh.check().map_err(|e| InputError::new(e.to_string()).in_file(path))?;
    Ok(mesh)
}

/// One material group of every triangle, with no material.
pub(crate) fn one_group(triangles: usize) -> Vec<MaterialGroup> {
    vec![MaterialGroup { first: 0, count: 3 * triangles as u32, material: None }]
}

/// A warning, formatted like an [`InputError`].
pub(crate) fn warning(file: &Path, line: Option<usize>, message: String) -> String {
    let e = InputError::new(message).in_file(file);
    match line {
        Some(line) => e.at(line, None).to_string(),
        None => e.to_string(),
    }
}
