//! A view's descriptor set: the `Frame` uniform block, `lights[]`, the `MaterialRow` blocks
//! (one bound per draw, by a dynamic offset) and `light_products[]`, all regions of one
//! host-visible view buffer that a frame slot writes before each frame.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::memory::Buffer;
use super::pipeline::PipelineLayout;
use crate::draw::gpu_types::MaterialRowBlock;
use crate::error::{Result, vk_err};
use crate::shading::defines::{BINDING_FRAME, BINDING_LIGHT_PRODUCTS, BINDING_LIGHTS, BINDING_MATERIAL_ROW};

/// A byte range of a buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    /// Bytes from the buffer's start; a multiple of [`ViewRegions::ALIGN`] in a view buffer.
    pub offset: u64,
    /// Bytes.
    pub size: u64,
}

/// Where each binding's data lies in the view buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewRegions {
    /// The `Frame` uniform block (`FrameUniforms`), std140: `BINDING_FRAME`.
    pub frame: Region,
    /// The lights in world space: `BINDING_LIGHTS`.
    pub lights: Region,
    /// The `MaterialRow` blocks, 1024 bytes (`MaterialRowBlock::STRIDE`) apart:
    /// `BINDING_MATERIAL_ROW`, one block at a time.
    pub material_rows: Region,
    /// Each material's coefficients times each light's intensities: `BINDING_LIGHT_PRODUCTS`.
    pub light_products: Region,
}

impl ViewRegions {
    /// Offsets are multiples of this: 256 is the largest `minUniformBufferOffsetAlignment` and
    /// `minStorageBufferOffsetAlignment` the Vulkan spec allows, so it suits every device.
    pub const ALIGN: u64 = 256;

    /// Consecutive aligned regions of these sizes (none may be 0: a binding cannot be empty).
    pub fn packed(sizes: [u64; 4]) -> ViewRegions {
        let mut offset = 0;
        let [frame, lights, material_rows, light_products] = sizes.map(|size| {
            assert!(size > 0, "descriptor ranges are not empty");
            let region = Region { offset, size };
            offset += size.div_ceil(Self::ALIGN) * Self::ALIGN;
            region
        });
        ViewRegions { frame, lights, material_rows, light_products }
    }

    /// Bytes of a buffer holding every region.
    pub fn total(&self) -> u64 {
        self.light_products.offset + self.light_products.size
    }
}

/// A pool holding exactly one set, and that set.
pub struct ViewDescriptors {
    pub(crate) set: vk::DescriptorSet,
    pool: vk::DescriptorPool,
    device: Arc<Device>,
}

impl ViewDescriptors {
    /// Allocates the set for `layout`'s set 0; [`Self::point_at`] fills it.
    pub fn new(device: &Arc<Device>, layout: &PipelineLayout) -> Result<Self> {
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER, descriptor_count: 1 },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, descriptor_count: 1 },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 2 },
        ];
        let pool_info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: the device is alive.
        let pool = unsafe { device.raw.create_descriptor_pool(&pool_info, None) }
            .map_err(vk_err("vkCreateDescriptorPool"))?;
        let mut descriptors =
            ViewDescriptors { set: vk::DescriptorSet::null(), pool, device: device.clone() };
        let set_layouts = [layout.set_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&set_layouts);
        // SAFETY: the pool has room for this one set.
        descriptors.set = unsafe { device.raw.allocate_descriptor_sets(&alloc) }
            .map_err(vk_err("vkAllocateDescriptorSets"))?[0];
        device.set_name(pool, "view descriptor pool");
        device.set_name(descriptors.set, "view descriptor set");
        Ok(descriptors)
    }

    /// Points every binding at its region of `buffer`. The set must not be in use by a pending
    /// submission (the frame slot waits for its fence first).
    pub fn point_at(&mut self, buffer: &Buffer, regions: &ViewRegions) {
        assert!(regions.total() <= buffer.size, "the regions lie inside the buffer");
        let info =
            |r: Region| [vk::DescriptorBufferInfo { buffer: buffer.raw, offset: r.offset, range: r.size }];
        // The first row's block; a draw's dynamic offset moves to its own.
        let first_row = Region { offset: regions.material_rows.offset, size: MaterialRowBlock::STRIDE };
        let (f, l, m, k) =
            (info(regions.frame), info(regions.lights), info(first_row), info(regions.light_products));
        let writes = [
            (BINDING_FRAME, vk::DescriptorType::UNIFORM_BUFFER, &f),
            (BINDING_LIGHTS, vk::DescriptorType::STORAGE_BUFFER, &l),
            (BINDING_MATERIAL_ROW, vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, &m),
            (BINDING_LIGHT_PRODUCTS, vk::DescriptorType::STORAGE_BUFFER, &k),
        ]
        .map(|(binding, ty, buffer)| {
            vk::WriteDescriptorSet::default()
                .dst_set(self.set)
                .dst_binding(binding)
                .descriptor_type(ty)
                .buffer_info(buffer)
        });
        // SAFETY: the set and buffer are alive, the set is not in use (caller's contract, kept by
        // the frame slot), the types match the layout and the ranges lie inside the buffer.
        unsafe { self.device.raw.update_descriptor_sets(&writes, &[]) };
    }
}

impl Drop for ViewDescriptors {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the GPU first; destroying the pool frees the set.
        unsafe { self.device.raw.destroy_descriptor_pool(self.pool, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_are_aligned_and_do_not_overlap() {
        let r = ViewRegions::packed([96, 48 * 3, 32, 1]);
        assert_eq!(
            [r.frame.offset, r.lights.offset, r.material_rows.offset, r.light_products.offset],
            [0, 256, 512, 768]
        );
        assert_eq!(r.total(), 769);
        let r = ViewRegions::packed([300, 4, 4, 4]);
        assert_eq!(r.lights.offset, 512, "a region longer than the alignment pushes the next one on");
    }
}
