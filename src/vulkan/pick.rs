//! The sample pick: the second subpass of a 4-sample render pass with geometry attachments
//! (`glsl/pick.frag`). Its pipeline draws one fullscreen triangle that reads each pixel's
//! geometry samples (position and ID, normal and material) as input attachments and writes one sample's values — the
//! first covered — to single-sample images, so that labels and positions are never averaged.
//!
//! The layout (two input attachments, `PipelineLayout::pick`) is the renderer's; the
//! descriptor set pointing at a target's images is the target's ([`PickInputs`]).

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::pipeline::{GraphicsState, PipelineLayout, create_graphics};
use super::pipeline_cache::PipelineCache;
use super::render_pass::RenderPass;
use super::shader::{ShaderModule, pick_spirv};
use crate::error::{Result, vk_err};
use crate::frame::attachments::PassAttachment;
use crate::shading::Cull;

/// The pick's graphics pipeline for subpass 1 of one render pass.
pub struct PickPipeline {
    pub(crate) raw: vk::Pipeline,
    device: Arc<Device>,
}

impl PickPipeline {
    /// Builds the pick pipeline for subpass 1 of `pass`, which must have one
    /// ([`crate::vulkan::render_pass::RenderPassDesc::picks`]), with the pick `layout`.
    pub fn new(
        device: &Arc<Device>,
        layout: &PipelineLayout,
        pass: &RenderPass,
        cache: &PipelineCache,
    ) -> Result<PickPipeline> {
        assert!(pass.desc.picks(), "the render pass has a pick subpass");
        let (vert_spv, frag_spv) = pick_spirv();
        let vert = ShaderModule::new(device, vert_spv, "pick.vert")?;
        let frag = ShaderModule::new(device, frag_spv, "pick.frag")?;
        let stage = |stage, module| {
            vk::PipelineShaderStageCreateInfo::default().stage(stage).module(module).name(c"main")
        };
        let stages =
            [stage(vk::ShaderStageFlags::VERTEX, vert.raw), stage(vk::ShaderStageFlags::FRAGMENT, frag.raw)];
        let state = GraphicsState {
            stages: &stages,
            vertex_input: &vk::PipelineVertexInputStateCreateInfo::default(),
            cull: Cull::None,
            samples: 1,
            depth_test: false,
            color_slots: PassAttachment::GEOMETRY.len() as u32,
            layout,
            pass,
            subpass: 1,
        };
        let raw = create_graphics(device, cache, &state)?;
        device.set_name(raw, "pick pipeline");
        Ok(PickPipeline { raw, device: device.clone() })
    }
}

impl Drop for PickPipeline {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU before dropping pipelines.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}

/// A pool with one pick descriptor set, pointing at one target's multisampled geometry images.
pub struct PickInputs {
    pub(crate) set: vk::DescriptorSet,
    pool: vk::DescriptorPool,
    device: Arc<Device>,
}

impl PickInputs {
    /// The set for `layout`, pointing at `views` ([`PassAttachment::GEOMETRY`]'s).
    pub fn new(
        device: &Arc<Device>,
        layout: vk::DescriptorSetLayout,
        views: [vk::ImageView; PassAttachment::GEOMETRY.len()],
    ) -> Result<Self> {
        let count = views.len() as u32;
        let sizes =
            [vk::DescriptorPoolSize { ty: vk::DescriptorType::INPUT_ATTACHMENT, descriptor_count: count }];
        let pool_info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: the device is alive.
        let pool = unsafe { device.raw.create_descriptor_pool(&pool_info, None) }
            .map_err(vk_err("vkCreateDescriptorPool"))?;
        let mut inputs = PickInputs { set: vk::DescriptorSet::null(), pool, device: device.clone() };
        let set_layouts = [layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&set_layouts);
        // SAFETY: the pool has room for this one set.
        inputs.set = unsafe { device.raw.allocate_descriptor_sets(&alloc) }
            .map_err(vk_err("vkAllocateDescriptorSets"))?[0];
        let infos = views.map(|view| {
            [vk::DescriptorImageInfo::default()
                .image_view(view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]
        });
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(binding, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(inputs.set)
                    .dst_binding(binding as u32)
                    .descriptor_type(vk::DescriptorType::INPUT_ATTACHMENT)
                    .image_info(info)
            })
            .collect();
        // SAFETY: the set is new (not in use) and the views are alive input-attachment views.
        unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
        device.set_name(pool, "pick descriptor pool");
        Ok(inputs)
    }
}

impl Drop for PickInputs {
    fn drop(&mut self) {
        // SAFETY: the owner (a target) waits for the GPU first; destroying the pool frees the set.
        unsafe { self.device.raw.destroy_descriptor_pool(self.pool, None) };
    }
}
