//! Command recording and submission: one pool, one primary command buffer and a fence,
//! used as "record, submit, wait".

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use crate::error::{Result, vk_err};

/// A reusable one-shot command buffer.
pub struct Commands {
    fence: vk::Fence,
    buffer: vk::CommandBuffer,
    pool: vk::CommandPool,
    device: Arc<Device>,
}

impl Commands {
    /// A pool on the device's graphics queue family, its buffer and a fence.
    pub fn new(device: &Arc<Device>) -> Result<Commands> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .flags(vk::CommandPoolCreateFlags::TRANSIENT)
            .queue_family_index(device.queue_family);
        // SAFETY: the device is alive; `Drop` destroys what is created here.
        let pool = unsafe { device.raw.create_command_pool(&pool_info, None) }
            .map_err(vk_err("vkCreateCommandPool"))?;
        let mut commands = Commands {
            fence: vk::Fence::null(),
            buffer: vk::CommandBuffer::null(),
            pool,
            device: device.clone(),
        };
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: `pool` is alive.
        commands.buffer = unsafe { device.raw.allocate_command_buffers(&alloc) }
            .map_err(vk_err("vkAllocateCommandBuffers"))?[0];
        // SAFETY: the device is alive.
        commands.fence = unsafe { device.raw.create_fence(&vk::FenceCreateInfo::default(), None) }
            .map_err(vk_err("vkCreateFence"))?;
        device.set_name(pool, "command pool");
        device.set_name(commands.buffer, "command buffer");
        device.set_name(commands.fence, "submit fence");
        Ok(commands)
    }

    /// Records with `record`, submits to the queue and waits for completion.
    pub fn run(&mut self, record: impl FnOnce(&ash::Device, vk::CommandBuffer)) -> Result<()> {
        let device = &self.device.raw;
        // SAFETY: the previous submission (if any) completed before `run` returned, so the
        // pool's buffer is not in use; the fence is unsignalled (reset after each wait).
        unsafe {
            device
                .reset_command_pool(self.pool, vk::CommandPoolResetFlags::empty())
                .map_err(vk_err("vkResetCommandPool"))?;
            let begin =
                vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device.begin_command_buffer(self.buffer, &begin).map_err(vk_err("vkBeginCommandBuffer"))?;
            record(device, self.buffer);
            device.end_command_buffer(self.buffer).map_err(vk_err("vkEndCommandBuffer"))?;
            let buffers = [self.buffer];
            let submit = [vk::SubmitInfo::default().command_buffers(&buffers)];
            device.queue_submit(self.device.queue, &submit, self.fence).map_err(vk_err("vkQueueSubmit"))?;
            let waited = device.wait_for_fences(&[self.fence], true, u64::MAX);
            device.reset_fences(&[self.fence]).map_err(vk_err("vkResetFences"))?;
            waited.map_err(vk_err("vkWaitForFences"))?;
        }
        Ok(())
    }
}

impl Drop for Commands {
    fn drop(&mut self) {
        // SAFETY: `run` waits for every submission, so nothing is pending.
        unsafe {
            self.device.raw.destroy_fence(self.fence, None);
            self.device.raw.destroy_command_pool(self.pool, None);
        }
    }
}
