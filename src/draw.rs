//! What gets drawn: the vertex and index data of every mesh a scene places, and one draw per
//! (object, material group). Both renderers — the Vulkan one and the CPU reference — draw
//! exactly this, so they see identical bytes.
//!
//! The geometry lives as long as the scene's meshes ([`Geometries`]: one entry per distinct
//! mesh and winding); the draws are per view ([`draws`]), because an object's transform and
//! material are values a view may change without touching a mesh.
//!
//! Vertex colours travel in a vertex binding of their own, uploaded for every mesh of a scene
//! in which any mesh has colours (white for the others, never read: their draws'
//! [`VertexColorUse`] is `None`). What a draw's colours replace depends on its material, a
//! per-view value, so it is a push constant ([`ObjectPush::vertex_color`]), and the material
//! row of a draw whose colours replace `k_d` and `k_a` is its material's with `k_d = k_a = 1`
//! ([`material_row`]).

use std::sync::Arc;

use glam::Vec3;

use crate::gpu_types::{FacetedVertex, ObjectPush, SmoothVertex, VertexColor};
use crate::material::{Material, VertexColor as MaterialVertexColor};
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::shading::{Interpolation, VertexColorUse};

/// The colour of a vertex of a mesh without colours, in a scene where some mesh has them.
pub const WHITE: VertexColor = [1.0; 3];

/// The vertex data of one mesh, as uploaded.
#[derive(Debug, Clone)]
pub struct Geometry {
    /// Indexed vertices for the Gouraud and Phong pipelines.
    pub vertices: Vec<SmoothVertex>,
    /// Three per triangle. Re-wound (second and third swapped) for mirroring transforms.
    pub indices: Vec<u32>,
    /// One vertex per index, for the faceted pipeline: `faceted[i]` is `indices[i]`'s vertex
    /// with its triangle's centroid and face normal. Empty unless drawing faceted.
    pub faceted: Vec<FacetedVertex>,
    /// One per vertex: the mesh's colours ([`WHITE`] if it has none). Empty unless some mesh
    /// of the scene has colours ([`Geometries::have_colors`]).
    pub colors: Vec<VertexColor>,
    /// One per faceted vertex: the mean of its triangle's three vertex colours, the colour at
    /// the centroid, where faceted lights the triangle. Empty unless drawing faceted and
    /// [`Self::colors`] is not empty.
    pub faceted_colors: Vec<VertexColor>,
}

/// One draw call: a range of a geometry's indices (or faceted vertices) with push constants.
#[derive(Debug, Clone, Copy)]
pub struct Draw {
    pub geometry: usize,
    /// First index (= first faceted vertex) and count; multiples of 3.
    pub first: u32,
    pub count: u32,
    pub push: ObjectPush,
}

/// The distinct (mesh, mirrored) pairs of a scene's objects, in first-use order: what a
/// [`Geometry`] is made for. Holds the meshes, so that their identity (the `Arc`'s address)
/// cannot be reused by another mesh while these exist.
#[derive(Debug, Clone, Default)]
pub struct Geometries {
    keys: Vec<(Arc<Mesh>, bool)>,
}

impl Geometries {
    /// The geometries `scene`'s objects need.
    pub fn of(scene: &Scene) -> Geometries {
        let mut g = Geometries::default();
        for object in &scene.objects {
            let mirrored = object.transform.mirrors();
            if g.index(&object.mesh, mirrored).is_none() {
                g.keys.push((object.mesh.clone(), mirrored));
            }
        }
        g
    }

    /// The index of `mesh` drawn `mirrored`, if it is one of these.
    pub fn index(&self, mesh: &Arc<Mesh>, mirrored: bool) -> Option<usize> {
        self.keys.iter().position(|(m, r)| Arc::ptr_eq(m, mesh) && *r == mirrored)
    }

    /// Whether every object of `scene` has its geometry here.
    pub fn covers(&self, scene: &Scene) -> bool {
        scene.objects.iter().all(|o| self.index(&o.mesh, o.transform.mirrors()).is_some())
    }

    /// Whether any of the meshes has vertex colours (then every geometry carries colours).
    pub fn have_colors(&self) -> bool {
        self.keys.iter().any(|(mesh, _)| mesh.colors.is_some())
    }

    /// The vertex data of each, in order; faceted vertices only if `faceted`.
    pub fn build(&self, faceted: bool) -> Vec<Geometry> {
        let colors = self.have_colors();
        self.keys.iter().map(|(mesh, mirrored)| Geometry::new(mesh, *mirrored, faceted, colors)).collect()
    }
}

/// What the vertex colours of `mesh` replace where `material` draws it.
pub fn vertex_color_use(material: &Material, mesh: &Mesh) -> VertexColorUse {
    if mesh.colors.is_none() {
        return VertexColorUse::None;
    }
    match material.vertex_color {
        MaterialVertexColor::Diffuse => VertexColorUse::Diffuse,
        MaterialVertexColor::Emissive => VertexColorUse::Emissive,
        MaterialVertexColor::Ignore => VertexColorUse::None,
    }
}

/// The [`VertexColorUse`] of every (object, material group) of `scene`, in scene order.
pub fn vertex_color_uses(scene: &Scene) -> impl Iterator<Item = VertexColorUse> + '_ {
    scene.objects.iter().flat_map(move |object| {
        object.materials.iter().map(move |&m| vertex_color_use(&scene.materials[m], &object.mesh))
    })
}

/// Whether the materials need the rows with `k_d = k_a = 1` (some draw's colours replace them):
/// they follow the scene's materials, in the same order.
pub fn has_vertex_diffuse_rows(scene: &Scene) -> bool {
    vertex_color_uses(scene).any(|u| u == VertexColorUse::Diffuse)
}

/// The row of `materials[]` a draw of `scene`'s material `material` is shaded with: the
/// material's own, or, where the vertex colours replace `k_d` and `k_a`, its row with
/// `k_d = k_a = 1` (after the scene's materials).
pub fn material_row(scene: &Scene, material: usize, vertex_color: VertexColorUse) -> usize {
    match vertex_color {
        VertexColorUse::Diffuse => scene.materials.len() + material,
        VertexColorUse::None | VertexColorUse::Emissive => material,
    }
}

/// The draws of `scene`: one per non-empty (object, material group), in scene order, indexing
/// `geometries`. Panics if an object's mesh is not among them (see [`Geometries::covers`]).
pub fn draws(scene: &Scene, geometries: &Geometries) -> Vec<Draw> {
    let mut draws = Vec::new();
    for (index, object) in scene.objects.iter().enumerate() {
        let geometry = geometries
            .index(&object.mesh, object.transform.mirrors())
            .expect("the scene's meshes are the ones its geometry was made for");
        let model = object.transform.matrix();
        let normal_matrix = object.transform.normal_matrix();
        for (group, &material) in object.mesh.groups.iter().zip(&object.materials) {
            if group.count == 0 {
                continue; // nothing to draw, and an empty range has no vertex bounds
            }
            let vertex_color = vertex_color_use(&scene.materials[material], &object.mesh);
            let row = material_row(scene, material, vertex_color);
            draws.push(Draw {
                geometry,
                first: group.first,
                count: group.count,
                push: ObjectPush::new(model, normal_matrix, material, row, index + 1, vertex_color),
            });
        }
    }
    draws
}

/// Everything of a scene drawn in one mode: its geometry and draws (the CPU reference's input).
#[derive(Debug, Clone)]
pub struct DrawList {
    pub interpolation: Interpolation,
    pub geometries: Vec<Geometry>,
    pub draws: Vec<Draw>,
}

impl DrawList {
    /// The draw list of `scene` in `interpolation` mode.
    pub fn new(scene: &Scene, interpolation: Interpolation) -> DrawList {
        let keys = Geometries::of(scene);
        let geometries = keys.build(interpolation == Interpolation::Faceted);
        DrawList { interpolation, geometries, draws: draws(scene, &keys) }
    }
}

impl Geometry {
    /// Vertex data of `mesh`; faceted vertices only if `faceted`, colours only if `colors`.
    pub fn new(mesh: &Mesh, mirrored: bool, faceted: bool, colors: bool) -> Geometry {
        let vertices = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| SmoothVertex { position: p.to_array(), normal: n.to_array() })
            .collect();
        let mut indices = mesh.indices.clone();
        if mirrored {
            indices.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
        }
        let faceted_colors = if faceted && colors { faceted_colors(mesh, &indices) } else { Vec::new() };
        let faceted = if faceted { faceted_vertices(mesh, &indices) } else { Vec::new() };
        let colors = match (&mesh.colors, colors) {
            (_, false) => Vec::new(),
            (Some(c), true) => c.iter().map(|c| c.to_array()).collect(),
            (None, true) => vec![WHITE; mesh.positions.len()],
        };
        Geometry { vertices, indices, faceted, colors, faceted_colors }
    }

    /// The colour of vertex `i` (smooth pipelines), white where there are none.
    pub fn color(&self, i: usize) -> VertexColor {
        self.colors.get(i).copied().unwrap_or(WHITE)
    }

    /// The colour of faceted vertex `i`, white where there are none.
    pub fn faceted_color(&self, i: usize) -> VertexColor {
        self.faceted_colors.get(i).copied().unwrap_or(WHITE)
    }
}

/// One colour per index: the mean of its triangle's vertex colours (white for a mesh without),
/// summed in the mesh's own vertex order, as the centroid is.
fn faceted_colors(mesh: &Mesh, indices: &[u32]) -> Vec<VertexColor> {
    let Some(colors) = &mesh.colors else {
        return vec![WHITE; indices.len()];
    };
    let mut out = Vec::with_capacity(indices.len());
    for original in mesh.indices.chunks_exact(3) {
        let [c0, c1, c2] = [0, 1, 2].map(|k| colors[original[k] as usize]);
        out.extend([((c0 + c1 + c2) / 3.0).to_array(); 3]);
    }
    out
}

/// One vertex per index with the triangle's centroid and geometric normal. The normal is
/// taken from the mesh's own winding (counter-clockwise = front), before any re-winding, so
/// that the normal matrix maps it to the outward world normal.
fn faceted_vertices(mesh: &Mesh, indices: &[u32]) -> Vec<FacetedVertex> {
    let mut out = Vec::with_capacity(indices.len());
    for (original, drawn) in mesh.indices.chunks_exact(3).zip(indices.chunks_exact(3)) {
        let [p0, p1, p2] = [0, 1, 2].map(|k| mesh.positions[original[k] as usize]);
        let centroid = ((p0 + p1 + p2) / 3.0).to_array();
        let mut face_normal = (p1 - p0).cross(p2 - p0);
        if face_normal == Vec3::ZERO || !face_normal.is_finite() {
            face_normal = Vec3::Z; // zero-area triangle: never rasterised, keep the maths finite
        }
        for &i in drawn {
            out.push(FacetedVertex {
                position: mesh.positions[i as usize].to_array(),
                centroid,
                face_normal: face_normal.to_array(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::MaterialGroup;

    #[test]
    fn empty_material_groups_are_not_drawn() {
        let mut scene = Scene::demo();
        let mut mesh = (*scene.objects[0].mesh).clone();
        let count = mesh.indices.len() as u32;
        mesh.groups = vec![
            MaterialGroup { first: 0, count: 0, material: None },
            MaterialGroup { first: 0, count, material: None },
        ];
        scene.objects = vec![crate::scene::Object {
            mesh: Arc::new(mesh),
            materials: vec![0, 0],
            ..scene.objects[0].clone()
        }];
        let list = DrawList::new(&scene, Interpolation::Phong);
        assert_eq!(list.draws.len(), 1);
        let frame = crate::reference::render(&scene, &Default::default());
        assert_eq!(frame.color.dimensions(), (scene.image.width, scene.image.height));
    }
}
