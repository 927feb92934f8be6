//! Pure translations from vkshade's types to Vulkan's. No side effects, no `unsafe`.

use ash::vk;

use crate::frame::attachments::{ColorFormat, PassAttachment};
use crate::shading::Cull;

/// The colour attachment's Vulkan format.
pub fn map_color_format(format: ColorFormat) -> vk::Format {
    match format {
        ColorFormat::Unorm8 => vk::Format::R8G8B8A8_UNORM,
        ColorFormat::Srgb8 => vk::Format::R8G8B8A8_SRGB,
        ColorFormat::Float32 => vk::Format::R32G32B32A32_SFLOAT,
    }
}

/// A pass attachment's Vulkan format: four 32-bit floats, or four 32-bit unsigned integers.
pub fn map_pass_format(attachment: PassAttachment) -> vk::Format {
    if attachment.is_integer() { vk::Format::R32G32B32A32_UINT } else { vk::Format::R32G32B32A32_SFLOAT }
}

/// The cull mode.
pub fn map_cull(cull: Cull) -> vk::CullModeFlags {
    match cull {
        Cull::None => vk::CullModeFlags::NONE,
        Cull::Back => vk::CullModeFlags::BACK,
    }
}

/// The sample count flag for 1, 2, 4, … samples.
pub fn map_samples(samples: u32) -> vk::SampleCountFlags {
    vk::SampleCountFlags::from_raw(samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_output_uses_an_srgb_attachment() {
        use crate::frame::PixelFormat;
        use crate::scene::ColorEncoding;
        let format = |p, e| map_color_format(ColorFormat::new(p, e));
        assert_eq!(format(PixelFormat::Rgba8, ColorEncoding::Srgb), vk::Format::R8G8B8A8_SRGB);
        assert_eq!(format(PixelFormat::Rgba8, ColorEncoding::Linear), vk::Format::R8G8B8A8_UNORM);
        assert_eq!(format(PixelFormat::Rgba32Float, ColorEncoding::Srgb), vk::Format::R32G32B32A32_SFLOAT);
        assert_eq!(map_samples(4), vk::SampleCountFlags::TYPE_4);
    }
}
