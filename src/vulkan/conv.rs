//! Pure translations from vkshade's types to Vulkan's. No side effects, no `unsafe`.

use ash::vk;

use crate::frame::PixelFormat;
use crate::scene::ColorEncoding;
use crate::shading::Cull;

/// The colour attachment format for a pixel format and encoding.
pub fn map_color_format(format: PixelFormat, encoding: ColorEncoding) -> vk::Format {
    match (format, encoding) {
        (PixelFormat::Rgba32Float, _) => vk::Format::R32G32B32A32_SFLOAT,
        (PixelFormat::Rgba8, ColorEncoding::Srgb) => vk::Format::R8G8B8A8_SRGB,
        (PixelFormat::Rgba8, ColorEncoding::Linear) => vk::Format::R8G8B8A8_UNORM,
    }
}

/// Bytes per pixel of a colour attachment format.
pub fn map_bytes_per_pixel(format: vk::Format) -> u64 {
    match format {
        vk::Format::R32G32B32A32_SFLOAT => 16,
        _ => 4,
    }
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
        assert_eq!(map_color_format(PixelFormat::Rgba8, ColorEncoding::Srgb), vk::Format::R8G8B8A8_SRGB);
        assert_eq!(map_color_format(PixelFormat::Rgba8, ColorEncoding::Linear), vk::Format::R8G8B8A8_UNORM);
        assert_eq!(map_samples(4), vk::SampleCountFlags::TYPE_4);
    }
}
