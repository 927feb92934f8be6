//! The pipeline layout (one descriptor set: frame uniforms, lights, the draw's material row,
//! light products; push constants per object) and the graphics pipelines, one per [`Program`], built state by state.

use std::sync::Arc;

use ash::vk;

use super::conv::{map_cull, map_samples};
use super::device::Device;
use super::pipeline_cache::PipelineCache;
use super::render_pass::{RenderPass, RenderPassDesc};
use super::shader::{Program, ShaderModule};
use crate::draw::gpu_types::{FacetedVertex, ObjectPush, ShaderConstants, VertexColor};
use crate::error::{Result, vk_err};
use crate::shading::Cull;
use crate::shading::defines::{
    BINDING_FRAME, BINDING_LIGHT_PRODUCTS, BINDING_LIGHTS, BINDING_MATERIAL_ROW, FLAG_VERTEX_COLORS,
};

/// The descriptor set layout and pipeline layout every pipeline shares.
pub struct PipelineLayout {
    pub(crate) raw: vk::PipelineLayout,
    pub(crate) set_layout: vk::DescriptorSetLayout,
    /// Bytes of push constants the layout takes.
    pub(crate) push_bytes: u32,
    device: Arc<Device>,
}

impl PipelineLayout {
    /// Set 0: `Frame` (uniform), `lights[]` (storage), `MaterialRow` (uniform, dynamic offset)
    /// and `light_products[]` (storage); `Object` push constants.
    pub fn new(device: &Arc<Device>) -> Result<PipelineLayout> {
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let bindings = [
            (BINDING_FRAME, vk::DescriptorType::UNIFORM_BUFFER),
            (BINDING_LIGHTS, vk::DescriptorType::STORAGE_BUFFER),
            (BINDING_MATERIAL_ROW, vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC),
            (BINDING_LIGHT_PRODUCTS, vk::DescriptorType::STORAGE_BUFFER),
        ];
        let push_bytes = size_of::<ObjectPush>() as u32;
        Self::with(device, &bindings, stages, push_bytes, "scene")
    }

    /// The sample pick's (`super::pick`): set 0 binds the geometry samples as input
    /// attachments 0 and 1; no push constants.
    pub fn pick(device: &Arc<Device>) -> Result<PipelineLayout> {
        let bindings = [0, 1].map(|b| (b, vk::DescriptorType::INPUT_ATTACHMENT));
        const _: () = assert!(crate::frame::attachments::PassAttachment::GEOMETRY.len() == 2);
        Self::with(device, &bindings, vk::ShaderStageFlags::FRAGMENT, 0, "pick")
    }

    /// One descriptor set of one descriptor per `(binding, type)`, seen by `stages`, and
    /// `push_bytes` of push constants (none if 0).
    fn with(
        device: &Arc<Device>,
        bindings: &[(u32, vk::DescriptorType)],
        stages: vk::ShaderStageFlags,
        push_bytes: u32,
        name: &str,
    ) -> Result<PipelineLayout> {
        let bindings: Vec<_> = bindings
            .iter()
            .map(|&(binding, ty)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(ty)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let set_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: the device is alive; `set_info` points at live locals.
        let set_layout = unsafe { device.raw.create_descriptor_set_layout(&set_info, None) }
            .map_err(vk_err("vkCreateDescriptorSetLayout"))?;
        let mut layout = PipelineLayout {
            raw: vk::PipelineLayout::null(),
            set_layout,
            push_bytes,
            device: device.clone(),
        };
        let push = [vk::PushConstantRange { stage_flags: stages, offset: 0, size: push_bytes }];
        let set_layouts = [set_layout];
        let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        if push_bytes > 0 {
            info = info.push_constant_ranges(&push);
        }
        // SAFETY: as above.
        layout.raw = unsafe { device.raw.create_pipeline_layout(&info, None) }
            .map_err(vk_err("vkCreatePipelineLayout"))?;
        device.set_name(set_layout, &format!("{name} descriptor set layout"));
        device.set_name(layout.raw, &format!("{name} pipeline layout"));
        Ok(layout)
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: pipelines and descriptor sets using it are dropped first.
        unsafe {
            self.device.raw.destroy_pipeline_layout(self.raw, None);
            self.device.raw.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// What varies between pipelines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PipelineDesc {
    /// The shader pair: an interpolation mode's, or the unlit benchmark baseline.
    pub program: Program,
    /// Which faces the rasterizer discards (counter-clockwise as seen is front).
    pub cull: Cull,
    /// The scene's options and light kinds, compiled in.
    pub constants: ShaderConstants,
    /// The render pass it is compatible with: formats, samples, attachments.
    pub pass: RenderPassDesc,
}

impl PipelineDesc {
    /// Whether its shaders read the vertex colours (`FLAG_VERTEX_COLORS`): vertex binding 1
    /// then has one colour per vertex, else stride 0 (one colour, declared but unread).
    pub fn reads_vertex_colors(&self) -> bool {
        self.constants.flags & FLAG_VERTEX_COLORS != 0
    }
}

/// A graphics pipeline.
pub struct Pipeline {
    pub(crate) raw: vk::Pipeline,
    /// What it was built from; `crate::renderer::pipelines::Pipelines` keys its cache on it.
    pub desc: PipelineDesc,
    device: Arc<Device>,
}

impl Pipeline {
    /// Compiles the pipeline for `desc` (through `cache`).
    pub fn new(
        device: &Arc<Device>,
        layout: &PipelineLayout,
        pass: &RenderPass,
        cache: &PipelineCache,
        desc: &PipelineDesc,
    ) -> Result<Pipeline> {
        let name = desc.program.name();
        let (vert_spv, frag_spv) = desc.program.spirv(desc.pass.groups);
        let vert = ShaderModule::new(device, vert_spv, &format!("{name}.vert"))?;
        let frag = ShaderModule::new(device, frag_spv, &format!("{name}.frag"))?;
        let entries =
            [0, 1, 2, 3].map(|id| vk::SpecializationMapEntry { constant_id: id, offset: 4 * id, size: 4 });
        let constants = bytemuck::bytes_of(&desc.constants);
        let spec = vk::SpecializationInfo::default().map_entries(&entries).data(constants);
        let stage = |stage, module| {
            vk::PipelineShaderStageCreateInfo::default()
                .stage(stage)
                .module(module)
                .name(c"main")
                .specialization_info(&spec)
        };
        let stages =
            [stage(vk::ShaderStageFlags::VERTEX, vert.raw), stage(vk::ShaderStageFlags::FRAGMENT, frag.raw)];
        let (bindings, attributes) = vertex_layout(desc.program, desc.reads_vertex_colors());
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let state = GraphicsState {
            stages: &stages,
            vertex_input: &vertex_input,
            cull: desc.cull,
            samples: desc.pass.samples,
            depth_test: true,
            // One per colour slot of the drawing subpass (slots without an attachment included).
            color_slots: desc.pass.groups.color_slots(),
            layout,
            pass,
            subpass: 0,
        };
        let raw = create_graphics(device, cache, &state)?;
        device.set_name(raw, &format!("{name} pipeline"));
        Ok(Pipeline { raw, desc: *desc, device: device.clone() })
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU before dropping pipelines.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}

/// What differs between vkshade's graphics pipelines. The rest they share: triangle lists,
/// one viewport and scissor set when recording, every colour slot written RGBA, no blending.
pub(crate) struct GraphicsState<'a> {
    pub stages: &'a [vk::PipelineShaderStageCreateInfo<'a>],
    pub vertex_input: &'a vk::PipelineVertexInputStateCreateInfo<'a>,
    pub cull: Cull,
    pub samples: u32,
    /// Depth test LESS with writes ([`depth_stencil_state`]); else the subpass has no depth.
    pub depth_test: bool,
    pub color_slots: u32,
    pub layout: &'a PipelineLayout,
    pub pass: &'a RenderPass,
    pub subpass: u32,
}

/// Compiles the graphics pipeline of `state` through `cache`.
pub(crate) fn create_graphics(
    device: &Arc<Device>,
    cache: &PipelineCache,
    state: &GraphicsState,
) -> Result<vk::Pipeline> {
    let input_assembly =
        vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let rasterization = rasterization_state(state.cull);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(map_samples(state.samples));
    let depth_stencil = depth_stencil_state();
    let blend_attachments: Vec<_> = (0..state.color_slots)
        .map(|_| {
            vk::PipelineColorBlendAttachmentState::default().color_write_mask(vk::ColorComponentFlags::RGBA)
        })
        .collect();
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let mut info = vk::GraphicsPipelineCreateInfo::default()
        .stages(state.stages)
        .vertex_input_state(state.vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&rasterization)
        .multisample_state(&multisample)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(state.layout.raw)
        .render_pass(state.pass.raw)
        .subpass(state.subpass);
    if state.depth_test {
        info = info.depth_stencil_state(&depth_stencil);
    }
    // SAFETY: every referenced object is alive; the caller's layout matches the shaders'
    // interface and the subpass has `color_slots` colour attachments.
    let raw = unsafe { device.raw.create_graphics_pipelines(cache.raw, &[info], None) }
        .map_err(|(_, result)| crate::Error::Vulkan { call: "vkCreateGraphicsPipelines", result })?[0];
    Ok(raw)
}

/// Binding 0, per vertex: for the faceted program `FacetedVertex` (position, centroid, face
/// normal), else the position, with the normal in binding 2 (so that both can be a mesh's own
/// arrays, [`crate::mesh::Mesh::positions`] and [`crate::mesh::Mesh::normals`]); all `vec3`.
/// Binding 1, for the shaded programs: the vertex colour (`vec3`, the next location), per
/// vertex if `colors`, else with stride 0 (Vulkan reads the one colour for every vertex; the
/// shaders compile its use out).
fn vertex_layout(
    program: Program,
    colors: bool,
) -> (Vec<vk::VertexInputBindingDescription>, Vec<vk::VertexInputAttributeDescription>) {
    const VEC3: u32 = size_of::<[f32; 3]>() as u32;
    let per_vertex = |binding, stride| vk::VertexInputBindingDescription {
        binding,
        stride,
        input_rate: vk::VertexInputRate::VERTEX,
    };
    let attribute = |location, binding, offset| vk::VertexInputAttributeDescription {
        location,
        binding,
        format: vk::Format::R32G32B32_SFLOAT,
        offset,
    };
    let (mut bindings, mut attributes) = if program.faceted_vertices() {
        let stride = size_of::<FacetedVertex>() as u32;
        (
            vec![per_vertex(0, stride)],
            (0..3).map(|location| attribute(location, 0, location * VEC3)).collect(),
        )
    } else {
        (vec![per_vertex(0, VEC3), per_vertex(2, VEC3)], vec![attribute(0, 0, 0), attribute(1, 2, 0)])
    };
    if let Program::Shaded(_) = program {
        bindings.push(per_vertex(1, if colors { size_of::<VertexColor>() as u32 } else { 0 }));
        attributes.push(attribute(attributes.len() as u32, 1, 0));
    }
    (bindings, attributes)
}

/// Filled triangles, counter-clockwise front (see `camera/mod.rs` for why), culling as asked.
fn rasterization_state(cull: Cull) -> vk::PipelineRasterizationStateCreateInfo<'static> {
    vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(map_cull(cull))
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0)
}

/// Depth test LESS with writes, against a buffer cleared to 1.0.
fn depth_stencil_state() -> vk::PipelineDepthStencilStateCreateInfo<'static> {
    vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS)
}
