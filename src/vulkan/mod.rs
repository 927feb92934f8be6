//! The Vulkan path, one file per object in lifecycle order:
//!
//! `instance` (loader, instance, validation messenger in `debug`) → `adapter` (physical
//! devices and the choice among them) → `device` (logical device, queue, allocator) →
//! `memory` (buffers, images) and `upload` (staging) → `render_pass` and `target`
//! (offscreen images, framebuffer) → `shader`, `pipeline`, `pick` (the subpass that picks
//! one sample of the labels), `pipeline_cache` →
//! `descriptors` → `commands` (record, submit, wait) with `encoder` (the safe recording
//! of draws, copies and barriers, readback included) and `query` (the timestamps between a
//! frame's parts). Pure translations live in `conv`.
//!
//! Ownership: each wrapper destroys its handle on drop and holds an `Arc` of its parent
//! ([`device::Device`] holds the [`instance::Instance`], everything else the device), so a
//! parent can never go first; structs that own several objects declare them child-first.
//! All `unsafe` of the crate lives in this module.

pub(crate) mod adapter;
pub(crate) mod commands;
pub(crate) mod conv;
pub(crate) mod debug;
pub(crate) mod descriptors;
pub(crate) mod device;
pub(crate) mod encoder;
pub(crate) mod instance;
pub(crate) mod memory;
pub(crate) mod pick;
pub(crate) mod pipeline;
pub(crate) mod pipeline_cache;
pub(crate) mod query;
pub(crate) mod render_pass;
pub(crate) mod shader;
pub(crate) mod target;
pub(crate) mod upload;

pub use adapter::{AdapterInfo, select as select_adapter};
pub use debug::ValidationLog;
pub use device::Device;
pub use instance::{Instance, InstanceDesc, keep_drivers_loaded};
pub use memory::{Buffer, BufferDesc, Image, ImageDesc, MemoryUse};
pub use pipeline::{Pipeline, PipelineDesc, PipelineLayout};
pub use pipeline_cache::{CacheLocation, PipelineCache};
pub use render_pass::{RenderPass, RenderPassDesc};
pub use shader::{Program, ShaderModule};
pub use target::{RenderTarget, TargetDesc};

/// The `ash` device behind `device`, for calls vkshade does not wrap: the one way out of the
/// safe API.
///
/// # Safety
///
/// Objects made with it are the caller's: they must be destroyed before the last
/// `Arc<Device>` goes (the validation layer reports any that are not), and nothing done
/// through it may destroy, or change the state of, an object vkshade made.
pub unsafe fn ash_device(device: &Device) -> &ash::Device {
    device.raw()
}
