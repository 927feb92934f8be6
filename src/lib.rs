//! vkshade (placeholder lib.rs, being written)
pub mod camera;
pub mod draw;
pub mod error;
pub mod frame;
pub mod gpu_types;
pub mod light;
pub mod material;
pub mod mesh;
pub mod scene;
pub mod shader_defines;
pub mod shading;

pub use error::{Error, InputError, Result};
pub mod bench;
pub mod cli;
pub mod output;
pub mod renderer;
pub mod vulkan;
