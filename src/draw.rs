//! What gets drawn: the vertex and index data of every mesh and one draw per (object,
//! material group). Both renderers — the Vulkan one and the CPU reference — draw exactly
//! this list, so they see identical bytes.

use std::collections::HashMap;
use std::sync::Arc;

use glam::Vec3;

use crate::gpu_types::{
    FacetedVertex, FrameUniforms, GpuLight, GpuLightProduct, GpuMaterial, ObjectPush, ShaderConstants,
    SmoothVertex,
};
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::shading::{Environment, Interpolation, MaterialProducts};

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

/// Every draw of a scene, in scene order.
#[derive(Debug, Clone)]
pub struct DrawList {
    pub interpolation: Interpolation,
    pub geometries: Vec<Geometry>,
    pub draws: Vec<Draw>,
}

impl DrawList {
    /// The draw list of `scene` in `interpolation` mode.
    pub fn new(scene: &Scene, interpolation: Interpolation) -> DrawList {
        let mut geometries = Vec::new();
        let mut by_mesh: HashMap<(*const Mesh, bool), usize> = HashMap::new();
        let mut draws = Vec::new();
        for object in &scene.objects {
            let mirrored = object.transform.mirrors();
            let key = (Arc::as_ptr(&object.mesh), mirrored);
            let geometry = *by_mesh.entry(key).or_insert_with(|| {
                geometries.push(Geometry::new(&object.mesh, mirrored, interpolation));
                geometries.len() - 1
            });
            let model = object.transform.matrix();
            let normal_matrix = object.transform.normal_matrix();
            for (group, &material) in object.mesh.groups.iter().zip(&object.materials) {
                if group.count == 0 {
                    continue; // nothing to draw, and an empty range has no vertex bounds
                }
                draws.push(Draw {
                    geometry,
                    first: group.first,
                    count: group.count,
                    push: ObjectPush::new(model, normal_matrix, material),
                });
            }
        }
        DrawList { interpolation, geometries, draws }
    }
}

impl Geometry {
    /// Vertex data of `mesh`; faceted vertices only when `interpolation` is faceted.
    pub fn new(mesh: &Mesh, mirrored: bool, interpolation: Interpolation) -> Geometry {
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
        let faceted = if interpolation == Interpolation::Faceted {
            faceted_vertices(mesh, &indices)
        } else {
            Vec::new()
        };
        Geometry { vertices, indices, faceted }
    }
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

/// Per-frame constants of `scene`, as the shaders read them.
pub fn frame_uniforms(scene: &Scene) -> FrameUniforms {
    let camera = &scene.camera;
    FrameUniforms::new(
        camera.view_proj(scene.image.width, scene.image.height),
        camera.eye(),
        camera.backward(),
    )
}

/// `lights[]` of `scene`, as the shaders read it.
pub fn gpu_lights(scene: &Scene) -> Vec<GpuLight> {
    scene.lights.iter().map(GpuLight::from).collect()
}

/// Every material of `scene` with the scene's intensities multiplied in, in material order.
pub fn material_products(scene: &Scene) -> Vec<MaterialProducts> {
    let env = environment(scene);
    scene.materials.iter().map(|m| env.products(m)).collect()
}

/// `materials[]` and `light_products[]` of `scene`, as the shaders read them.
pub fn gpu_materials(scene: &Scene) -> (Vec<GpuMaterial>, Vec<GpuLightProduct>) {
    let products = material_products(scene);
    let materials = scene.materials.iter().zip(&products).map(|(m, p)| GpuMaterial::new(m, p)).collect();
    let light_products = products.iter().flat_map(|p| p.lights.iter().map(GpuLightProduct::from)).collect();
    (materials, light_products)
}

/// The specialisation constants of `scene`'s pipelines; `clamp` as for [`ShaderConstants::new`].
pub fn shader_constants(scene: &Scene, clamp: bool) -> ShaderConstants {
    ShaderConstants::new(scene.shading.flags(), &scene.lights, clamp)
}

/// The shading environment of `scene`: the CPU twin of the frame block and `lights[]`.
pub fn environment(scene: &Scene) -> Environment<'_> {
    Environment {
        ambient: scene.ambient,
        lights: &scene.lights,
        flags: scene.shading.flags(),
        eye: scene.camera.eye(),
        view_back: scene.camera.backward(),
    }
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

    #[test]
    fn light_products_are_one_row_of_lights_per_material() {
        let mut scene = Scene::demo();
        // Three different intensities per light, so that a product with the wrong one shows.
        for (j, light) in scene.lights.iter_mut().enumerate() {
            let s = j as f32 + 1.0;
            light.ambient = Vec3::new(0.1, 0.2, 0.3) * s;
            light.diffuse = Vec3::new(0.7, 0.5, 0.3) * s;
            light.specular = Vec3::new(0.2, 0.9, 0.4) * s;
        }
        let (materials, products) = gpu_materials(&scene);
        let (nm, nl) = (scene.materials.len(), scene.lights.len());
        assert!(nm > 1 && nl > 1, "the demo has several materials and lights");
        assert_eq!((materials.len(), products.len()), (nm, nm * nl));
        for (i, m) in scene.materials.iter().enumerate() {
            for (j, light) in scene.lights.iter().enumerate() {
                let k = &products[i * nl + j];
                assert_eq!(k.diffuse, (m.diffuse * light.diffuse).to_array(), "material {i}, light {j}");
                assert_eq!(k.specular, (m.specular * light.specular).to_array());
                assert_eq!(k.ambient, (m.ambient * light.ambient).to_array());
            }
            let scene_color = m.emissive + m.ambient * scene.ambient;
            assert_eq!(materials[i].scene_color, scene_color.to_array());
            assert_eq!(materials[i].diffuse, m.diffuse.to_array());
        }
    }

    #[test]
    fn terms_that_are_off_leave_the_scene_colour() {
        let mut scene = Scene::demo();
        scene.shading.terms = crate::shading::Terms { emissive: false, ..crate::shading::Terms::ALL };
        let (materials, _) = gpu_materials(&scene);
        assert_eq!(materials[0].scene_color, (scene.materials[0].ambient * scene.ambient).to_array());
        scene.shading.terms = crate::shading::Terms::NONE;
        assert_eq!(gpu_materials(&scene).0[0].scene_color, [0.0; 3]);
    }

    #[test]
    fn only_lights_with_an_ambient_intensity_have_their_ambient_read() {
        let mut scene = Scene::demo();
        let mut light = scene.lights[0];
        light.ambient = Vec3::ZERO;
        scene.lights = vec![light; 20];
        for j in [1, 3, 17] {
            scene.lights[j].ambient = Vec3::new(0.0, 0.1, 0.0);
        }
        let constants = shader_constants(&scene, true);
        assert_eq!(constants.light_ambient, 0b1010, "light 17 is past the specialised ones");
        assert_eq!(constants.light_count, 20);
    }
}
