//! The offscreen render target: one image per attachment of the render pass (colour, depth,
//! the pass attachments; multisampled when asked, with their single-sample images), the
//! framebuffer binding them, and the pick's descriptor set pointing at the geometry samples.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::memory::{Image, ImageDesc};
use super::pick::PickInputs;
use super::render_pass::{RenderPass, RenderPassDesc, Role};
use crate::error::{Result, vk_err};
use crate::frame::attachments::PassAttachment;

/// A target's size and format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TargetDesc {
    /// Pixels.
    pub width: u32,
    /// Pixels.
    pub height: u32,
    /// The render pass it is drawn in, which fixes its attachments' formats and samples.
    pub pass: RenderPassDesc,
}

/// Images and framebuffer of one render target.
pub struct RenderTarget {
    pub(crate) pick: Option<PickInputs>,
    framebuffer: vk::Framebuffer,
    /// In the render pass's attachment order.
    images: Vec<(Role, Image)>,
    /// What it was built from.
    pub desc: TargetDesc,
    device: Arc<Device>,
}

/// How `role`'s image is used besides as an attachment.
fn usage(desc: &RenderPassDesc, role: Role) -> vk::ImageUsageFlags {
    if desc.read_in_place(role) {
        // What `AdapterInfo::linear_pass_extent` and `linear_color_extent` checked.
        return vk::ImageUsageFlags::empty();
    }
    let ms = desc.multisampled();
    let copy = vk::ImageUsageFlags::TRANSFER_SRC;
    let transient = vk::ImageUsageFlags::TRANSIENT_ATTACHMENT;
    match role {
        Role::Color | Role::Pass(_) if !ms => copy,
        Role::Pass(a) if !a.averaged() => transient | vk::ImageUsageFlags::INPUT_ATTACHMENT,
        Role::Color | Role::Pass(_) => transient,
        Role::Depth if desc.keep_depth && !ms => copy,
        Role::Depth => vk::ImageUsageFlags::empty(),
        Role::ColorResolve | Role::PassSingle(_) => copy,
    }
}

impl RenderTarget {
    /// Creates the images and the framebuffer for `pass`; a pass with a pick subpass needs the
    /// pick's descriptor set layout, `pick_layout`.
    pub fn new(
        device: &Arc<Device>,
        pass: &RenderPass,
        desc: &TargetDesc,
        pick_layout: Option<vk::DescriptorSetLayout>,
    ) -> Result<RenderTarget> {
        let p = &desc.pass;
        let mut images = Vec::new();
        for role in p.roles() {
            let (format, samples) = p.image_format(role);
            let (attachment, aspect) = match role {
                Role::Depth => (vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT, vk::ImageAspectFlags::DEPTH),
                _ => (vk::ImageUsageFlags::COLOR_ATTACHMENT, vk::ImageAspectFlags::COLOR),
            };
            let name = match role {
                Role::Color => "colour target".to_string(),
                Role::Depth => "depth target".to_string(),
                Role::ColorResolve => "resolve target".to_string(),
                Role::Pass(a) => format!("{} target", a.name()),
                Role::PassSingle(a) => format!("{} single-sample target", a.name()),
            };
            let image_desc = ImageDesc {
                name: &name,
                width: desc.width,
                height: desc.height,
                format,
                samples,
                usage: attachment | usage(p, role),
                aspect,
                host_read: p.read_in_place(role),
            };
            images.push((role, Image::new(device, &image_desc)?));
        }
        let views: Vec<_> = images.iter().map(|(_, i)| i.view).collect();
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(pass.raw)
            .attachments(&views)
            .width(desc.width)
            .height(desc.height)
            .layers(1);
        // SAFETY: the views match the render pass's attachments in order, format and samples.
        let framebuffer =
            unsafe { device.raw.create_framebuffer(&info, None) }.map_err(vk_err("vkCreateFramebuffer"))?;
        device.set_name(framebuffer, "framebuffer");
        let mut target =
            RenderTarget { pick: None, framebuffer, images, desc: *desc, device: device.clone() };
        if p.picks() {
            let layout = pick_layout.expect("a pick subpass needs the pick layout");
            let views = PassAttachment::GEOMETRY.map(|a| target.image(Role::Pass(a)).view);
            target.pick = Some(PickInputs::new(device, layout, views)?);
        }
        Ok(target)
    }

    /// The framebuffer.
    pub(crate) fn framebuffer(&self) -> vk::Framebuffer {
        self.framebuffer
    }

    /// The image of `role` (panics if the render pass has none).
    pub(crate) fn image(&self, role: Role) -> &Image {
        &self.images.iter().find(|(r, _)| *r == role).expect("an attachment of the render pass").1
    }

    /// The single-sample image that holds the final values of `role` (`Color` or `Pass`).
    pub(crate) fn output(&self, role: Role) -> &Image {
        self.image(self.desc.pass.output(role))
    }

    /// [`Self::output`], writable.
    pub(crate) fn output_mut(&mut self, role: Role) -> &mut Image {
        let role = self.desc.pass.output(role);
        &mut self.images.iter_mut().find(|(r, _)| *r == role).expect("an attachment of the render pass").1
    }
}

impl Drop for RenderTarget {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU before dropping the target; images go after.
        unsafe { self.device.raw.destroy_framebuffer(self.framebuffer, None) };
    }
}
