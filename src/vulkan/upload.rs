//! Uploads through staging: the data of several buffers goes into one host-visible staging
//! buffer, and one submission copies each part into its device-local buffer.

use std::sync::Arc;

use ash::vk;

use super::commands::Commands;
use super::device::Device;
use super::memory::{Buffer, BufferDesc};
use crate::error::Result;

/// One buffer to create and fill.
pub struct Upload<'a> {
    pub name: &'a str,
    pub bytes: &'a [u8],
    pub usage: vk::BufferUsageFlags,
}

/// Creates a device-local buffer per upload and fills it; returns them in order.
pub fn upload(device: &Arc<Device>, commands: &mut Commands, uploads: &[Upload]) -> Result<Vec<Buffer>> {
    const ALIGN: u64 = 16;
    let mut offsets = Vec::with_capacity(uploads.len());
    let mut total = 0u64;
    for u in uploads {
        offsets.push(total);
        total += (u.bytes.len() as u64).div_ceil(ALIGN) * ALIGN;
    }
    let mut staging = Buffer::new(device, &BufferDesc::staging("staging", total.max(ALIGN)))?;
    let mut bytes = vec![0u8; total as usize];
    for (u, &offset) in uploads.iter().zip(&offsets) {
        bytes[offset as usize..offset as usize + u.bytes.len()].copy_from_slice(u.bytes);
    }
    staging.write(&bytes);
    let buffers = uploads
        .iter()
        .map(|u| Buffer::new(device, &BufferDesc::gpu_only(u.name, u.bytes.len() as u64, u.usage)))
        .collect::<Result<Vec<_>>>()?;
    commands.run(|d, cmd| {
        for ((u, &offset), dst) in uploads.iter().zip(&offsets).zip(&buffers) {
            if u.bytes.is_empty() {
                continue;
            }
            let region = [vk::BufferCopy { src_offset: offset, dst_offset: 0, size: u.bytes.len() as u64 }];
            // SAFETY: both buffers are alive and the region lies inside each.
            unsafe { d.cmd_copy_buffer(cmd, staging.raw, dst.raw, &region) };
        }
        // Make the copies visible to vertex input, uniform and storage reads.
        let barrier =
            [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::TRANSFER_WRITE).dst_access_mask(
                vk::AccessFlags::VERTEX_ATTRIBUTE_READ
                    | vk::AccessFlags::INDEX_READ
                    | vk::AccessFlags::SHADER_READ
                    | vk::AccessFlags::UNIFORM_READ,
            )];
        // SAFETY: recording into the command buffer `run` began.
        unsafe {
            d.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::VERTEX_INPUT
                    | vk::PipelineStageFlags::VERTEX_SHADER
                    | vk::PipelineStageFlags::FRAGMENT_SHADER,
                vk::DependencyFlags::empty(),
                &barrier,
                &[],
                &[],
            )
        };
    })?;
    Ok(buffers)
}
