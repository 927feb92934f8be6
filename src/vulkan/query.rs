//! Timestamp queries: the `VkQueryPool` a frame slot writes timestamps into between the parts
//! of its draws ([`super::adapter::AdapterInfo::draws_in_parts`]). Their values are never
//! read: on lavapipe, writing one is what hands the triangles binned so far to the rasterizer
//! threads, so that a frame's rasterizing overlaps the shading and binning of its later parts.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use crate::error::{Result, vk_err};

/// A pool of `count` timestamp queries, reset at the start of every frame that writes them.
pub struct TimestampQueries {
    pub(crate) raw: vk::QueryPool,
    /// Queries in the pool.
    pub count: u32,
    device: Arc<Device>,
}

impl TimestampQueries {
    /// A pool of `count` timestamp queries, named `name`.
    pub fn new(device: &Arc<Device>, name: &str, count: u32) -> Result<TimestampQueries> {
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(count);
        // SAFETY: the device is alive; `Drop` destroys the pool.
        let raw =
            unsafe { device.raw.create_query_pool(&info, None) }.map_err(vk_err("vkCreateQueryPool"))?;
        device.set_name(raw, name);
        Ok(TimestampQueries { raw, count, device: device.clone() })
    }
}

impl Drop for TimestampQueries {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU before dropping what its commands use.
        unsafe { self.device.raw.destroy_query_pool(self.raw, None) };
    }
}
