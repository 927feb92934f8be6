//! The SPIR-V that `build.rs` compiled from `glsl/`, embedded in the binary, and shader
//! modules made from it.

use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::device::Device;
use crate::error::{Result, vk_err};
use crate::shading::Interpolation;

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// Which pair of shaders a pipeline runs: a mode's, or the unlit baseline of the benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Program {
    /// The shading model, evaluated where the mode says.
    Shaded(Interpolation),
    /// The same vertex transform and raster as the others, each material's `k_d` unlit.
    Unlit,
}

impl Program {
    /// Vertex and fragment SPIR-V.
    pub fn spirv(self) -> (&'static [u8], &'static [u8]) {
        match self {
            Program::Shaded(Interpolation::Faceted) => (spirv!("faceted.vert"), spirv!("faceted.frag")),
            Program::Shaded(Interpolation::Gouraud) => (spirv!("gouraud.vert"), spirv!("gouraud.frag")),
            Program::Shaded(Interpolation::Phong) => (spirv!("phong.vert"), spirv!("phong.frag")),
            Program::Unlit => (spirv!("unlit.vert"), spirv!("unlit.frag")),
        }
    }

    /// Whether it reads `FacetedVertex` (else `SmoothVertex`).
    pub fn faceted_vertices(self) -> bool {
        self == Program::Shaded(Interpolation::Faceted)
    }

    /// A name for debug labels.
    pub fn name(self) -> &'static str {
        match self {
            Program::Shaded(mode) => mode.name(),
            Program::Unlit => "unlit",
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
