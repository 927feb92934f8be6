//! What one view draws besides geometry: every value the shaders read that a view may change.
//! That is the camera's frame block; the lights (the default rig is fixed to the camera, so it
//! turns with every view); the materials with the light intensities multiplied in (a sweep may
//! change any of them); the pipeline's specialisation constants; and, per draw, the push
//! constants. Built on the CPU for each frame from a [`Scene`] — a few hundred bytes for a
//! typical scene — then the Vulkan path writes it into a frame slot's view buffer and the CPU
//! reference reads the same numbers.

use crate::draw::gpu_types::{
    FrameUniforms, GpuLight, GpuLightProduct, GpuMaterial, MaterialRowBlock, ShaderConstants,
};
use crate::draw::{Draw, Geometries, draws, has_vertex_diffuse_rows, vertex_color_uses};
use crate::frame::attachments::ColorFormat;
use crate::scene::Scene;
use crate::shading::defines::FLAG_VERTEX_COLORS;
use crate::shading::material::Material;
use crate::shading::{Environment, MaterialProducts, VertexColorUse};

/// The per-view values of one frame, as the shaders read them.
#[derive(Debug, Clone)]
pub struct ViewData {
    /// The `Frame` uniform block.
    pub frame: FrameUniforms,
    /// `lights[]`.
    pub lights: Vec<GpuLight>,
    /// The material rows' light-independent parts (on the device, in `material_rows`).
    pub materials: Vec<GpuMaterial>,
    /// `light_products[]`: one row of `lights.len()` per material.
    pub light_products: Vec<GpuLightProduct>,
    /// The `MaterialRow` blocks: each material row with its products with the specialised
    /// lights (a copy of the start of its row of `light_products`).
    pub material_rows: Vec<MaterialRowBlock>,
    /// The pipeline's specialisation constants (`FLAG_CLAMP` as `format` needs).
    pub constants: ShaderConstants,
    /// One per (object, material group), indexing the geometries the view was built against.
    pub draws: Vec<Draw>,
}

impl ViewData {
    /// The values of `scene` drawn into `format`, its draws indexing `geometries`.
    pub fn new(scene: &Scene, geometries: &Geometries, format: ColorFormat) -> ViewData {
        let (materials, light_products) = gpu_materials(scene);
        let lights = gpu_lights(scene);
        let n = lights.len();
        let mut material_rows: Vec<MaterialRowBlock> = (0..materials.len())
            .map(|i| MaterialRowBlock::new(materials[i], &light_products[i * n..(i + 1) * n]))
            .collect();
        if material_rows.is_empty() {
            // A binding cannot be empty: one zeroed, unread block.
            material_rows.push(bytemuck::Zeroable::zeroed());
        }
        ViewData {
            frame: frame_uniforms(scene, &lights),
            material_rows,
            lights,
            materials,
            light_products,
            constants: shader_constants(scene, format.clamps()),
            draws: draws(scene, geometries),
        }
    }

    /// An error unless every storage binding fits the device's `maxStorageBufferRange`: the
    /// light products grow as materials × lights (48 bytes each), which is where a scene with
    /// many of both meets the limit (128 MiB on many GPUs). `device` names the device in the
    /// error.
    pub fn check_fits(&self, max_storage_buffer_range: u32, device: &str) -> crate::error::Result<()> {
        let limit = u64::from(max_storage_buffer_range);
        let [_, lights, _, products] = self.binding_bytes().map(|b| b.len() as u64);
        if lights.max(products) <= limit {
            return Ok(());
        }
        let rows = self.materials.len();
        let per_row = self.light_products.len().checked_div(rows).unwrap_or(0);
        Err(crate::error::Error::LightProductsTooLarge {
            rows,
            lights: per_row,
            bytes: products.max(lights),
            product_bytes: size_of::<crate::draw::gpu_types::GpuLightProduct>(),
            limit,
            device: device.to_string(),
        })
    }

    /// The bytes of the four bindings — frame, lights, material rows, light products. A storage
    /// buffer cannot be empty, so an empty array (no lights, say) is one zeroed, unread element.
    pub fn binding_bytes(&self) -> [&[u8]; 4] {
        fn storage<T: bytemuck::Pod>(items: &[T]) -> &[u8] {
            static ZEROS: [u8; 64] = [0; 64];
            if items.is_empty() { &ZEROS[..size_of::<T>()] } else { bytemuck::cast_slice(items) }
        }
        [
            bytemuck::bytes_of(&self.frame),
            storage(&self.lights),
            bytemuck::cast_slice(&self.material_rows),
            storage(&self.light_products),
        ]
    }
}

/// Per-frame constants of `scene`, as the shaders read them, with the copy of its `lights`.
pub fn frame_uniforms(scene: &Scene, lights: &[GpuLight]) -> FrameUniforms {
    let camera = &scene.camera;
    FrameUniforms::new(
        camera.view_proj(scene.image.width, scene.image.height),
        camera.eye(),
        camera.backward(),
        lights,
    )
}

/// `lights[]` of `scene`, as the shaders read it.
pub fn gpu_lights(scene: &Scene) -> Vec<GpuLight> {
    scene.lights.iter().map(GpuLight::from).collect()
}

/// The material rows of `scene`, in the order [`crate::draw::material_row`] indexes them: each
/// material, then (if some draw's vertex colours replace `k_d` and `k_a`) each material again
/// with `k_d = k_a = 1`.
fn material_rows(scene: &Scene) -> impl Iterator<Item = (&Material, VertexColorUse)> {
    let diffuse_rows = if has_vertex_diffuse_rows(scene) { scene.materials.as_slice() } else { &[] };
    let rows = scene.materials.iter().map(|m| (m, VertexColorUse::None));
    rows.chain(diffuse_rows.iter().map(|m| (m, VertexColorUse::Diffuse)))
}

/// Every material row of `scene` with the scene's intensities multiplied in.
pub fn material_products(scene: &Scene) -> Vec<MaterialProducts> {
    let env = environment(scene);
    material_rows(scene)
        .map(|(m, use_)| match use_ {
            VertexColorUse::Diffuse => env.vertex_diffuse_products(m),
            VertexColorUse::None | VertexColorUse::Emissive => env.products(m),
        })
        .collect()
}

/// `materials[]` and `light_products[]` of `scene`, as the shaders read them.
pub fn gpu_materials(scene: &Scene) -> (Vec<GpuMaterial>, Vec<GpuLightProduct>) {
    let products = material_products(scene);
    let materials = material_rows(scene).zip(&products).map(|((m, _), p)| GpuMaterial::new(m, p)).collect();
    let light_products = products.iter().flat_map(|p| p.lights.iter().map(GpuLightProduct::from)).collect();
    (materials, light_products)
}

/// The specialisation constants of `scene`'s pipelines; `clamp` as for [`ShaderConstants::new`].
pub fn shader_constants(scene: &Scene, clamp: bool) -> ShaderConstants {
    let colors = if uses_vertex_colors(scene) { FLAG_VERTEX_COLORS } else { 0 };
    ShaderConstants::new(scene.shading.flags() | colors, &scene.lights, clamp)
}

/// Whether some draw of `scene` uses its mesh's vertex colours (`FLAG_VERTEX_COLORS`).
pub fn uses_vertex_colors(scene: &Scene) -> bool {
    vertex_color_uses(scene).any(|u| u != VertexColorUse::None)
}

/// The shading environment of `scene`: the CPU twin of the frame block and `lights[]`.
pub fn environment(scene: &Scene) -> Environment<'_> {
    Environment {
        ambient: scene.ambient,
        ambient_spectrum: scene.ambient_spectrum.as_deref(),
        lights: &scene.lights,
        flags: scene.shading.flags(),
        eye: scene.camera.eye(),
        view_back: scene.camera.backward(),
        // The driver's, not the scene's: the reference sets its profile's.
        pow_zero_test: crate::shading::fmath::ZeroTest::default(),
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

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
    fn a_spectral_scenes_products_are_integrated_once_per_material_and_light() {
        use crate::spectral::{emission_rgb, product_rgb};
        let mut scene = Scene::demo();
        scene.set_color_model(crate::shading::ColorModel::Spectral).unwrap();
        let (materials, products) = gpu_materials(&scene);
        let nl = scene.lights.len();
        let i_la = scene.ambient_spectrum.as_deref().unwrap();
        for (i, m) in scene.materials.iter().enumerate() {
            let k = m.spectra.as_deref().unwrap();
            for (j, light) in scene.lights.iter().enumerate() {
                let (p, l) = (&products[i * nl + j], light.spectra.as_deref().unwrap());
                assert_eq!(
                    p.ambient,
                    product_rgb(&k.ambient, &l.ambient).to_array(),
                    "material {i}, light {j}"
                );
                assert_eq!(p.diffuse, product_rgb(&k.diffuse, &l.diffuse).to_array());
                assert_eq!(p.specular, product_rgb(&k.specular, &l.specular).to_array());
            }
            let scene_color = emission_rgb(&k.emissive) + product_rgb(&k.ambient, i_la);
            assert_eq!(materials[i].scene_color, scene_color.to_array());
        }
        // The terms apply as in RGB.
        scene.shading.terms = crate::shading::Terms { emissive: false, ..crate::shading::Terms::ALL };
        let k = scene.materials[0].spectra.clone().unwrap();
        assert_eq!(gpu_materials(&scene).0[0].scene_color, product_rgb(&k.ambient, i_la).to_array());
        scene.shading.terms = crate::shading::Terms::NONE;
        assert_eq!(gpu_materials(&scene).0[0].scene_color, [0.0; 3]);
    }

    #[test]
    fn only_lights_with_an_ambient_intensity_have_their_ambient_read() {
        let mut scene = Scene::demo();
        let mut light = scene.lights[0].clone();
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
