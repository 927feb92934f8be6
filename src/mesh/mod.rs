//! Triangle meshes: positions, unit vertex normals, counter-clockwise triangles, and ranges
//! of triangles that share a material.
//!
//! Loaded from Wavefront OBJ + MTL ([`obj`]) or built in ([`builtin`]); normals come from the
//! file where it has them, otherwise they are computed ([`normals`]).

pub mod builtin;
mod mtl;
pub mod normals;
pub mod obj;

use glam::Vec3;

use crate::material::Material;

/// A triangle mesh in object space. Counter-clockwise triangles (seen from outside) are front.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Where it came from (file path or built-in name), for messages.
    pub name: String,
    /// Vertex positions, object space.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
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
    Computed { crease_angle_degrees: f32 },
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
    pub fn check(&self) -> Result<(), String> {
        if self.indices.is_empty() {
            return Err("the mesh has no triangles".into());
        }
        if self.indices.len() % 3 != 0 {
            return Err(format!("{} indices is not a whole number of triangles", self.indices.len()));
        }
        if self.normals.len() != self.positions.len() {
            return Err(format!("{} normals for {} positions", self.normals.len(), self.positions.len()));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {} has a non-finite position {}", i + 1, self.positions[i]));
        }
        if let Some(&i) = self.indices.iter().find(|&&i| i as usize >= self.positions.len()) {
            return Err(format!("index {i} is out of range ({} vertices)", self.positions.len()));
        }
        let mut next = 0;
        for g in &self.groups {
            if g.first != next || g.count % 3 != 0 {
                return Err(format!("material groups do not tile the triangles at index {next}"));
            }
            if g.material.is_some_and(|m| m >= self.materials.len()) {
                return Err("a material group names a missing material".into());
            }
            next += g.count;
        }
        if next as usize != self.indices.len() {
            return Err("material groups do not cover every triangle".into());
        }
        Ok(())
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
