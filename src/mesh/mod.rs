//! Triangle meshes: positions, unit vertex normals, counter-clockwise triangles, and ranges
//! of triangles that share a material.
//!
//! Loaded from Wavefront OBJ + MTL (`obj`), PLY (`ply`) or STL (`stl`) by [`load`], or
//! built in ([`builtin`]); normals come from the file where it has them, otherwise they are
//! computed (`normals`), optionally after merging equal positions (`weld`).

mod assemble;
pub(crate) mod builtin;
#[cfg(test)]
mod fuzz;
mod mtl;
pub(crate) mod normals;
pub(crate) mod obj;
mod obj_fast;
pub(crate) mod ply;
pub(crate) mod stl;
pub(crate) mod weld;

pub use builtin::{BUILTIN_NAMES, builtin};
pub use normals::smooth_normals;

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::error::InputError;

use crate::shading::material::Material;

/// A triangle mesh in object space. Counter-clockwise triangles (seen from outside) are front.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Where it came from (file path or built-in name), for messages.
    pub name: String,
    /// Vertex positions, object space.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// The file's vertex colours, one per position, where it has them (OBJ `v x y z r g b`,
    /// PLY `red green blue`): RGB as written, in 0..=1 (PLY bytes divided by 255, alpha
    /// dropped), not decoded from sRGB — the same numbers as an MTL `Kd` or a scene's
    /// `diffuse`, which vkshade uses as linear coefficients. What they replace is the
    /// material's [`crate::shading::material::VertexColor`]: by default per-vertex `k_d` and `k_a`.
    pub colors: Option<Vec<Vec3>>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
    /// Consecutive ranges of `indices`, each drawn with one material. They cover `indices`.
    pub groups: Vec<MaterialGroup>,
    /// The mesh's own materials (from its MTL files); [`MaterialGroup::material`] indexes them.
    pub materials: Vec<Material>,
    /// Where the normals came from.
    pub normal_source: NormalSource,
}

/// A range of triangles drawn with one material.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MaterialGroup {
    /// First index (a multiple of 3) into [`Mesh::indices`].
    pub first: u32,
    /// Number of indices (a multiple of 3).
    pub count: u32,
    /// Index into [`Mesh::materials`]; `None` when the faces name no (known) material.
    pub material: Option<usize>,
}

/// Where a mesh's normals came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalSource {
    /// The file's `vn` lines.
    File,
    /// Computed: area-weighted face normals, split at edges sharper than the crease angle.
    Computed {
        /// The crease angle they were computed with, degrees.
        crease_angle_degrees: f32,
    },
    /// Computed as [`NormalSource::Computed`], after merging equal positions (`weld`): an STL,
    /// or a mesh loaded with [`LoadOptions::weld`].
    Welded {
        /// The crease angle they were computed with, degrees.
        crease_angle_degrees: f32,
    },
}

impl NormalSource {
    /// The options that load a mesh with these normals again at another crease angle.
    pub fn reload_options(self, crease_angle_degrees: f32) -> LoadOptions {
        LoadOptions { crease_angle_degrees, weld: matches!(self, NormalSource::Welded { .. }) }
    }
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The bounding sphere (centre of the bounding box, radius to the farthest vertex).
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        bounding_sphere(self.positions.iter().copied())
    }

    /// Checks the invariants every renderer relies on; the message says what is broken.
    pub fn check(&self) -> Result<(), MeshError> {
        let positions = self.positions.len();
        if self.indices.is_empty() {
            return Err(MeshError::NoTriangles);
        }
        if self.indices.len() % 3 != 0 {
            return Err(MeshError::PartialTriangle { indices: self.indices.len() });
        }
        if self.normals.len() != positions {
            return Err(MeshError::Normals { normals: self.normals.len(), positions });
        }
        if let Some(colors) = &self.colors {
            if colors.len() != positions {
                return Err(MeshError::Colors { colors: colors.len(), positions });
            }
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinitePosition { vertex: i + 1, position: self.positions[i] });
        }
        if let Some(&index) = self.indices.iter().find(|&&i| i as usize >= positions) {
            return Err(MeshError::IndexOutOfRange { index, vertices: positions });
        }
        let mut next = 0;
        for g in &self.groups {
            if g.first != next || g.count % 3 != 0 {
                return Err(MeshError::GroupsDoNotTile { at: next });
            }
            if g.material.is_some_and(|m| m >= self.materials.len()) {
                return Err(MeshError::MissingMaterial);
            }
            next += g.count;
        }
        if next as usize != self.indices.len() {
            return Err(MeshError::GroupsDoNotCover);
        }
        Ok(())
    }
}

/// A broken invariant of a [`Mesh`] ([`Mesh::check`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// No index at all.
    #[error("the mesh has no triangles")]
    NoTriangles,
    /// An index count that is not a multiple of 3.
    #[error("{indices} indices is not a whole number of triangles")]
    PartialTriangle {
        /// The number of indices.
        indices: usize,
    },
    /// Not one normal per position.
    #[error("{normals} normals for {positions} positions")]
    Normals {
        /// Normals there are.
        normals: usize,
        /// Positions there are.
        positions: usize,
    },
    /// Vertex colours, but not one per position.
    #[error("{colors} colours for {positions} positions")]
    Colors {
        /// Colours there are.
        colors: usize,
        /// Positions there are.
        positions: usize,
    },
    /// A position with an infinite or NaN coordinate.
    #[error("vertex {vertex} has a non-finite position {position}")]
    NonFinitePosition {
        /// The vertex, 1-based.
        vertex: usize,
        /// Its position.
        position: Vec3,
    },
    /// An index past the last vertex.
    #[error("index {index} is out of range ({vertices} vertices)")]
    IndexOutOfRange {
        /// The index.
        index: u32,
        /// The vertices there are.
        vertices: usize,
    },
    /// A material group that does not start where the one before ended, or holds part of a
    /// triangle.
    #[error("material groups do not tile the triangles at index {at}")]
    GroupsDoNotTile {
        /// The index where the next group should start.
        at: u32,
    },
    /// A material group whose material index is past the materials.
    #[error("a material group names a missing material")]
    MissingMaterial,
    /// Triangles after the last material group.
    #[error("material groups do not cover every triangle")]
    GroupsDoNotCover,
}

/// How a mesh file is turned into a [`Mesh`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadOptions {
    /// For computed normals: faces meeting at more than this share no normal.
    pub crease_angle_degrees: f32,
    /// Merge equal positions before computing normals (`weld`), so that a surface the file
    /// stores as separate patches (the teapot's seams) is smooth across them. STL is always
    /// welded. No effect where the file's normals are used.
    pub weld: bool,
}

impl LoadOptions {
    /// Normals computed at `crease_angle_degrees`, positions kept as the file has them.
    pub fn crease(crease_angle_degrees: f32) -> Self {
        LoadOptions { crease_angle_degrees, weld: false }
    }
}

/// A loaded mesh file, and what was wrong with it that did not stop it loading.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The mesh, indexed, with a normal per vertex and its material groups.
    pub mesh: Mesh,
    /// One line each: `file:line: message`.
    pub warnings: Vec<String>,
    /// The files read: the mesh file, and an OBJ's MTL files.
    pub files: Vec<PathBuf>,
}

/// The mesh file formats [`load`] reads, by extension (any case): `obj`, `ply`, `stl`.
pub const FILE_EXTENSIONS: [&str; 3] = ["obj", "ply", "stl"];

/// Whether `path` names a mesh file [`load`] reads (by its extension).
pub fn is_mesh_file(path: &Path) -> bool {
    format_of(path).is_some()
}

fn format_of(path: &Path) -> Option<&'static str> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    FILE_EXTENSIONS.into_iter().find(|&e| e == ext)
}

/// Loads the mesh file at `path`, its format chosen by the extension: `.ply`, `.stl`, and
/// anything else as OBJ.
///
/// ```
/// use vkshade::mesh::{self, LoadOptions};
///
/// # fn main() -> Result<(), vkshade::InputError> {
/// let loaded = mesh::load("tests/data/meshes/suzanne.obj".as_ref(), &LoadOptions::crease(30.0))?;
/// let mesh = &loaded.mesh;
/// assert_eq!(mesh.indices.len() % 3, 0);
/// assert_eq!(mesh.positions.len(), mesh.normals.len());
/// println!("{}: {} triangles, normals {:?}", mesh.name, mesh.indices.len() / 3, mesh.normal_source);
/// # Ok(())
/// # }
/// ```
pub fn load(path: &Path, options: &LoadOptions) -> Result<Loaded, InputError> {
    let loaded = match format_of(path) {
        Some("ply") => ply::load_ply(path, options),
        Some("stl") => stl::load_stl(path, options),
        _ => obj::load(path, options),
    };
    if loaded.as_ref().is_ok_and(|l| l.mesh.indices.len() >= RETURN_FREED_FROM) {
        return_freed_memory();
    }
    loaded
}

/// Indices (3 per triangle) from which a load gives the memory its parser freed back to the
/// system ([`return_freed_memory`]).
const RETURN_FREED_FROM: usize = 1 << 20;

/// Gives the heap's free pages back to the system. A large parse (tobj's vectors, the
/// loaders' own) leaves tens to hundreds of MB free but resident in glibc's heap, which the
/// driver's large allocations (lavapipe's device memory, mapped afresh) cannot reuse: on a
/// 1 M-triangle OBJ drawn faceted that was about 47 MB of the peak (345 to 298 MB). The one
/// foreign call of the crate outside Vulkan and the float model's intrinsics.
#[allow(unsafe_code)]
fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        unsafe extern "C" {
            /// glibc's `int malloc_trim(size_t pad)`.
            fn malloc_trim(pad: usize) -> std::ffi::c_int;
        }
        // SAFETY: malloc_trim only releases free memory; any thread may call it at any time.
        unsafe { malloc_trim(0) };
    }
}

/// The whole file, or an error naming it.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, InputError> {
    crate::input::read(path, crate::input::Limit::Mesh).map_err(|e| InputError::cannot_read(path, &e))
}

/// [`read_file`] for a text format (OBJ, PLY's header): UTF-16 or UTF-32 text is an error
/// naming its encoding ([`crate::input::check_utf8`]), not a file of nothing.
pub(crate) fn read_text_file(path: &Path) -> Result<Vec<u8>, InputError> {
    let bytes = read_file(path)?;
    crate::input::check_utf8(&bytes).map_err(|e| InputError::cannot_read(path, &e))?;
    Ok(bytes)
}

/// `bytes` as text, any invalid UTF-8 replaced by U+FFFD. Valid text (the usual case) is
/// borrowed after one check, which runs word by word over ASCII: `String::from_utf8_lossy`
/// alone walks valid text several times slower (3 ms of the bunny's 2.4 MB OBJ).
pub(crate) fn text(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    match std::str::from_utf8(bytes) {
        Ok(text) => std::borrow::Cow::Borrowed(text),
        Err(_) => String::from_utf8_lossy(bytes),
    }
}

/// Bounding sphere of a point set: the box centre and the distance to the farthest point.
pub fn bounding_sphere(points: impl Iterator<Item = Vec3> + Clone) -> (Vec3, f32) {
    let (min, max) =
        points.clone().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(p), hi.max(p)));
    if !min.is_finite() {
        return (Vec3::ZERO, 0.0);
    }
    let center = 0.5 * (min + max);
    let radius = points.map(|p| p.distance(center)).fold(0.0, f32::max);
    (center, radius)
}
