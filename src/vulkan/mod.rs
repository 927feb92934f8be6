//! The Vulkan path, one file per object in lifecycle order:
//!
//! [`instance`] (loader, instance, validation messenger in [`debug`]) → [`adapter`] (physical
//! devices and the choice among them) → [`device`] (logical device, queue, allocator) →
//! [`memory`] (buffers, images) and [`upload`] (staging) → [`render_pass`] and [`target`]
//! (offscreen images, framebuffer) → [`shader`], [`pipeline`], [`pick`] (the subpass that picks
//! one sample of the labels), [`pipeline_cache`] →
//! [`descriptors`] → [`commands`] (record, submit, wait) with [`encoder`] (the safe recording
//! of draws, copies and barriers, readback included) and [`query`] (the timestamps between a
//! frame's parts). Pure translations live in [`conv`].
//!
//! Ownership: each wrapper destroys its handle on drop and holds an `Arc` of its parent
//! ([`device::Device`] holds the [`instance::Instance`], everything else the device), so a
//! parent can never go first; structs that own several objects declare them child-first.
//! All `unsafe` of the crate lives in this module.

pub mod adapter;
pub mod commands;
pub mod conv;
pub mod debug;
pub mod descriptors;
pub mod device;
pub mod encoder;
pub mod instance;
pub mod memory;
pub mod pick;
pub mod pipeline;
pub mod pipeline_cache;
pub mod query;
pub mod render_pass;
pub mod shader;
pub mod target;
pub mod upload;
