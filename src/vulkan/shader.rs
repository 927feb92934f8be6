//! The SPIR-V that `build.rs` compiled from `glsl/`, embedded in the binary, and shader
//! modules made from it.

use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::device::Device;
use crate::error::{Result, vk_err};
use crate::frame::attachments::PassGroups;
use crate::shading::Interpolation;

macro_rules! spirv {
    ($($name:literal),+) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $($name),+, ".spv"))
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

/// A mode's vertex and fragment SPIR-V in its four pass variants (`build.rs`).
macro_rules! variants {
    ($mode:literal, $groups:expr) => {
        match $groups.shader_suffix() {
            "" => (spirv!($mode, ".vert"), spirv!($mode, ".frag")),
            "-g" => (spirv!($mode, "-g.vert"), spirv!($mode, "-g.frag")),
            "-t" => (spirv!($mode, "-t.vert"), spirv!($mode, "-t.frag")),
            _ => (spirv!($mode, "-gt.vert"), spirv!($mode, "-gt.frag")),
        }
    };
}

/// The sample pick of 4-sample renders with geometry passes: vertex and fragment SPIR-V.
pub fn pick_spirv() -> (&'static [u8], &'static [u8]) {
    (spirv!("pick.vert"), spirv!("pick.frag"))
}

impl Program {
    /// Vertex and fragment SPIR-V, writing the pass attachments of `groups` too. The unlit
    /// baseline has no pass outputs.
    pub fn spirv(self, groups: PassGroups) -> (&'static [u8], &'static [u8]) {
        match self {
            Program::Shaded(Interpolation::Faceted) => variants!("faceted", groups),
            Program::Shaded(Interpolation::Gouraud) => variants!("gouraud", groups),
            Program::Shaded(Interpolation::Phong) => variants!("phong", groups),
            Program::Unlit => {
                assert_eq!(groups, PassGroups::NONE, "the unlit baseline renders colour only");
                (spirv!("unlit.vert"), spirv!("unlit.frag"))
            }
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
