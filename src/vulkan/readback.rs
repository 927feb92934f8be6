//! Copying the rendered image (and depth) into host-visible buffers, and turning the bytes
//! into [`Pixels`]. Rows are tightly packed (`buffer_row_length = 0`).

use ash::vk;
use image::{ImageBuffer, Rgba32FImage, RgbaImage};

use super::memory::{Buffer, Image};
use crate::frame::Pixels;

/// Records the copy of a whole single-sample `image` (in `TRANSFER_SRC_OPTIMAL`) to `buffer`,
/// and the barrier that makes it visible to the host.
pub fn record_copy(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    image: &Image,
    buffer: &Buffer,
    extent: (u32, u32),
    aspect: vk::ImageAspectFlags,
) {
    let region = [vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers {
            aspect_mask: aspect,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        })
        .image_extent(vk::Extent3D { width: extent.0, height: extent.1, depth: 1 })];
    let barrier = [vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(vk::AccessFlags::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer.raw)
        .size(vk::WHOLE_SIZE)];
    // SAFETY: recording; the image is in TRANSFER_SRC_OPTIMAL (the render pass's final
    // layout) and the buffer holds the whole image.
    unsafe {
        d.cmd_copy_image_to_buffer(
            cmd,
            image.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer.raw,
            &region,
        );
        d.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            &barrier,
            &[],
        );
    }
}

/// The colour pixels in `buffer`: 4 bytes per pixel for 8-bit formats, 16 for float.
pub fn read_pixels(buffer: &Buffer, width: u32, height: u32, float: bool) -> Pixels {
    let bytes = buffer.mapped();
    if float {
        let floats: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes[..(width * height * 16) as usize]);
        let image: Rgba32FImage = ImageBuffer::from_raw(width, height, floats).expect("size matches");
        Pixels::Rgba32F(image)
    } else {
        let image: RgbaImage =
            ImageBuffer::from_raw(width, height, bytes[..(width * height * 4) as usize].to_vec())
                .expect("size matches");
        Pixels::Rgba8(image)
    }
}

/// The D32 depth values in `buffer`.
pub fn read_depth(buffer: &Buffer, width: u32, height: u32) -> Vec<f32> {
    bytemuck::pod_collect_to_vec(&buffer.mapped()[..(width * height * 4) as usize])
}
