//! What can go wrong setting a value of a loaded scene in code: a key path that names nothing
//! ([`KeyError`], from [`super::keys`]) and a colour model the scene cannot turn to
//! ([`ColorModelError`]). Each variant holds the values; its text is what a user reads after
//! where the value came from (a sweep's file and line, a flag).

use super::check::ValueError;
use super::color::ColorError;
use crate::spectral::SpectrumError;

/// Why a key path names no value of a scene, or why a value cannot be set there.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KeyError {
    /// Text that is no key path at all.
    #[error("`{path}` is not a key path ({why})")]
    NotAKeyPath {
        /// The path as written.
        path: String,
        /// What is wrong with its syntax.
        why: &'static str,
    },
    /// `materials.KEY` without a name.
    #[error("a material is named: materials.NAME.KEY")]
    MaterialUnnamed,
    /// A material the scene does not have, with those it has.
    #[error("the scene has no material `{name}` (it has: {})", has.join(", "))]
    NoMaterial {
        /// The name given.
        name: String,
        /// The scene's materials.
        has: Vec<String>,
    },
    /// An object's material that the scene does not have.
    #[error("the scene has no material `{name}`")]
    UnknownMaterial {
        /// The name given.
        name: String,
    },
    /// `lights[i]` in a scene lit by the camera's rig.
    #[error("the scene names no [[lights]]: its default rig follows the camera")]
    NoLights,
    /// `lights[i]` past the last light.
    #[error("the scene has {count} light(s): lights[0] to lights[{}]", count.saturating_sub(1))]
    LightIndex {
        /// How many lights the scene has.
        count: usize,
    },
    /// `objects[i]` past the last object.
    #[error("the scene has {count} object(s): objects[0] to objects[{}]", count.saturating_sub(1))]
    ObjectIndex {
        /// How many objects the scene has.
        count: usize,
    },
    /// A table's key that does not exist, with those that do.
    #[error("`{table}` has no key `{}` (known: {})", name.as_deref().unwrap_or("?"), known.join(", "))]
    UnknownField {
        /// The table, as the path writes it (`materials.NAME`).
        table: &'static str,
        /// The key given (`None`: an index where a key belongs).
        name: Option<String>,
        /// The keys it has.
        known: Vec<&'static str>,
    },
    /// A path to something that is not a settable value.
    #[error(
        "`{path}` is not a value a sweep can set (image.background, image.samples, \
         ambient.intensity, shading.KEY, materials.NAME.KEY, lights[i].KEY, objects[i].KEY)"
    )]
    NotSettable {
        /// The path as written.
        path: String,
    },
    /// A value of the wrong type, as the TOML decoder says it.
    #[error("{message}")]
    Type {
        /// The decoder's words.
        message: String,
    },
    /// A value that fails its check.
    #[error(transparent)]
    Value(#[from] ValueError),
    /// A colour value that fails its check.
    #[error("{}", .0.describe())]
    Color(ColorError),
    /// A `shading.terms` name that is no term.
    #[error("unknown term `{name}` (known: {})", crate::shading::Terms::NAMES.join(", "))]
    UnknownTerm {
        /// The name given.
        name: String,
    },
    /// A key the light's kind does not have (a point light's `cutoff`).
    #[error("a {kind} light has no {key}")]
    Inapplicable {
        /// `directional`, `point` or `spot`.
        kind: &'static str,
        /// The key.
        key: &'static str,
    },
    /// Attenuation coefficients that fail their check.
    #[error("{0}")]
    Attenuation(#[from] crate::shading::light::AttenuationError),
    /// A spectral scene that would use a mesh's vertex colours.
    #[error(transparent)]
    VertexColors(#[from] VertexColorsError),
    /// A colour model the scene cannot turn to.
    #[error(transparent)]
    ColorModel(#[from] ColorModelError),
    /// A crease angle on a built-in mesh.
    #[error("`{name}` is a built-in mesh, whose normals are fixed")]
    BuiltinMesh {
        /// The mesh.
        name: String,
    },
    /// A mesh that could not be loaded again for a new crease angle.
    #[error("{message}")]
    Reload {
        /// The loader's error, in words.
        message: String,
    },
}

/// Why a scene cannot turn spectral ([`super::Scene::set_color_model`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ColorModelError {
    /// The ambient intensity has no spectrum.
    #[error("I_La: {0}")]
    Ambient(SpectrumError),
    /// A material's colours have none.
    #[error("material `{name}`: {source}")]
    Material {
        /// The material.
        name: String,
        /// Why.
        source: SpectrumError,
    },
    /// A light's intensities have none.
    #[error("lights[{index}]: {source}")]
    Light {
        /// The light's index.
        index: usize,
        /// Why.
        source: SpectrumError,
    },
    /// A mesh's vertex colours would be used.
    #[error(transparent)]
    VertexColors(#[from] VertexColorsError),
}

/// A spectral scene in which a draw would use its mesh's vertex colours
/// ([`super::Scene::check_spectral`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "`{mesh}` has vertex colours, which `color_model = \"spectral\"` cannot use (an RGB                          colour per vertex is no spectrum): give material `{material}` vertex_color = \"ignore\", or                          use color_model = \"rgb\""
)]
pub struct VertexColorsError {
    /// The object's index in the scene.
    pub object: usize,
    /// Its mesh.
    pub mesh: String,
    /// The material that uses the vertex colours.
    pub material: String,
}
