//! The bytes the shaders read. Twin: `glsl/interface.glsl` (same fields, same order; std140
//! for `Frame` and `MaterialRow`, std430 for the storage buffers and push constants; [`ShaderConstants`] for the
//! specialisation constants). The sizes are asserted below so a field added on one side only
//! fails the build.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

use crate::shading::defines::{FLAG_CLAMP, LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT, SPECIALISED_LIGHTS};
use crate::shading::light::{Light, LightKind};
use crate::shading::material::Material;
use crate::shading::{LightProduct, MaterialProducts, VertexColorUse};

/// The `Frame` uniform block.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub view_back: [f32; 4],
    /// The first [`SPECIALISED_LIGHTS`] of `lights[]`, zeros past the scene's lights.
    pub lights: [GpuLight; SPECIALISED_LIGHTS as usize],
}

/// The specialisation constants, `constant_id` 0 to 3: fixed per pipeline, so lavapipe
/// compiles only the branches and loads a scene needs (it executes both sides of any other
/// branch).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Pod, Zeroable)]
pub struct ShaderConstants {
    /// `TERM_*` | `FLAG_*`.
    pub flags: u32,
    /// Number of lights in `lights[]`.
    pub light_count: u32,
    /// `LIGHT_*` of the first [`SPECIALISED_LIGHTS`] lights, 2 bits each, light 0 lowest.
    pub light_kinds: u32,
    /// Bit `j` set: light `j` (of the first [`SPECIALISED_LIGHTS`]) has an ambient intensity
    /// `I_a,j`; for the others `k_a·I_a,j` is zero for every material and is not read.
    pub light_ambient: u32,
}

/// One element of `lights[]`: where the light is and how it falls off (its intensities are in
/// [`GpuLightProduct`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuLight {
    pub position: [f32; 3],
    pub kind: u32,
    pub direction: [f32; 3],
    pub cos_cutoff: f32,
    pub attenuation: [f32; 3],
    pub exponent: f32,
}

/// A material row's light-independent part: `MaterialRow::material`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuMaterial {
    /// `k_e + k_a·I_La` (the terms that are on).
    pub scene_color: [f32; 3],
    pub shininess: f32,
    /// `k_d`, for the unlit benchmark baseline.
    pub diffuse: [f32; 3],
    pub pad0: f32,
    /// `k_e` (if its term is on), for the term passes.
    pub emissive: [f32; 3],
    pub pad1: f32,
    /// `k_a·I_La` (if its term is on), for the term passes.
    pub scene_ambient: [f32; 3],
    pub pad2: f32,
}

/// One element of `light_products[]`: material `i`'s coefficients times light `j`'s
/// intensities, at `i·light_count + j`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuLightProduct {
    pub ambient: [f32; 3],
    pub pad0: f32,
    pub diffuse: [f32; 3],
    pub pad1: f32,
    pub specular: [f32; 3],
    pub pad2: f32,
}

/// The `MaterialRow` uniform block, one per material row, [`MaterialRowBlock::STRIDE`] bytes
/// apart in the view buffer: a draw binds its row's block by a dynamic offset.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct MaterialRowBlock {
    pub material: GpuMaterial,
    /// The row's products with the first [`SPECIALISED_LIGHTS`] lights, zeros past the scene's.
    pub products: [GpuLightProduct; SPECIALISED_LIGHTS as usize],
    /// To [`MaterialRowBlock::STRIDE`].
    pub pad: [u32; 48],
}

impl MaterialRowBlock {
    /// Bytes from one row's block to the next: a multiple of 256, the largest
    /// `minUniformBufferOffsetAlignment` Vulkan allows, so a valid dynamic offset on any device.
    pub const STRIDE: u64 = size_of::<MaterialRowBlock>() as u64;

    /// The block of `material` and its `products` with the lights (the first
    /// [`SPECIALISED_LIGHTS`] kept).
    pub fn new(material: GpuMaterial, products: &[GpuLightProduct]) -> Self {
        let mut block = MaterialRowBlock { material, ..Zeroable::zeroed() };
        for (slot, k) in block.products.iter_mut().zip(products) {
            *slot = *k;
        }
        block
    }
}

/// The `Object` push constants of one draw.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ObjectPush {
    pub model: [[f32; 4]; 4],
    /// Columns of the 3×3 normal matrix, each padded to 16 bytes (std430 `mat3`).
    pub normal_matrix: [[f32; 4]; 3],
    /// The material row the draw is shaded with (its `MaterialRow` block and its row of
    /// `light_products[]`): the scene's
    /// material, or its row with `k_d = k_a = 1` for a draw whose vertex colours replace them
    /// ([`crate::draw::material_row`]).
    pub material: u32,
    /// 1-based index of the scene's object (the `object_id` pass).
    pub object_id: u32,
    /// 1-based index of the scene's material (the `material_id` pass).
    pub material_id: u32,
    /// What the vertex colour replaces: `VERTEX_COLOR_*` ([`crate::shading::VertexColorUse`]).
    pub vertex_color: u32,
}

/// A vertex of the Gouraud, Phong and constant pipelines, as the CPU reference reads it. The
/// Vulkan pipelines read the same two values from two vertex bindings (positions at 0,
/// normals at 2), so that both can be a mesh's own arrays.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SmoothVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// A vertex colour, in its own vertex binding (1): the mesh's, per vertex; for the faceted
/// pipeline the mean of the triangle's three, per faceted vertex.
pub type VertexColor = [f32; 3];

/// A vertex of the faceted pipeline: its triangle's centroid and face normal ride along.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct FacetedVertex {
    pub position: [f32; 3],
    pub centroid: [f32; 3],
    pub face_normal: [f32; 3],
}

const _: () = {
    assert!(size_of::<FrameUniforms>() == 96 + 48 * SPECIALISED_LIGHTS as usize);
    assert!(size_of::<MaterialRowBlock>() % 256 == 0 && size_of::<MaterialRowBlock>() == 1024);
    assert!(size_of::<ShaderConstants>() == 16);
    assert!(size_of::<GpuLight>() == 48);
    assert!(size_of::<GpuMaterial>() == 64);
    assert!(size_of::<GpuLightProduct>() == 48);
    // The most every Vulkan device takes (`maxPushConstantsSize` is at least 128).
    assert!(size_of::<ObjectPush>() == 128);
    assert!(size_of::<SmoothVertex>() == 24);
    assert!(size_of::<FacetedVertex>() == 36);
};

impl FrameUniforms {
    /// The frame block, with a copy of the first [`SPECIALISED_LIGHTS`] of `lights`.
    pub fn new(view_proj: Mat4, eye: Vec3, view_back: Vec3, lights: &[GpuLight]) -> Self {
        let mut frame = FrameUniforms {
            view_proj: view_proj.to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            view_back: view_back.extend(0.0).to_array(),
            lights: Zeroable::zeroed(),
        };
        for (slot, light) in frame.lights.iter_mut().zip(lights) {
            *slot = *light;
        }
        frame
    }
}

impl ShaderConstants {
    /// The constants for `flags` (`TERM_*` | `FLAG_*` of the shading options) and `lights`;
    /// `clamp` sets `FLAG_CLAMP` (off only for unclamped float output).
    pub fn new(flags: u32, lights: &[Light], clamp: bool) -> Self {
        let (mut light_kinds, mut light_ambient) = (0, 0);
        for (j, light) in lights.iter().take(SPECIALISED_LIGHTS as usize).enumerate() {
            light_kinds |= kind(light) << (2 * j);
            if light.has_ambient() {
                light_ambient |= 1 << j;
            }
        }
        ShaderConstants {
            flags: flags | if clamp { FLAG_CLAMP } else { 0 },
            light_count: lights.len() as u32,
            light_kinds,
            light_ambient,
        }
    }
}

/// The `LIGHT_*` code of `light`'s kind.
fn kind(light: &Light) -> u32 {
    match light.kind {
        LightKind::Directional { .. } => LIGHT_DIRECTIONAL,
        LightKind::Point { .. } => LIGHT_POINT,
        LightKind::Spot { .. } => LIGHT_SPOT,
    }
}

impl From<&Light> for GpuLight {
    fn from(light: &Light) -> Self {
        let a = light.attenuation;
        let mut g = GpuLight { kind: kind(light), attenuation: [a.a, a.b, a.c], ..Zeroable::zeroed() };
        match light.kind {
            LightKind::Directional { direction } => {
                g.direction = direction.to_array();
            }
            LightKind::Point { position } => {
                g.position = position.to_array();
            }
            LightKind::Spot { position, direction, cone } => {
                g.position = position.to_array();
                g.direction = direction.to_array();
                g.cos_cutoff = cone.cos_cutoff;
                g.exponent = cone.exponent;
            }
        }
        g
    }
}

impl GpuMaterial {
    /// The element for `material`, whose products with the scene's intensities are `products`.
    pub fn new(material: &Material, products: &MaterialProducts) -> Self {
        GpuMaterial {
            scene_color: products.scene_color.to_array(),
            shininess: products.shininess,
            diffuse: material.diffuse.to_array(),
            emissive: products.emissive.to_array(),
            scene_ambient: products.scene_ambient.to_array(),
            ..Zeroable::zeroed()
        }
    }
}

impl From<&LightProduct> for GpuLightProduct {
    fn from(k: &LightProduct) -> Self {
        GpuLightProduct {
            ambient: k.ambient.to_array(),
            diffuse: k.diffuse.to_array(),
            specular: k.specular.to_array(),
            ..Zeroable::zeroed()
        }
    }
}

impl ObjectPush {
    /// Push constants for a draw of object `object_id` (1-based) with `model`, `normal_matrix`
    /// and the scene's material `material`, shaded with row `row` of the materials, its vertex
    /// colours used as `vertex_color` says.
    pub fn new(
        model: Mat4,
        normal_matrix: Mat3,
        material: usize,
        row: usize,
        object_id: usize,
        vertex_color: VertexColorUse,
    ) -> Self {
        let c = normal_matrix.to_cols_array_2d();
        let pad = |v: [f32; 3]| [v[0], v[1], v[2], 0.0];
        ObjectPush {
            model: model.to_cols_array_2d(),
            normal_matrix: [pad(c[0]), pad(c[1]), pad(c[2])],
            material: row as u32,
            object_id: object_id as u32,
            material_id: material as u32 + 1,
            vertex_color: vertex_color.code(),
        }
    }

    /// What the draw's vertex colour replaces.
    pub fn vertex_color(&self) -> VertexColorUse {
        VertexColorUse::from_code(self.vertex_color)
    }

    /// The model matrix.
    pub fn model(&self) -> Mat4 {
        Mat4::from_cols_array_2d(&self.model)
    }

    /// The normal matrix.
    pub fn normal_matrix(&self) -> Mat3 {
        let c = |i: usize| Vec3::from_slice(&self.normal_matrix[i][..3]);
        Mat3::from_cols(c(0), c(1), c(2))
    }
}
