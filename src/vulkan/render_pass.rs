//! The render passes: colour + D32 depth, plus the pass attachments a set of passes needs
//! ([`crate::frame::attachments::PassGroups`]); 1 sample, or 4 samples resolved into single-sample
//! images. With 4 samples and the geometry attachments a second subpass picks one sample of
//! each (`glsl/pick.frag`), since labels and positions must not be averaged. Whatever is copied
//! out ends in `TRANSFER_SRC_OPTIMAL`; single-sample colour and pass images read in place by
//! the host ([`RenderPassDesc::read_in_place`]) end in `GENERAL`.

use std::sync::Arc;

use ash::vk;

use super::conv::{map_color_format, map_pass_format};
use super::device::Device;
use crate::error::{Result, vk_err};
use crate::frame::attachments::{ColorFormat, PassAttachment, PassGroups};

/// The depth format: 32-bit float ([`crate::frame::attachments`]: cleared to `DEPTH_CLEAR`, tested LESS).
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// What the render pass renders into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RenderPassDesc {
    /// The colour attachment's format: RGBA8 sRGB or UNORM, or RGBA32F.
    pub color_format: ColorFormat,
    /// 1 or 4.
    pub samples: u32,
    /// Store depth and leave it ready to copy (single-sample only): asked for, or the coverage
    /// of single-sample terms without the geometry attachments.
    pub keep_depth: bool,
    /// The pass attachments beyond colour and depth.
    pub groups: PassGroups,
    /// The single-sample pass images are linear and host-visible, and the host reads them in
    /// place ([`Self::read_in_place`]); else they are copied into readback buffers.
    pub passes_in_place: bool,
    /// The same for the single-sample colour image.
    pub color_in_place: bool,
}

/// The part an attachment plays, in the order of the render pass's (and framebuffer's)
/// attachments: [`RenderPassDesc::roles`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The colour image drawn into (multisampled with 4 samples).
    Color,
    /// The D32 depth image ([`DEPTH_FORMAT`]), with as many samples as colour.
    Depth,
    /// The single-sample colour image (4 samples).
    ColorResolve,
    /// A pass attachment drawn into (multisampled with 4 samples).
    Pass(PassAttachment),
    /// Its single-sample image (4 samples): resolved for the terms, picked for the geometry.
    PassSingle(PassAttachment),
}

impl RenderPassDesc {
    /// Whether resolve attachments are needed.
    pub fn multisampled(&self) -> bool {
        self.samples > 1
    }

    /// Whether the second subpass picks the geometry attachments' samples.
    pub fn picks(&self) -> bool {
        self.multisampled() && self.groups.geometry
    }

    /// Every attachment, in order.
    pub fn roles(&self) -> Vec<Role> {
        let ms = self.multisampled();
        let mut roles = vec![Role::Color, Role::Depth];
        if ms {
            roles.push(Role::ColorResolve);
        }
        for a in self.groups.attachments() {
            roles.push(Role::Pass(a));
            if ms {
                roles.push(Role::PassSingle(a));
            }
        }
        roles
    }

    /// The index of `role` among the attachments.
    pub fn index(&self, role: Role) -> Option<u32> {
        self.roles().iter().position(|&r| r == role).map(|i| i as u32)
    }

    /// The single-sample image that holds the final values of `role` (`Color` or `Pass`).
    pub fn output(&self, role: Role) -> Role {
        match (self.multisampled(), role) {
            (false, r) => r,
            (true, Role::Color) => Role::ColorResolve,
            (true, Role::Pass(a)) => Role::PassSingle(a),
            (true, r) => r,
        }
    }

    /// Whether `role`'s image holds final colour or pass values that the host reads in place.
    pub fn read_in_place(&self, role: Role) -> bool {
        let single = !self.multisampled();
        match role {
            Role::Color => single && self.color_in_place,
            Role::ColorResolve => self.color_in_place,
            Role::Pass(_) => single && self.passes_in_place,
            Role::PassSingle(_) => self.passes_in_place,
            Role::Depth => false,
        }
    }

    /// The Vulkan format and sample count of `role`'s image.
    pub fn image_format(&self, role: Role) -> (vk::Format, u32) {
        match role {
            Role::Color => (map_color_format(self.color_format), self.samples),
            Role::ColorResolve => (map_color_format(self.color_format), 1),
            Role::Depth => (DEPTH_FORMAT, self.samples),
            Role::Pass(a) => (map_pass_format(a), self.samples),
            Role::PassSingle(a) => (map_pass_format(a), 1),
        }
    }

    /// Whether `role`'s load op clears it. Which pixels no triangle covers the frame reads from
    /// the ID words ([`crate::frame::attachments::id_word`]) or, for the terms alone, the depth
    /// buffer, and gives them the background's values on the host: so the other pass
    /// attachments are not cleared, but for the 4-sample terms (a sample without a triangle
    /// must add zeros to their average). Resolve and pick targets are written in every pixel.
    fn load_clears(&self, role: Role) -> bool {
        match role {
            Role::Color => !self.color_cleared_in_pass(),
            Role::Depth => true,
            Role::Pass(a) => self.pass_clear(a) != PassClear::None,
            Role::ColorResolve | Role::PassSingle(_) => false,
        }
    }

    /// What pass attachment `a` is cleared to.
    pub fn pass_clear(&self, a: PassAttachment) -> PassClear {
        match (self.multisampled(), a) {
            (false, PassAttachment::PositionId) => PassClear::AsColor,
            (true, PassAttachment::PositionId) => PassClear::Zeros,
            (true, a) if a.averaged() => PassClear::Zeros,
            _ => PassClear::None,
        }
    }

    /// Whether the colour attachment is cleared by a clear command at the start of the first
    /// subpass (`super::encoder::Encoder::render_pass`) rather than by its load op: where
    /// pass attachments are cleared to zeros (4 samples). lavapipe clears the attachments a
    /// render pass clears in one go, binned per tile and in parallel, only where they share one
    /// clear value; otherwise one by one, on one thread, before anything is drawn (at 1920x1080
    /// with every pass, a third of the frame).
    pub fn color_cleared_in_pass(&self) -> bool {
        self.groups.attachments().into_iter().any(|a| self.pass_clear(a) == PassClear::Zeros)
    }

    /// The attachment description of `role`.
    fn description(&self, role: Role) -> vk::AttachmentDescription {
        let ms = self.multisampled();
        let (format, samples) = self.image_format(role);
        let load = if self.load_clears(role) {
            vk::AttachmentLoadOp::CLEAR
        } else {
            vk::AttachmentLoadOp::DONT_CARE
        };
        let (store, final_layout) = match role {
            // Read by the host where they lie (only `GENERAL` allows it).
            r if self.read_in_place(r) => (vk::AttachmentStoreOp::STORE, vk::ImageLayout::GENERAL),
            Role::Color | Role::Pass(_) if !ms => {
                (vk::AttachmentStoreOp::STORE, vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
            }
            // Read by the pick subpass, then no longer needed.
            Role::Pass(a) if !a.averaged() => {
                (vk::AttachmentStoreOp::DONT_CARE, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
            }
            Role::Color | Role::Pass(_) => {
                (vk::AttachmentStoreOp::DONT_CARE, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            }
            Role::Depth if self.keep_depth && !ms => {
                (vk::AttachmentStoreOp::STORE, vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
            }
            Role::Depth => {
                (vk::AttachmentStoreOp::DONT_CARE, vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
            }
            Role::ColorResolve | Role::PassSingle(_) => {
                (vk::AttachmentStoreOp::STORE, vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
            }
        };
        vk::AttachmentDescription::default()
            .format(format)
            .samples(vk::SampleCountFlags::from_raw(samples))
            .load_op(load)
            .store_op(store)
            .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
            .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
            .initial_layout(vk::ImageLayout::UNDEFINED)
            .final_layout(final_layout)
    }
}

/// What a pass attachment's load op clears it to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassClear {
    /// Nothing: every pixel that matters is drawn (or resolved, or picked).
    None,
    /// Zeros, float and integer alike.
    Zeros,
    /// The colour attachment's clear value, the same bytes (so that lavapipe clears both in
    /// one go): its alpha's bits are no [`crate::frame::attachments::id_word`] of a drawn pixel.
    AsColor,
}

/// A `VkRenderPass`.
pub struct RenderPass {
    pub(crate) raw: vk::RenderPass,
    /// What it was built from.
    pub desc: RenderPassDesc,
    device: Arc<Device>,
}

/// A reference to attachment `role`, or `VK_ATTACHMENT_UNUSED`.
fn reference(desc: &RenderPassDesc, role: Option<Role>, layout: vk::ImageLayout) -> vk::AttachmentReference {
    let attachment = role.and_then(|r| desc.index(r)).unwrap_or(vk::ATTACHMENT_UNUSED);
    vk::AttachmentReference { attachment, layout }
}

impl RenderPass {
    /// Creates the render pass for `desc`.
    pub fn new(device: &Arc<Device>, desc: &RenderPassDesc) -> Result<RenderPass> {
        let ms = desc.multisampled();
        let attachments: Vec<_> = desc.roles().into_iter().map(|r| desc.description(r)).collect();
        let color_layout = vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL;
        // Subpass 0 draws: slot 0 is colour, slot L the pass attachment at location L.
        let slot = |location: u32| {
            if location == 0 {
                return Some(Role::Color);
            }
            desc.groups.attachments().into_iter().find(|a| a.location() == location).map(Role::Pass)
        };
        let slots = 0..desc.groups.color_slots();
        let color_refs: Vec<_> = slots.clone().map(|l| reference(desc, slot(l), color_layout)).collect();
        let resolve_refs: Vec<_> = slots
            .map(|l| {
                let single = match slot(l) {
                    Some(Role::Color) => Some(Role::ColorResolve),
                    Some(Role::Pass(a)) if a.averaged() => Some(Role::PassSingle(a)),
                    _ => None,
                };
                reference(desc, single, color_layout)
            })
            .collect();
        let depth_ref = reference(desc, Some(Role::Depth), vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        let mut draw = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs)
            .depth_stencil_attachment(&depth_ref);
        if ms {
            draw = draw.resolve_attachments(&resolve_refs);
        }
        // Subpass 1 (picks only) reads the geometry samples and writes one of each.
        let geometry = PassAttachment::GEOMETRY;
        let input_refs =
            geometry.map(|a| reference(desc, Some(Role::Pass(a)), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL));
        let pick_refs = geometry.map(|a| reference(desc, Some(Role::PassSingle(a)), color_layout));
        let pick = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .input_attachments(&input_refs)
            .color_attachments(&pick_refs);
        let subpasses = if desc.picks() { vec![draw, pick] } else { vec![draw] };
        let dependencies = dependencies(desc.picks());
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        // SAFETY: the device is alive and `info` points at live locals.
        let raw =
            unsafe { device.raw.create_render_pass(&info, None) }.map_err(vk_err("vkCreateRenderPass"))?;
        let groups = desc.groups.shader_suffix();
        device.set_name(raw, &format!("render pass {:?} x{} {groups}", desc.color_format, desc.samples));
        Ok(RenderPass { raw, desc: *desc, device: device.clone() })
    }
}

/// Before: the previous frame's copy-out must finish reading before this frame writes.
/// Between (picks): the drawn samples must land before the pick reads them.
/// After: attachment writes (and resolves) must land before the copy to the readback buffers
/// (and before the barrier that makes pass images read in place visible to the host, which
/// waits for the transfer stage too, so as to chain with this one).
fn dependencies(picks: bool) -> Vec<vk::SubpassDependency> {
    let attachment_stages = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
    let attachment_writes =
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
    let to_transfer = |subpass| {
        vk::SubpassDependency::default()
            .src_subpass(subpass)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(attachment_stages)
            .src_access_mask(attachment_writes)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ)
    };
    let mut all = vec![
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(vk::PipelineStageFlags::TRANSFER | attachment_stages)
            .src_access_mask(vk::AccessFlags::empty())
            .dst_stage_mask(attachment_stages)
            .dst_access_mask(attachment_writes | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ),
        to_transfer(0),
    ];
    if picks {
        all.push(
            vk::SubpassDependency::default()
                .src_subpass(0)
                .dst_subpass(1)
                .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
                .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags::FRAGMENT_SHADER)
                .dst_access_mask(vk::AccessFlags::INPUT_ATTACHMENT_READ)
                .dependency_flags(vk::DependencyFlags::BY_REGION),
        );
        all.push(to_transfer(1));
    }
    all
}

impl Drop for RenderPass {
    fn drop(&mut self) {
        // SAFETY: framebuffers and pipelines using it are dropped first (owners' field order).
        unsafe { self.device.raw.destroy_render_pass(self.raw, None) };
    }
}
