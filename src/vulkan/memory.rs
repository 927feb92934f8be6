//! Buffers and images with their memory (sub-allocated by `gpu-allocator`), described first
//! and then created; each frees itself on drop.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::device::Device;
use crate::error::{Error, Result, vk_err};

/// Where a buffer lives, by what it is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemoryUse {
    /// Read by the GPU only; filled through a staging buffer.
    GpuOnly,
    /// Read by the GPU, written once by the CPU through its mapping: device-local memory
    /// that is also host-visible (`writes_in_place` says whether the device has it).
    GpuMapped,
    /// Written by the CPU, read by the GPU (staging, uniforms).
    Upload,
    /// Written by the GPU, read back by the CPU.
    Readback,
}

/// A buffer to create.
#[derive(Debug, Clone, Copy)]
pub struct BufferDesc<'a> {
    /// Debug name of the buffer and its allocation; also what an out-of-memory error names.
    pub name: &'a str,
    /// Bytes the caller uses (the `VkBuffer` is at least 4, as Vulkan wants non-zero).
    pub size: u64,
    /// What the GPU does with it (vertex, index, uniform, transfer source or destination).
    pub usage: vk::BufferUsageFlags,
    /// Who reads and writes it, which picks the memory type.
    pub memory: MemoryUse,
}

impl<'a> BufferDesc<'a> {
    /// A host-visible source of transfers.
    pub fn staging(name: &'a str, size: u64) -> Self {
        BufferDesc { name, size, usage: vk::BufferUsageFlags::TRANSFER_SRC, memory: MemoryUse::Upload }
    }

    /// A device-local buffer of `usage`, filled by a transfer.
    pub fn gpu_only(name: &'a str, size: u64, usage: vk::BufferUsageFlags) -> Self {
        let usage = usage | vk::BufferUsageFlags::TRANSFER_DST;
        BufferDesc { name, size, usage, memory: MemoryUse::GpuOnly }
    }

    /// A device-local, host-visible buffer of `usage`, written in place through
    /// [`Buffer::mapped_mut`]; only where `writes_in_place`.
    pub fn gpu_mapped(name: &'a str, size: u64, usage: vk::BufferUsageFlags) -> Self {
        BufferDesc { name, size, usage, memory: MemoryUse::GpuMapped }
    }

    /// A host-visible destination of transfers.
    pub fn readback(name: &'a str, size: u64) -> Self {
        BufferDesc { name, size, usage: vk::BufferUsageFlags::TRANSFER_DST, memory: MemoryUse::Readback }
    }
}

/// Bytes in host memory that a buffer can read in place ([`Buffer::import`]), which holds
/// this for as long as it lives: the same bytes, unchanged, at every call. Implemented for a
/// part of a value shared through an `Arc` (`(Arc<O>, fn(&O) -> &[T])`), which stays allocated
/// while the buffer holds the `Arc` and, shared, is never changed.
pub trait HostBytes: Send + Sync {
    /// The bytes.
    fn bytes(&self) -> &[u8];
}

impl<O: Send + Sync, T: bytemuck::Pod> HostBytes for (Arc<O>, fn(&O) -> &[T]) {
    fn bytes(&self) -> &[u8] {
        bytemuck::cast_slice((self.1)(&self.0))
    }
}

/// A buffer and its memory.
pub struct Buffer {
    allocation: Option<Allocation>,
    /// Host memory imported for this buffer alone ([`Buffer::import`]); null otherwise.
    imported: vk::DeviceMemory,
    /// What `imported` lies in, held until the memory is freed (fields drop after `drop`).
    host: Option<Box<dyn HostBytes>>,
    pub(crate) raw: vk::Buffer,
    /// [`BufferDesc::size`]: the bytes [`Buffer::mapped`] exposes, not the allocation's size.
    pub size: u64,
    /// Where in the `VkBuffer` the contents begin: 0, except for an imported buffer, which
    /// covers whole pages around them. Binding the buffer binds from here.
    pub offset: u64,
    device: Arc<Device>,
}

impl Buffer {
    /// Creates and binds a buffer.
    pub fn new(device: &Arc<Device>, desc: &BufferDesc) -> Result<Buffer> {
        let info = vk::BufferCreateInfo::default()
            .size(desc.size.max(4))
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let mut buffer = Buffer::unbound(device, desc.name, &info, desc.size, 0)?;
        let raw = buffer.raw;
        // SAFETY: `raw` was just created on this device.
        let mut requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        if desc.memory == MemoryUse::GpuMapped {
            // Only the device-local host-visible types; should the buffer accept none of them
            // (no driver is known to), any host-visible type still takes the writes.
            let in_place = requirements.memory_type_bits & mapped_device_local_types(device);
            if in_place != 0 {
                requirements.memory_type_bits = in_place;
            }
        }
        let scheme = AllocationScheme::GpuAllocatorManaged;
        let allocation = allocate(device, desc.name, requirements, location(desc.memory), true, scheme)?;
        // SAFETY: the memory is only bound here and freed in `Drop`, after the buffer.
        let (memory, offset) = (unsafe { allocation.memory() }, allocation.offset());
        buffer.allocation = Some(allocation);
        // SAFETY: the allocation satisfies `requirements` and is not bound elsewhere.
        unsafe { device.raw.bind_buffer_memory(raw, memory, offset) }.map_err(oom_or(
            device,
            desc.name,
            requirements.size,
            "vkBindBufferMemory",
        ))?;
        device.set_name(raw, desc.name);
        Ok(buffer)
    }

    /// A buffer of `usage` whose contents are `host`'s bytes where they lie, with no copy, on
    /// a device that imports host memory ([`AdapterInfo::host_import_alignment`]: lavapipe):
    /// the whole pages around them imported as its memory, the bytes at [`Buffer::offset`];
    /// the buffer holds `host` until that memory is freed. `Ok(None)` where the device imports
    /// none, there are no bytes, or the pages cannot back a buffer of `usage`: the caller
    /// writes a buffer instead.
    ///
    /// [`AdapterInfo::host_import_alignment`]: super::adapter::AdapterInfo::host_import_alignment
    pub fn import(
        device: &Arc<Device>,
        name: &str,
        host: Box<dyn HostBytes>,
        usage: vk::BufferUsageFlags,
    ) -> Result<Option<Buffer>> {
        let (Some(ext), Some(align)) = (&device.external_memory_host, device.info.host_import_alignment)
        else {
            return Ok(None);
        };
        let bytes = host.bytes();
        if bytes.is_empty() {
            return Ok(None);
        }
        // The pages holding the bytes: mapped (readable and writable) for as long as any byte
        // of them is allocated, which `host`, held by the buffer, keeps them.
        let address = bytes.as_ptr() as u64;
        let start = address & !(align - 1);
        let size = (address + bytes.len() as u64).next_multiple_of(align) - start;
        let (len, pointer) = (bytes.len() as u64, start as usize as *mut std::ffi::c_void);
        let handle = vk::ExternalMemoryHandleTypeFlags::HOST_ALLOCATION_EXT;
        let mut properties = vk::MemoryHostPointerPropertiesEXT::default();
        // SAFETY: `pointer` is aligned to `minImportedHostPointerAlignment` and points at
        // mapped host memory; `properties` is a complete output structure.
        unsafe {
            (ext.fp().get_memory_host_pointer_properties_ext)(
                device.raw.handle(),
                handle,
                pointer,
                &mut properties,
            )
        }
        .result()
        .map_err(vk_err("vkGetMemoryHostPointerPropertiesEXT"))?;
        let mut external = vk::ExternalMemoryBufferCreateInfo::default().handle_types(handle);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .push_next(&mut external);
        let mut buffer = Buffer::unbound(device, name, &info, len, address - start)?;
        let raw = buffer.raw;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let types = requirements.memory_type_bits & properties.memory_type_bits;
        if types == 0 || requirements.size > size {
            return Ok(None);
        }
        let mut import =
            vk::ImportMemoryHostPointerInfoEXT::default().handle_type(handle).host_pointer(pointer);
        let allocate = vk::MemoryAllocateInfo::default()
            .allocation_size(size)
            .memory_type_index(types.trailing_zeros())
            .push_next(&mut import);
        // SAFETY: the pointer and size are multiples of the import alignment, the type one the
        // pointer allows; the buffer holds `host`, so the pages stay allocated while the
        // memory exists, and the bytes unchanged.
        buffer.imported = unsafe { device.raw.allocate_memory(&allocate, None) }.map_err(oom_or(
            device,
            name,
            size,
            "vkAllocateMemory",
        ))?;
        buffer.host = Some(host);
        // SAFETY: the memory is this buffer's alone, as large as its requirements.
        unsafe { device.raw.bind_buffer_memory(raw, buffer.imported, 0) }.map_err(oom_or(
            device,
            name,
            size,
            "vkBindBufferMemory",
        ))?;
        device.set_name(raw, name);
        Ok(Some(buffer))
    }

    /// Whether its memory is host memory imported in place ([`Buffer::import`]).
    pub fn is_imported(&self) -> bool {
        self.imported != vk::DeviceMemory::null()
    }

    /// The `VkBuffer` of `info`, with no memory yet: `size` bytes of contents from `offset`.
    /// Dropped, it destroys the buffer (and whatever memory is bound by then).
    fn unbound(
        device: &Arc<Device>,
        name: &str,
        info: &vk::BufferCreateInfo,
        size: u64,
        offset: u64,
    ) -> Result<Buffer> {
        // SAFETY: the device is alive and `info` is complete.
        let raw = unsafe { device.raw.create_buffer(info, None) }.map_err(oom_or(
            device,
            name,
            info.size,
            "vkCreateBuffer",
        ))?;
        let imported = vk::DeviceMemory::null();
        Ok(Buffer { allocation: None, imported, host: None, raw, size, offset, device: device.clone() })
    }

    /// The `VkBuffer`.
    pub fn raw(&self) -> vk::Buffer {
        self.raw
    }

    /// The mapped bytes of an `Upload`, `GpuMapped` or `Readback` buffer.
    pub fn mapped(&self) -> &[u8] {
        let slice = self.allocation.as_ref().and_then(Allocation::mapped_slice);
        &slice.expect("only host-visible buffers are mapped")[..self.size as usize]
    }

    /// The mapped bytes, writable (host-visible buffers only). A `GpuMapped` buffer's may be
    /// write-combined: write them in order and never read them.
    pub fn mapped_mut(&mut self) -> &mut [u8] {
        let size = self.size as usize;
        let slice = self.allocation.as_mut().and_then(Allocation::mapped_slice_mut);
        &mut slice.expect("only host-visible buffers are mapped")[..size]
    }

    /// Copies `bytes` to the start of an `Upload` buffer.
    pub fn write(&mut self, bytes: &[u8]) {
        self.write_at(0, bytes);
    }

    /// Copies `bytes` into an `Upload` buffer at `offset`.
    pub fn write_at(&mut self, offset: u64, bytes: &[u8]) {
        let slice = self.allocation.as_mut().and_then(Allocation::mapped_slice_mut);
        let start = offset as usize;
        slice.expect("only host-visible buffers are mapped")[start..start + bytes.len()]
            .copy_from_slice(bytes);
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU before dropping resources it used.
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
        if let Some(a) = self.allocation.take() {
            let _ = self.device.allocator().free(a);
        }
        if self.imported != vk::DeviceMemory::null() {
            // SAFETY: the memory was imported for this buffer alone, destroyed above.
            unsafe { self.device.raw.free_memory(self.imported, None) };
        }
    }
}

/// A 2D image to create, with one view of all of it.
#[derive(Debug, Clone, Copy)]
pub struct ImageDesc<'a> {
    /// Debug name of the image and its memory; also what an out-of-memory error names.
    pub name: &'a str,
    /// Texels.
    pub width: u32,
    /// Texels.
    pub height: u32,
    /// The texel format (an attachment format of `crate::frame::attachments`).
    pub format: vk::Format,
    /// Samples per texel, a `VkSampleCountFlagBits` value: 1 or 4.
    pub samples: u32,
    /// What the image is used as (attachment, transfer source).
    pub usage: vk::ImageUsageFlags,
    /// The aspect its view covers: colour or depth.
    pub aspect: vk::ImageAspectFlags,
    /// Linear tiling in host-visible memory, so that the host reads it in place (single-sample
    /// colour attachments in `GENERAL` layout only); else optimal tiling in device-local memory.
    pub host_read: bool,
}

/// An image, its memory and a view.
pub struct Image {
    pub(crate) view: vk::ImageView,
    /// Where the texels of a `host_read` image lie in its mapped memory.
    host_layout: Option<vk::SubresourceLayout>,
    allocation: Option<Allocation>,
    pub(crate) raw: vk::Image,
    /// As created ([`ImageDesc::format`]).
    pub format: vk::Format,
    /// Texels, as created.
    pub width: u32,
    /// Texels, as created.
    pub height: u32,
    device: Arc<Device>,
}

impl Image {
    /// Creates an image with dedicated memory, and its view.
    pub fn new(device: &Arc<Device>, desc: &ImageDesc) -> Result<Image> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.width, height: desc.height, depth: 1 })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::from_raw(desc.samples))
            .tiling(if desc.host_read { vk::ImageTiling::LINEAR } else { vk::ImageTiling::OPTIMAL })
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let estimate = u64::from(desc.width) * u64::from(desc.height) * u64::from(desc.samples) * 16;
        // SAFETY: the device is alive and `info` is complete.
        let raw = unsafe { device.raw.create_image(&info, None) }.map_err(oom_or(
            device,
            desc.name,
            estimate,
            "vkCreateImage",
        ))?;
        let mut image = Image {
            view: vk::ImageView::null(),
            host_layout: None,
            allocation: None,
            raw,
            format: desc.format,
            width: desc.width,
            height: desc.height,
            device: device.clone(),
        };
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let scheme = AllocationScheme::DedicatedImage(raw);
        let location = if desc.host_read { MemoryLocation::GpuToCpu } else { MemoryLocation::GpuOnly };
        let allocation = allocate(device, desc.name, requirements, location, desc.host_read, scheme)?;
        // SAFETY: the memory is only bound here and freed in `Drop`, after the image.
        let (memory, offset) = (unsafe { allocation.memory() }, allocation.offset());
        image.allocation = Some(allocation);
        // SAFETY: the allocation satisfies `requirements` and is not bound elsewhere.
        unsafe { device.raw.bind_image_memory(raw, memory, offset) }.map_err(oom_or(
            device,
            desc.name,
            requirements.size,
            "vkBindImageMemory",
        ))?;
        if desc.host_read {
            let subresource = vk::ImageSubresource { aspect_mask: desc.aspect, mip_level: 0, array_layer: 0 };
            // SAFETY: a linear image's one level and layer.
            image.host_layout = Some(unsafe { device.raw.get_image_subresource_layout(raw, subresource) });
        }
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(desc.format)
            .subresource_range(subresource_range(desc.aspect));
        // SAFETY: `raw` is bound to memory; the range covers its one level and layer.
        image.view =
            unsafe { device.raw.create_image_view(&view_info, None) }.map_err(vk_err("vkCreateImageView"))?;
        device.set_name(raw, desc.name);
        device.set_name(image.view, &format!("{} view", desc.name));
        Ok(image)
    }
}

impl Image {
    /// The `VkImage` and its `VkImageView`.
    pub fn raw(&self) -> (vk::Image, vk::ImageView) {
        (self.raw, self.view)
    }

    /// The mapped texels of a `host_read` image and the bytes from one row's start to the
    /// next's (`rowPitch`, at least a row's bytes). Valid once the GPU's writes were made
    /// visible to the host and have completed.
    pub fn mapped_rows(&self) -> (&[u8], usize) {
        let layout = self.host_layout.expect("only host_read images are read in place");
        let slice = self.allocation.as_ref().and_then(Allocation::mapped_slice);
        let memory = slice.expect("host_read images are mapped");
        let (offset, size) = (layout.offset as usize, layout.size as usize);
        (&memory[offset..offset + size], layout.row_pitch as usize)
    }

    /// [`Self::mapped_rows`], writable: the host may change the texels of a completed frame
    /// before it reads them (the next frame's render pass overwrites them).
    pub fn mapped_rows_mut(&mut self) -> (&mut [u8], usize) {
        let layout = self.host_layout.expect("only host_read images are read in place");
        let slice = self.allocation.as_mut().and_then(Allocation::mapped_slice_mut);
        let memory = slice.expect("host_read images are mapped");
        let (offset, size) = (layout.offset as usize, layout.size as usize);
        (&mut memory[offset..offset + size], layout.row_pitch as usize)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU before dropping resources it used.
        unsafe {
            self.device.raw.destroy_image_view(self.view, None);
            self.device.raw.destroy_image(self.raw, None);
        }
        if let Some(a) = self.allocation.take() {
            let _ = self.device.allocator().free(a);
        }
    }
}

/// The whole of a one-level, one-layer image.
pub fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// Whether buffers the GPU reads can be device-local and written by the CPU in place
/// ([`MemoryUse::GpuMapped`]), with no staging copy: where a device-local, host-visible and
/// coherent memory type lies in the device's largest device-local heap. That is all memory of
/// lavapipe and of integrated GPUs, and a discrete GPU's with resizable BAR; not the 256 MiB
/// window of a discrete GPU without it, which is too small to hold meshes.
pub fn writes_in_place(device: &Device) -> bool {
    mapped_device_local_types(device) != 0
}

/// The bit of each memory type [`writes_in_place`] would write into.
fn mapped_device_local_types(device: &Device) -> u32 {
    let wanted = vk::MemoryPropertyFlags::DEVICE_LOCAL
        | vk::MemoryPropertyFlags::HOST_VISIBLE
        | vk::MemoryPropertyFlags::HOST_COHERENT;
    // SAFETY: the physical device belongs to the device's instance.
    let memory = unsafe { device.instance.raw.get_physical_device_memory_properties(device.info.raw) };
    let types = &memory.memory_types[..memory.memory_type_count as usize];
    let in_largest_heap = |t: &vk::MemoryType| {
        let heap = memory.memory_heaps[t.heap_index as usize];
        heap.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL) && heap.size >= device.info.device_local_bytes
    };
    let mapped = |t: &vk::MemoryType| t.property_flags.contains(wanted) && in_largest_heap(t);
    types.iter().enumerate().filter(|(_, t)| mapped(t)).fold(0, |bits, (i, _)| bits | 1 << i)
}

fn location(memory: MemoryUse) -> MemoryLocation {
    match memory {
        MemoryUse::GpuOnly => MemoryLocation::GpuOnly,
        MemoryUse::Upload | MemoryUse::GpuMapped => MemoryLocation::CpuToGpu,
        MemoryUse::Readback => MemoryLocation::GpuToCpu,
    }
}

fn allocate(
    device: &Device,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
    allocation_scheme: AllocationScheme,
) -> Result<Allocation> {
    let desc = AllocationCreateDesc { name, requirements, location, linear, allocation_scheme };
    device.allocator().allocate(&desc).map_err(|e| match e {
        gpu_allocator::AllocationError::OutOfMemory => Error::OutOfDeviceMemory {
            what: name.to_string(),
            bytes: requirements.size,
            device: device.info.name.clone(),
        },
        source => Error::Allocation { what: name.to_string(), source },
    })
}

/// Maps a creation failure: out-of-memory results become [`Error::OutOfDeviceMemory`].
fn oom_or<'a>(
    device: &'a Device,
    what: &'a str,
    bytes: u64,
    call: &'static str,
) -> impl Fn(vk::Result) -> Error + 'a {
    move |result| match result {
        vk::Result::ERROR_OUT_OF_DEVICE_MEMORY | vk::Result::ERROR_OUT_OF_HOST_MEMORY => {
            Error::OutOfDeviceMemory { what: what.to_string(), bytes, device: device.info.name.clone() }
        }
        result => Error::Vulkan { call, result },
    }
}
