//! Command buffers: a pool, one primary command buffer and its fence. Recording goes through
//! the safe [`Encoder`]; submitting and waiting are separate steps, so that one frame can be
//! on the GPU while the CPU records the next.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::encoder::Encoder;
use crate::error::{Result, vk_err};

/// A reusable command buffer with the fence of its last submission.
pub struct CommandBuffer {
    fence: vk::Fence,
    raw: vk::CommandBuffer,
    pool: vk::CommandPool,
    /// Submitted and not yet waited for: the buffer and what it references are in use.
    pending: bool,
    device: Arc<Device>,
}

impl CommandBuffer {
    /// A pool on the device's graphics queue family, its buffer and a fence, named `name`.
    pub fn new(device: &Arc<Device>, name: &str) -> Result<CommandBuffer> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .flags(vk::CommandPoolCreateFlags::TRANSIENT)
            .queue_family_index(device.queue_family);
        // SAFETY: the device is alive; `Drop` destroys what is created here.
        let pool = unsafe { device.raw.create_command_pool(&pool_info, None) }
            .map_err(vk_err("vkCreateCommandPool"))?;
        let mut commands = CommandBuffer {
            fence: vk::Fence::null(),
            raw: vk::CommandBuffer::null(),
            pool,
            pending: false,
            device: device.clone(),
        };
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: `pool` is alive.
        commands.raw = unsafe { device.raw.allocate_command_buffers(&alloc) }
            .map_err(vk_err("vkAllocateCommandBuffers"))?[0];
        // SAFETY: the device is alive.
        commands.fence = unsafe { device.raw.create_fence(&vk::FenceCreateInfo::default(), None) }
            .map_err(vk_err("vkCreateFence"))?;
        device.set_name(pool, &format!("{name} pool"));
        device.set_name(commands.raw, name);
        device.set_name(commands.fence, &format!("{name} fence"));
        Ok(commands)
    }

    /// Records anew: waits for an earlier submission, resets the pool, begins, lets `record`
    /// fill the buffer through an [`Encoder`], and ends.
    pub fn record<T>(&mut self, record: impl FnOnce(&mut Encoder) -> T) -> Result<T> {
        self.wait()?;
        let device = &self.device.raw;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: nothing is pending (waited above), so the pool's buffer is not in use.
        unsafe {
            device
                .reset_command_pool(self.pool, vk::CommandPoolResetFlags::empty())
                .map_err(vk_err("vkResetCommandPool"))?;
            device.begin_command_buffer(self.raw, &begin).map_err(vk_err("vkBeginCommandBuffer"))?;
        }
        let out = record(&mut Encoder::new(device, self.raw));
        // SAFETY: the buffer is in the recording state begun above.
        unsafe { device.end_command_buffer(self.raw) }.map_err(vk_err("vkEndCommandBuffer"))?;
        Ok(out)
    }

    /// Submits what was recorded; returns without waiting.
    pub fn submit(&mut self) -> Result<()> {
        assert!(!self.pending, "a command buffer is submitted once per recording");
        self.device.submit(self.raw, self.fence)?;
        self.pending = true;
        Ok(())
    }

    /// Waits until the last submission (if any) has completed.
    pub fn wait(&mut self) -> Result<()> {
        if !self.pending {
            return Ok(());
        }
        self.pending = false;
        let device = &self.device.raw;
        // SAFETY: the fence belongs to this device and was submitted with the buffer; it is
        // reset only after the wait, so the next submission starts unsignalled.
        unsafe {
            let waited = device.wait_for_fences(&[self.fence], true, u64::MAX);
            device.reset_fences(&[self.fence]).map_err(vk_err("vkResetFences"))?;
            waited.map_err(vk_err("vkWaitForFences"))
        }
    }

    /// Records, submits and waits: for one-off work such as uploads.
    pub fn run<T>(&mut self, record: impl FnOnce(&mut Encoder) -> T) -> Result<T> {
        let out = self.record(record)?;
        self.submit()?;
        self.wait()?;
        Ok(out)
    }
}

impl Drop for CommandBuffer {
    fn drop(&mut self) {
        // A submission still pending is waited for: its buffer must not be freed under the GPU.
        let _ = self.wait();
        // SAFETY: nothing is pending, so neither the pool's buffer nor the fence is in use.
        unsafe {
            self.device.raw.destroy_fence(self.fence, None);
            self.device.raw.destroy_command_pool(self.pool, None);
        }
    }
}
