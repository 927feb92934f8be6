//! The logical device: one graphics queue, a memory allocator, and debug names for objects.

use std::ffi::CString;
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use super::adapter::AdapterInfo;
use super::instance::Instance;
use crate::error::{Error, Result, vk_err};

/// Device memory is sub-allocated from blocks of this size; larger resources (render targets,
/// big meshes) get blocks of their own.
const MEMORY_BLOCK_BYTES: u64 = 16 << 20;

/// A logical device and its queue. Every object made on it holds an `Arc<Device>`.
pub struct Device {
    allocator: ManuallyDrop<Mutex<Allocator>>,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    /// `VK_EXT_external_memory_host`, enabled where [`AdapterInfo::host_import_alignment`]
    /// is known: buffers then draw from host memory in place ([`super::memory::Buffer::import`]).
    pub(crate) external_memory_host: Option<ash::ext::external_memory_host::Device>,
    pub(crate) raw: ash::Device,
    pub(crate) queue: vk::Queue,
    /// `vkQueueSubmit` needs the queue externally synchronised: submitters take this lock.
    queue_lock: Mutex<()>,
    pub(crate) queue_family: u32,
    /// The physical device this was created on: its name, driver, limits.
    pub info: AdapterInfo,
    pub(crate) instance: Arc<Instance>,
}

impl Device {
    /// Opens `adapter` (from `instance`) with one graphics queue.
    pub fn new(instance: &Arc<Instance>, adapter: &AdapterInfo) -> Result<Arc<Device>> {
        let queue_family = adapter
            .graphics_queue_family
            .ok_or_else(|| Error::NoGraphicsQueue { device: adapter.name.clone() })?;
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let extensions: Vec<*const std::ffi::c_char> = adapter
            .host_import_alignment
            .map(|_| ash::ext::external_memory_host::NAME.as_ptr())
            .into_iter()
            .collect();
        let info =
            vk::DeviceCreateInfo::default().queue_create_infos(&queues).enabled_extension_names(&extensions);
        // SAFETY: `adapter.raw` belongs to `instance`; `info` points at live locals.
        let raw = unsafe { instance.raw.create_device(adapter.raw, &info, None) }
            .map_err(vk_err("vkCreateDevice"))?;
        // SAFETY: the family and index were requested above.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: raw.clone(),
            physical_device: adapter.raw,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: gpu_allocator::AllocationSizes::new(MEMORY_BLOCK_BYTES, MEMORY_BLOCK_BYTES),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing has been created on the device yet.
                unsafe { raw.destroy_device(None) };
                return Err(Error::AllocatorCreation { source: e });
            }
        };
        let debug_utils =
            instance.debug_utils().then(|| ash::ext::debug_utils::Device::new(&instance.raw, &raw));
        let external_memory_host = adapter
            .host_import_alignment
            .map(|_| ash::ext::external_memory_host::Device::new(&instance.raw, &raw));
        let device = Arc::new(Device {
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            debug_utils,
            external_memory_host,
            raw,
            queue,
            queue_lock: Mutex::new(()),
            queue_family,
            info: adapter.clone(),
            instance: instance.clone(),
        });
        device.set_name(device.queue, "graphics queue");
        Ok(device)
    }

    /// The `ash` device (outside the crate: [`crate::vulkan::ash_device`]).
    pub(crate) fn raw(&self) -> &ash::Device {
        &self.raw
    }

    /// The graphics queue and its family index.
    pub fn queue(&self) -> (vk::Queue, u32) {
        (self.queue, self.queue_family)
    }

    /// The allocator, locked.
    pub(crate) fn allocator(&self) -> MutexGuard<'_, Allocator> {
        self.allocator.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Gives `handle` a debug name (shown in validation messages), when debug utils is on.
    pub(crate) fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(utils) = &self.debug_utils else { return };
        let Ok(name) = CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
        // SAFETY: `handle` is a live object of this device. Naming is best effort: a failure
        // only loses the name.
        let _ = unsafe { utils.set_debug_utils_object_name(&info) };
    }

    /// Submits one command buffer to the queue, signalling `fence` when it completes.
    pub(crate) fn submit(&self, buffer: vk::CommandBuffer, fence: vk::Fence) -> Result<()> {
        let buffers = [buffer];
        let submit = [vk::SubmitInfo::default().command_buffers(&buffers)];
        let _queue = self.queue_lock.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: the buffer is fully recorded and not pending, the fence unsignalled (the
        // caller's contract, kept by `CommandBuffer`); the lock serialises queue access.
        unsafe { self.raw.queue_submit(self.queue, &submit, fence) }.map_err(vk_err("vkQueueSubmit"))
    }

    /// Waits until the queue is idle.
    pub fn wait_idle(&self) -> Result<()> {
        let _queue = self.queue_lock.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: the device is alive; the lock keeps submissions out meanwhile.
        unsafe { self.raw.device_wait_idle() }.map_err(vk_err("vkDeviceWaitIdle"))
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: every object made on the device holds an `Arc<Device>`, so all are gone;
        // the allocator frees its memory blocks before the device goes.
        unsafe {
            let _ = self.raw.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}
