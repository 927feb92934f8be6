//! Buffers the GPU reads, filled once by the CPU. Their contents are written straight into
//! where they end up, never built in host memory first, or not written at all:
//!
//! - [`UploadPath::InPlace`], where the device has device-local memory the host can map
//!   ([`super::memory::writes_in_place`]: lavapipe, integrated GPUs, resizable BAR): each
//!   buffer is made there and written through its mapping; the submission that first reads
//!   it makes the writes visible (the memory is coherent). A buffer whose contents already
//!   lie in host memory ([`Upload::shared`]: a mesh's own positions, normals, indices) is,
//!   on a device that imports host memory (lavapipe), that memory itself
//!   ([`Buffer::import`]): nothing is copied;
//! - [`UploadPath::Staged`] elsewhere: every buffer's contents are written into one
//!   host-visible staging buffer, and one submission copies each part into its device-local
//!   buffer.

use std::sync::Arc;

use ash::vk;

use super::commands::CommandBuffer;
use super::device::Device;
use super::memory::{Buffer, BufferDesc, HostBytes};
use crate::error::Result;

/// How the contents reach the buffers (see the module's text).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UploadPath {
    /// Written through the buffers' own mapping, in device-local host-visible memory.
    InPlace,
    /// Written into a staging buffer and copied by the GPU.
    Staged,
}

/// One buffer to create and fill.
pub struct Upload<'a> {
    /// Debug name of the buffer; also what an out-of-memory error names.
    pub name: &'a str,
    /// Its length in bytes.
    pub size: u64,
    /// What the GPU reads it as (vertex, index); transfer destination is added where staged.
    pub usage: vk::BufferUsageFlags,
    /// Writes the contents into the `size` bytes it is given: mapped memory, aligned for
    /// 4-byte values (vkshade's vertex data is all `f32` and `u32`), maybe write-combined
    /// (written once, never read back).
    pub fill: Fill<'a>,
    /// The contents where they already lie ([`Upload::shared`]), for a device to read in
    /// place; `fill` copies them elsewhere.
    host: Option<Box<dyn HostBytes>>,
}

/// What writes an [`Upload`]'s bytes.
pub type Fill<'a> = Box<dyn FnOnce(&mut [u8]) + 'a>;

impl<'a> Upload<'a> {
    /// A buffer of `count` values of `T`, written by `fill`.
    pub fn of<T: bytemuck::Pod>(
        name: &'a str,
        count: usize,
        usage: vk::BufferUsageFlags,
        fill: impl FnOnce(&mut [T]) + 'a,
    ) -> Self {
        let size = (count * size_of::<T>()) as u64;
        let fill = Box::new(move |bytes: &mut [u8]| fill(bytemuck::cast_slice_mut(bytes)));
        Upload { name, size, usage, fill, host: None }
    }

    /// A buffer whose contents are `part(owner)`, a part of a value shared through an `Arc`
    /// (a mesh's positions): where the device imports host memory, those very bytes, read in
    /// place by a buffer that holds `owner` ([`Buffer::import`]); else a copy of them.
    pub fn shared<O: Send + Sync + 'static, T: bytemuck::Pod>(
        name: &'a str,
        owner: &Arc<O>,
        part: fn(&O) -> &[T],
        usage: vk::BufferUsageFlags,
    ) -> Self {
        let size = std::mem::size_of_val(part(owner)) as u64;
        let copied = (owner.clone(), part);
        let fill = Box::new(move |bytes: &mut [u8]| bytes.copy_from_slice(copied.bytes()));
        Upload { name, size, usage, fill, host: Some(Box::new((owner.clone(), part))) }
    }
}

/// Creates a device-local buffer per upload and fills it by `path`; returns them in order.
pub fn upload(
    device: &Arc<Device>,
    commands: &mut CommandBuffer,
    uploads: Vec<Upload>,
    path: UploadPath,
) -> Result<Vec<Buffer>> {
    if path == UploadPath::InPlace {
        let write = |u: Upload| {
            if let Some(host) = u.host {
                if let Some(buffer) = Buffer::import(device, u.name, host, u.usage)? {
                    return Ok(buffer);
                }
            }
            let mut buffer = Buffer::new(device, &BufferDesc::gpu_mapped(u.name, u.size, u.usage))?;
            (u.fill)(buffer.mapped_mut());
            Ok(buffer)
        };
        return uploads.into_iter().map(write).collect();
    }
    const ALIGN: u64 = 16;
    let mut offsets = Vec::with_capacity(uploads.len());
    let mut total = 0u64;
    for u in &uploads {
        offsets.push(total);
        total += u.size.div_ceil(ALIGN) * ALIGN;
    }
    let buffers = uploads
        .iter()
        .map(|u| Buffer::new(device, &BufferDesc::gpu_only(u.name, u.size, u.usage)))
        .collect::<Result<Vec<_>>>()?;
    let mut staging = Buffer::new(device, &BufferDesc::staging("staging", total.max(ALIGN)))?;
    let sizes: Vec<u64> = uploads.iter().map(|u| u.size).collect();
    let mapped = staging.mapped_mut();
    for (u, &offset) in uploads.into_iter().zip(&offsets) {
        (u.fill)(&mut mapped[offset as usize..(offset + u.size) as usize]);
    }
    commands.run(|encoder| {
        for ((&size, &offset), dst) in sizes.iter().zip(&offsets).zip(&buffers) {
            encoder.copy_buffer(&staging, offset, dst, size);
        }
        encoder.transfers_to_shader_reads();
    })?;
    Ok(buffers)
}
