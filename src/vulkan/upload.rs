//! Uploads through staging: the data of several buffers goes into one host-visible staging
//! buffer, and one submission copies each part into its device-local buffer.

use std::sync::Arc;

use ash::vk;

use super::commands::CommandBuffer;
use super::device::Device;
use super::memory::{Buffer, BufferDesc};
use crate::error::Result;

/// One buffer to create and fill.
pub struct Upload<'a> {
    /// Debug name of the buffer; also what an out-of-memory error names.
    pub name: &'a str,
    /// The contents; the buffer is this long.
    pub bytes: &'a [u8],
    /// What the GPU reads it as (vertex, index); transfer destination is added.
    pub usage: vk::BufferUsageFlags,
}

/// Creates a device-local buffer per upload and fills it; returns them in order.
pub fn upload(device: &Arc<Device>, commands: &mut CommandBuffer, uploads: &[Upload]) -> Result<Vec<Buffer>> {
    const ALIGN: u64 = 16;
    let mut offsets = Vec::with_capacity(uploads.len());
    let mut total = 0u64;
    for u in uploads {
        offsets.push(total);
        total += (u.bytes.len() as u64).div_ceil(ALIGN) * ALIGN;
    }
    let mut staging = Buffer::new(device, &BufferDesc::staging("staging", total.max(ALIGN)))?;
    for (u, &offset) in uploads.iter().zip(&offsets) {
        staging.write_at(offset, u.bytes);
    }
    let buffers = uploads
        .iter()
        .map(|u| Buffer::new(device, &BufferDesc::gpu_only(u.name, u.bytes.len() as u64, u.usage)))
        .collect::<Result<Vec<_>>>()?;
    commands.run(|encoder| {
        for ((u, &offset), dst) in uploads.iter().zip(&offsets).zip(&buffers) {
            encoder.copy_buffer(&staging, offset, dst, u.bytes.len() as u64);
        }
        encoder.transfers_to_shader_reads();
    })?;
    Ok(buffers)
}
