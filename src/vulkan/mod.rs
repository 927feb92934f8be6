//! The Vulkan path, one file per object in lifecycle order:
//!
//! `instance.rs` (loader, instance, validation messenger in `debug.rs`) → `adapter.rs`
//! (physical devices and the choice among them) → `device.rs` (logical device, queue,
//! allocator) → `memory.rs` (buffers, images) and `upload.rs` (staging) → `render_pass.rs` and
//! `target.rs` (offscreen images, framebuffer) → `shader.rs`, `pipeline.rs`, `pick.rs` (the
//! subpass that picks one sample of the labels), `pipeline_cache.rs` → `descriptors.rs` →
//! `commands.rs` (record, submit, wait) with `encoder.rs` (the safe recording of draws, copies
//! and barriers, readback included) and `query.rs` (the timestamps between a frame's parts).
//! Pure translations live in `conv.rs`.
//!
//! **The public face** is the objects a user may make and hold beside a
//! [`crate::renderer::Renderer`] — [`Instance`], [`AdapterInfo`], [`Device`], [`Buffer`],
//! [`Image`], [`RenderPass`], [`RenderTarget`], [`ShaderModule`], [`Pipeline`],
//! [`PipelineCache`] — each made from a descriptor; recording (`commands`, `encoder`),
//! descriptor sets, queries and the picking subpass are the renderer's business and stay
//! inside the crate. The one way out to `ash` is [`ash_device`], `unsafe` and documented.
//!
//! ```no_run
//! use vkshade::vulkan::{AdapterInfo, Buffer, BufferDesc, Device, Instance, InstanceDesc};
//!
//! # fn main() -> vkshade::Result<()> {
//! let instance = Instance::new(&InstanceDesc { validation: true, ..Default::default() })?;
//! let adapters = AdapterInfo::enumerate(&instance)?;
//! let adapter = vkshade::vulkan::select_adapter(&adapters, None)?; // or "llvmpipe", "1"
//! let device = Device::new(&instance, adapter)?;
//! let staging = Buffer::new(&device, &BufferDesc::staging("my upload", 1 << 20))?;
//! assert_eq!(staging.size, 1 << 20);
//! # Ok(())
//! # }
//! ```
//!
//! Ownership: each wrapper destroys its handle on drop and holds an `Arc` of its parent
//! ([`Device`] holds the [`Instance`], everything else the device), so a parent can never go
//! first; structs that own several objects declare them child-first. All `unsafe` of the
//! crate's Vulkan calls lives in this module (the crate root denies `unsafe_code` elsewhere).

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
