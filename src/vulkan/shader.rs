//! The SPIR-V that `build.rs` compiled from `glsl/`, embedded in the binary, and shader
//! modules made from it.

use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::device::Device;
use crate::error::{Result, vk_err};

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// Which pair of shaders a pipeline runs: one per interpolation mode, plus an unlit baseline
/// for benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PipelineKind {
    Faceted,
    Gouraud,
    Phong,
    /// The same vertex transform and raster as the others, a constant colour (no lighting).
    Constant,
}

impl PipelineKind {
    /// Vertex and fragment SPIR-V.
    pub fn spirv(self) -> (&'static [u8], &'static [u8]) {
        match self {
            PipelineKind::Faceted => (spirv!("faceted.vert"), spirv!("faceted.frag")),
            PipelineKind::Gouraud => (spirv!("gouraud.vert"), spirv!("gouraud.frag")),
            PipelineKind::Phong => (spirv!("phong.vert"), spirv!("phong.frag")),
            PipelineKind::Constant => (spirv!("constant.vert"), spirv!("constant.frag")),
        }
    }

    /// Whether it reads [`crate::gpu_types::FacetedVertex`] (else `SmoothVertex`).
    pub fn faceted_vertices(self) -> bool {
        self == PipelineKind::Faceted
    }
}

impl From<crate::shading::Interpolation> for PipelineKind {
    fn from(i: crate::shading::Interpolation) -> Self {
        match i {
            crate::shading::Interpolation::Faceted => PipelineKind::Faceted,
            crate::shading::Interpolation::Gouraud => PipelineKind::Gouraud,
            crate::shading::Interpolation::Phong => PipelineKind::Phong,
        }
    }
}

/// A `VkShaderModule`, destroyed on drop.
pub struct ShaderModule {
    pub(crate) raw: vk::ShaderModule,
    device: Arc<Device>,
}

impl ShaderModule {
    /// A module from SPIR-V bytes (re-aligned to words by `ash::util::read_spv`).
    pub fn new(device: &Arc<Device>, spirv: &[u8], name: &str) -> Result<ShaderModule> {
        let words = ash::util::read_spv(&mut Cursor::new(spirv)).expect("build.rs emits whole SPIR-V words");
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: the device is alive; the words are valid SPIR-V from glslc/shaderc.
        let raw = unsafe { device.raw.create_shader_module(&info, None) }
            .map_err(vk_err("vkCreateShaderModule"))?;
        device.set_name(raw, name);
        Ok(ShaderModule { raw, device: device.clone() })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: modules are only needed while pipelines are created.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}
