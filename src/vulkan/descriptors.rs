//! The scene's descriptor set: `Frame` uniforms, `lights[]`, `materials[]`, `light_products[]`.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::memory::Buffer;
use super::pipeline::PipelineLayout;
use crate::error::{Result, vk_err};
use crate::shader_defines::{BINDING_FRAME, BINDING_LIGHT_PRODUCTS, BINDING_LIGHTS, BINDING_MATERIALS};

/// A pool holding exactly one set, and that set.
pub struct SceneDescriptors {
    pub(crate) set: vk::DescriptorSet,
    pool: vk::DescriptorPool,
    device: Arc<Device>,
}

impl SceneDescriptors {
    /// Allocates the set and points it at the buffers: frame, lights, materials, light products.
    pub fn new(device: &Arc<Device>, layout: &PipelineLayout, buffers: [&Buffer; 4]) -> Result<Self> {
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER, descriptor_count: 1 },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 3 },
        ];
        let pool_info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: the device is alive.
        let pool = unsafe { device.raw.create_descriptor_pool(&pool_info, None) }
            .map_err(vk_err("vkCreateDescriptorPool"))?;
        let mut descriptors =
            SceneDescriptors { set: vk::DescriptorSet::null(), pool, device: device.clone() };
        let set_layouts = [layout.set_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&set_layouts);
        // SAFETY: the pool has room for this one set.
        descriptors.set = unsafe { device.raw.allocate_descriptor_sets(&alloc) }
            .map_err(vk_err("vkAllocateDescriptorSets"))?[0];
        let info =
            |b: &Buffer| [vk::DescriptorBufferInfo { buffer: b.raw, offset: 0, range: vk::WHOLE_SIZE }];
        let [f, l, m, k] = buffers.map(info);
        let set = descriptors.set;
        let writes = [
            (BINDING_FRAME, vk::DescriptorType::UNIFORM_BUFFER, &f),
            (BINDING_LIGHTS, vk::DescriptorType::STORAGE_BUFFER, &l),
            (BINDING_MATERIALS, vk::DescriptorType::STORAGE_BUFFER, &m),
            (BINDING_LIGHT_PRODUCTS, vk::DescriptorType::STORAGE_BUFFER, &k),
        ]
        .map(|(binding, ty, buffer)| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(binding)
                .descriptor_type(ty)
                .buffer_info(buffer)
        });
        // SAFETY: the set and buffers are alive; the types match the layout.
        unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
        device.set_name(pool, "scene descriptor pool");
        device.set_name(descriptors.set, "scene descriptor set");
        Ok(descriptors)
    }
}

impl Drop for SceneDescriptors {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU first; destroying the pool frees the set.
        unsafe { self.device.raw.destroy_descriptor_pool(self.pool, None) };
    }
}
