//! The scene file's schema, as serde sees it: every section and key, nothing checked beyond
//! types. Unknown keys are errors (`deny_unknown_fields`): a typo must not be ignored.
//! [`super::parse`] turns this into a checked [`super::Scene`].
//!
//! Each field is one TOML key of the same name; `None` means the key is absent and
//! [`super::parse`] supplies the default stated here (docs/scene-files.md is the annotated
//! version). Colours and intensities ([`RawColor`]) are linear, per channel,
//! `>= 0`, or (with `[shading] color_model = "spectral"`) spectra; positions and directions are
//! in world space, in scene units; angles are in degrees.

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::value::MapAccessDeserializer;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};

use crate::camera::CameraSpec;
use crate::shading::{ColorModel, Cull, SpecularModel, Viewer};

/// `Deserialize` for a unit-only enum of [`crate::shading`] by its variants' names in a scene
/// file: the calls serde's derive makes (`deserialize_enum`, then the variant's name as an
/// identifier, then a unit variant), so that a bad value is refused in the derive's words.
macro_rules! deserialize_by_name {
    ($ty:ident { $($name:literal => $variant:ident),+ $(,)? }) => {
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                const NAMES: &[&str] = &[$($name),+];
                struct Name;
                impl<'de> Visitor<'de> for Name {
                    type Value = $ty;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        f.write_str("variant identifier")
                    }
                    fn visit_str<E: de::Error>(self, name: &str) -> Result<$ty, E> {
                        match name {
                            $($name => Ok($ty::$variant),)+
                            _ => Err(E::unknown_variant(name, NAMES)),
                        }
                    }
                }
                impl<'de> de::DeserializeSeed<'de> for Name {
                    type Value = $ty;
                    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<$ty, D::Error> {
                        d.deserialize_identifier(Name)
                    }
                }
                struct Unit;
                impl<'de> Visitor<'de> for Unit {
                    type Value = $ty;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        f.write_str(concat!("enum ", stringify!($ty)))
                    }
                    fn visit_enum<A: de::EnumAccess<'de>>(self, data: A) -> Result<$ty, A::Error> {
                        let (value, variant) = data.variant_seed(Name)?;
                        de::VariantAccess::unit_variant(variant)?;
                        Ok(value)
                    }
                }
                deserializer.deserialize_enum(stringify!($ty), NAMES, Unit)
            }
        }
    };
}

/// A whole scene file, one field per top-level table.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    /// `[image]`: size, samples, background, colour encoding.
    pub image: Option<RawImage>,
    /// `[camera]`: its keys are [`crate::camera::CameraSpec`]'s.
    pub camera: Option<CameraSpec>,
    /// `[shading]`: interpolation, specular model, viewer, faces, terms.
    pub shading: Option<RawShading>,
    /// `[ambient]`: the global ambient intensity `I_La`.
    pub ambient: Option<RawAmbient>,
    /// `[[lights]]`, summed in order. Absent: the default rig fixed to the camera
    /// ([`super::default_lights`]); `lights = []`: no lights at all.
    pub lights: Option<Vec<RawLight>>,
    /// `[materials.NAME]`, by the name an object's `material` key gives.
    #[serde(default)]
    pub materials: BTreeMap<String, RawMaterial>,
    /// `[[objects]]`, one mesh each.
    #[serde(default)]
    pub objects: Vec<RawObject>,
    /// `[views]`, `[[sweep]]` and `[output]` belong to a job ([`crate::job::load()`]), which
    /// reads and checks them; a scene accepts them, unread.
    #[serde(rename = "views")]
    pub _views: Option<toml::Value>,
    /// `[[sweep]]`: read by [`crate::job::load()`], accepted unread by a scene (see `views`).
    #[serde(rename = "sweep")]
    pub _sweep: Option<toml::Value>,
    /// `[output]`: read by [`crate::job::load()`], accepted unread by a scene (see `views`).
    #[serde(rename = "output")]
    pub _output: Option<toml::Value>,
}

/// A run of `[[objects]]` tables alone ([`super::sections`]): what [`RawScene::objects`] is
/// read from, a few thousand at a time.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObjects {
    /// `[[objects]]`, in order.
    pub objects: Vec<RawObject>,
}

/// `[image]`: the output image.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawImage {
    /// `width`, pixels, at least 1 and within the device's `maxImageDimension2D`; default 800.
    pub width: Option<u32>,
    /// `height`, pixels, at least 1 and within the device's `maxImageDimension2D`; default 600.
    pub height: Option<u32>,
    /// `samples`, multisample count per pixel: 1 (default) or 4.
    pub samples: Option<u32>,
    /// `background`, linear RGBA (alpha 1 if three numbers are given); default
    /// `[0.02, 0.02, 0.025, 1]`.
    pub background: Option<Rgba>,
    /// `color`, how the colour output is encoded: `"srgb"` (default) or `"linear"`.
    pub color: Option<RawColorEncoding>,
}

/// `[image] color`: the colour output's encoding.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawColorEncoding {
    /// `"srgb"` (the default): shaded values are linear and the sRGB curve encodes them on
    /// output.
    Srgb,
    /// `"linear"`: shaded values are written as computed, as OpenGL 1.x did.
    Linear,
}

/// `[shading]`: how the shading equation is evaluated.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawShading {
    /// `interpolation`: `"faceted"`, `"gouraud"` or `"phong"` (default).
    pub interpolation: Option<crate::shading::Interpolation>,
    /// `specular`: `"blinn-phong"` (default) or `"phong"`.
    pub specular: Option<SpecularModel>,
    /// `viewer`: `"local"` (default) or `"infinite"`.
    pub viewer: Option<Viewer>,
    /// `two_sided`: light back faces with the flipped normal; default `false`.
    pub two_sided: Option<bool>,
    /// `cull`: `"none"` (default) or `"back"`.
    pub cull: Option<Cull>,
    /// `terms`: which of `"emissive"`, `"ambient"`, `"diffuse"`, `"specular"` are summed;
    /// default all four, an unknown name is an error.
    pub terms: Option<Vec<String>>,
    /// `color_model`: `"rgb"` (default) or `"spectral"`: whether colours and intensities are
    /// RGB or spectra ([`RawColor`]).
    pub color_model: Option<ColorModel>,
}

// `[shading] specular`, `viewer` and `cull` take the real enums' variants by name, as
// `interpolation` and `color_model` do; the names are the kebab-case of the variants, and a bad
// one is refused with serde's words (`unknown variant `x`, expected `none` or `back``).
deserialize_by_name!(SpecularModel {
    // `n·h`, with `h` the half vector of `l` and `v` (the default).
    "blinn-phong" => BlinnPhong,
    // `r·v`, with `r` the reflection of `l` about `n`.
    "phong" => Phong,
});
deserialize_by_name!(Viewer {
    // `v` points from each surface point to the eye (the default).
    "local" => Local,
    // One `v` for the whole image, the camera's backward axis (OpenGL's default,
    // `GL_LIGHT_MODEL_LOCAL_VIEWER` false).
    "infinite" => Infinite,
});
deserialize_by_name!(Cull {
    // Both faces are drawn (the default).
    "none" => None,
    // Clockwise triangles (as seen) are discarded.
    "back" => Back,
});

/// `[ambient]`: the light that reaches every surface from no particular direction.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAmbient {
    /// `intensity`, `I_La`, multiplied by each material's `k_a`; default 0.2 (OpenGL's
    /// `GL_LIGHT_MODEL_AMBIENT`).
    pub intensity: Option<RawColor>,
}

/// One `[[lights]]` entry. Which keys apply depends on `kind`; a key the kind has not
/// (a `position` on a directional light, a `cutoff` off a spot) is an error.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLight {
    /// `kind` (required): `"directional"`, `"point"` or `"spot"`.
    pub kind: RawLightKind,
    /// `direction`, world space, non-zero (normalised on load): the way a directional light's
    /// rays travel, or a spot's cone axis. Required for those two kinds.
    pub direction: Option<[f32; 3]>,
    /// `position`, world space: required for point and spot lights.
    pub position: Option<[f32; 3]>,
    /// `intensity`: the default of both `diffuse` and `specular` (`I_d` and `I_s`); default 1.
    pub intensity: Option<RawColor>,
    /// `ambient`, `I_a,j`, this light's contribution to the ambient term; default 0.
    pub ambient: Option<RawColor>,
    /// `diffuse`, `I_d,j`; default `intensity`.
    pub diffuse: Option<RawColor>,
    /// `specular`, `I_s,j`; default `intensity`.
    pub specular: Option<RawColor>,
    /// `attenuation`, `[a, b, c]` of `1 / (a + b·d + c·d²)` with `d` the distance in scene
    /// units; default `[1, 0, 0]`. Must be positive at every `d >= 0` (`a > 0`). A directional
    /// light ignores it, with a warning.
    pub attenuation: Option<[f32; 3]>,
    /// `cutoff`, the spot cone's half angle in degrees, `0..=90`; required on a spot, an error
    /// on other kinds.
    pub cutoff: Option<f32>,
    /// `exponent`, the spot's falloff `(cos angle)^exponent` inside the cone, `>= 0`; default 0
    /// (a hard-edged cone). Spot lights only.
    pub exponent: Option<f32>,
}

/// `[[lights]] kind`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawLightKind {
    /// `"directional"`: parallel rays along `direction`, no attenuation (a sun).
    Directional,
    /// `"point"`: from `position` in every direction, attenuated by distance.
    Point,
    /// `"spot"`: a point light limited to a cone about `direction` (`cutoff`, `exponent`).
    Spot,
}

/// One `[materials.NAME]` table: a preset, its coefficients overridden one by one, or the
/// coefficients alone (starting from the default grey plastic).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    /// `preset`: `"metal"`, `"plastic"` or `"planet"` (docs/scene-files.md's table of `k_a`, `k_d`,
    /// `k_s`, `n_s`); absent: the default 0.8 grey plastic.
    pub preset: Option<String>,
    /// `color`, the preset's base colour `c`; default 0.8 grey. Only with `preset`: without
    /// one it is an error (give `diffuse`).
    pub color: Option<RawColor>,
    /// `emissive`, `k_e`: overrides the preset's (0 in every preset).
    pub emissive: Option<RawColor>,
    /// `ambient`, `k_a`: overrides the preset's.
    pub ambient: Option<RawColor>,
    /// `diffuse`, `k_d`: overrides the preset's.
    pub diffuse: Option<RawColor>,
    /// `specular`, `k_s`: overrides the preset's.
    pub specular: Option<RawColor>,
    /// `shininess`, the specular exponent `n_s`, a finite number `>= 0`: overrides the preset's.
    pub shininess: Option<f32>,
    /// `"diffuse"`, `"emissive"` or `"ignore"`: [`crate::shading::material::VertexColor`].
    pub vertex_color: Option<String>,
}

/// One `[[objects]]` entry: a mesh, its material and its placement in the world. The
/// transform applies scale, then rotation, then translation.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObject {
    /// `mesh` (required): an OBJ, PLY or STL path relative to the scene file, or a built-in
    /// mesh: `"sphere"`, `"plane"`, `"cube"`.
    pub mesh: String,
    /// `material`: a name from `[materials]`, for every face. Absent: the OBJ's own MTL
    /// materials, else the default grey plastic.
    pub material: Option<String>,
    /// `translate`, world-space offset in scene units; default `[0, 0, 0]`.
    pub translate: Option<[f32; 3]>,
    /// `rotate`, degrees about x, then y, then z; default `[0, 0, 0]`.
    pub rotate: Option<[f32; 3]>,
    /// `scale`, a number (uniform) or `[x, y, z]`, each non-zero (negative mirrors, with the
    /// triangles re-wound); default 1.
    pub scale: Option<Rgb>,
    /// `crease_angle`, degrees in `0..=180`, for normals computed where the mesh has none:
    /// faces meeting at a larger angle keep a hard edge; default 60.
    pub crease_angle: Option<f32>,
    /// `weld`: merge bit-equal positions before computing normals (fixes the teapot's seams);
    /// default `false`, always on for STL.
    pub weld: Option<bool>,
}

impl RawObject {
    /// An object of `mesh` and nothing else: every other key at its default.
    pub fn of_mesh(mesh: &str) -> RawObject {
        RawObject {
            mesh: mesh.to_string(),
            material: None,
            translate: None,
            rotate: None,
            scale: None,
            crease_angle: None,
            weld: None,
        }
    }
}

/// Three numbers, or one number meaning all three (a grey, a uniform scale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgb(pub [f32; 3]);

/// A colour or intensity: a number or `[r, g, b]`, or a table describing a spectrum
/// ([`RawSpectrum`]; spectral scenes only, [`super::color`] checks which).
#[derive(Debug, Clone, PartialEq)]
pub enum RawColor {
    /// `0.8`, `[0.9, 0.5, 0.3]`.
    Rgb(Rgb),
    /// `{ illuminant = "D65" }`, `{ spectrum = [[380.0, 0.05], ...], scale = 0.5 }`, ...
    Spectrum(RawSpectrum),
}

/// A spectrum's description: one of `spectrum`, `illuminant`, `blackbody`, `colorchecker`,
/// and optionally `scale` (checked in [`super::color`]).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSpectrum {
    /// `spectrum`: `[nm, value]` samples, wavelengths increasing, values `>= 0`, at least two;
    /// linearly interpolated, flat beyond the ends.
    pub spectrum: Option<Vec<[f32; 2]>>,
    /// `illuminant`: a CIE illuminant's name (`"D65"`, `"A"`, `"F11"`, ...), normalised to Y = 1.
    pub illuminant: Option<String>,
    /// `blackbody`: Planck's law at this temperature, K, normalised to Y = 1.
    pub blackbody: Option<f32>,
    /// `colorchecker`: a ColorChecker Classic patch's reflectance by name (`"dark skin"`).
    pub colorchecker: Option<String>,
    /// `scale`: a factor `>= 0` on the spectrum; default 1.
    pub scale: Option<f32>,
}

impl<'de> Deserialize<'de> for RawColor {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ColorVisitor)
    }
}

/// [`RawColor`]'s forms: what [`Rgb`] takes, or a table.
struct ColorVisitor;

impl ColorVisitor {
    const NUMBERS: NumbersVisitor = NumbersVisitor { allowed: &[1, 3] };

    fn rgb(v: Vec<f32>) -> RawColor {
        RawColor::Rgb(Rgb(if v.len() == 1 { [v[0]; 3] } else { [v[0], v[1], v[2]] }))
    }
}

impl<'de> Visitor<'de> for ColorVisitor {
    type Value = RawColor;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}, or a spectrum table such as {{ illuminant = \"D65\" }}", Self::NUMBERS.expected())
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Self::NUMBERS.visit_f64(v).map(Self::rgb)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        Self::NUMBERS.visit_i64(v).map(Self::rgb)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        Self::NUMBERS.visit_u64(v).map(Self::rgb)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
        Self::NUMBERS.visit_seq(seq).map(Self::rgb)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
        RawSpectrum::deserialize(MapAccessDeserializer::new(map)).map(RawColor::Spectrum)
    }
}

/// Four numbers, or three with alpha 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgba(pub [f32; 4]);

impl<'de> Deserialize<'de> for Rgb {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_any(NumbersVisitor { allowed: &[1, 3] })?;
        Ok(Rgb(if v.len() == 1 { [v[0]; 3] } else { [v[0], v[1], v[2]] }))
    }
}

impl<'de> Deserialize<'de> for Rgba {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_seq(NumbersVisitor { allowed: &[3, 4] })?;
        Ok(Rgba([v[0], v[1], v[2], v.get(3).copied().unwrap_or(1.0)]))
    }
}

/// Accepts a number or an array of numbers whose length is in `allowed` (1 = a bare number).
struct NumbersVisitor {
    allowed: &'static [usize],
}

impl NumbersVisitor {
    fn expected(&self) -> String {
        let lengths: Vec<String> = self.allowed.iter().filter(|&&n| n > 1).map(|n| n.to_string()).collect();
        let array = format!("an array of {} numbers", lengths.join(" or "));
        if self.allowed.contains(&1) { format!("a number or {array}") } else { array }
    }
}

impl<'de> Visitor<'de> for NumbersVisitor {
    type Value = Vec<f32>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.expected())
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        if self.allowed.contains(&1) {
            Ok(vec![v as f32])
        } else {
            Err(E::invalid_type(de::Unexpected::Float(v), &self))
        }
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        if self.allowed.contains(&1) {
            Ok(vec![v as f32])
        } else {
            Err(E::invalid_type(de::Unexpected::Signed(v), &self))
        }
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        self.visit_i64(v.min(i64::MAX as u64) as i64)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut values = Vec::new();
        while let Some(v) = seq.next_element::<f32>()? {
            values.push(v);
        }
        if values.len() > 1 && self.allowed.contains(&values.len()) {
            Ok(values)
        } else {
            Err(de::Error::invalid_length(values.len(), &self))
        }
    }
}
