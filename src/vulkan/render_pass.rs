//! The one render pass: colour + D32 depth, 1 sample, or 4 samples resolved into a
//! single-sample image. Whatever is read back ends in `TRANSFER_SRC_OPTIMAL`.

use std::sync::Arc;

use ash::vk;

use super::conv::map_color_format;
use super::device::Device;
use crate::attachments::ColorFormat;
use crate::error::{Result, vk_err};

/// The depth format: 32-bit float ([`crate::attachments`]: cleared to `DEPTH_CLEAR`, tested LESS).
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// What the render pass renders into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RenderPassDesc {
    pub color_format: ColorFormat,
    /// 1 or 4.
    pub samples: u32,
    /// Store depth and leave it ready to copy (single-sample only).
    pub keep_depth: bool,
}

impl RenderPassDesc {
    /// Whether a resolve attachment is needed.
    pub fn multisampled(&self) -> bool {
        self.samples > 1
    }
}

/// A `VkRenderPass`.
pub struct RenderPass {
    pub(crate) raw: vk::RenderPass,
    pub desc: RenderPassDesc,
    device: Arc<Device>,
}

impl RenderPass {
    /// Creates the render pass for `desc`.
    pub fn new(device: &Arc<Device>, desc: &RenderPassDesc) -> Result<RenderPass> {
        let ms = desc.multisampled();
        let keep_depth = desc.keep_depth && !ms;
        let samples = vk::SampleCountFlags::from_raw(desc.samples);
        let color = vk::AttachmentDescription::default()
            .format(map_color_format(desc.color_format))
            .samples(samples)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(if ms { vk::AttachmentStoreOp::DONT_CARE } else { vk::AttachmentStoreOp::STORE })
            .initial_layout(vk::ImageLayout::UNDEFINED)
            .final_layout(if ms {
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL
            } else {
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL
            });
        let depth = vk::AttachmentDescription::default()
            .format(DEPTH_FORMAT)
            .samples(samples)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(if keep_depth {
                vk::AttachmentStoreOp::STORE
            } else {
                vk::AttachmentStoreOp::DONT_CARE
            })
            .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
            .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
            .initial_layout(vk::ImageLayout::UNDEFINED)
            .final_layout(if keep_depth {
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL
            } else {
                vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL
            });
        let resolve = vk::AttachmentDescription::default()
            .format(map_color_format(desc.color_format))
            .samples(vk::SampleCountFlags::TYPE_1)
            .load_op(vk::AttachmentLoadOp::DONT_CARE)
            .store_op(vk::AttachmentStoreOp::STORE)
            .initial_layout(vk::ImageLayout::UNDEFINED)
            .final_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
        let mut attachments = vec![color, depth];
        if ms {
            attachments.push(resolve);
        }
        let color_ref =
            [vk::AttachmentReference { attachment: 0, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL }];
        let depth_ref = vk::AttachmentReference {
            attachment: 1,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let resolve_ref =
            [vk::AttachmentReference { attachment: 2, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL }];
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_ref)
            .depth_stencil_attachment(&depth_ref);
        if ms {
            subpass = subpass.resolve_attachments(&resolve_ref);
        }
        let dependencies = dependencies();
        let subpasses = [subpass];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        // SAFETY: the device is alive and `info` points at live locals.
        let raw =
            unsafe { device.raw.create_render_pass(&info, None) }.map_err(vk_err("vkCreateRenderPass"))?;
        device.set_name(raw, &format!("render pass {:?} x{}", desc.color_format, desc.samples));
        Ok(RenderPass { raw, desc: *desc, device: device.clone() })
    }
}

/// Before: the previous frame's copy-out must finish reading before this frame writes.
/// After: attachment writes must land before the copy to the readback buffer reads them.
fn dependencies() -> [vk::SubpassDependency; 2] {
    let attachment_stages = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
    let attachment_writes =
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
    [
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(vk::PipelineStageFlags::TRANSFER | attachment_stages)
            .src_access_mask(vk::AccessFlags::empty())
            .dst_stage_mask(attachment_stages)
            .dst_access_mask(attachment_writes | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ),
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(attachment_stages)
            .src_access_mask(attachment_writes)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ),
    ]
}

impl Drop for RenderPass {
    fn drop(&mut self) {
        // SAFETY: framebuffers and pipelines using it are dropped first (owners' field order).
        unsafe { self.device.raw.destroy_render_pass(self.raw, None) };
    }
}
