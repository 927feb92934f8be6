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

/// A mode's vertex and fragment SPIR-V in its four pass variants (`build.rs`), in the order
/// of [`VARIANT_SUFFIXES`].
macro_rules! variants {
    ($mode:literal) => {
        [
            (spirv!($mode, ".vert"), spirv!($mode, ".frag")),
            (spirv!($mode, "-g.vert"), spirv!($mode, "-g.frag")),
            (spirv!($mode, "-t.vert"), spirv!($mode, "-t.frag")),
            (spirv!($mode, "-gt.vert"), spirv!($mode, "-gt.frag")),
        ]
    };
}

/// The pass variants' file suffixes ([`PassGroups::shader_suffix`]), in [`ModeShaders`] order.
const VARIANT_SUFFIXES: [&str; 4] = ["", "-g", "-t", "-gt"];

/// A mode's shaders: the vertex and fragment SPIR-V of each pass variant, and which vertex
/// stream its vertex shader reads.
struct ModeShaders {
    /// Vertex and fragment SPIR-V, one pair per [`VARIANT_SUFFIXES`] entry.
    variants: [(&'static [u8], &'static [u8]); 4],
    /// It reads `FacetedVertex` (else `SmoothVertex`).
    faceted_vertices: bool,
}

/// The one table from a mode to its shaders (`glsl/<mode>.{vert,frag}`, built in every pass
/// variant by `build.rs`). A new mode is a line here.
const fn mode_shaders(mode: Interpolation) -> ModeShaders {
    match mode {
        Interpolation::Faceted => ModeShaders { variants: variants!("faceted"), faceted_vertices: true },
        Interpolation::Gouraud => ModeShaders { variants: variants!("gouraud"), faceted_vertices: false },
        Interpolation::Phong => ModeShaders { variants: variants!("phong"), faceted_vertices: false },
    }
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
            Program::Shaded(mode) => {
                let suffix = groups.shader_suffix();
                let variant = VARIANT_SUFFIXES.iter().position(|&s| s == suffix);
                mode_shaders(mode).variants[variant.expect("build.rs builds every pass variant")]
            }
            Program::Unlit => {
                assert_eq!(groups, PassGroups::NONE, "the unlit baseline renders colour only");
                (spirv!("unlit.vert"), spirv!("unlit.frag"))
            }
        }
    }

    /// Whether it reads `FacetedVertex` (else `SmoothVertex`).
    pub fn faceted_vertices(self) -> bool {
        match self {
            Program::Shaded(mode) => mode_shaders(mode).faceted_vertices,
            Program::Unlit => false,
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mode_has_every_pass_variant() {
        let groups = [false, true]
            .into_iter()
            .flat_map(|g| [false, true].map(|t| PassGroups { geometry: g, terms: t }));
        for groups in groups {
            for mode in Interpolation::ALL {
                let (vert, frag) = Program::Shaded(mode).spirv(groups);
                for spirv in [vert, frag] {
                    assert_eq!(spirv[..4], 0x0723_0203u32.to_le_bytes(), "{mode}{}", groups.shader_suffix());
                }
            }
        }
        let faceted = Interpolation::ALL.map(|m| Program::Shaded(m).faceted_vertices());
        assert_eq!(faceted, [true, false, false]);
        assert!(!Program::Unlit.faceted_vertices());
    }
}
