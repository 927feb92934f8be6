//! The offscreen render target: colour and depth images (multisampled when asked), the
//! single-sample resolve image, and the framebuffer binding them to the render pass.

use std::sync::Arc;

use ash::vk;

use super::conv::map_color_format;
use super::device::Device;
use super::memory::{Image, ImageDesc};
use super::render_pass::{DEPTH_FORMAT, RenderPass, RenderPassDesc};
use crate::error::{Result, vk_err};

/// A target's size and format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TargetDesc {
    pub width: u32,
    pub height: u32,
    pub pass: RenderPassDesc,
}

/// Images and framebuffer of one render target.
pub struct RenderTarget {
    framebuffer: vk::Framebuffer,
    resolve: Option<Image>,
    pub(crate) depth: Image,
    color: Image,
    pub desc: TargetDesc,
    device: Arc<Device>,
}

impl RenderTarget {
    /// Creates the images and the framebuffer for `pass`.
    pub fn new(device: &Arc<Device>, pass: &RenderPass, desc: &TargetDesc) -> Result<RenderTarget> {
        let ms = desc.pass.multisampled();
        let base = ImageDesc {
            name: "colour target",
            width: desc.width,
            height: desc.height,
            format: map_color_format(desc.pass.color_format),
            samples: desc.pass.samples,
            usage: vk::ImageUsageFlags::COLOR_ATTACHMENT,
            aspect: vk::ImageAspectFlags::COLOR,
        };
        let color = Image::new(
            device,
            &ImageDesc {
                usage: base.usage
                    | if ms {
                        vk::ImageUsageFlags::TRANSIENT_ATTACHMENT
                    } else {
                        vk::ImageUsageFlags::TRANSFER_SRC
                    },
                ..base
            },
        )?;
        let depth_copy = if desc.pass.keep_depth && !ms {
            vk::ImageUsageFlags::TRANSFER_SRC
        } else {
            vk::ImageUsageFlags::empty()
        };
        let depth = Image::new(
            device,
            &ImageDesc {
                name: "depth target",
                format: DEPTH_FORMAT,
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | depth_copy,
                aspect: vk::ImageAspectFlags::DEPTH,
                ..base
            },
        )?;
        let resolve = if ms {
            Some(Image::new(
                device,
                &ImageDesc {
                    name: "resolve target",
                    samples: 1,
                    usage: base.usage | vk::ImageUsageFlags::TRANSFER_SRC,
                    ..base
                },
            )?)
        } else {
            None
        };
        let mut views = vec![color.view, depth.view];
        views.extend(resolve.as_ref().map(|r| r.view));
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
        Ok(RenderTarget { framebuffer, resolve, depth, color, desc: *desc, device: device.clone() })
    }

    /// The framebuffer.
    pub(crate) fn framebuffer(&self) -> vk::Framebuffer {
        self.framebuffer
    }

    /// The single-sample colour image that holds the final pixels.
    pub(crate) fn output(&self) -> &Image {
        self.resolve.as_ref().unwrap_or(&self.color)
    }
}

impl Drop for RenderTarget {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU before dropping the target; images go after.
        unsafe { self.device.raw.destroy_framebuffer(self.framebuffer, None) };
    }
}
